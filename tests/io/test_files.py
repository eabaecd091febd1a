"""Mesh files in and out through one load/save: rows stay the input's vertices, outputs carry
every field, any format gzipped, unknown extensions recognized by content, the sample meshes agree
with trimesh."""

import gzip
import shutil

import numpy as np
import pytest
from _samples import SAMPLES  # noqa: E402
from _variants import torus

import curvtensor as ct
from curvtensor.io.files import load, save
from curvtensor import surfaces


@pytest.fixture
def sphere():
    s = surfaces.icosphere(2)
    return s.vertices, s.faces, ct.curvature(s.vertices, s.faces)


def test_ply_round_trip_keeps_every_field(tmp_path, sphere):
    V, F, c = sphere
    plyfile = pytest.importorskip("plyfile")  # an independent reader
    path = save(tmp_path / "s.ply", V, F, c)
    m = plyfile.PlyData.read(str(path))
    v = m["vertex"]
    np.testing.assert_array_equal(np.column_stack([v["x"], v["y"], v["z"]]), V)
    np.testing.assert_array_equal(np.stack(m["face"]["vertex_indices"]), F)
    for name in ("nx", "ny", "nz", "k1", "k2", "d1x", "d1y", "d1z", "d2x", "d2y", "d2z", "mean", "gaussian"):
        assert name in v.data.dtype.names, name
    np.testing.assert_array_equal(v["k1"], c.k1)
    np.testing.assert_array_equal(v["d2z"], c.d2[:, 2])
    np.testing.assert_array_equal(v["valid"], 1)
    assert b"binary_little_endian" in path.read_bytes()[:100]
    V2, F2 = load(path)
    np.testing.assert_allclose(V2, V)
    np.testing.assert_array_equal(F2, F)


def test_npz_and_csv(tmp_path, sphere):
    V, F, c = sphere
    z = np.load(save(tmp_path / "s.npz", V, F, c))
    assert "tensor" not in z.files  # k1, k2, d1, d2 give it (equations (3)-(4))
    np.testing.assert_array_equal(z["k1"], c.k1)
    np.testing.assert_array_equal(z["faces"], F)
    np.testing.assert_array_equal(z["valid"], c.valid)
    table = np.genfromtxt(save(tmp_path / "s.csv", V, F, c), delimiter=",", names=True)
    np.testing.assert_allclose(table["k2"], c.k2, rtol=1e-15)
    np.testing.assert_allclose(table["x"], V[:, 0])


def test_load_keeps_unreferenced_vertices_and_order(tmp_path):
    text = "v 0 0 0\nv 9 9 9\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 3/1/1 4/1/1 5/1/1\nf 1 3 4\n"
    (tmp_path / "m.obj").write_text(text)
    V, F = load(tmp_path / "m.obj")
    assert V.shape == (5, 3) and V[1].tolist() == [9, 9, 9]
    assert [list(f) for f in F] == [[0, 2, 3, 4], [0, 2, 3]]


def test_polygon_off(tmp_path):
    (tmp_path / "m.off").write_text("OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3\n3 1 4 2\n")
    V, F = load(tmp_path / "m.off")
    assert V.shape == (5, 3) and [list(f) for f in F] == [[0, 1, 2, 3], [1, 4, 2]]


def test_stl_soup_is_welded(tmp_path):
    s = surfaces.icosphere(1)
    soup = s.vertices[s.faces].reshape(-1, 3)
    save(tmp_path / "s.stl", soup, np.arange(len(soup)).reshape(-1, 3))
    V, F = load(tmp_path / "s.stl")
    assert len(V) == len(s.vertices) and F.shape == s.faces.shape
    c = ct.curvature(V, F)
    np.testing.assert_allclose(c.mean, ct.curvature(s.vertices, s.faces).mean.mean(), rtol=0.02)


