"""curvtensor.mesh.topology: edge and vertex checks against hand-counted meshes and a brute-force
reference; orientation patches and `orient`."""


import numpy as np
import pytest
from _robust_meshes import (
    bowtie,
    cube_quads,
    fin,
    grid,
    icosphere,
    moebius,
    signed_volume,
    strip,
    tetrahedron,
    triangle,
)
from _topology_reference import assert_matches_reference, reference  # noqa: F401

import curvtensor as ct
from curvtensor import MeshError
from curvtensor.mesh import topology
from curvtensor.mesh.polygons import Polygons, as_polygons, as_vertices

# ------------------------------------------------------------------ a brute-force reference


def test_single_triangle():
    V, F = triangle()
    t = topology.check(V, F)
    assert (t.boundary_edges, t.non_manifold_edges, t.inconsistent_edges) == (3, 0, 0)
    assert not t.non_manifold.any() and t.is_manifold and t.is_consistent and not t.is_closed
    np.testing.assert_array_equal(topology.boundary_edges(F), [[0, 1], [1, 2], [2, 0]])


def test_tetrahedron_is_closed_manifold_consistent():
    V, F = tetrahedron()
    t = topology.analyse(V, F)
    assert t.is_closed and t.is_manifold and t.is_consistent
    assert (t.twin >= 0).all()
    # the twin of the half-edge a -> b runs b -> a
    E = as_polygons(F, 4).edges()
    np.testing.assert_array_equal(E[t.twin], E[:, ::-1])
    np.testing.assert_array_equal(topology.components(F), [0, 0, 0, 0])


def test_open_strip_has_one_boundary_loop_and_half_disk_fans():
    V, F = strip(6)
    t = topology.check(V, F)
    assert t.boundary_edges == 2 * 6 + 2 and t.is_manifold and t.is_consistent
    b = topology.boundary_edges(F)
    assert len(b) == 14 and set(b[:, 0]) == set(b[:, 1]) == set(range(14))  # a single loop


def test_two_triangles_sharing_one_vertex():
    V, F = bowtie()
    t = topology.check(V, F)
    np.testing.assert_array_equal(t.non_manifold, [True, False, False, False, False])
    assert t.non_manifold_edges == 0 and not t.on_non_manifold_edge.any()
    np.testing.assert_array_equal(topology.components(F), [0, 1])
    np.testing.assert_array_equal(topology.non_manifold_vertices(F), t.non_manifold)


def test_three_faces_on_one_edge():
    V, F = fin()
    t = topology.check(V, F)
    assert t.non_manifold_edges == 1 and t.boundary_edges == 6
    np.testing.assert_array_equal(t.non_manifold, [True, True, False, False, False])
    np.testing.assert_array_equal(t.on_non_manifold_edge, t.non_manifold)
    np.testing.assert_array_equal(topology.non_manifold_edges(F), [[0, 1]])
    np.testing.assert_array_equal(topology.components(F), [0, 0, 0])  # connected through it


def test_docstring_example():
    t = topology.check(None, [[0, 1, 2], [0, 1, 3], [1, 0, 4]])
    assert (t.non_manifold_edges, int(t.non_manifold.sum())) == (1, 2)


def test_one_flipped_face_is_found():
    V, F = icosphere(1)
    F = F.copy()
    F[7] = F[7, ::-1]
    t = topology.check(V, F)
    assert t.inconsistent_edges == 3
    np.testing.assert_array_equal(np.flatnonzero(t.on_inconsistent_edge), np.sort(F[7]))
    np.testing.assert_array_equal(np.flatnonzero(topology.inconsistent_faces(F)), [7])


def test_repeating_faces_are_ignored():
    V, F = tetrahedron()
    F2 = np.vstack([F, [[0, 0, 1]], [[2, 3, 3]]])
    t = topology.check(V, F2)
    np.testing.assert_array_equal(t.repeating_faces, [False] * 4 + [True, True])
    assert t.is_closed and t.is_manifold and t.is_consistent
    assert topology.components(F2).tolist() == [0, 0, 0, 0, -1, -1]


