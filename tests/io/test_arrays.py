"""Our array files: .npz holds every array (uncompressed), .csv a row per vertex."""

import zipfile

import numpy as np
import pytest
from _variants import same_faces, torus

import curvtensor as ct

V, Q, T, MIXED = torus()


def test_npz_round_trip(tmp_path):
    for faces in (Q, MIXED):
        c = ct.curvature(V, faces)
        path = ct.save(tmp_path / "o.npz", V, faces, c)
        z = np.load(path)
        assert zipfile.ZipFile(path).testzip() is None  # every member's CRC-32 right
        # the PLY's fields (not the tensor, which k1, k2, d1, d2 give), as their own arrays
        assert set(z.files) == {"vertices", "faces" if faces is Q else "face_offsets", "normals", "k1", "k2",
                                "d1", "d2", "mean", "gaussian", "shape_index", "curvedness", "valid", "reason",
                                "method"} | ({"face_indices"} if faces is MIXED else set())
        np.testing.assert_array_equal(z["d1"], c.d1)
        assert z["valid"].dtype == bool and z["method"].shape == () and str(z["method"]) == "taubin"
        Vr, Fr = ct.load(path)
        np.testing.assert_array_equal(Vr, V)
        assert same_faces(Fr, faces)
        back = ct.load_result(path)
        # rebuilt by equations (3)-(4); the paper's method estimates the matrix first: round-off apart
        scale = np.abs(c.tensor[c.valid]).max()
        np.testing.assert_allclose(back.tensor, c.tensor, rtol=0, atol=1e-14 * scale)
        np.testing.assert_array_equal(back.d2, c.d2)
        np.testing.assert_array_equal(back.k1, c.k1)
        assert back.method == "taubin"


def test_npz_is_numpys(tmp_path):
    # the members np.savez would write, byte for byte once loaded: dtypes, shapes, 0-d, bool,
    # empty, non-contiguous (copied), big-endian, more than one CRC piece, the flags
    from curvtensor.io import arrays

    c = ct.curvature(V, Q, method="taubin-lsq")
    assert c.flags, "taubin-lsq reports its fallback vertices"
    path = ct.save(tmp_path / "f.npz", V, Q, c)
    np.testing.assert_array_equal(np.load(path)["flag_fallback"], c.flags["fallback"])
    np.testing.assert_array_equal(ct.load_result(path).flags["fallback"], c.flags["fallback"])
    big = np.arange(arrays.CRC_PIECE // 8 * 2 + 5, dtype=np.float64)
    extra = {"scalar": np.array(2.5), "empty": np.zeros((0, 3)), "strided": np.arange(30.0).reshape(10, 3)[:, 1],
             "be": np.arange(4, dtype=">i4"), "flag": np.array([True, False]), "text": np.array("taubin"), "big": big}
    from curvtensor.mesh.polygons import as_polygons

    with open(tmp_path / "g.npz", "wb") as f:
        arrays.write_npz(f, V, as_polygons(Q, len(V)), extra)
    z = np.load(tmp_path / "g.npz")
    assert zipfile.ZipFile(tmp_path / "g.npz").testzip() is None
    for name, value in extra.items():
        assert z[name].dtype == value.dtype and z[name].shape == value.shape, name
        np.testing.assert_array_equal(z[name], value)


def test_crc32_combine():
    import zlib

    from curvtensor.io.arrays import crc32_combine

    rng = np.random.default_rng(3)
    for n1, n2 in ((0, 5), (5, 0), (1, 1), (1000, 77), (3, 1 << 20)):
        a, b = rng.bytes(n1), rng.bytes(n2)
        assert crc32_combine(zlib.crc32(a), zlib.crc32(b), len(b)) == zlib.crc32(a + b)


def test_csv(tmp_path):
    c = ct.curvature(V, Q)
    table = np.genfromtxt(ct.save(tmp_path / "o.csv", V, Q, c), delimiter=",", names=True)
    np.testing.assert_array_equal(table["k2"], c.k2)
    np.testing.assert_array_equal(table["x"], V[:, 0])
    np.testing.assert_array_equal(table["valid"], 1)


@pytest.mark.parametrize("arrays,message", [
    ({"faces": np.zeros((1, 3), int)}, "needs the array 'vertices'"),
    ({"vertices": np.zeros((3, 3)), "faces": np.array([[0.5, 1, 2]])}, "array 'faces': must be (m, k >= 3) integers"),
    ({"vertices": np.zeros((3, 3)), "face_offsets": np.array([0, 4]), "face_indices": np.arange(3)},
     "array 'face_offsets': must rise from 0"),
    ({"vertices": np.zeros((3, 3)), "faces": np.array([[0, 1, 3]])}, "face 0 refers to vertex 3"),
])
def test_bad_npz(tmp_path, arrays, message):
    np.savez(tmp_path / "b.npz", **arrays)
    with pytest.raises(ct.MeshError, match="b.npz: .*" + message.replace("(", r"\(").replace(")", r"\)")):
        ct.load(tmp_path / "b.npz")