def test_quad_sample_mesh_round_trips_polygons(tmp_path):
    path = SAMPLES / "horse_quad.obj"
    if not path.exists():
        pytest.skip("sample meshes absent")
    V, F = load(path)
    assert F.shape[1] == 4
    c = ct.curvature(V, F)
    assert c.valid.all()
    out = save(tmp_path / "h.ply", V, F, c)
    V2, F2 = load(out)
    np.testing.assert_array_equal(F2, F)


def test_failed_save_leaves_nothing(tmp_path, sphere):
    V, F, c = sphere
    target = tmp_path / "out.ply"
    target.write_bytes(b"previous")
    with pytest.raises(ct.MeshError):
        save(target, V, F, ct.curvature(V[:12], F[F.max(axis=1) < 12]))  # wrong row count
    assert target.read_bytes() == b"previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ply"]


def test_unknown_formats(tmp_path, sphere):
    V, F, c = sphere
    with pytest.raises(ct.MeshError, match="unknown output format"):
        save(tmp_path / "s.xyz", V, F, c)
    (tmp_path / "m.xyz").write_text("1 2 3\n")
    with pytest.raises(ct.MeshError, match="unknown mesh format"):
        load(tmp_path / "m.xyz")
    (tmp_path / "bad.ply").write_text("not a ply file\n")
    with pytest.raises(ct.MeshError, match="bad.ply"):
        load(tmp_path / "bad.ply")
    with pytest.raises(FileNotFoundError):
        load(tmp_path / "missing.off")


def test_ply_opens_in_meshlab_with_mean_curvature_as_quality(tmp_path, sphere):
    pymeshlab = pytest.importorskip("pymeshlab")
    V, F, c = sphere
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(save(tmp_path / "s.ply", V, F, c)))
    m = ms.current_mesh()
    assert (m.vertex_number(), m.face_number()) == (len(V), len(F))
    np.testing.assert_allclose(m.vertex_scalar_array(), c.mean)
    np.testing.assert_allclose(m.vertex_normal_matrix(), c.normals, atol=1e-12)


def test_vtk_output_carries_every_field_into_vtk(tmp_path, sphere):
    pv = pytest.importorskip("pyvista")
    V, F, c = sphere
    for ext in (".vtk", ".vtu"):
        mesh = pv.read(save(tmp_path / f"s{ext}", V, F, c))
        for name in ("k1", "k2", "d1x", "mean", "gaussian", "valid", "reason"):
            assert name in mesh.point_data, (ext, name)
        np.testing.assert_allclose(mesh.point_data["k2"], c.k2)


def test_obj_relative_indices(tmp_path):
    (tmp_path / "r.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf 2 4 3\n")
    V, F = load(tmp_path / "r.obj")
    np.testing.assert_array_equal(F, [[0, 1, 2], [1, 3, 2]])


def test_off_variants_and_broken_off(tmp_path):
    (tmp_path / "c.off").write_text("COFF\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 9 9 9 255\n4 0 1 2 3 200 0 0\n3 0 2 3\n")
    V, F = load(tmp_path / "c.off")
    assert V.tolist()[3] == [0, 1, 0] and [list(f) for f in F] == [[0, 1, 2, 3], [0, 2, 3]]
    (tmp_path / "n.off").write_text("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n")
    assert load(tmp_path / "n.off")[0].shape == (3, 3)
    (tmp_path / "t.off").write_text("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2\n")
    with pytest.raises(ct.MeshError, match="t.off.*face 0 announces 4 vertices but lists 3"):
        load(tmp_path / "t.off")
    (tmp_path / "d.off").write_text("4OFF\n1 1 0\n0 0 0 0\n3 0 0 0\n")  # 4-d points
    with pytest.raises(ct.MeshError, match="not an OFF header of 3-d points"):
        load(tmp_path / "d.off")


