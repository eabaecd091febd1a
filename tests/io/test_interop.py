"""interop: trimesh / PyVista / meshio objects in, curvature attached to them out."""

from __future__ import annotations

import numpy as np
import pytest

import curvtensor as ct
from curvtensor.errors import MeshError
from curvtensor.io import interop
from curvtensor import surfaces


@pytest.fixture(scope="module")
def sphere():
    s = surfaces.icosphere(level=3, radius=2.0)
    return s.vertices, s.faces, ct.curvature(s.vertices, s.faces)


def test_plain_arrays_are_refused_without_faces():
    with pytest.raises(TypeError, match="without faces"):
        interop.as_arrays(np.zeros((4, 3)))
    assert not interop.is_mesh_object(np.zeros((4, 3)))


def test_point_fields_shapes(sphere):
    V, F, c = sphere
    fields = interop.point_fields(c, tensor=True)
    assert fields["d1"].shape == (len(V), 3) and fields["k1"].shape == (len(V),)
    assert fields["tensor"].shape == (len(V), 9)
    assert fields["valid"].dtype == np.uint8 and fields["valid"].all()
    np.testing.assert_allclose(fields["mean"], c.mean)


# -- trimesh -----------------------------------------------------------------------------------


def test_trimesh_round_trip(sphere):
    trimesh = pytest.importorskip("trimesh")
    V, F, c = sphere
    mesh = trimesh.Trimesh(V, F, process=False)
    V2, F2 = interop.as_arrays(mesh)
    np.testing.assert_array_equal(V2, V)
    np.testing.assert_array_equal(F2, F)
    out = interop.to_trimesh(mesh, result=c)
    assert out is not mesh and "k1" not in mesh.vertex_attributes  # the user's object is untouched
    np.testing.assert_allclose(out.vertex_attributes["k1"], c.k1)
    assert out.vertex_attributes["d1"].shape == (len(V), 3)


def test_trimesh_icosphere_curvature_sign():
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=2.0)
    c = ct.curvature(*interop.as_arrays(mesh))
    # trimesh's icosphere has outward normals: k1 = k2 = +1/r; the mean curvature is within 1%,
    # from below (the split k1 > 1/r > k2 is the estimator's, at irregular vertices)
    assert np.all(c.k2 > 0) and np.all(np.abs(c.mean - 0.5) < 5e-3) and np.all(c.mean <= 0.5 + 1e-12)


def test_to_trimesh_from_arrays_fans_quads():
    pytest.importorskip("trimesh")
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], float)
    F = [[0, 1, 2, 3], [1, 4, 5, 2]]
    out = interop.to_trimesh(V, F)
    assert out.faces.shape == (4, 3) and len(out.vertices) == 6
    assert out.faces.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]]  # fans from the first vertex
    with pytest.raises(ValueError, match="faces"):
        interop.to_trimesh(V)


# -- pyvista -----------------------------------------------------------------------------------


def test_pyvista_round_trip_and_point_data(sphere):
    pv = pytest.importorskip("pyvista")
    V, F, c = sphere
    poly = pv.PolyData(V, np.column_stack([np.full(len(F), 3), F]).ravel())
    V2, F2 = interop.as_arrays(poly)
    np.testing.assert_allclose(V2, V)
    np.testing.assert_array_equal(F2, F)
    out = interop.to_pyvista(poly, result=c)
    assert "k1" not in poly.point_data
    assert out.point_data["d1"].shape == (len(V), 3)
    assert out.point_data["tensor"].shape == (len(V), 9)
    np.testing.assert_allclose(out.point_data["k2"], c.k2)
    assert out.active_scalars_name == "mean"
    glyphs = out.glyph(orient="d1", scale=False, factor=0.05)  # vectors are usable as such
    assert glyphs.n_points > 0


