"""io.ply_blocks: the PLY header parser and the block reader/writer against meshio's reading."""

from __future__ import annotations

import numpy as np
import pytest

import curvtensor as ct
from curvtensor.io.ply_blocks import PlyWriter, read_header
from curvtensor import surfaces


def _write(path, header_lines, body: bytes):
    path.write_bytes(("\n".join(header_lines) + "\nend_header\n").encode() + body)
    return path


def _torus():
    s = surfaces.torus(5, m=7)
    return s.vertices, s.faces


def test_reads_what_save_writes(tmp_path):
    V, F = _torus()
    c = ct.curvature(V, F)
    ct.save(tmp_path / "t.ply", V, F, c)
    L = read_header(tmp_path / "t.ply")
    assert (L.n_vertices, L.n_faces, L.corners) == (len(V), len(F), 3)
    assert L.vertex_dtype.names[:5] == ("x", "y", "z", "nx", "ny")
    assert np.array_equal(L.read_vertices(0, len(V)), V)
    assert np.array_equal(L.read_faces(3, 17), F[3:17])
    assert np.array_equal(L.gather_vertices(np.array([0, 2, 3, 30, 34]), window=2), V[[0, 2, 3, 30, 34]])
    assert L.read_faces(5, 5).shape == (0, 3)


def test_big_endian_float32_extra_properties(tmp_path):
    """A big-endian file with float32 coordinates, an extra vertex property, a face property
    before and one after the list, and an element after the faces."""
    V, F = _torus()
    vrow = np.dtype([("x", ">f4"), ("y", ">f4"), ("z", ">f4"), ("confidence", ">u2")])
    frow = np.dtype([("flags", ">i2"), ("n", "u1"), ("idx", ">u4", (3,)), ("label", ">f8")])
    v = np.zeros(len(V), vrow)
    v["x"], v["y"], v["z"], v["confidence"] = *V.T, 7
    f = np.zeros(len(F), frow)
    f["n"], f["idx"], f["flags"], f["label"] = 3, F, -1, 2.5
    header = ["ply", "format binary_big_endian 1.0", "comment made by hand", "obj_info test",
              f"element vertex {len(V)}", "property float x", "property float32 y", "property float z",
              "property ushort confidence", f"element face {len(F)}", "property short flags",
              "property list uchar uint vertex_indices", "property double label", "element edge 1",
              "property list uchar int vertex_indices"]
    path = _write(tmp_path / "be.ply", header, v.tobytes() + f.tobytes() + bytes([2, 0, 0, 0, 1, 0, 0, 0, 2]))
    L = read_header(path)
    assert L.corners == 3 and L.vertex_dtype.itemsize == 14 and L.face_dtype.itemsize == 23
    np.testing.assert_array_equal(L.read_vertices(0, len(V)), V.astype(np.float32))
    np.testing.assert_array_equal(L.read_faces(0, len(F)), F)


@pytest.mark.parametrize(
    "header, body, message",
    [
        (["ply", "format ascii 1.0", "element vertex 0", "property float x", "element face 0",
          "property list uchar int vertex_indices"], b"", "format 'ascii' does not stream"),
        (["ply", "format binary_little_endian 1.0", "element vertex 3", "property float x", "property float y",
          "property float z"], bytes(36), "no 'face' element"),
        (["ply", "format binary_little_endian 1.0", "element vertex 1", "property float x", "property float y",
          "element face 0", "property list uchar int vertex_indices"], bytes(8), "no x, y, z"),
        (["ply", "format binary_little_endian 1.0", "element vertex 1", "property quaternion x"], b"",
         "header line 4: cannot read the property .property quaternion x."),
        (["ply", "format binary_little_endian 1.0", "element material 1", "property list uchar int ids",
          "element vertex 0", "property float x", "property float y", "property float z", "element face 0",
          "property list uchar int vertex_indices"], bytes(5), "list properties before the faces"),
        (["ply", "format binary_little_endian 1.0", "element vertex 10", "property double x", "property double y",
          "property double z", "element face 1", "property list uchar int vertex_indices"], bytes(30),
         "the file ends before its first face (byte +)"),
        (["ply", "format binary_little_endian 1.0", "element vertex 10", "property double x", "property double y",
          "property double z", "element face 2", "property list uchar int vertex_indices"], bytes(240) + b"\x03" + bytes(12),
         "the file has + bytes, but + if every face had the 3 corners of face 0: either it is truncated, "
         "or its faces have mixed sizes"),
    ],
)
def test_header_errors_name_the_problem(tmp_path, header, body, message):
    path = _write(tmp_path / "bad.ply", header, body)
    with pytest.raises(ct.MeshError, match=message.replace("+", r"\d+").replace("(", r"\(").replace(")", r"\)")) as info:
        read_header(path)
    assert str(path) in str(info.value)


def test_not_ply(tmp_path):
    (tmp_path / "x.ply").write_text("solid cube\nendsolid\n")
    with pytest.raises(ct.MeshError, match="not a PLY file"):
        read_header(tmp_path / "x.ply")


def test_mixed_sizes_refused_by_stream(tmp_path):
    # a small file of mixed faces is shorter than the first face's size predicts: said so, not a traceback
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0.5, 0]])
    ct.save(tmp_path / "m.ply", V, ct.Polygons(np.array([0, 4, 7]), np.array([0, 1, 2, 3, 1, 4, 2])))
    with pytest.raises(ct.MeshError, match="faces have mixed sizes, which do not stream"):
        ct.stream.compute(tmp_path / "m.ply", tmp_path / "o.ply", max_memory="1GB")


def test_face_errors_name_the_face(tmp_path):
    V, F = _torus()
    mixed = [*F[:4], np.array([0, 1, 2, 3]), *F[4:]]
    ct.save(tmp_path / "mixed.ply", V, mixed)
    L = read_header(tmp_path / "mixed.ply")
    with pytest.raises(ct.MeshError, match="face 4 has 4 corners and face 0 has 3"):
        L.read_faces(0, 10)
    w = PlyWriter(tmp_path / "range.ply", 5, 2, [("x", "f8"), ("y", "f8"), ("z", "f8")])
    w.write_faces(0, np.array([[0, 1, 2], [2, 3, 9]]))
    with pytest.raises(ct.MeshError, match="face 1 refers to vertex 9, outside 0..4"):
        read_header(tmp_path / "range.ply").read_faces(0, 2)
    rows = w.vertex_rows(5)
    rows["x"][3] = np.nan
    w.write_vertices(0, rows)
    with pytest.raises(ct.MeshError, match="vertex 3 has a non-finite coordinate"):
        read_header(tmp_path / "range.ply").read_vertices(0, 5)


def test_writer_in_pieces_any_order_reads_back_with_load(tmp_path):
    V, F = _torus()
    w = PlyWriter(tmp_path / "w.ply", len(V), len(F), [("x", "f8"), ("y", "f8"), ("z", "f8"), ("t", "u1")])
    rows = w.vertex_rows(len(V))
    rows["x"], rows["y"], rows["z"], rows["t"] = *V.T, 1
    for a, b in ((20, 35), (0, 7), (7, 20)):
        w.write_vertices(a, rows[a:b])
    w.write_faces(40, F[40:])
    w.write_faces(0, F[:40])
    V2, F2 = ct.load(tmp_path / "w.ply")  # meshio reads it
    assert np.array_equal(V2, V) and np.array_equal(F2, F)
    with pytest.raises(ValueError, match="outside"):
        w.write_vertices(30, rows[:10])
