"""Analytic test surfaces with exact ground truth (Section 6 of Taubin 1995, and more).

Every generator returns a `Surface`: a triangle mesh whose vertices lie on a smooth surface, and,
at every vertex, the exact unit normal, principal curvatures, principal directions and the exact
matrix ``M_p`` of equation (2),

    M_p = (3/8 k1 + 1/8 k2) d1 d1^t + (1/8 k1 + 3/8 k2) d2 d2^t = (2 K + trace(K) P) / 8,

where ``K`` is the (3, 3) shape operator (second fundamental form, zero along the normal) and
``P = I - N N^t``.

Conventions (the library's)
---------------------------
* Curvature is positive where the surface bends *away* from its normal: the unit sphere with
  outward normals has ``k1 = k2 = +1``. This is the negative of the paper's kappa
  (``x'' = kappa N``).
* ``k1 >= k2`` by value. ``d1``, ``d2`` are unit tangent vectors; they are NaN where the
  principal directions are undefined (umbilics, ``|k1 - k2| <= 1e-9 * max(1, |k1|, |k2|)``).
* Faces are counter-clockwise seen from the side the normal points to. Closed surfaces have
  outward normals. Open surfaces say in their docstring which side the normal is on.
* Units: curvature in 1/length of the vertex coordinates.

The paper's three experiments use `icosphere`, `torus` and `implicit`; the other generators
(`ellipsoid`, `cylinder`, `saddle`, `monkey_saddle`, `plane`) are for users' own tests. The
graph surfaces and the plane accept ``sampling="regular" | "jittered" | "random"``.

Modules
-------
==========  ==================================================================================
record      `Surface` and its constructors (`from_principal`, `from_shape_operator`)
shape       shape operators: `implicit_curvature`, `tensor_from_shape_operator`, principal parts
grids       connectivity: the icosahedron, four-to-one subdivision, grid triangles
parametric  `icosphere`, `torus`, `ellipsoid`, `cylinder`
graphs      `saddle`, `monkey_saddle`, `plane` and the sampling of their domains
levelset    the paper's ``f`` and its derivatives, grid rotations, the line search, `implicit`
==========  ==================================================================================

Every public name of this list is importable from ``curvtensor.surfaces``; the helpers the
modules share are public in the module that owns them.

References
----------
G. Taubin, "Estimating the tensor of curvature of a surface from a polyhedral approximation",
ICCV 1995, pp. 902-907. doi:10.1109/ICCV.1995.466840
"""

from .graphs import monkey_saddle, plane, saddle
from .levelset import IMPLICIT_ROTATIONS, ellipsoid_isosurface, implicit, paper_f, paper_f_gradient, paper_f_hessian
from .parametric import cylinder, ellipsoid, icosphere, torus
from .record import Surface
from .shape import implicit_curvature, tensor_from_shape_operator

__all__ = [
    "Surface",
    "icosphere",
    "torus",
    "implicit",
    "ellipsoid_isosurface",
    "ellipsoid",
    "cylinder",
    "saddle",
    "monkey_saddle",
    "plane",
    "paper_f",
    "paper_f_gradient",
    "paper_f_hessian",
    "implicit_curvature",
    "tensor_from_shape_operator",
    "IMPLICIT_ROTATIONS",
]
