"""`curvtensor.surfaces` as a whole: its public names, and the generators' orientation and sign
checked end to end against the estimator."""

import numpy as np
import pytest

from curvtensor import surfaces as S


@pytest.mark.parametrize(
    "make",
    [lambda: S.icosphere(3), lambda: S.torus(36), lambda: S.implicit("B", resolution=31),
     lambda: S.ellipsoid(level=3), lambda: S.cylinder(48, 12), lambda: S.saddle(31)],
)  # fmt: skip
def test_orientation_and_sign_agree_with_the_estimator(make):
    """End to end: the faces' orientation gives the estimator the exact normals' side, and the
    library sign of the exact curvatures matches the estimate's where |k| is not small."""
    import warnings

    from curvtensor import curvature

    s = make()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = curvature(s.vertices, s.faces)
    assert np.nanmin(np.einsum("ij,ij->i", c.normals, s.normals)) > 0.9
    scale = np.maximum(np.abs(s.k1), np.abs(s.k2)).max()
    for exact, est in ((s.k1, c.k1), (s.k2, c.k2)):
        big = np.abs(exact) > 0.3 * scale
        if not big.any():  # the cylinder's k2 = 0
            continue
        assert np.mean(np.sign(est[big]) == np.sign(exact[big])) > 0.95


def test_public_names_are_re_exported():
    assert sorted(S.__all__) == sorted([
        "Surface", "icosphere", "torus", "implicit", "ellipsoid_isosurface", "ellipsoid", "cylinder", "saddle",
        "monkey_saddle", "plane",
        "paper_f", "paper_f_gradient", "paper_f_hessian", "implicit_curvature", "tensor_from_shape_operator",
        "IMPLICIT_ROTATIONS",
    ])  # fmt: skip
    for name in S.__all__:
        assert getattr(S, name) is not None
    assert S.implicit is S.levelset.implicit and S.icosphere is S.parametric.icosphere
