"""A brute-force topology reference (edges counted in dictionaries) for the linear-time check."""

from collections import defaultdict

import numpy as np

from curvtensor.mesh import topology
from curvtensor.mesh.polygons import as_polygons


def reference(faces, n):
    """Edge multiplicities, inconsistent edges and fans per vertex by dictionaries (quadratic,
    obviously right)."""
    faces = [list(f) for f in faces if len(set(f)) == len(f)]
    uses = defaultdict(list)  # {a, b} -> [(face, a->b direction)]
    for fi, f in enumerate(faces):
        for a, b in zip(f, f[1:] + f[:1]):
            uses[frozenset((a, b))].append((fi, (a, b)))
    boundary = sum(len(u) == 1 for u in uses.values())
    non_manifold = sum(len(u) > 2 for u in uses.values())
    inconsistent = sum(len(u) == 2 and u[0][1] == u[1][1] for u in uses.values())
    fans = np.zeros(n, dtype=int)
    on_nm = np.zeros(n, dtype=bool)
    on_boundary = np.zeros(n, dtype=bool)
    for e, u in uses.items():
        if len(u) == 1:
            on_boundary[list(e)] = True
    for v in range(n):
        inc = [fi for fi, f in enumerate(faces) if v in f]
        parent = {fi: fi for fi in inc}

        def find(x):
            while parent[x] != x:
                x = parent[x]
            return x

        for e, u in uses.items():
            if v in e and len(u) == 2:
                parent[find(u[0][0])] = find(u[1][0])
            if v in e and len(u) > 2:
                on_nm[v] = True
        fans[v] = len({find(fi) for fi in inc})
    return dict(boundary=boundary, non_manifold=non_manifold, inconsistent=inconsistent,
                non_manifold_vertices=(fans > 1) | on_nm, unreferenced=fans == 0, on_boundary=on_boundary)


def assert_matches_reference(faces, n):
    t = topology.check(n, faces)
    ref = reference(faces, n)
    assert t.boundary_edges == ref["boundary"]
    assert t.non_manifold_edges == ref["non_manifold"]
    assert t.inconsistent_edges == ref["inconsistent"]
    np.testing.assert_array_equal(t.non_manifold, ref["non_manifold_vertices"])
    np.testing.assert_array_equal(t.unreferenced_vertices, ref["unreferenced"])
    np.testing.assert_array_equal(t.on_boundary_edge, ref["on_boundary"])
    P = as_polygons(faces, n)
    if P.size:  # faces of one size: the scan over the vertex-to-corner index finds the same
        indexed, _ = topology.check_indexed(None, P, n)
        for name in ("non_manifold", "unreferenced_vertices", "on_boundary_edge", "on_non_manifold_edge",
                     "on_inconsistent_edge"):
            np.testing.assert_array_equal(getattr(indexed, name), getattr(t, name), err_msg=name)
    a = topology.analyse(n, faces)
    assert (a.boundary_edges, a.non_manifold_edges, a.inconsistent_edges) == (
        t.boundary_edges, t.non_manifold_edges, t.inconsistent_edges)
    np.testing.assert_array_equal(a.non_manifold, t.non_manifold)


# ------------------------------------------------------------------ hand-counted cases
