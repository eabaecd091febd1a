"""curvtensor.Polygons: the compressed rows that `load` returns for faces of mixed sizes, read
like the list of faces they stand for, and accepted wherever faces are."""

import numpy as np
import pytest
from _variants import torus

import curvtensor as ct

V, Q, T, MIXED = torus()


def test_layout_and_sequence():
    P = ct.Polygons(np.array([0, 4, 7, 10]), np.array([0, 1, 2, 3, 1, 4, 2, 2, 4, 3]))
    assert P.size == 0 and P.n_faces == len(P) == 3  # the size found from the offsets
    assert P[0].tolist() == [0, 1, 2, 3] and P[-1].tolist() == [2, 4, 3] and P[1].dtype == np.int64
    assert [f.tolist() for f in P] == P.to_list() == [[0, 1, 2, 3], [1, 4, 2], [2, 4, 3]]
    assert P.sizes.tolist() == [4, 3, 3]
    with pytest.raises(IndexError):
        P[3]
    with pytest.raises(TypeError, match="select"):
        P[np.array([True, False, True])]
    tri = ct.Polygons(np.array([0, 3, 6]), np.arange(6))
    assert tri.size == 3 and tri.as_array().tolist() == [[0, 1, 2], [3, 4, 5]]
    assert [f.tolist() for f in tri] == [[0, 1, 2], [3, 4, 5]]


def test_as_polygons_from_a_list_of_arrays():
    P = ct.as_polygons(MIXED, len(V))
    assert isinstance(P, ct.Polygons) and len(P) == len(MIXED)
    assert all(np.array_equal(P[f], MIXED[f]) for f in range(len(MIXED)))
    np.testing.assert_array_equal(P.offsets, np.r_[0, np.cumsum([len(f) for f in MIXED])])


def test_load_returns_polygons_for_mixed_sizes(tmp_path):
    for ext in (".obj", ".off", ".ply", ".vtk", ".npz"):
        path = ct.save(tmp_path / f"m{ext}", V, MIXED)
        Vr, F = ct.load(path)
        assert isinstance(F, ct.Polygons), ext
        assert F.indices.dtype == F.offsets.dtype == np.int64
        np.testing.assert_array_equal(F.indices, np.concatenate(MIXED))
        np.testing.assert_array_equal(F.sizes, [len(f) for f in MIXED])
        _, Fq = ct.load(ct.save(tmp_path / f"q{ext}", V, Q))  # one size: still an (m, k) array
        assert isinstance(Fq, np.ndarray) and Fq.shape == Q.shape


def test_everything_taking_faces_takes_polygons(tmp_path):
    P = ct.as_polygons(MIXED, len(V))
    c_list, c = ct.curvature(V, MIXED), ct.curvature(V, P)
    for name in ("k1", "k2", "d1", "normals"):
        np.testing.assert_array_equal(getattr(c, name), getattr(c_list, name))
    np.testing.assert_array_equal(ct.smooth(V, P, iterations=3), ct.smooth(V, MIXED, iterations=3))
    _, F = ct.load(ct.save(tmp_path / "m.ply", V, P, c))
    np.testing.assert_array_equal(F.indices, P.indices)
    pytest.importorskip("trimesh")
    assert len(ct.interop.to_trimesh(V, P).faces) == sum(len(f) - 2 for f in MIXED)  # fans
