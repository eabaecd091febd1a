"""curvtensor: principal curvatures and directions of polygon meshes.

Built on G. Taubin, "Estimating the tensor of curvature of a surface from a polyhedral
approximation", ICCV 1995. The core is `curvature`, a pure function on arrays::

    import curvtensor as ct
    c = ct.curvature(vertices, faces)     # k1 >= k2; unit sphere, outward normals: k1 = k2 = 1
    c.k1, c.k2, c.d1, c.d2, c.normals, c.tensor, c.valid

Conventions are in ``docs/conventions.md`` and in the docstring of `curvtensor.result`.
"""

__version__ = "0.1.0"

from . import _jit  # noqa: F401  (first: the compiled-code cache keyed by the sources)
from .errors import MeshError, MeshWarning
from .estimators import METHODS, curvature
from .io.files import load, load_result, save
from .mesh import topology
from .mesh.polygons import Polygons, as_polygons
from .mesh.topology import orient
from .result import Curvature, Reason
from .studies.accuracy import curvature_errors, direction_error, relative_error, tensor_error

# Imported on first use (PEP 562), so that a command's start (`curvtensor compute`) does not
# pay for what it does not use: the test surfaces, smoothing (scipy.sparse), streaming, volumes.
_LAZY = {
    "surfaces": ("curvtensor.surfaces", None),
    "stream": ("curvtensor.stream", None),
    "interop": ("curvtensor.io.interop", None),
    "volume": ("curvtensor.io.volume", None),
    "smooth": ("curvtensor.smoothing", "smooth"),
}


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'curvtensor' has no attribute {name!r}")
    import importlib

    module, attribute = _LAZY[name]
    value = importlib.import_module(module)
    value = getattr(value, attribute) if attribute else value
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))

__all__ = [
    "curvature",
    "Curvature",
    "Reason",
    "Polygons",
    "as_polygons",
    "MeshError",
    "MeshWarning",
    "METHODS",
    "load",
    "load_result",
    "save",
    "smooth",
    "orient",
    "topology",
    "interop",
    "volume",
    "surfaces",
    "stream",
    "tensor_error",
    "curvature_errors",
    "relative_error",
    "direction_error",
    "__version__",
]
