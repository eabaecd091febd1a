"""adjacency: CSR neighbours V^i, k-rings and boundary vertices against straightforward sets."""

import numpy as np

from curvtensor.mesh.adjacency import boundary_vertices, faces_by_vertex, rings, vertex_adjacency
from curvtensor.mesh.polygons import as_polygons
from curvtensor import surfaces


def _reference(faces, n):
    nb = [set() for _ in range(n)]
    for f in faces:
        if len(set(f)) < len(f):
            continue
        for a in f:
            nb[a].update(b for b in f if b != a)
    return [sorted(s) for s in nb]


def test_matches_sets_on_mixed_polygons():
    faces = [[0, 1, 2, 3], [1, 4, 2], [0, 0, 1], [4, 5, 6]]
    offsets, nb = vertex_adjacency(as_polygons(faces, 8), 8)
    ref = _reference(faces, 8)
    assert [nb[offsets[i] : offsets[i + 1]].tolist() for i in range(8)] == ref  # vertex 7: none


def test_matches_sets_on_a_random_saddle():
    s = surfaces.saddle(11, sampling="random")
    offsets, nb = vertex_adjacency(as_polygons(s.faces, len(s.vertices)), len(s.vertices))
    ref = _reference(s.faces.tolist(), len(s.vertices))
    assert [nb[offsets[i] : offsets[i + 1]].tolist() for i in range(len(ref))] == ref


def test_rings_on_a_torus_grid():
    s = surfaces.torus(12)
    offsets, nb = vertex_adjacency(as_polygons(s.faces, len(s.vertices)), len(s.vertices))
    assert len(rings(offsets, nb, 0, 1)) == 6
    assert len(rings(offsets, nb, 0, 2)) == 18  # hexagonal 2-ring of a triangulated grid
    r2 = rings(offsets, nb, 5, 2)
    assert 5 not in r2 and len(set(r2.tolist())) == len(r2)


def test_boundary():
    s = surfaces.cylinder(8, 4)
    b = boundary_vertices(s.vertices, s.faces)
    assert b.sum() == 16
    assert not boundary_vertices(36, surfaces.torus(6).faces).any()


def _shuffled_fan(valence, seed=0):
    """A fan of ``valence`` triangles around vertex 0 with its rim numbered at random."""
    import numpy as np

    rng = np.random.default_rng(seed)
    rim = rng.permutation(valence) + 1
    return np.column_stack([np.zeros(valence, dtype=int), rim, np.roll(rim, -1)])


def test_high_valence_neighbours_are_sorted_like_the_sets():
    # above 32 neighbours the run is sorted by numpy instead of by insertion: same lists
    F = _shuffled_fan(500)
    offsets, nb = vertex_adjacency(as_polygons(F, 501), 501)
    ref = _reference(F.tolist(), 501)
    assert [nb[offsets[i] : offsets[i + 1]].tolist() for i in range(501)] == ref


def test_rings_do_not_walk_through_a_hub():
    from curvtensor.mesh.adjacency import HUB

    F = _shuffled_fan(HUB + 10)
    n = HUB + 11
    offsets, nb = vertex_adjacency(as_polygons(F, n), n)
    apex_ring = rings(offsets, nb, 0, 2)
    assert sorted(apex_ring.tolist()) == list(range(1, n))  # the hub's own rings are whole
    a = int(F[0, 1])  # a rim vertex: its 2-ring reaches the apex but not through it
    r2 = set(rings(offsets, nb, a, 2).tolist())
    rim_next = {int(x) for f in F.tolist() for x in f[1:] if a in f}
    two_away = {int(x) for f in F.tolist() if set(f[1:]) & (rim_next - {a}) for x in f[1:]} - {a}
    assert r2 == ({0} | rim_next | two_away) - {a}
    # below the threshold the walk goes through
    small = _shuffled_fan(50)
    offsets, nb = vertex_adjacency(as_polygons(small, 51), 51)
    assert len(rings(offsets, nb, int(small[0, 1]), 2)) == 50


def test_boundary_matches_the_edge_counts():
    import numpy as np

    from curvtensor.mesh.polygons import undirected_edges

    rng = np.random.default_rng(1)
    for _ in range(200):
        n = 12
        faces = [list(rng.choice(n, size=rng.integers(3, 6), replace=rng.random() < 0.2)) for _ in range(rng.integers(1, 15))]
        edges, counts = undirected_edges(as_polygons(faces, n), return_counts=True)
        ref = np.zeros(n, dtype=bool)
        ref[edges[counts == 1].ravel()] = True
        np.testing.assert_array_equal(boundary_vertices(n, faces), ref)


