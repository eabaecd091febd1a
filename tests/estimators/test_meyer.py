"""meyer: cotangent mean curvature and angle-deficit Gaussian curvature over the mixed
Voronoi area (Meyer et al. 2003); closed forms, no directions, boundary NaN."""

import numpy as np
import pytest
from _closed_forms import CYLINDER, SADDLE, SPHERE, TORUS, run, signed_errors

import curvtensor as ct
from curvtensor.estimators import meyer
from curvtensor.mesh.normals import vertex_normals
from curvtensor.mesh.polygons import as_polygons

M = "meyer"


@pytest.mark.parametrize("flip", [False, True])
def test_sphere_both_orientations(flip):
    e1, e2 = signed_errors(SPHERE, M, flip=flip)
    assert max(np.abs(e1).max(), np.abs(e2).max()) < 2e-5  # radius 2
    c, _ = run(SPHERE, M, flip=flip)
    assert c.tensor.shape == (len(c), 3, 3) and np.isnan(c.tensor).all() and np.isnan(c.d1).all() and np.isnan(c.d2).all()


def test_mixed_areas_partition_the_surface():
    P = as_polygons(TORUS.faces, len(TORUS.vertices))
    A = meyer.corner_areas(TORUS.vertices, TORUS.faces)
    tri = 0.5 * np.linalg.norm(
        np.cross(TORUS.vertices[TORUS.faces[:, 1]] - TORUS.vertices[TORUS.faces[:, 0]],
                 TORUS.vertices[TORUS.faces[:, 2]] - TORUS.vertices[TORUS.faces[:, 0]]), axis=1)  # fmt: skip
    np.testing.assert_allclose(A.sum(1), tri, rtol=1e-12)
    ops = meyer.operators(TORUS.vertices, P, vertex_normals(TORUS.vertices, P))
    # Gauss-Bonnet: the integrated Gaussian curvature of a torus is 0
    assert abs((ops["gaussian"] * ops["area"]).sum()) < 1e-10


def test_cylinder_exact_and_boundary_nan():
    e1, e2 = signed_errors(CYLINDER, M)
    assert np.abs(e1).max() < 1e-12 and np.abs(e2).max() < 1e-12
    c, inner = run(CYLINDER, M)
    assert np.isnan(c.k1[~inner]).all() and (~inner).sum() == 2 * 32


def test_saddle():
    e1, e2 = signed_errors(SADDLE, M)
    assert np.abs(e1).mean() < 0.01 and np.abs(e1).max() < 0.03


def test_torus():
    c, _ = run(TORUS, M)
    assert np.abs(c.k1 - TORUS.k1).mean() < 5e-3 and np.abs(c.k2 - TORUS.k2).mean() < 5e-3


def test_clamped_where_h2_below_k():
    """The apex of a regular hexagonal cone (slope 1/2) has H^2 = 0.64 < K = 0.77 (a discrete
    cone is more curved in the angle deficit than in the cotangent Laplacian): clamped to
    k1 = k2 = H and flagged by `operators`."""
    a = np.arange(6) * np.pi / 3
    ring = np.stack([np.cos(a), np.sin(a), np.full(6, -0.5)], 1)
    outer = 3 * np.stack([np.cos(a + np.pi / 6), np.sin(a + np.pi / 6), np.full(6, -0.5)], 1)
    V = np.vstack([[0, 0, 0.0], ring, outer])
    F = [[0, 1 + i, 1 + (i + 1) % 6] for i in range(6)]
    F += [[1 + i, 7 + i, 1 + (i + 1) % 6] for i in range(6)]
    F += [[1 + (i + 1) % 6, 7 + i, 7 + (i + 1) % 6] for i in range(6)]
    F = np.array(F)
    P = as_polygons(F, len(V))
    ops = meyer.operators(V, P, vertex_normals(V, P))
    H, K = ops["mean"], ops["gaussian"]
    assert ops["clamped"][0] and abs(H[0] ** 2 - 0.64) < 1e-9 and K[0] > 0.7
    assert not ops["clamped"][ops["boundary"]].any()
    with pytest.warns(ct.MeshWarning):  # the boundary vertices have no estimate
        c = ct.curvature(V, F, method=M)
    assert c.k1[0] == c.k2[0] == pytest.approx(H[0])


def test_scaling():
    c0, _ = run(TORUS, M)
    c1, _ = run(TORUS, M, scale=4.0)
    np.testing.assert_allclose(c1.k1 * 4.0, c0.k1, atol=1e-9)


def test_gathered_operators_are_the_face_loops_to_the_bit(monkeypatch):
    """With the topology check's corner index (what `curvature` passes on triangles) the sums
    are gathered per vertex on every core: the same bits as the serial loop over the faces, on
    a noisy open patch with a sliver, a zero-area face, a fin of three faces on one edge and a
    face repeating a vertex."""
    from curvtensor.mesh.adjacency import boundary_vertices
    from curvtensor.mesh.topology import check_indexed

    rng = np.random.default_rng(5)
    side = 30
    u, v = np.meshgrid(np.linspace(0, 1, side), np.linspace(0, 1, side))
    V = np.column_stack([u.ravel(), v.ravel(), 0.3 * np.sin(3 * u.ravel()) * v.ravel()])
    V += 0.002 * rng.normal(size=V.shape)
    q = np.arange(side * side).reshape(side, side)[:-1, :-1].ravel()
    F = np.vstack([np.column_stack([q, q + 1, q + side]), np.column_stack([q + 1, q + side + 1, q + side])])
    a, b, c = F[100]
    V[c] = 0.5 * (V[a] + V[b]) + 1e-13  # a sliver
    V = np.vstack([V, V[5], V[7] + [0, 0, 1]])
    n = len(V)
    F = np.vstack([F, [[5, 6, n - 2]], [[5, 6, n - 1]], [[40, 40, 41]]])  # zero area + fin; a repeat
    P = as_polygons(F, n)
    N = vertex_normals(V, P)
    topo, corners = check_indexed(V, P, n)
    serial = meyer.operators(V, P, N)
    gathered = meyer.operators(V, P, N, corners=corners, boundary=topo.on_boundary_edge)
    assert serial["degenerate"].sum() >= 2 and serial["boundary"].sum() > 4 * (side - 1)
    np.testing.assert_array_equal(topo.on_boundary_edge, boundary_vertices(n, P))
    for name in serial:
        np.testing.assert_array_equal(gathered[name], serial[name], err_msg=name)
    # and `curvature` takes that path: its k1, k2 are the serial operators' to the bit
    calls = []
    gather = meyer._gathered_operators
    monkeypatch.setattr(meyer, "_gathered_operators", lambda *a: calls.append(1) or gather(*a))
    with pytest.warns(ct.MeshWarning):
        c = ct.curvature(V, F, method="meyer")
    assert calls == [1]
    H, K = serial["mean"], serial["gaussian"]
    root = np.sqrt(np.maximum(H * H - K, 0.0))
    np.testing.assert_array_equal(c.k1, H + root)
    np.testing.assert_array_equal(c.k2, H - root)