def test_outputs_get_the_usual_file_mode(tmp_path, sphere):
    import os
    import stat

    V, F, c = sphere
    old = os.umask(0o022)
    try:
        new = save(tmp_path / "m.ply", V, F, c)
        assert stat.S_IMODE(new.stat().st_mode) == 0o644
        os.chmod(new, 0o640)
        save(new, V, F, c)  # replacing keeps the mode of the file replaced
        assert stat.S_IMODE(new.stat().st_mode) == 0o640
    finally:
        os.umask(old)


V, Q, T, MIXED = torus()


def _formats(tmp_path):
    """One file of each format that needs no other library, written by us."""
    c = ct.curvature(V, Q)
    return {ext: save(tmp_path / f"m{ext}", V, Q, c if ext in (".ply", ".vtk", ".vtu", ".npz") else None)
            for ext in (".ply", ".obj", ".off", ".npz", ".vtk", ".vtu")}


def test_every_format_gzipped_and_by_content(tmp_path):
    for ext, path in _formats(tmp_path).items():
        if ext in (".vtk", ".vtu"):
            pytest.importorskip("vtk")
        Vr, Fr = load(path)
        zipped = tmp_path / (path.name + ".gz")
        zipped.write_bytes(gzip.compress(path.read_bytes()))
        V2, F2 = load(zipped)
        np.testing.assert_array_equal(V2, Vr)
        np.testing.assert_array_equal(F2, Fr)
        if ext != ".obj":  # every format that says what it is inside
            other = tmp_path / f"renamed{ext.replace('.', '_')}.dat"
            shutil.copy(path, other)
            np.testing.assert_array_equal(load(other)[1], Fr)
    obj = tmp_path / "obj.mesh"  # an OBJ is recognized by its v and f lines
    shutil.copy(tmp_path / "m.obj", obj)
    np.testing.assert_array_equal(load(obj)[1], Q)


def test_unknown_content_lists_what_is_read(tmp_path):
    (tmp_path / "m.xyz").write_text("1 2 3\n")
    with pytest.raises(ct.MeshError, match=r"m.xyz: unknown mesh format .* ply, obj, off, stl, gifti, freesurfer, vtk"):
        load(tmp_path / "m.xyz")
    (tmp_path / "d.ply.gz").write_bytes(gzip.compress(b"ply\nformat ascii 1.0\n")[:-6])
    with pytest.raises(ct.MeshError, match="d.ply.gz: a damaged gzip file"):
        load(tmp_path / "d.ply.gz")


def test_load_result_needs_fields(tmp_path):
    path = save(tmp_path / "plain.ply", V, Q)
    with pytest.raises(ct.MeshError, match="plain.ply: no curvature fields k1, k2"):
        ct.load_result(path)
    with pytest.raises(ct.MeshError, match="holds no curvature fields"):
        ct.load_result(save(tmp_path / "plain.obj", V, Q))
    with pytest.raises(ct.MeshError, match="GIfTI output is '.shape.gii' or '.func.gii'"):
        save(tmp_path / "x.gii", V, Q, ct.curvature(V, Q))


@pytest.mark.parametrize("name", sorted(p.name for p in SAMPLES.glob("*") if p.suffix in (".off", ".obj", ".ply", ".stl"))
                         if SAMPLES.exists() else [])
def test_sample_meshes_agree_with_trimesh(name):
    trimesh = pytest.importorskip("trimesh")
    V, F = load(SAMPLES / name)
    ref = trimesh.load(SAMPLES / name, process=False, force="mesh")
    n_faces = len(F)
    sizes = {len(f) for f in F}
    assert len(V) == len(ref.vertices), name
    if sizes == {3}:
        assert n_faces == len(ref.faces), name
        np.testing.assert_array_equal(np.asarray(F), ref.faces)
    else:  # trimesh splits polygons into triangles
        assert sum(len(f) - 2 for f in F) == len(ref.faces), name
    np.testing.assert_allclose(V, ref.vertices, rtol=0, atol=0)
