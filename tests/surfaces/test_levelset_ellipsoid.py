"""`curvtensor.surfaces.ellipsoid_isosurface`: issue 13's ellipsoid through marching cubes, with
the exact curvature of each vertex's closest point."""

import numpy as np
import pytest

from curvtensor import surfaces as S
from curvtensor.io.volume import isosurface


def test_a_sphere_has_k_one_over_r_and_radial_normals():
    s = S.ellipsoid_isosurface(30, axes=(0.8, 0.8, 0.8))
    np.testing.assert_allclose(s.k1, 1.25, atol=1e-9)
    np.testing.assert_allclose(s.k2, 1.25, atol=1e-9)
    np.testing.assert_allclose(s.normals, s.vertices / np.linalg.norm(s.vertices, axis=1)[:, None], atol=1e-9)


@pytest.mark.parametrize("mask", [True, False])
def test_the_truth_is_at_the_closest_point(mask):
    """The foot point x = p - d N lies on the ellipsoid and p - x is along its normal there (the
    closest point); the vertices are isosurface's; at the foot, H and K are the closed forms of
    the ellipsoid (K = 1 / (a b c)^2 / (sum x_i^2 / a_i^4)^2)."""
    a = np.array([1.0, 0.7, 0.5])
    s = S.ellipsoid_isosurface(24, mask=mask)
    t = np.linspace(-1.2, 1.2, 24)
    x, y, z = np.meshgrid(t, t, t, indexing="ij")
    g = (x / a[0]) ** 2 + (y / a[1]) ** 2 + (z / a[2]) ** 2 - 1
    A = np.diag([t[1] - t[0]] * 3 + [1.0])
    A[:3, 3] = -1.2
    V, F = isosurface((g < 0).astype(float), 0.5, affine=A) if mask else isosurface(-g, 0.0, affine=A)
    np.testing.assert_array_equal(s.vertices, V)
    np.testing.assert_array_equal(s.faces, F)
    # the foot from the exact normal: N is along grad = 2 x / a^2, so x = a^2 N scaled onto the ellipsoid
    u = a**2 * s.normals
    foot = u / np.sqrt(((u / a) ** 2).sum(axis=1))[:, None]
    np.testing.assert_allclose(((foot / a) ** 2).sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(s.vertices - foot, s.normals), 0.0, atol=1e-9)
    K = 1.0 / np.prod(a) ** 2 / ((foot**2 / a**4).sum(axis=1)) ** 2
    np.testing.assert_allclose(s.k1 * s.k2, K, rtol=1e-9)
    assert (s.k2 > 0).all() and (s.k1 >= s.k2).all()  # convex, outward normals: the library sign
    assert (np.einsum("ij,ij->i", s.normals, s.vertices) > 0).all()