def test_unreferenced_zero_area_and_coincident():
    V, F = tetrahedron()
    V = np.vstack([V, V[0], [[9.0, 9, 9]]])  # vertex 4 coincides with 0; vertex 5 unused
    F = np.vstack([F, [[0, 4, 1]]])  # a sliver with a zero-length edge, zero area
    t = topology.check(V, F)
    np.testing.assert_array_equal(t.unreferenced_vertices, [False] * 5 + [True])
    np.testing.assert_array_equal(t.zero_area_faces, [False] * 4 + [True])
    np.testing.assert_array_equal(np.flatnonzero(t.coincident_vertices), [0, 4])
    # polygons: a quad with two coincident corners has area, but still a zero-length edge
    Vq = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 0]])
    tq = topology.check(Vq, [[0, 1, 2, 3]])
    assert not tq.zero_area_faces.any()
    np.testing.assert_array_equal(tq.coincident_vertices, [False, False, True, True])


def test_high_valence_vertex_uses_the_sorting_path():
    """A cone over a 200-gon: the apex bucket exceeds the quadratic scan's limit."""
    k = 200
    t = 2 * np.pi * np.arange(k) / k
    V = np.vstack([[0, 0, 1.0], np.column_stack([np.cos(t), np.sin(t), np.zeros(k)]), [0, 0, -1.0]])
    F = [[0, 1 + i, 1 + (i + 1) % k] for i in range(k)] + [[k + 1, 1 + (i + 1) % k, 1 + i] for i in range(k)]
    assert_matches_reference(F, k + 2)
    tc = topology.check(V, F)
    assert tc.is_closed and tc.is_manifold and tc.is_consistent
    F2 = np.array(F)
    F2[[3, 50]] = F2[[3, 50], ::-1]
    assert_matches_reference(F2, k + 2)
    # two cones touching at the apex: one vertex, two closed fans
    F3 = F + [[0, k + 2 + 1 + (i + 1) % k, k + 2 + 1 + i] for i in range(k)]
    assert_matches_reference(F3, 2 * k + 3)
    assert topology.check(2 * k + 3, F3).non_manifold[0]