def test_near_coincident_edges_of_a_uv_pole():
    import numpy as np

    from _robust_meshes import uv_sphere

    from curvtensor.mesh.adjacency import near_coincident_edges

    V, F = uv_sphere(7, 12)
    pairs = near_coincident_edges(V, as_polygons(F, len(V)))
    # each pole is 13 copies in a chain of 12 round-off edges
    assert len(pairs) == 24
    assert set(np.unique(pairs).tolist()) == set(range(13)) | set(range(6 * 13, 7 * 13))


def test_indexed_adjacency_matches_sets_with_zero_area_and_repeating_faces():
    """`vertex_adjacency_indexed` through the topology check's corner index: the straightforward
    sets over the faces of nonzero area that repeat no vertex, and the arrays of
    `vertex_adjacency` with the vertices (triangles and quads, one and two threads)."""
    import numba
    import numpy as np

    from curvtensor.mesh.adjacency import vertex_adjacency_indexed
    from curvtensor.mesh.topology import check_indexed

    s = surfaces.saddle(9, sampling="random")
    V = s.vertices.copy()
    V[20] = V[21]  # faces through the edge 20-21 collapse to zero area
    tri = s.faces.copy()
    tri[3] = [tri[3, 0], tri[3, 0], tri[3, 1]]  # repeats a vertex
    quads = np.array([[0, 1, 10, 9], [1, 2, 11, 10], [2, 3, 12, 12], [20, 21, 30, 29]])
    for faces in (tri, quads):
        P = as_polygons(faces, len(V))
        topo, corners = check_indexed(V, P, len(V))
        assert topo.zero_area_faces.any() or faces is quads
        kept = [f for f, z in zip(faces.tolist(), topo.zero_area_faces) if not z]
        ref = _reference(kept, len(V))
        expected = vertex_adjacency(P, len(V), V)
        for threads in (1, 2):
            previous = numba.get_num_threads()
            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
            try:
                offsets, nb = vertex_adjacency_indexed(P, corners, topo.zero_area_faces)
            finally:
                numba.set_num_threads(previous)
            assert [nb[offsets[i] : offsets[i + 1]].tolist() for i in range(len(V))] == ref
            assert np.array_equal(offsets, expected[0]) and np.array_equal(nb, expected[1])


def test_faces_by_vertex_is_the_stable_sort_of_the_corners():
    """Against numpy: the faces of each vertex, ascending, once per corner, mixed sizes too."""
    rng = np.random.default_rng(7)
    for faces in (rng.integers(0, 40, size=(200, 3)), [list(rng.integers(0, 40, size=int(s))) for s in rng.integers(3, 7, size=150)]):
        P = as_polygons(faces, 45)
        corner_face = np.repeat(np.arange(P.n_faces), P.sizes)
        order = np.argsort(P.indices, kind="stable")
        offsets, got = faces_by_vertex(P, 45)
        assert np.array_equal(offsets, np.concatenate([[0], np.cumsum(np.bincount(P.indices, minlength=45))]))
        assert np.array_equal(got, corner_face[order])


def test_faces_with_area_are_the_nonzero_vector_areas():
    """`faces_with_area` is `face_vector_areas`' non-zero rows (computed without the array), on
    triangles, quads and polygons of more than `SMALL_FACE` corners, with zero-area faces and
    faces repeating a vertex among them."""
    from curvtensor.mesh.adjacency import faces_with_area
    from curvtensor.mesh.normals import face_vector_areas

    rng = np.random.default_rng(2)
    V = rng.normal(size=(40, 3))
    V[7] = V[8]  # coincident: faces through both have no area
    cases = [
        [[0, 1, 2], [7, 8, 3], [4, 4, 5], [5, 6, 9]],
        [[0, 1, 2, 3], [7, 8, 7, 8], [10, 11, 12, 10], [13, 14, 15, 16]],
        [list(range(20)), list(range(20, 38)) + [20], [1, 2, 3], [0, 0, 1], list(range(30, 40)) + [30]],
    ]
    for faces in cases:
        P = as_polygons(faces, len(V))
        expected = np.any(face_vector_areas(V, P) != 0, axis=1)
        assert not expected.all() and expected.any()
        np.testing.assert_array_equal(faces_with_area(V, P), expected)
