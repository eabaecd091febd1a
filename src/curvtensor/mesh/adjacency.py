"""Vertex adjacency of a polygon mesh: neighbours ``V^i`` in compressed-row form, k-rings, boundary.

The paper's neighbours (Section 4): "the set of vertices that share a face with ``v_i``", written
``V^i``. In a polygon every vertex is a neighbour of every other (the paper's "trivial
extension"), so for triangles ``V^i`` is the 1-ring. Faces that repeat a vertex are ignored (they
are not faces in the paper's sense).

The adjacency is built once (numba, linear in the number of face corners) and stored as CSR: the neighbours of ``i`` are
``neighbours[offsets[i]:offsets[i + 1]]``, sorted by index, each once. Kernels that gather per
vertex read it; the k-ring of a vertex is a breadth-first search over it (`collect_ring`, numba).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from .kernels import SMALL_FACE, face_range, vector_area
from .polygons import Polygons, as_polygons, as_vertices, repeats_a_vertex
from .topology import parallel_chunks

__all__ = [
    "vertex_adjacency", "vertex_adjacency_indexed", "faces_by_vertex", "faces_with_area", "boundary_vertices", "rings", "collect_ring", "HUB", "NEAR", "near_coincident_edges",
    "snap_near_coincident",
]  # fmt: skip

#: A vertex with more neighbours than this is a hub: `collect_ring` takes it as a point of a k-ring
#: but does not walk on through it (from any other vertex), so that rings stay bounded around
#: cone apices, poles and fan-triangulated caps.
HUB = 1024

#: An edge is "near-coincident" when it is shorter than ``NEAR`` times the median edge at each of
#: its ends (and not exactly zero): the difference of its ends is then mostly the round-off of
#: their coordinates (relative ``1e-16 |v| / |v_j - v_i|``), so no direction can be read from it.
NEAR = 1e-8


@njit(cache=True, inline="always")
def _sort_run(out, first, pos):
    """Sort ``out[first:pos]`` in place: by insertion when short (the common valence), else
    numpy's sort (``d log d`` at any valence)."""
    if pos - first > 32:
        out[first:pos].sort()
        return
    for q in range(first + 1, pos):
        j = out[q]
        p = q
        while p > first and out[p - 1] > j:
            out[p] = out[p - 1]
            p -= 1
        out[p] = j


@njit(cache=True)
def _faces_by_vertex(offsets, indices, k, n_faces, keep, n):
    """Vertex -> kept faces by a counting sort: the faces of ``i`` are
    ``faces[count[i]:count[i + 1]]``, in increasing order. Also the bound on each vertex's
    number of neighbours (the summed sizes of its faces, minus one each), as the prefix sums
    ``bound``."""
    count = np.zeros(n + 1, dtype=np.int64)
    bound = np.zeros(n + 1, dtype=np.int64)
    for f in range(n_faces):
        if not keep[f]:
            continue
        start, end = face_range(offsets, k, f)
        for c in range(start, end):
            count[indices[c] + 1] += 1
            bound[indices[c] + 1] += end - start - 1
    for i in range(n):
        count[i + 1] += count[i]
        bound[i + 1] += bound[i]
    faces = np.empty(count[n], dtype=np.int64)
    fill = count[:n].copy()
    for f in range(n_faces):
        if not keep[f]:
            continue
        start, end = face_range(offsets, k, f)
        for c in range(start, end):
            v = indices[c]
            faces[fill[v]] = f
            fill[v] += 1
    return count, faces, bound


#: Vertices per chunk of the parallel passes of `vertex_adjacency`.
_CHUNK = 1 << 12


