"""The package's namespace: what ``import curvtensor`` loads, and the names it gives on first use."""

import subprocess
import sys

import curvtensor as ct

#: Not loaded by ``import curvtensor`` (nor by ``curvtensor compute``'s start): heavy optional
#: packages, and the parts of the package a curvature estimate does not use.
NOT_AT_IMPORT = (
    "matplotlib", "skimage", "meshio", "trimesh", "pyvista", "nibabel", "vtk", "scipy.sparse",
    "curvtensor.surfaces", "curvtensor.smoothing", "curvtensor.stream", "curvtensor.io.volume",
)  # fmt: skip


def _loaded_after(code: str) -> set:
    out = subprocess.run([sys.executable, "-c", f"import sys\n{code}\nprint('\\n'.join(sys.modules))"],
                         capture_output=True, text=True, check=True)  # fmt: skip
    return set(out.stdout.split())


def test_import_loads_only_the_core():
    loaded = _loaded_after("import curvtensor")
    assert "curvtensor.estimators" in loaded and "numba" in loaded
    assert sorted(loaded & set(NOT_AT_IMPORT)) == []


def test_the_command_line_parser_loads_no_sparse_algebra_or_plotting():
    # every subcommand registers its options (the smoothing ones read `curvtensor.smoothing`'s
    # defaults, which no longer import scipy.sparse): none of them loads those at start
    loaded = _loaded_after("from curvtensor.cli import build_parser\nbuild_parser()")
    assert sorted(loaded & {"scipy.sparse", "matplotlib", "skimage", "curvtensor.surfaces"}) == []


def test_lazy_names_resolve_to_their_modules():
    from curvtensor import interop, surfaces, volume  # noqa: F401  (from-imports go through __getattr__)
    from curvtensor.io import interop as real_interop
    from curvtensor.smoothing import smooth

    assert ct.smooth is smooth and ct.interop is real_interop and ct.surfaces.torus is surfaces.torus
    assert ct.stream.__name__ == "curvtensor.stream" and volume.__name__ == "curvtensor.io.volume"
    assert set(ct.__all__) <= set(dir(ct))
    try:
        ct.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("an unknown name must raise AttributeError")
