"""The entry point: method options, method-specific reasons and flags reach the result."""

import numpy as np
import pytest

import curvtensor as ct
from curvtensor import surfaces
from curvtensor.estimators.registry import lookup
from curvtensor.mesh.normals import vertex_normals
from curvtensor.mesh.polygons import as_polygons


@pytest.mark.parametrize(
    "method, options",
    [("quadric", {"rings": 1}), ("quadric", {"rings": 3}), ("quadric", {"degree": 3}), ("jet", {"rings": 3, "degree": 3})],
)  # fmt: skip
def test_options_reach_the_method(method, options):
    """`curvature(..., **options)` is the method's own estimate called with those options: the
    same values to the last bit, and not those of the method's defaults."""
    s = surfaces.torus(24)
    V = s.vertices
    P = as_polygons(s.faces, len(V))
    N = vertex_normals(V, P)
    direct = lookup(method)(V, P, N, **options)
    default = lookup(method)(V, P, N)
    c = ct.curvature(V, s.faces, method=method, **options)
    for name in ("k1", "k2", "d1", "d2"):
        np.testing.assert_array_equal(getattr(c, name), direct[name], err_msg=name)
    assert np.abs(direct["k1"] - default["k1"]).max() > 1e-6  # the option changes the answer here


def test_bad_options_name_the_method_and_the_option():
    s = surfaces.torus(24)
    with pytest.raises(ValueError, match="method 'quadric' has no option 'ring'; it takes rings, degree"):
        ct.curvature(s.vertices, s.faces, method="quadric", ring=2)
    with pytest.raises(ValueError, match="rings must be an integer"):
        ct.curvature(s.vertices, s.faces, method="quadric", rings=0)


def test_every_method_exposes_only_its_user_options():
    """The options a method takes are the keyword-only parameters of its registered estimate:
    what the batch compares to decide that an output was made with other settings. Internal
    inputs (corner indices, boundary masks) must not appear there."""
    from curvtensor.estimators.registry import resolve_options

    expected = {"taubin": {}, "taubin-lsq": {"ridge": 0.0}, "chen-schmitt": {}, "rusinkiewicz": {}, "meyer": {},
                "quadric": {"rings": 2, "degree": 2}, "jet": {"rings": 2, "degree": 4}}  # fmt: skip
    for method, options in expected.items():
        assert resolve_options(method) == options, method
    assert set(resolve_options("corrected")) == {"radius", "field", "mean"}


def test_method_reasons_and_flags():
    s = surfaces.saddle(9)
    with pytest.warns(ct.MeshWarning):
        c = ct.curvature(s.vertices, s.faces, method="meyer")
    boundary = c.reason == ct.Reason.BOUNDARY
    assert boundary.sum() == 32  # the 9 x 9 grid's rim
    assert np.isnan(c.k1[boundary]).all() and np.isfinite(c.k1[~boundary]).all()
    assert set(c.flags) == {"clamped"} and c.flags["clamped"].dtype == bool
    with pytest.raises(ValueError):
        c.flags["clamped"][0] = True
    lsq = ct.curvature(s.vertices, s.faces, method="taubin-lsq")
    assert lsq.flags["fallback"].shape == (len(s.vertices),)


@pytest.mark.parametrize("method", sorted(ct.METHODS))
def test_zero_area_face_changes_no_method(method):
    """A face of exactly zero area carries no weight and makes no neighbours, in every method:
    the values are those of the mesh without it (the MeshWarning says "no weight"). The face
    joins vertex p, a copy w of p, and a far vertex q that is no neighbour of p. Without the
    care the neighbour-list methods (chen-schmitt, quadric, jet) change by 1e-2 to 1."""
    s = surfaces.torus(12)  # not a sphere, where every far vertex would fit the same curvature
    V, F = s.vertices, s.faces
    p, q = 0, len(V) // 2 + 3  # q: across the torus
    w = len(V)
    V2 = np.vstack([V, V[p]])
    with pytest.warns(ct.MeshWarning, match="1 unreferenced vertex"):
        ref = ct.curvature(V2, F, method=method)  # w unused
    with pytest.warns(ct.MeshWarning, match="zero-area face"):
        got = ct.curvature(V2, np.vstack([F, [[p, w, q]]]), method=method)
    keep = np.arange(len(V))
    if method == "meyer":
        # meyer's boundary is topological: the dangling sliver's edges are boundary edges, so
        # p and q are boundary vertices there (NaN, Reason.BOUNDARY); everything else is equal
        assert (got.reason[[p, q]] == ct.Reason.BOUNDARY).all()
        keep = np.setdiff1d(keep, [p, q])
    np.testing.assert_allclose(got.k1[keep], ref.k1[keep], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.k2[keep], ref.k2[keep], rtol=0, atol=1e-12)