@pytest.mark.parametrize("seed", range(12))
def test_random_meshes_agree_with_reference(seed):
    """Random triangles and polygons over few vertices: every kind of defect at once."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 12))
    faces = []
    for _ in range(int(rng.integers(1, 25))):
        k = 3 if seed % 2 else int(rng.integers(3, 6))
        faces.append(rng.integers(0, n, size=k).tolist())
    if all(len(set(f)) < len(f) for f in faces):
        faces.append([0, 1, 2])
    assert_matches_reference(faces, n)


@pytest.mark.parametrize("seed", range(6))
def test_damaged_spheres_agree_with_reference(seed):
    rng = np.random.default_rng(seed)
    V, F = icosphere(1)
    F = F.copy()
    flip = rng.random(len(F)) < 0.2
    F[flip] = F[flip, ::-1]
    F = np.vstack([F, rng.integers(0, len(V), size=(3, 3)), F[rng.integers(0, len(F), size=2)]])
    assert_matches_reference(F, len(V) + 2)


def test_mixed_polygons():
    V, F = cube_quads()
    faces = [list(f) for f in F[:5]] + [[1, 5, 7], [1, 7, 3]]  # last quad split in two
    t = topology.check(V, faces)
    assert t.is_closed and t.is_manifold and t.is_consistent
    assert_matches_reference(faces, 8)


# ------------------------------------------------------------------ orient


def test_orient_repairs_a_flipped_face_and_keeps_outward():
    V, F = icosphere(1)
    bad = F.copy()
    bad[[3, 40, 41]] = bad[[3, 40, 41], ::-1]
    out, flipped = topology.orient(V, bad, return_flipped=True)
    np.testing.assert_array_equal(np.flatnonzero(flipped), [3, 40, 41])
    assert topology.check(None, out).is_consistent
    assert signed_volume(V, out) > 0
    # reversed faces keep their first vertex and are the original triangles
    np.testing.assert_array_equal(np.sort(out, axis=1), np.sort(F, axis=1))
    np.testing.assert_array_equal(out[:, 0], bad[:, 0])


def test_orient_turns_an_inward_closed_mesh_outward():
    V, F = icosphere(1)
    inward = F[:, ::-1]
    assert signed_volume(V, inward) < 0
    out, flipped = topology.orient(V, inward, return_flipped=True)
    assert flipped.all() and signed_volume(V, out) > 0
    # even when most faces are inward: volume, not the majority, decides for closed patches
    mostly = F.copy()
    mostly[: 3 * len(F) // 4] = mostly[: 3 * len(F) // 4, ::-1]
    assert signed_volume(V, topology.orient(V, mostly)) > 0


def test_orient_each_component_separately():
    V1, F1 = tetrahedron()
    V2, F2 = icosphere(1)
    V = np.vstack([V1, V2 + 5.0])
    F = np.vstack([F1[:, ::-1], F2 + 4])  # first inward, second outward
    out = topology.orient(V, F)
    assert signed_volume(V, out[:4]) > 0 and signed_volume(V, out[4:]) > 0
    np.testing.assert_array_equal(out[4:], F2 + 4)


def test_orient_open_patch_keeps_the_majority():
    V, F = strip(6)
    bad = F.copy()
    bad[[0, 5]] = bad[[0, 5], ::-1]
    out, flipped = topology.orient(V, bad, return_flipped=True)
    np.testing.assert_array_equal(np.flatnonzero(flipped), [0, 5])
    # all reversed but one: the majority (reversed) wins
    worse = F[:, ::-1].copy()
    worse[2] = F[2]
    out, flipped = topology.orient(V, worse, return_flipped=True)
    np.testing.assert_array_equal(np.flatnonzero(flipped), [2])
    assert topology.check(None, out).is_consistent


def test_orient_non_orientable_leaves_a_seam():
    V, F = moebius(12)
    t = topology.check(V, F)
    assert t.is_manifold and t.inconsistent_edges >= 1
    out = topology.orient(V, F)
    t2 = topology.analyse(V, out)
    assert t2.inconsistent_edges >= 1  # no orientation is consistent
    assert not t2.patches.orientable[0]  # the patch is reported non-orientable
    assert t2.patches.closed.tolist() == [False]


def test_orient_polygons_and_mixed():
    V, F = cube_quads()
    bad = F.copy()
    bad[2] = bad[2, ::-1]
    out = topology.orient(V, bad)
    assert isinstance(out, np.ndarray) and topology.check(None, out).is_consistent
    np.testing.assert_array_equal(topology.orient(V, F), F)
    mixed = [list(f) for f in F[:5]] + [[1, 7, 5], [1, 7, 3]]  # one triangle reversed
    out = topology.orient(V, mixed)
    assert isinstance(out, ct.Polygons) and topology.check(None, out).is_consistent
    assert list(out[5]) == [1, 5, 7]


def test_orient_leaves_repeating_faces():
    V, F = tetrahedron()
    F2 = np.vstack([F[:, ::-1], [[0, 0, 1]]])
    out = topology.orient(V, F2)
    np.testing.assert_array_equal(out[4], [0, 0, 1])
    assert signed_volume(V, out[:4]) > 0


# ------------------------------------------------------------------ input checks


def test_faces_are_validated():
    with pytest.raises(MeshError, match="face 1 refers to vertex 7, but there are 4 vertices"):
        topology.check(4, [[0, 1, 2], [0, 1, 7]])
    with pytest.raises(MeshError, match="empty"):
        topology.check(4, np.zeros((0, 3), dtype=int))
    with pytest.raises(MeshError, match="face 0 refers to vertex 3, but there are 3 vertices"):
        topology.check(np.zeros((3, 3)), [[0, 1, 3]])
    with pytest.raises(MeshError, match=r"vertices must be an \(n, 3\) array"):
        topology.check(np.zeros((3, 2)), [[0, 1, 2]])


def test_linear_time_scaling():
    """Doubling the mesh roughly doubles the time (no quadratic blow-up); loose bound."""
    import time

    def best(F, n):
        times = []
        for _ in range(3):
            t = time.perf_counter()
            topology.check(n, F)
            times.append(time.perf_counter() - t)
        return min(times)

    V, F = grid(150)
    V2, F2 = grid(300)
    best(F[:10], len(V))
    small, large = best(F, len(V)), best(F2, len(V2))
    assert large < 12 * small + 0.05  # 4x the faces


def test_patch_ending_at_a_non_manifold_edge_is_open():
    """A closed tetrahedron with a fin (a third face) on one of its edges: that edge is
    non-manifold, the tetrahedron's patch ends there, so it is open (`orient` keeps its
    majority instead of applying the signed-volume rule of closed patches)."""
    from curvtensor.mesh import topology

    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]])
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3], [0, 1, 4]])
    t = topology.analyse(V, F)
    assert t.non_manifold_edges == 1
    assert not t.patches.closed.any()


def _as_mixed(P):
    """The same faces stored as mixed polygons (``size`` 0): the face-loop kernels, not the
    vertex-to-corner index."""
    return Polygons(np.asarray(P.offsets), P.indices, 0)


@pytest.mark.parametrize("seed", range(40))
def test_indexed_check_is_the_face_loop_check(seed):
    """Faces of one size take the vertex-to-corner path (`check_indexed`, parallel scan); the
    same faces as mixed polygons take the face loops: every count and flag agrees, with and
    without the geometry, on meshes with every kind of defect."""
    rng = np.random.default_rng(seed)
    k = (3, 3, 4, 5)[seed % 4]
    if seed % 3 == 0:
        V, F = icosphere(2)
        F = F.copy()
        flip = rng.random(len(F)) < 0.1
        F[flip] = F[flip, ::-1]  # inconsistent edges
        F = np.vstack([F, F[:3], [[0, 0, 1]], rng.integers(0, len(V), size=(2, 3))])
        V = np.vstack([V, [[2.0, 2.0, 2.0]]])
        V[7] = V[8]  # coincident neighbours: zero-area faces
    else:
        n = int(rng.integers(4, 30))
        V = rng.integers(0, 3, size=(n + 2, 3)).astype(float)  # coincident vertices, zero areas
        F = rng.integers(0, n, size=(int(rng.integers(1, 60)), k))
    P = as_polygons(F, len(V))
    for VV in (as_vertices(V), None):
        indexed = topology.check_validated(VV, P, len(V))
        loops = topology.check_validated(VV, _as_mixed(P), len(V))
        for name in (
            "repeating_faces", "zero_area_faces", "coincident_vertices", "unreferenced_vertices", "boundary_edges",
            "non_manifold_edges", "inconsistent_edges", "non_manifold", "on_inconsistent_edge", "on_non_manifold_edge",
        ):  # fmt: skip
            a, b = getattr(indexed, name), getattr(loops, name)
            if a is None or b is None:
                assert a is None and b is None, name
            else:
                np.testing.assert_array_equal(a, b, err_msg=name)


def test_corner_index_lists_each_vertex_corners_in_face_order():
    V, F = icosphere(1)
    F = np.vstack([F, [[3, 3, 4]]])  # a face repeating a vertex is left out
    P = as_polygons(F, len(V))
    _, corners = topology.check_indexed(V, P, len(V))
    expected = [[c for c in range(3 * (len(F) - 1)) if F.ravel()[c] == v] for v in range(len(V))]
    got = [corners.corner[corners.start[v] : corners.start[v + 1]].tolist() for v in range(len(V))]
    assert got == expected


def test_indexed_check_in_blocks_of_faces():
    """A mesh large enough for one block of faces per thread: the corner index is a stable sort
    of the corners by vertex, and the counts and flags are the face loops'."""
    from curvtensor import surfaces

    rng = np.random.default_rng(1)
    s = surfaces.torus(80, m=160)
    V, F = s.vertices.copy(), s.faces.copy()
    flip = rng.random(len(F)) < 0.01
    F[flip] = F[flip, ::-1]
    F = np.vstack([F, F[rng.integers(0, len(F), 20)], rng.integers(0, len(V), size=(20, 3)), [[1, 1, 2]]])
    moved = rng.integers(0, len(V) - 1, 30)
    V[moved] = V[moved + 1]
    F = F[rng.permutation(len(F))]
    P = as_polygons(F, len(V))
    topo, corners = topology.check_indexed(V, P, len(V))
    loops = topology.check_validated(V, _as_mixed(P), len(V))
    for name in ("zero_area_faces", "coincident_vertices", "non_manifold", "on_inconsistent_edge", "on_non_manifold_edge"):
        np.testing.assert_array_equal(getattr(topo, name), getattr(loops, name), err_msg=name)
    assert (topo.boundary_edges, topo.non_manifold_edges, topo.inconsistent_edges) == (
        loops.boundary_edges, loops.non_manifold_edges, loops.inconsistent_edges,
    )  # fmt: skip
    assert topo.inconsistent_edges > 0 and topo.non_manifold_edges > 0 and topo.coincident_vertices.any()
    order = np.argsort(P.indices, kind="stable")
    kept = ~np.repeat(topo.repeating_faces, 3)
    np.testing.assert_array_equal(corners.corner, order[kept[order]])
