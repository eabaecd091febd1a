"""The result record: derived fields and their conventions."""

import numpy as np
import pytest

import curvtensor as ct
from curvtensor import surfaces


def make(k1, k2):
    n = len(k1)
    nan3 = np.full((n, 3), np.nan)
    return ct.Curvature(
        normals=nan3, k1=np.asarray(k1, float), k2=np.asarray(k2, float), d1=nan3, d2=nan3,
        tensor=None, valid=np.ones(n, bool), reason=np.zeros(n, np.uint8),
    )


def test_shape_index_sign_convention():
    c = make([1.0, 1.0, 1.0, 0.0, -1.0, 0.0, 2.0], [1.0, 0.0, -1.0, -1.0, -1.0, 0.0, 2.0])
    np.testing.assert_allclose(c.shape_index[:5], [1.0, 0.5, 0.0, -0.5, -1.0], atol=1e-15)
    assert np.isnan(c.shape_index[5])  # planar point: undefined
    assert c.shape_index[6] == 1.0  # umbilic cap


def test_curvedness_mean_gaussian():
    c = make([3.0, -1.0], [1.0, -2.0])
    np.testing.assert_allclose(c.curvedness, [np.sqrt(5.0), np.sqrt(2.5)])
    np.testing.assert_allclose(c.mean, [2.0, -1.5])
    np.testing.assert_allclose(c.gaussian, [3.0, 2.0])


def test_sphere_shape_index_is_one_and_curvedness_inverse_radius():
    s = surfaces.icosphere(0, radius=4.0)
    c = ct.curvature(s.vertices, s.faces)
    np.testing.assert_allclose(c.shape_index, 1.0, atol=1e-12)
    np.testing.assert_allclose(c.curvedness, 0.25, atol=1e-14)
    inward = ct.curvature(s.vertices, s.faces[:, ::-1])
    np.testing.assert_allclose(inward.shape_index, -1.0, atol=1e-12)


def test_record_is_frozen_and_dict_complete():
    c = make([1.0], [0.5])
    with pytest.raises(AttributeError):
        c.k1 = np.zeros(1)
    assert set(c.as_dict()) >= {"k1", "k2", "d1", "d2", "normals", "mean", "gaussian", "valid", "reason"}
    assert "invalid=0" in repr(c) and len(c) == 1


def test_tensor_computed_on_first_access_from_principal_values():
    """``tensor`` is equations (3)-(4) of ``k1, k2, d1, d2``: ``(3/8 k1 + 1/8 k2) d1 d1^t +
    (1/8 k1 + 3/8 k2) d2 d2^t``, computed once, read-only, NaN where the directions are NaN."""
    d1 = np.array([[1.0, 0.0, 0.0], [np.nan, np.nan, np.nan]])
    d2 = np.array([[0.0, 1.0, 0.0], [np.nan, np.nan, np.nan]])
    c = ct.Curvature(
        normals=np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]), k1=np.array([3.0, 1.0]), k2=np.array([1.0, 1.0]),
        d1=d1, d2=d2, valid=np.ones(2, bool), reason=np.zeros(2, np.uint8),
    )  # fmt: skip
    M = c.tensor
    np.testing.assert_array_equal(M[0], np.diag([1.25, 0.75, 0.0]))
    assert np.isnan(M[1]).all() and M.shape == (2, 3, 3) and M.dtype == np.float64
    assert c.tensor is M and not M.flags.writeable
    with pytest.raises(AttributeError):
        c.tensor = np.zeros((2, 3, 3))
    np.testing.assert_array_equal(c.as_dict()["tensor"], M)
    given = np.arange(18.0).reshape(2, 3, 3)
    kept = ct.Curvature(
        normals=c.normals, k1=c.k1, k2=c.k2, d1=d1, d2=d2, tensor=given, valid=c.valid, reason=c.reason
    )  # fmt: skip
    np.testing.assert_array_equal(kept.tensor, given)
    assert not kept.tensor.flags.writeable and given.flags.writeable