def test_pyvista_mixed_polygons_and_strips():
    pv = pytest.importorskip("pyvista")
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0.5, 0]], float)
    poly = pv.PolyData(V, np.array([4, 0, 1, 2, 3, 3, 1, 4, 2]))
    V2, F2 = interop.as_arrays(poly)
    assert isinstance(F2, ct.Polygons) and F2.sizes.tolist() == [4, 3] and F2.indices.tolist() == [0, 1, 2, 3, 1, 4, 2]
    back = interop.to_pyvista(V2, F2)
    assert back.n_cells == 2
    strip = pv.PolyData(V[:4], strips=np.array([4, 0, 1, 3, 2]))
    V3, F3 = interop.as_arrays(strip)
    assert F3.shape == (2, 3) and len(V3) == 4
    with pytest.raises(MeshError, match="no polygon faces"):
        interop.as_arrays(pv.PolyData(V))


def test_pyvista_builtin_sphere_curvature():
    pv = pytest.importorskip("pyvista")
    poly = pv.Icosphere(radius=3.0, nsub=3)
    c = ct.curvature(*interop.as_arrays(poly))
    assert abs(np.median(c.mean) - 1 / 3) < 5e-3  # outward normals: positive


# -- meshio ------------------------------------------------------------------------------------


def test_meshio_round_trip(sphere):
    meshio = pytest.importorskip("meshio")  # the interop extra

    V, F, c = sphere
    m = interop.to_meshio(V, F, c)
    assert m.point_data["d2"].shape == (len(V), 3)
    V2, F2 = interop.as_arrays(m)
    np.testing.assert_array_equal(F2, F)
    flat = meshio.Mesh(V[:, :2], [("triangle", F)])
    assert interop.as_arrays(flat)[0].shape == (len(V), 3)
    with pytest.raises(MeshError):
        interop.as_arrays(meshio.Mesh(V, [("line", F[:, :2])]))


def test_meshio_mixed_blocks():
    meshio = pytest.importorskip("meshio")  # the interop extra

    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0.5, 0]], float)
    m = meshio.Mesh(V, [("quad", np.array([[0, 1, 2, 3]])), ("triangle", np.array([[1, 4, 2]]))])
    _, F = interop.as_arrays(m)
    assert [len(f) for f in F] == [4, 3]


# -- files written by curvtensor, opened by VTK (what ParaView uses) -----------------------------


def test_curvature_accepts_a_mesh_object(sphere):
    trimesh = pytest.importorskip("trimesh")
    V, F, c = sphere
    c2 = ct.curvature(trimesh.Trimesh(V, F, process=False))
    np.testing.assert_allclose(c2.k1, c.k1)


def test_point_fields_tensor_of_another_method_is_M_of_eqs_3_4(sphere):
    V, F, _ = sphere
    c = ct.curvature(V, F, method="rusinkiewicz")
    M = interop.point_fields(c, tensor=True)["tensor"].reshape(-1, 3, 3)
    np.testing.assert_array_equal(M, c.tensor)
    # M = m1 d1 d1^T + m2 d2 d2^T with m1 = (3 k1 + k2) / 8, m2 = (k1 + 3 k2) / 8
    ok = c.valid
    m1 = np.einsum("ni,nij,nj->n", c.d1, M, c.d1)[ok]
    m2 = np.einsum("ni,nij,nj->n", c.d2, M, c.d2)[ok]
    np.testing.assert_allclose(m1, (3 * c.k1[ok] + c.k2[ok]) / 8, atol=1e-12)
    np.testing.assert_allclose(m2, (c.k1[ok] + 3 * c.k2[ok]) / 8, atol=1e-12)


def test_to_trimesh_refuses_a_result_of_another_length(sphere):
    trimesh = pytest.importorskip("trimesh")
    V, F, c = sphere
    small = surfaces.icosphere(level=1)
    for mesh, faces in ((trimesh.Trimesh(small.vertices, small.faces, process=False), None),
                        (small.vertices, small.faces)):
        with pytest.raises(MeshError, match="rows but the mesh has"):
            interop.to_trimesh(mesh, faces, result=c)