@njit(cache=True)
def _adjacency(offsets, indices, k, n_faces, keep, n, threads):
    """Per vertex the distinct vertices of its faces (a marker array per thread removes repeats;
    each list is then sorted, by insertion when short), written at its `_faces_by_vertex` bound
    in parallel chunks of vertices, then packed. Each vertex's list is its own iteration's: the
    same arrays whatever the number of threads. (The allocations are here, outside the parallel
    kernels, which numba would otherwise turn into parallel loops of their own.)"""
    count, faces, bound = _faces_by_vertex(offsets, indices, k, n_faces, keep, n)
    mark = np.full((threads, n), -1, dtype=np.int64)
    wide = np.empty(bound[n], dtype=np.int64)
    sizes = np.empty(n, dtype=np.int64)
    _gather_neighbours(offsets, indices, k, count, faces, bound, mark, wide, sizes)
    return _packed(bound, wide, sizes)


@njit(cache=True, parallel=True)
def _gather_neighbours(offsets, indices, k, count, faces, bound, mark, wide, sizes):
    """The neighbours of each vertex ``i``, sorted, to ``wide[bound[i]:bound[i] + sizes[i]]``;
    ``mark`` (threads, n) is each thread's marker row."""
    n = sizes.shape[0]
    threads = mark.shape[0]
    for chunk in prange((n + _CHUNK - 1) // _CHUNK):
        t = numba.get_thread_id()
        own = mark[t] if t < threads else np.full(n, -1, dtype=np.int64)  # not expected: own scratch
        for i in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
            first = pos = bound[i]
            own[i] = i
            for q in range(count[i], count[i + 1]):
                start, end = face_range(offsets, k, faces[q])
                for c in range(start, end):
                    j = indices[c]
                    if own[j] != i:
                        own[j] = i
                        wide[pos] = j
                        pos += 1
            _sort_run(wide, first, pos)
            sizes[i] = pos - first


@njit(cache=True)
def _packed(bound, wide, sizes):
    """The CSR ``(offsets, neighbours)`` of the lists ``wide[bound[i]:bound[i] + sizes[i]]``."""
    n = sizes.shape[0]
    out_offsets = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        out_offsets[i + 1] = out_offsets[i] + sizes[i]
    out = np.empty(out_offsets[n], dtype=np.int64)
    _pack(bound, wide, sizes, out_offsets, out)
    return out_offsets, out


@njit(cache=True, parallel=True)
def _pack(bound, wide, sizes, out_offsets, out):
    n = sizes.shape[0]
    for chunk in prange((n + _CHUNK - 1) // _CHUNK):
        for i in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
            a, b = out_offsets[i], bound[i]
            for q in range(sizes[i]):
                out[a + q] = wide[b + q]


@njit(cache=True, parallel=True)
def _drop_zero_area(vertices, offsets, indices, k, n_faces, keep):
    """``keep[f] = False`` for the kept faces of zero vector area (`face_vector_areas`' zero
    rows, computed alike), in parallel over the faces (each written by its own iteration)."""
    for f in prange(n_faces):
        if keep[f]:
            start, end = face_range(offsets, k, f)
            ax, ay, az = vector_area(vertices, indices, start, end)
            keep[f] = ax != 0.0 or ay != 0.0 or az != 0.0


def faces_with_area(vertices: np.ndarray, polygons: Polygons) -> np.ndarray:
    """(m,) bool: the faces that carry weight in the estimators, those of non-zero vector area
    (`curvtensor.mesh.normals.face_vector_areas`' non-zero rows, computed alike; a face repeating
    a vertex has none), without the (m, 3) array, on every core.

    Parameters
    ----------
    vertices : (n, 3) float64
        Validated vertex coordinates.
    polygons : Polygons
        Validated faces.
    """
    P = polygons
    keep = np.ones(P.n_faces, dtype=np.bool_) if 0 < P.size <= SMALL_FACE else ~repeats_a_vertex(P)
    with parallel_chunks(_CHUNK, P.n_faces):
        _drop_zero_area(vertices, P.kernel_offsets, P.indices, P.size, P.n_faces, keep)
    return keep


def vertex_adjacency(
    polygons: Polygons, n_vertices: int, vertices: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The neighbours ``V^i`` of every vertex (vertices sharing a face with it).

    Parameters
    ----------
    polygons : Polygons
        Validated faces; faces repeating a vertex are ignored.
    n_vertices : int
        Number of vertices ``n``.
    vertices : (n, 3) float64, optional
        When given, faces of zero area are ignored too: they carry no weight in the estimators
        (the `MeshWarning` says "zero-area face (no weight)"), so they make no neighbours.

    Returns
    -------
    offsets : (n + 1,) int64
        ``offsets[0] == 0``; vertex ``i`` has ``offsets[i + 1] - offsets[i]`` neighbours
        (0 for unreferenced vertices).
    neighbours : (offsets[-1],) int64
        Neighbour indices, sorted within each vertex, without repeats and without ``i`` itself.

    Notes
    -----
    Linear in the number of face corners (times the face size for polygons): a counting sort of
    the corners by vertex, then one gather per vertex, in parallel chunks of vertices (numba);
    the same arrays whatever the number of threads.
    """
    P = polygons
    n = int(n_vertices)
    keep = ~repeats_a_vertex(P) if vertices is None else faces_with_area(vertices, P)
    with parallel_chunks(1, n):  # chunks of `_CHUNK` vertices, one at a time
        return _adjacency(P.kernel_offsets, P.indices, P.size, P.n_faces, keep, n, numba.get_num_threads())


def faces_by_vertex(polygons: Polygons, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """The faces of every vertex (a counting sort of the corners by vertex).

    Parameters
    ----------
    polygons : Polygons
        Validated faces (every one counted, also those repeating a vertex: once per corner).
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    offsets : (n + 1,) int64
        Vertex ``i`` is a corner of ``faces[offsets[i]:offsets[i + 1]]``.
    faces : (offsets[-1],) int64
        Face indices, ascending within each vertex (a face appears once per corner at ``i``).
    """
    P = polygons
    keep = np.ones(P.n_faces, dtype=np.bool_)
    offsets, faces, _ = _faces_by_vertex(P.kernel_offsets, P.indices, P.size, P.n_faces, keep, int(n_vertices))
    return offsets, faces


def vertex_adjacency_indexed(polygons: Polygons, corners, skip: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`vertex_adjacency` for faces of one size, read through the vertex-to-corner index that
    `curvtensor.mesh.topology.check_indexed` builds (no counting sort of its own).

    Parameters
    ----------
    polygons : Polygons
        Validated faces with ``polygons.size > 0``.
    corners : curvtensor.mesh.topology.Corners
        Their vertex-to-corner index (faces repeating a vertex are not in it).
    skip : (m,) bool
        Faces to ignore as well: the topology check's ``zero_area_faces`` gives the
        neighbours of ``vertex_adjacency(polygons, n, vertices)`` (the faces of zero vector area).

    Returns
    -------
    offsets, neighbours
        As `vertex_adjacency`'s: the same arrays.
    """
    n = len(corners.start) - 1
    with parallel_chunks(1, n):  # chunks of `_CHUNK` vertices, one at a time
        return _adjacency_indexed(
            polygons.indices, polygons.size, corners.start, corners.corner, skip, numba.get_num_threads()
        )


@njit(cache=True)
def _adjacency_indexed(indices, k, start, corner, skip, threads):
    """`_adjacency` through the corner index: vertex ``i``'s neighbours are bounded by
    ``(k - 1)`` per corner, so the wide rows start at ``(k - 1) start[i]``."""
    n = start.shape[0] - 1
    bound = np.empty(n + 1, dtype=np.int64)
    for i in range(n + 1):
        bound[i] = (k - 1) * np.int64(start[i])
    mark = np.full((threads, n), -1, dtype=np.int64)
    wide = np.empty(bound[n], dtype=np.int64)
    sizes = np.empty(n, dtype=np.int64)
    _gather_indexed(indices, k, start, corner, skip, bound, mark, wide, sizes)
    return _packed(bound, wide, sizes)


@njit(cache=True, parallel=True)
def _gather_indexed(indices, k, start, corner, skip, bound, mark, wide, sizes):
    """`_gather_neighbours` through the corner index (faces ``f`` with ``skip[f]`` ignored)."""
    n = sizes.shape[0]
    threads = mark.shape[0]
    for chunk in prange((n + _CHUNK - 1) // _CHUNK):
        t = numba.get_thread_id()
        own = mark[t] if t < threads else np.full(n, -1, dtype=np.int64)  # not expected: own scratch
        for i in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
            first = pos = bound[i]
            own[i] = i
            for p in range(start[i], start[i + 1]):
                f = corner[p] // 3 if k == 3 else corner[p] // k  # a constant divisor: no division instruction
                if skip[f]:
                    continue
                for c in range(f * k, f * k + k):
                    j = indices[c]
                    if own[j] != i:
                        own[j] = i
                        wide[pos] = j
                        pos += 1
            _sort_run(wide, first, pos)
            sizes[i] = pos - first


def boundary_vertices(vertices, faces) -> np.ndarray:
    """(n,) bool: True for vertices on a boundary edge (an edge used by exactly one face).

    Faces repeating a vertex are ignored. Non-manifold edges (three or more faces) do not count
    as boundary.

    Parameters
    ----------
    vertices : (n, 3) array-like, or int
        The vertices, or just their number ``n`` (only the topology matters).
    faces : (m, k) integer array-like, sequence of index sequences, or `Polygons`
    """
    n = int(vertices) if isinstance(vertices, (int, np.integer)) else len(as_vertices(vertices))
    P = faces if isinstance(faces, Polygons) else as_polygons(faces, n)
    out = np.zeros(n, dtype=bool)
    _boundary(P.offsets, P.indices, P.size, P.n_faces, ~repeats_a_vertex(P), n, out)
    return out


@njit(cache=True)
def _boundary(offsets, indices, k, n_faces, keep, n, out):
    """Corners bucketed by vertex (a counting sort); at each vertex ``v`` the face sides
    ``{v, x}`` counted through its corners' next and previous vertices; a side counted once is
    a boundary edge. Linear in the corners."""
    count = np.zeros(n + 1, dtype=np.int64)
    for f in range(n_faces):
        if keep[f]:
            start, end = face_range(offsets, k, f)
            for c in range(start, end):
                count[indices[c] + 1] += 1
    for i in range(n):
        count[i + 1] += count[i]
    corners = np.empty(count[n], dtype=np.int64)
    fill = count[:n].copy()
    for f in range(n_faces):
        if keep[f]:
            start, end = face_range(offsets, k, f)
            for c in range(start, end):
                v = indices[c]
                corners[fill[v]] = c
                fill[v] += 1
    # the face of a corner: c // k, or a binary search of offsets for mixed polygons
    mark = np.full(n, -1, dtype=np.int64)
    seen = np.zeros(n, dtype=np.int64)
    for v in range(n):
        for side in range(2):
            for q in range(count[v], count[v + 1]):
                c = corners[q]
                f = c // k if k > 0 else np.searchsorted(offsets, c, side="right") - 1
                start, end = face_range(offsets, k, f)
                x = indices[c + 1 if c + 1 < end else start] if side == 0 else indices[c - 1 if c > start else end - 1]
                if mark[x] != v:
                    mark[x] = v
                    seen[x] = 0
                seen[x] += 1
        for side in range(2):
            for q in range(count[v], count[v + 1]):
                c = corners[q]
                f = c // k if k > 0 else np.searchsorted(offsets, c, side="right") - 1
                start, end = face_range(offsets, k, f)
                x = indices[c + 1 if c + 1 < end else start] if side == 0 else indices[c - 1 if c > start else end - 1]
                if seen[x] == 1:
                    out[v] = True
                    out[x] = True


@njit(cache=True)
def collect_ring(offsets, neighbours, i, depth, mark, out):
    """Breadth-first k-ring of vertex ``i`` (``depth`` rings), written to ``out[:count]``
    (excluding ``i``); ``mark`` (n,) int64 is scratch, left with ``mark[v] == i`` for the
    visited vertices (so it needs no reset between calls with distinct ``i``).

    The walk does not continue through a `HUB` (a vertex with more than ``HUB`` neighbours)
    other than ``i``: the hub is in the ring, its own neighbours only if reached another way.
    So the cost per vertex is bounded by ``HUB`` times its ring, whatever the valences."""
    mark[i] = i
    count = 0
    begin = 0
    # ring 1
    for a in range(offsets[i], offsets[i + 1]):
        j = neighbours[a]
        if mark[j] != i:
            mark[j] = i
            out[count] = j
            count += 1
    for _ in range(depth - 1):
        end = count
        for q in range(begin, end):
            v = out[q]
            if offsets[v + 1] - offsets[v] > HUB:
                continue
            for a in range(offsets[v], offsets[v + 1]):
                j = neighbours[a]
                if mark[j] != i:
                    mark[j] = i
                    out[count] = j
                    count += 1
        begin = end
    return count


def rings(offsets: np.ndarray, neighbours: np.ndarray, i: int, depth: int) -> np.ndarray:
    """The vertices within ``depth`` edges-of-adjacency of vertex ``i`` (its k-ring, ``i``
    excluded), nearest rings first. A convenience for tests and inspection; kernels call
    `collect_ring` directly."""
    n = len(offsets) - 1
    mark = np.full(n, -1, dtype=np.int64)
    out = np.empty(n, dtype=np.int64)
    count = collect_ring(offsets, neighbours, int(i), int(depth), mark, out)
    return out[:count].copy()


@njit(cache=True)
def _short_sides(vertices, offsets, indices, k, n_faces, near, out):
    """Mark in ``out`` the ends of every face side with ``0 < |v_b - v_a| <= near *`` (the face's
    longest side): the candidates of `near_coincident_edges` (one pass; rare hits). Returns
    their number of marks."""
    hits = 0
    near2 = near * near
    for f in range(n_faces):
        start, end = face_range(offsets, k, f)
        longest = 0.0
        for c in range(start, end):
            a = indices[c]
            b = indices[c + 1] if c + 1 < end else indices[start]
            dx, dy, dz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
            longest = max(longest, dx * dx + dy * dy + dz * dz)
        for c in range(start, end):
            a = indices[c]
            b = indices[c + 1] if c + 1 < end else indices[start]
            dx, dy, dz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
            dd = dx * dx + dy * dy + dz * dz
            if dd > 0.0 and dd <= near2 * longest:
                out[a] = True
                out[b] = True
                hits += 1
    return hits


@njit(cache=True, parallel=True)
def _short_triangles(vertices, faces, near, hit):
    """`_short_sides` for an (m, 3) array of triangles, in parallel over the faces: ``hit[f]``
    is set for each triangle with a side ``0 < |side| <= near * longest side`` (each face written
    by one thread: race-free)."""
    near2 = near * near
    for f in prange(faces.shape[0]):
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        ux, uy, uz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
        vx, vy, vz = vertices[c, 0] - vertices[b, 0], vertices[c, 1] - vertices[b, 1], vertices[c, 2] - vertices[b, 2]
        wx, wy, wz = vertices[a, 0] - vertices[c, 0], vertices[a, 1] - vertices[c, 1], vertices[a, 2] - vertices[c, 2]
        ab = ux * ux + uy * uy + uz * uz
        bc = vx * vx + vy * vy + vz * vz
        ca = wx * wx + wy * wy + wz * wz
        limit = near2 * max(ab, bc, ca)
        hit[f] = (0.0 < ab <= limit) or (0.0 < bc <= limit) or (0.0 < ca <= limit)


def near_coincident_edges(vertices: np.ndarray, polygons: Polygons, *, near: float = NEAR) -> np.ndarray:
    """The face sides whose ends are near-coincident: ``0 < |v_b - v_a| <= near * min(h_a, h_b)``
    with ``h_v`` the median length of the face sides at ``v`` (the upper median, sides shared by
    two faces counted twice).

    Parameters
    ----------
    vertices : (n, 3) float64
        Validated coordinates, in a frame where squared edge lengths neither overflow nor
        underflow (`curvtensor.curvature` scales the mesh so).
    polygons : Polygons
        Validated faces; sides of faces repeating a vertex count like the others.
    near : float
        The ratio (default `NEAR`).

    Returns
    -------
    (e, 2) int64
        Vertex pairs ``(a, b)``, ``a < b``, each once, sorted.

    Notes
    -----
    One pass over the face sides (numba) finds the sides short against their face's longest
    side; only when there are some are the medians computed (numpy, over the sides at those
    vertices). The median, not the face, is the scale: a needle to a far outlier has a side
    short against its face but not against the rest of its ends' rings. Exactly coincident
    vertices (zero length) are not listed: `curvtensor.mesh.topology.check` counts those.
    """
    P = polygons
    n = len(vertices)
    candidate = np.zeros(n, dtype=bool)
    if P.size == 3:  # the common case
        hit = np.empty(P.n_faces, dtype=np.bool_)
        _short_triangles(vertices, P.as_array(), float(near), hit)
        if not hit.any():
            return np.empty((0, 2), dtype=np.int64)
        candidate[P.as_array()[hit].ravel()] = True
    elif not _short_sides(vertices, P.offsets, P.indices, P.size, P.n_faces, float(near), candidate):
        return np.empty((0, 2), dtype=np.int64)
    e = P.edges()
    e = e[candidate[e[:, 0]] | candidate[e[:, 1]]]
    length = np.linalg.norm(vertices[e[:, 1]] - vertices[e[:, 0]], axis=1)
    # the upper median of the side lengths at each candidate vertex
    ends = np.concatenate([e[:, 0], e[:, 1]])
    lengths = np.concatenate([length, length])
    order = np.lexsort((lengths, ends))
    ends, lengths = ends[order], lengths[order]
    first = np.searchsorted(ends, ends, side="left")
    last = np.searchsorted(ends, ends, side="right")
    pick = np.unique(first + (last - first) // 2)
    h = np.full(n, np.inf)
    h[ends[pick]] = lengths[pick]
    a, b = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    short = (length > 0.0) & (length <= near * np.minimum(h[a], h[b])) & (a != b)
    pairs = np.unique(np.stack([a[short], b[short]], axis=1), axis=0)
    return pairs.astype(np.int64)


def snap_near_coincident(vertices: np.ndarray, polygons: Polygons, *, near: float = NEAR):
    """Move each cluster of near-coincident vertices (joined by `near_coincident_edges`) onto
    its vertex of smallest index, so that every estimator skips their edges as it skips
    zero-length ones.

    The move is below ``near`` times the local edge length (times the cluster's size), that is
    below the resolution at which the coordinates carry a direction.

    Returns
    -------
    vertices : (n, 3) float64
        ``vertices`` itself when nothing is near-coincident, else a snapped copy.
    moved : (n,) bool
        True for the vertices with a near-coincident neighbour (both ends of each edge).
    """
    pairs = near_coincident_edges(vertices, polygons, near=near)
    moved = np.zeros(len(vertices), dtype=bool)
    if not len(pairs):
        return vertices, moved
    moved[pairs.ravel()] = True
    root = _clusters(len(vertices), pairs)
    out = vertices.copy()
    out[moved] = vertices[root[moved]]
    return out, moved


@njit(cache=True)
def _clusters(n, pairs):
    """(n,) int64: the smallest index of each vertex's cluster (union-find over ``pairs``)."""
    parent = np.arange(n)
    for e in range(pairs.shape[0]):
        a, b = pairs[e, 0], pairs[e, 1]
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a < b:
            parent[b] = a
        elif b < a:
            parent[a] = b
    for v in range(n):
        r = v
        while parent[r] != r:
            r = parent[r]
        parent[v] = r
    return parent
