"""Edge and vertex topology of a polygon mesh: boundary, non-manifold edges and vertices,
orientation consistency, connected components, and `orient`.

The paper (Section 4) assumes the surface is *oriented* and *consistent*: every edge is shared
by one face (boundary) or two faces that traverse it in opposite directions, and the faces
around every vertex form a single disk (interior) or half-disk (boundary). This module checks
those assumptions and repairs the orientation where it can.

Definitions (faces that repeat a vertex are not faces in the paper's sense and are ignored
throughout):

* an **edge** ``{a, b}`` is a pair of vertices consecutive in some face; its *multiplicity* is
  the number of faces having it as an edge. Multiplicity 1: a **boundary edge**; 2: a manifold
  edge; 3 or more: a **non-manifold edge**.
* a manifold edge is **consistently oriented** when its two faces traverse it in opposite
  directions (``a -> b`` in one, ``b -> a`` in the other), **inconsistent** otherwise.
* the **fan** of a vertex is its incident faces, two of them linked when they share a manifold
  edge at the vertex. A vertex is **non-manifold** when its fan is not a single disk or half-disk,
  that is when its faces fall into more than one linked group (two sheets touching at a vertex,
  or the ends of a non-manifold edge, whose faces are not linked across it).
* an **orientation patch** is a set of faces connected through manifold edges; a **component**
  is a set of faces connected through shared edges of any multiplicity.

Algorithm: linear time, no global sort. A counting sort buckets the face corners by their vertex
(`_corner_buckets`); each bucket lists, per incident face, the vertex after and the vertex before
it in the face. Everything about the edges at a vertex is in its bucket: edge ``{v, x}`` is used
by the faces whose corner at ``v`` has ``x`` as next or previous vertex (``x`` as next means the
face runs ``v -> x``). A vertex whose corners chain into a single cycle (next of one = previous
of another, each match unique) has a closed disk fan with consistent manifold edges — the common
case, checked in ``O(d)`` for ``d`` incident faces with one scratch array of ``n`` marks.
Other vertices get the general analysis (`_analyse_vertex`), which sorts only their own bucket. Orientation patches are
a breadth-first search over the half-edge twins found on the way.

References: the paper's "oriented and consistent" cites Foley, van Dam, Feiner and Hughes,
*Computer Graphics, Principles and Practice* (2nd ed., 1992), its reference [8]. Repairing
non-manifold meshes (cutting and stitching) is out of scope; see A. Guéziec, G. Taubin,
F. Lazarus and W. Horn, "Cutting and stitching: converting sets of polygons to manifold
surfaces", IEEE TVCG 7(2), 2001, doi:10.1109/2945.928165.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from .kernels import SMALL_FACE, coincident_corners, face_range, repeats, vector_area
from .polygons import Polygons, as_polygons, as_vertices

__all__ = [
    "Topology",
    "Patches",
    "check",
    "analyse",
    "boundary_edges",
    "non_manifold_edges",
    "non_manifold_vertices",
    "inconsistent_faces",
    "components",
    "orient",
    "minority_faces",
    "check_validated",
    "check_indexed",
    "Corners",
    "parallel_chunks",
    "analyse_validated",
    "orient_validated",
]

#: Per-vertex flags returned by the scan.
NON_MANIFOLD_VERTEX = np.uint8(1)
ON_INCONSISTENT_EDGE = np.uint8(2)
ON_NON_MANIFOLD_EDGE = np.uint8(4)
ON_BOUNDARY_EDGE = np.uint8(8)

#: Buckets larger than this are analysed by sorting instead of the quadratic scans.
_SMALL = 24


# --------------------------------------------------------------------------- kernels


@njit(cache=True)
def _same(vertices, a, b):
    return vertices[a, 0] == vertices[b, 0] and vertices[a, 1] == vertices[b, 1] and vertices[a, 2] == vertices[b, 2]


@njit(cache=True)
def _zero_area_triangle(vertices, a, b, c, f, face_code, coincident):
    face_code[f] = 2
    for p, q in ((a, b), (b, c), (c, a)):
        if _same(vertices, p, q):
            coincident[p] = True
            coincident[q] = True


@njit(cache=True)
def _count_corners(vertices, offsets, indices, k, n_faces, n, face_code, coincident):
    """Pass 1 over the faces: per-vertex corner counts (``count[v + 1]``) of the faces that do
    not repeat a vertex, and per face ``face_code`` 0 (fine), 1 (repeats a vertex: ignored),
    2 (zero vector area: no weight in the estimators). ``coincident[v]`` is set for both ends of
    a face edge of zero length. With an empty ``vertices`` array the geometry is not looked at."""
    count = np.zeros(n + 1, dtype=np.int64)
    geometry = vertices.shape[0] > 0
    for f in range(n_faces):
        start, end = face_range(offsets, k, f)
        if k == 3:
            a, b, c = indices[start], indices[start + 1], indices[start + 2]
            if a == b or b == c or c == a:
                face_code[f] = 1
                continue
            count[a + 1] += 1
            count[b + 1] += 1
            count[c + 1] += 1
            if geometry:
                ux, uy, uz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
                vx, vy, vz = vertices[c, 0] - vertices[a, 0], vertices[c, 1] - vertices[a, 1], vertices[c, 2] - vertices[a, 2]
                if uy * vz - uz * vy == 0.0 and uz * vx - ux * vz == 0.0 and ux * vy - uy * vx == 0.0:
                    _zero_area_triangle(vertices, a, b, c, f, face_code, coincident)
            continue
        if repeats(indices, start, end):
            face_code[f] = 1
            continue
        for c in range(start, end):
            count[indices[c] + 1] += 1
        if not geometry:
            continue
        ax, ay, az = vector_area(vertices, indices, start, end)
        zero = ax == 0.0 and ay == 0.0 and az == 0.0
        if zero:
            face_code[f] = 2
        # Coincident neighbours (in a polygon every vertex neighbours every other). In a
        # triangle they imply an exactly zero vector area, so only those triangles are searched.
        if zero or end - start > 3:
            coincident_corners(vertices, indices, start, end, coincident)
    for v in range(n):
        count[v + 1] += count[v]
    return count


@njit(cache=True)
def _corner_buckets(offsets, indices, k, n_faces, start, face_code, slots):
    """Pass 2: ``slots[p] = (next vertex, previous vertex[, corner, previous corner])`` of every
    corner of vertex ``v`` at ``p`` in ``start[v]:start[v + 1]`` (faces in order)."""
    fill = start[:-1].copy()
    wide = slots.shape[1] > 2
    if k == 3 and not wide:
        for f in range(n_faces):
            if face_code[f] == 1:
                continue
            a, b, c = indices[3 * f], indices[3 * f + 1], indices[3 * f + 2]
            p = fill[a]
            fill[a] = p + 1
            slots[p, 0], slots[p, 1] = b, c
            p = fill[b]
            fill[b] = p + 1
            slots[p, 0], slots[p, 1] = c, a
            p = fill[c]
            fill[c] = p + 1
            slots[p, 0], slots[p, 1] = a, b
        return
    for f in range(n_faces):
        if face_code[f] == 1:
            continue
        s, e = face_range(offsets, k, f)
        for c in range(s, e):
            cn = c + 1 if c + 1 < e else s
            cp = c - 1 if c > s else e - 1
            v = indices[c]
            p = fill[v]
            fill[v] = p + 1
            slots[p, 0] = indices[cn]
            slots[p, 1] = indices[cp]
            if wide:
                slots[p, 2] = c
                slots[p, 3] = cp


@njit(cache=True, inline="always")
def _closed_disk(v, slots, lo, hi, mark, nxt):
    """True when the corners ``slots[lo:hi]`` of vertex ``v`` chain into one cycle: the
    previous vertices are distinct, every next vertex is the previous vertex of a corner
    (``nxt[j]`` is that corner), and following ``nxt`` from the first corner visits all. Then
    every edge at ``v`` has exactly two faces, running it in opposite directions, and the fan
    is a closed disk. ``mark`` (n,) int64 is scratch: ``mark[x] = 32 v + j`` records that ``x``
    precedes ``v`` in corner ``j``; values from earlier vertices are smaller, so it needs no
    reset. O(d) per vertex."""
    d = hi - lo
    if d < 3 or d > _SMALL:
        return False
    key = v * 32
    for j in range(d):
        x = slots[lo + j, 1]
        if mark[x] >= key:  # x precedes v in two faces
            return False
        mark[x] = key + j
    for j in range(d):
        found = mark[slots[lo + j, 0]]
        if found < key:  # the next vertex precedes v in no face
            return False
        nxt[j] = found - key
    j = 0
    for step in range(d):
        j = nxt[j]
        if j == 0:
            return step == d - 1
    return False


@njit(cache=True)
def _find(parent, a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True)
def _analyse_vertex(v, slots, lo, hi, xs, order, parent, twin, counts):
    """General analysis of one vertex's bucket; returns its flags. ``xs``, ``order``, ``parent``
    are scratch of length >= 2 d. Edge counts go to ``counts`` (boundary, non-manifold,
    inconsistent) for edges ``{v, x}`` with ``v < x``; with ``twin`` non-empty, the twins of the
    half-edges leaving ``v`` (-1 boundary, -2 non-manifold) are written."""
    d = hi - lo
    m = 2 * d
    for j in range(d):
        xs[2 * j] = slots[lo + j, 0]  # entry 2j: the face runs v -> x ("out")
        xs[2 * j + 1] = slots[lo + j, 1]  # entry 2j + 1: the face runs x -> v ("in")
        parent[j] = j
    for e in range(m):
        order[e] = e
    if m <= 2 * _SMALL:  # insertion sort of the entries by x
        for a in range(1, m):
            e = order[a]
            b = a - 1
            while b >= 0 and xs[order[b]] > xs[e]:
                order[b + 1] = order[b]
                b -= 1
            order[b + 1] = e
    else:
        order[:m] = np.argsort(xs[:m], kind="mergesort")
    wide = twin.shape[0] > 0
    flags = np.uint8(0)
    groups = d
    a = 0
    while a < m:
        b = a + 1
        x = xs[order[a]]
        while b < m and xs[order[b]] == x:
            b += 1
        mult = b - a
        if mult == 1:
            flags |= ON_BOUNDARY_EDGE
            if v < x:
                counts[0] += 1
            e = order[a]
            if wide and e % 2 == 0:
                twin[slots[lo + e // 2, 2]] = -1
        elif mult == 2:
            e1, e2 = order[a], order[a + 1]
            r1, r2 = _find(parent, e1 // 2), _find(parent, e2 // 2)
            if r1 != r2:
                parent[r1] = r2
                groups -= 1
            if e1 % 2 == e2 % 2:
                flags |= ON_INCONSISTENT_EDGE
                if v < x:
                    counts[2] += 1
            if wide:
                # half-edge of an entry: its corner ("out") or its previous corner ("in")
                h1 = slots[lo + e1 // 2, 2 + e1 % 2]
                h2 = slots[lo + e2 // 2, 2 + e2 % 2]
                if e1 % 2 == 0:
                    twin[h1] = h2
                if e2 % 2 == 0:
                    twin[h2] = h1
        else:
            flags |= NON_MANIFOLD_VERTEX | ON_NON_MANIFOLD_EDGE
            if v < x:
                counts[1] += 1
            if wide:
                for q in range(a, b):
                    e = order[q]
                    if e % 2 == 0:
                        twin[slots[lo + e // 2, 2]] = -2
        a = b
    if groups > 1:
        flags |= NON_MANIFOLD_VERTEX
    return flags


@njit(cache=True)
def _scan(start, slots, n, flags, twin):
    """Pass 3, vertex by vertex: returns (boundary edges, non-manifold edges, inconsistent edges);
    fills the per-vertex ``flags`` and, with ``twin`` non-empty, the half-edge twins."""
    counts = np.zeros(3, dtype=np.int64)
    dmax = 0
    for v in range(n):
        dmax = max(dmax, start[v + 1] - start[v])
    xs = np.empty(2 * dmax, dtype=slots.dtype)
    order = np.empty(2 * dmax, dtype=np.int64)
    parent = np.empty(dmax, dtype=np.int64)
    mark = np.full(n, -1, dtype=np.int64)
    nxt = np.empty(_SMALL, dtype=np.int64)
    wide = twin.shape[0] > 0
    for v in range(n):
        lo, hi = start[v], start[v + 1]
        if lo == hi:
            continue
        if _closed_disk(v, slots, lo, hi, mark, nxt):
            if wide:  # the half-edge v -> x of corner j; its twin x -> v leaves the corner before nxt[j]
                for j in range(hi - lo):
                    twin[slots[lo + j, 2]] = slots[lo + nxt[j], 3]
            continue
        flags[v] = _analyse_vertex(v, slots, lo, hi, xs, order, parent, twin, counts)
    return counts[0], counts[1], counts[2]


# Faces of one size: the vertex-to-corner index (`Corners`) and a per-vertex scan over it on
# every core. The scan gathers (each vertex reads its own corners and writes its own flags), so
# it is race-free.

#: Vertices per chunk of the parallel scan (each chunk has its own scratch and edge counts).
_CHUNK = 1 << 12


@njit(cache=True)
def _count_uniform(vertices, indices, k, n_faces, repeating, zero_area, coincident, start):
    """`_count_corners` for faces of ``k`` vertices: corners per vertex (``start[v + 1]``, then
    the running sum) of the faces that do not repeat a vertex, ``repeating[f]`` for the others;
    with ``vertices`` non-empty, ``zero_area[f]`` and ``coincident[v]`` as `_count_corners`
    finds them (one face at a time, in face order, while the face's corners are at hand)."""
    geometry = vertices.shape[0] > 0
    for f in range(n_faces):
        s = f * k
        if k == 3:
            a, b, c = indices[s], indices[s + 1], indices[s + 2]
            if a == b or b == c or c == a:
                repeating[f] = True
                continue
            start[a + 1] += 1
            start[b + 1] += 1
            start[c + 1] += 1
            if geometry:
                ux, uy, uz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
                vx, vy, vz = vertices[c, 0] - vertices[a, 0], vertices[c, 1] - vertices[a, 1], vertices[c, 2] - vertices[a, 2]
                if uy * vz - uz * vy == 0.0 and uz * vx - ux * vz == 0.0 and ux * vy - uy * vx == 0.0:
                    # coincident ends of an edge imply an exactly zero cross product
                    zero_area[f] = True
                    for p, q in ((a, b), (b, c), (c, a)):
                        if _same(vertices, p, q):
                            coincident[p] = True
                            coincident[q] = True
            continue
        if repeats(indices, s, s + k):
            repeating[f] = True
            continue
        for c in range(s, s + k):
            start[indices[c] + 1] += 1
        if not geometry:
            continue
        ax, ay, az = vector_area(vertices, indices, s, s + k)
        if ax == 0.0 and ay == 0.0 and az == 0.0:
            zero_area[f] = True
        for c in range(s, s + k):  # in a polygon every vertex neighbours every other
            for d in range(c + 1, s + k):
                if _same(vertices, indices[c], indices[d]):
                    coincident[indices[c]] = True
                    coincident[indices[d]] = True
    for v in range(start.shape[0] - 1):
        start[v + 1] += start[v]


@njit(cache=True)
def _fill_uniform(indices, k, n_faces, repeating, start, corner):
    """``corner[start[v]:start[v + 1]]``: the corners ``c`` with ``indices[c] == v``, in face order."""
    fill = start[:-1].copy()
    for f in range(n_faces):
        if repeating[f]:
            continue
        for c in range(f * k, f * k + k):
            v = indices[c]
            p = fill[v]
            fill[v] = p + 1
            corner[p] = c


@njit(cache=True, inline="always")
def _around(indices, k, c):
    """Corner ``c`` of a face of ``k`` vertices: ``(first corner of its face, next vertex,
    previous vertex)``."""
    if k == 3:
        s = c - c % 3
    else:
        s = c - c % k
    cn = c + 1 if c + 1 < s + k else s
    cp = c - 1 if c > s else s + k - 1
    return s, indices[cn], indices[cp]


@njit(cache=True, inline="always")
def _closed_disk_local(local, d):
    """`_closed_disk` on one vertex's gathered ``local[:d] = (next, previous)``, without scratch
    of size n: walk from corner 0 to the first corner whose previous vertex is the current
    corner's next, ``d`` times. The fan is a closed disk exactly when the walk first returns to
    corner 0 after ``d`` steps: the walk is then a cycle through all ``d`` corners (a cycle
    visits distinct corners), every next vertex is some corner's previous vertex, and the
    previous vertices are distinct (a second corner with the same previous vertex would never
    be reached, the search stopping at the first). O(d^2) for d <= `_SMALL`."""
    if d < 3 or d > _SMALL:
        return False
    j = 0
    for step in range(1, d + 1):
        y = local[j, 0]
        found = -1
        for i in range(d):
            if local[i, 1] == y:
                found = i
                break
        if found < 0:  # the next vertex precedes v in no face
            return False
        j = found
        if j == 0:
            return step == d
    return False


@njit(cache=True, parallel=True)
def _scan_uniform(indices, k, start, corner, unreferenced, non_manifold, on_inconsistent, on_non_manifold, on_boundary):
    """`_scan` over a `Corners` index, chunks of vertices on every core (each vertex reads its
    own corners and writes its own flags). Returns (boundary edges, non-manifold edges,
    inconsistent edges)."""
    n = start.shape[0] - 1
    dmax = 0
    for v in range(n):
        dmax = max(dmax, start[v + 1] - start[v])
    n_chunks = (n + _CHUNK - 1) // _CHUNK
    counts = np.zeros((n_chunks, 3), dtype=np.int64)
    for chunk in prange(n_chunks):
        local = np.empty((max(dmax, 1), 2), dtype=np.int64)
        xs = np.empty(2 * dmax, dtype=np.int64)
        order = np.empty(2 * dmax, dtype=np.int64)
        parent = np.empty(dmax, dtype=np.int64)
        no_twin = np.empty(0, dtype=np.int64)
        chunk_counts = counts[chunk]
        for v in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
            lo, hi = start[v], start[v + 1]
            if lo == hi:
                unreferenced[v] = True
                continue
            for j in range(hi - lo):
                _, x, y = _around(indices, k, corner[lo + j])
                local[j, 0], local[j, 1] = x, y
            if _closed_disk_local(local, hi - lo):
                continue
            flags = _analyse_vertex(v, local, 0, hi - lo, xs, order, parent, no_twin, chunk_counts)
            non_manifold[v] = (flags & NON_MANIFOLD_VERTEX) != 0
            on_inconsistent[v] = (flags & ON_INCONSISTENT_EDGE) != 0
            on_non_manifold[v] = (flags & ON_NON_MANIFOLD_EDGE) != 0
            on_boundary[v] = (flags & ON_BOUNDARY_EDGE) != 0
    total = counts.sum(axis=0)
    return total[0], total[1], total[2]


@njit(cache=True)
def _face_of(offsets, k, n_faces, n_corners):
    out = np.empty(n_corners, dtype=np.int64)
    for f in range(n_faces):
        s, e = face_range(offsets, k, f)
        for c in range(s, e):
            out[c] = f
    return out


@njit(cache=True)
def _patches(vertices, offsets, indices, k, n_faces, face_code, twin, face_of):
    """Breadth-first search over manifold edges. Returns per face ``patch`` (-1 for ignored
    faces) and ``flip`` (1 where the face disagrees with its patch's first face), and per patch
    the face counts of both classes, the number of conflicting edges (non-orientable when > 0),
    the number of boundary half-edges, and the signed volume with the first face's orientation."""
    patch = np.full(n_faces, -1, dtype=np.int64)
    flip = np.zeros(n_faces, dtype=np.uint8)
    queue = np.empty(n_faces, dtype=np.int64)
    sizes0 = np.zeros(n_faces, dtype=np.int64)
    sizes1 = np.zeros(n_faces, dtype=np.int64)
    conflicts = np.zeros(n_faces, dtype=np.int64)
    open_ = np.zeros(n_faces, dtype=np.int64)
    volume = np.zeros(n_faces, dtype=np.float64)
    geometry = vertices.shape[0] > 0
    n_patches = 0
    for seed in range(n_faces):
        if patch[seed] != -1 or face_code[seed] == 1:
            continue
        p = n_patches
        n_patches += 1
        patch[seed] = p
        head, tail = 0, 1
        queue[0] = seed
        while head < tail:
            g = queue[head]
            head += 1
            if flip[g]:
                sizes1[p] += 1
            else:
                sizes0[p] += 1
            s, e = face_range(offsets, k, g)
            if geometry:
                i0 = indices[s]
                vol = 0.0
                for c in range(s + 1, e - 1):
                    a, b = indices[c], indices[c + 1]
                    vol += (
                        vertices[i0, 0] * (vertices[a, 1] * vertices[b, 2] - vertices[a, 2] * vertices[b, 1])
                        + vertices[i0, 1] * (vertices[a, 2] * vertices[b, 0] - vertices[a, 0] * vertices[b, 2])
                        + vertices[i0, 2] * (vertices[a, 0] * vertices[b, 1] - vertices[a, 1] * vertices[b, 0])
                    )
                volume[p] += -vol / 6.0 if flip[g] else vol / 6.0
            for c in range(s, e):
                t = twin[c]
                if t < 0:
                    if t == -1 or t == -2:  # a boundary or non-manifold edge: the patch is not closed
                        open_[p] += 1
                    continue
                h = face_of[t]
                same = indices[t] == indices[c]  # both run v -> x: opposite orientations
                want = flip[g] ^ np.uint8(1 if same else 0)
                if patch[h] == -1:
                    patch[h] = p
                    flip[h] = want
                    queue[tail] = h
                    tail += 1
                elif flip[h] != want:
                    conflicts[p] += 1
    return (
        patch,
        flip,
        sizes0[:n_patches].copy(),
        sizes1[:n_patches].copy(),
        conflicts[:n_patches] // 2,
        open_[:n_patches].copy(),
        volume[:n_patches].copy(),
    )


@njit(cache=True)
def _union_components(offsets, indices, k, n_faces, face_code, start, slots, face_of):
    """Face components through shared edges of any multiplicity (union-find over faces)."""
    parent = np.arange(n_faces)
    n = start.shape[0] - 1
    # faces with corners at v share edge {v, x} when both have x as a neighbour at v: each is
    # joined to the first face seen with that neighbour (linear in the corners, any valence)
    seen = np.full(n, -1, dtype=np.int64)
    owner = np.empty(n, dtype=np.int64)
    for v in range(n):
        lo, hi = start[v], start[v + 1]
        for j in range(lo, hi):
            fj = face_of[slots[j, 2]]
            for side in range(2):
                x = slots[j, side]
                if seen[x] != v:
                    seen[x] = v
                    owner[x] = fj
                    continue
                a, b = _find(parent, fj), _find(parent, owner[x])
                if a != b:
                    parent[a] = b
    label = np.full(n_faces, -1, dtype=np.int64)
    root_label = np.full(n_faces, -1, dtype=np.int64)
    count = 0
    for f in range(n_faces):
        if face_code[f] == 1:
            continue
        r = _find(parent, f)
        if root_label[r] == -1:
            root_label[r] = count
            count += 1
        label[f] = root_label[r]
    return label


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class Patches:
    """Per orientation patch ``p`` (faces connected through manifold edges), from `analyse`.

    Attributes
    ----------
    agree, disagree : (p,) int64
        Faces oriented like the patch's first face, and the others.
    conflicts : (p,) int64
        Edges left inconsistent by every orientation: > 0 for a non-orientable patch.
    boundary : (p,) int64
        Half-edges of the patch on a boundary or non-manifold edge (where the patch ends); 0 for
        a closed patch.
    volume : (p,) float64
        Signed volume enclosed with the first face's orientation (meaningful when closed).
    """

    agree: np.ndarray
    disagree: np.ndarray
    conflicts: np.ndarray
    boundary: np.ndarray
    volume: np.ndarray

    @property
    def orientable(self) -> np.ndarray:
        return self.conflicts == 0

    @property
    def closed(self) -> np.ndarray:
        return self.boundary == 0


@dataclass(frozen=True, eq=False)
class Topology:
    """What `check` (counts, per-vertex flags) or `analyse` (also half-edges, patches) found.

    Attributes
    ----------
    n_vertices, n_faces : int
    repeating_faces : (m,) bool
        Faces that list a vertex more than once; ignored by every check and by the estimators.
    zero_area_faces : (m,) bool or None
        Faces (not repeating a vertex) whose vector area is exactly zero; they carry no weight
        in the estimators. None when no vertices were given.
    coincident_vertices : (n,) bool or None
        Vertices with exactly the same coordinates as a neighbour (a vertex sharing a face with
        them); the estimators skip such zero-length edges. None when no vertices were given.
    unreferenced_vertices : (n,) bool
        Vertices no face refers to (faces repeating a vertex do not count).
    boundary_edges, non_manifold_edges, inconsistent_edges : int
        Edge counts (see the module docstring).
    non_manifold : (n,) bool
        Vertices whose fan is not a single disk or half-disk (this includes both ends of every
        non-manifold edge).
    on_inconsistent_edge : (n,) bool
        Vertices on an inconsistently oriented manifold edge: their incident faces disagree in
        orientation, so their area-weighted normal is unreliable.
    on_non_manifold_edge : (n,) bool
        Vertices on an edge shared by three or more faces (a subset of ``non_manifold``).
    on_boundary_edge : (n,) bool
        Vertices on a boundary edge (an edge of exactly one face, faces repeating a vertex
        ignored): `curvtensor.mesh.adjacency.boundary_vertices`, found by the same scan.
    twin : (c,) int64 or None
        ``analyse`` only: for the half-edge leaving corner ``c`` (``indices[c] -> next``), the
        corner whose half-edge is the other side of the same manifold edge; -1 on a boundary
        edge, -2 on a non-manifold edge, -3 in an ignored face.
    patch, flip : (m,) int64, (m,) uint8 or None
        ``analyse`` only: the orientation patch of each face (-1 for ignored faces), and 1 where
        a face must be reversed to agree with its patch's first face.
    patches : Patches or None
        ``analyse`` only: per-patch counts.
    """

    n_vertices: int
    n_faces: int
    repeating_faces: np.ndarray
    zero_area_faces: np.ndarray | None
    coincident_vertices: np.ndarray | None
    unreferenced_vertices: np.ndarray
    boundary_edges: int
    non_manifold_edges: int
    inconsistent_edges: int
    non_manifold: np.ndarray
    on_inconsistent_edge: np.ndarray
    on_non_manifold_edge: np.ndarray
    on_boundary_edge: np.ndarray
    twin: np.ndarray | None = None
    patch: np.ndarray | None = None
    flip: np.ndarray | None = None
    patches: "Patches | None" = None

    @property
    def is_manifold(self) -> bool:
        """No non-manifold edge or vertex."""
        return self.non_manifold_edges == 0 and not self.non_manifold.any()

    @property
    def is_consistent(self) -> bool:
        """Every manifold edge is traversed in opposite directions by its two faces."""
        return self.inconsistent_edges == 0

    @property
    def is_closed(self) -> bool:
        """No boundary edge."""
        return self.boundary_edges == 0


def _run(V, P: Polygons, n: int, wide: bool) -> tuple:
    m = P.n_faces
    face_code = np.zeros(m, dtype=np.uint8)
    coincident = np.zeros(n if V is not None else 0, dtype=np.bool_)
    Vg = V if V is not None else np.zeros((0, 3))
    start = _count_corners(Vg, P.kernel_offsets, P.indices, P.size, m, n, face_code, coincident)
    total = int(start[-1])
    small = n < 2**31 and len(P.indices) < 2**31
    slots = np.empty((total, 4 if wide else 2), dtype=np.int32 if small else np.int64)
    _corner_buckets(P.kernel_offsets, P.indices, P.size, m, start, face_code, slots)
    flags = np.zeros(n, dtype=np.uint8)
    twin = np.full(len(P.indices) if wide else 0, -3, dtype=np.int64)
    nb, nn, ni = _scan(start, slots, n, flags, twin)
    topo = dict(
        n_vertices=n,
        n_faces=m,
        repeating_faces=face_code == 1,
        zero_area_faces=(face_code == 2) if V is not None else None,
        coincident_vertices=coincident if V is not None else None,
        unreferenced_vertices=np.diff(start) == 0,
        boundary_edges=int(nb),
        non_manifold_edges=int(nn),
        inconsistent_edges=int(ni),
        non_manifold=(flags & NON_MANIFOLD_VERTEX) != 0,
        on_inconsistent_edge=(flags & ON_INCONSISTENT_EDGE) != 0,
        on_non_manifold_edge=(flags & ON_NON_MANIFOLD_EDGE) != 0,
        on_boundary_edge=(flags & ON_BOUNDARY_EDGE) != 0,
    )
    return topo, face_code, start, slots, twin


def check(vertices, faces) -> Topology:
    """Count the topological (and, given ``vertices``, geometric) defects of a mesh.

    Linear time and memory: one counting sort of the face corners by vertex, then a scan of each
    vertex's corners (see the module docstring). This is the check `curvtensor.curvature` runs.

    Parameters
    ----------
    vertices : (n, 3) array-like, int or None
        The vertex coordinates: with them, zero-area faces and coincident vertices are found
        too. For the topology alone, the number of vertices ``n`` or None (the largest index
        + 1).
    faces : (m, k) integer array-like, sequence of index sequences, or `Polygons`
        Validated like `curvtensor.curvature`'s faces.

    Returns
    -------
    Topology
        Counts and per-vertex flags; ``twin``, ``patch`` and ``flip`` are None (see `analyse`).

    Examples
    --------
    >>> t = check(None, [[0, 1, 2], [0, 1, 3], [1, 0, 4]])   # three faces on edge {0, 1}
    >>> t.non_manifold_edges, int(t.non_manifold.sum())
    (1, 2)
    """
    return check_validated(*_inputs(vertices, faces))


def check_validated(V: np.ndarray | None, P: Polygons, n: int) -> Topology:
    """`check` on arrays validated by `as_vertices` and `as_polygons` (``V`` None for the
    topology alone): what `curvtensor.curvature` calls, having validated them already. Faces
    of one small size take the indexed check; larger ones (a single polygon of 100,000 corners)
    the general one, which stays linear in their size."""
    if 0 < P.size <= SMALL_FACE:
        return check_indexed(V, P, n)[0]
    topo, *_ = _run(V, P, n, wide=False)
    return Topology(**topo)


#: Below this many items the per-vertex kernels run on the calling thread alone: waking a
#: second thread costs microseconds on an idle machine but milliseconds on a busy one, more
#: than the work of a small mesh.
SERIAL_BELOW = 1 << 16


@contextmanager
def parallel_chunks(size: int, n_items: int):
    """Within the block, numba's parallel loops (``prange``) hand out ``size`` iterations at a
    time to whichever thread is free, instead of one equal share per thread decided up front:
    on a machine whose cores are also busy with other work, a slowed thread then takes fewer.
    With fewer than `SERIAL_BELOW` items (``n_items``, e.g. vertices), one thread. The
    per-vertex kernels write only their own rows, so results do not depend on either."""
    previous = numba.set_parallel_chunksize(size)
    threads = numba.get_num_threads()
    if n_items < SERIAL_BELOW:
        numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(threads)
        numba.set_parallel_chunksize(previous)


@dataclass(frozen=True, eq=False)
class Corners:
    """The face corners around every vertex, for faces of one size ``k``: a compressed-row index
    that per-vertex kernels gather through (each vertex reads its own corners, so a parallel
    loop over vertices is race-free).

    Attributes
    ----------
    start : (n + 1,) int32 (int64 for 2**31 corners or more)
        Vertex ``v``'s corners are ``corner[start[v]:start[v + 1]]``.
    corner : (c,) int32 (int64 likewise)
        Corner ids ``c``: ``indices[c] == v``, in face ``c // k``, listed in face order (so a
        sum over them adds in the order of a loop over the faces). Faces repeating a vertex are
        left out.
    """

    start: np.ndarray
    corner: np.ndarray


def check_indexed(V: np.ndarray | None, P: Polygons, n: int) -> tuple[Topology, Corners]:
    """`check_validated` for faces of one size (``P.size > 0``), also returning the
    vertex-to-corner index it builds: two serial passes over the faces (a counting sort of the
    corners by vertex; the first also finds the zero-area faces and coincident vertices), then
    one pass over the vertices, in chunks on every core. Memory: 4 bytes per corner and per
    vertex for the index (8 beyond 2**31 corners)."""
    k, m = P.size, P.n_faces
    if not k:
        raise ValueError("check_indexed needs faces of one size")
    dtype = np.int32 if len(P.indices) < 2**31 - 1 else np.int64
    geometry = V is not None
    repeating = np.zeros(m, dtype=np.bool_)
    zero_area = np.zeros(m if geometry else 0, dtype=np.bool_)
    coincident = np.zeros(n if geometry else 0, dtype=np.bool_)
    start = np.zeros(n + 1, dtype=dtype)
    Vg = V if geometry else np.zeros((0, 3))
    _count_uniform(Vg, P.indices, k, m, repeating, zero_area, coincident, start)
    corner = np.empty(int(start[-1]), dtype=dtype)
    _fill_uniform(P.indices, k, m, repeating, start, corner)
    unreferenced, non_manifold = np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.bool_)
    on_inconsistent, on_non_manifold = np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.bool_)
    on_boundary = np.zeros(n, dtype=np.bool_)
    with parallel_chunks(1, n):  # the scan's chunks of vertices, one at a time
        nb, nn, ni = _scan_uniform(
            P.indices, k, start, corner, unreferenced, non_manifold, on_inconsistent, on_non_manifold, on_boundary
        )
    topo = Topology(
        n_vertices=n,
        n_faces=m,
        repeating_faces=repeating,
        zero_area_faces=zero_area if geometry else None,
        coincident_vertices=coincident if geometry else None,
        unreferenced_vertices=unreferenced,
        boundary_edges=int(nb),
        non_manifold_edges=int(nn),
        inconsistent_edges=int(ni),
        non_manifold=non_manifold,
        on_inconsistent_edge=on_inconsistent,
        on_non_manifold_edge=on_non_manifold,
        on_boundary_edge=on_boundary,
    )
    return topo, Corners(start, corner)


def _inputs(vertices, faces):
    V, n_vertices = None, None
    if isinstance(vertices, (int, np.integer)) and not isinstance(vertices, bool):
        n_vertices = int(vertices)
    elif vertices is not None:
        V = as_vertices(vertices)
        n_vertices = len(V)
    if n_vertices is None:
        P = as_polygons(faces, np.iinfo(np.int64).max)
        n_vertices = int(P.indices.max()) + 1
    else:
        P = as_polygons(faces, int(n_vertices))
    return V, P, int(n_vertices)


def analyse(vertices, faces) -> Topology:
    """Like `check`, plus the half-edge twins and the orientation patches (a breadth-first
    search over manifold edges). Linear time; about three times the memory of `check`."""
    return analyse_validated(*_inputs(vertices, faces))


def analyse_validated(V: np.ndarray | None, P: Polygons, n: int) -> Topology:
    """`analyse` on validated arrays (see `check_validated`)."""
    topo, face_code, start, slots, twin = _run(V, P, n, wide=True)
    face_of = _face_of(P.kernel_offsets, P.size, P.n_faces, len(P.indices))
    Vg = V if V is not None else np.zeros((0, 3))
    patch, flip, n0, n1, conflicts, open_, volume = _patches(
        Vg, P.kernel_offsets, P.indices, P.size, P.n_faces, face_code, twin, face_of
    )
    return Topology(**topo, twin=twin, patch=patch, flip=flip, patches=Patches(n0, n1, conflicts, open_, volume))


# --------------------------------------------------------------------------- queries


def _edge_list(P: Polygons, twin: np.ndarray, code: int) -> np.ndarray:
    """Directed half-edges (a, b) whose twin code is ``code``, as an (e, 2) array."""
    return P.edges()[twin == code]


def boundary_edges(faces, n_vertices: int | None = None) -> np.ndarray:
    """(b, 2) int64: the boundary edges (used by one face), directed as their face runs them,
    in face order. Faces repeating a vertex are ignored."""
    _, P, n = _inputs(n_vertices, faces)
    t = analyse_validated(None, P, n)
    return _edge_list(P, t.twin, -1)


def non_manifold_edges(faces, n_vertices: int | None = None) -> np.ndarray:
    """(e, 2) int64: the edges shared by three or more faces, as sorted pairs ``a < b``, sorted."""
    _, P, n = _inputs(n_vertices, faces)
    t = analyse_validated(None, P, n)
    e = np.sort(_edge_list(P, t.twin, -2), axis=1)
    return np.unique(e, axis=0) if len(e) else e.reshape(0, 2)


def non_manifold_vertices(faces, n_vertices: int | None = None) -> np.ndarray:
    """(n,) bool: vertices whose incident faces do not form a single disk or half-disk (two
    sheets touching at a vertex, or an end of an edge shared by three or more faces)."""
    return check(n_vertices, faces).non_manifold


def inconsistent_faces(faces, n_vertices: int | None = None) -> np.ndarray:
    """(m,) bool: a smallest set of faces whose reversal makes every orientation patch
    consistent — per patch, the faces of the smaller of its two orientation classes (on a tie,
    the class not containing the patch's first face). On a non-orientable patch (a Möbius
    strip) no reversal helps; its faces are classed by a spanning tree of the search."""
    _, P, n = _inputs(n_vertices, faces)
    return minority_faces(analyse_validated(None, P, n))


def minority_faces(t: Topology) -> np.ndarray:
    """(m,) bool: `inconsistent_faces` of a `Topology` from `analyse` (which has the patches)."""
    n0, n1 = t.patches.agree, t.patches.disagree
    minority = (n1 <= n0).astype(np.uint8)  # the class to reverse, per patch (1 on a tie)
    ok = t.patch >= 0
    out = np.zeros(t.n_faces, dtype=bool)
    out[ok] = t.flip[ok] == minority[t.patch[ok]]
    return out


def components(faces, n_vertices: int | None = None) -> np.ndarray:
    """(m,) int64: the connected component of every face (faces connected through shared
    edges), numbered 0, 1, ... in order of first face; -1 for faces repeating a vertex. Faces
    touching only at a vertex are in different components."""
    _, P, n = _inputs(n_vertices, faces)
    topo, face_code, start, slots, twin = _run(None, P, n, wide=True)
    face_of = _face_of(P.kernel_offsets, P.size, P.n_faces, len(P.indices))
    return _union_components(P.kernel_offsets, P.indices, P.size, P.n_faces, face_code, start, slots, face_of)


def orient(vertices, faces, *, return_flipped: bool = False):
    """Re-orient the faces so that each orientation patch is consistent.

    Faces are grouped into orientation patches (connected through edges shared by exactly two
    faces; edges with three or more faces separate patches, since no orientation need agree
    across them). Within a patch the orientation propagates face to face (breadth-first). Then:

    * a **closed** patch (no boundary edge, and no non-manifold edge where it would end) is
      given the orientation with positive signed
      volume, so its normals point outward (for a nested inner shell this is outward of the
      shell itself, not of the solid);
    * an **open** patch (with boundary), for which inside and outside mean nothing, keeps the
      orientation of the majority of its faces (on a tie, that of its first face), so that the
      fewest faces are reversed; likewise a closed patch of exactly zero volume;
    * a **non-orientable** patch (a Möbius strip, a Klein bottle) cannot be made consistent:
      it gets the orientation of a spanning tree of the search, and edges off the tree stay
      inconsistent (`check` still reports them).

    A reversed face keeps its first vertex and lists the others backwards. Faces repeating a
    vertex are left as they are.

    Parameters
    ----------
    vertices : (n, 3) array-like of real numbers
    faces : (m, k) integer array-like, or a sequence of index sequences
    return_flipped : bool
        Also return the (m,) bool mask of the faces that were reversed.

    Returns
    -------
    faces : (m, k) int64 array, or `Polygons` for mixed polygons (as `curvtensor.load`
        returns them) and for `Polygons` input
    flipped : (m,) bool, only with ``return_flipped``
    """
    V = as_vertices(vertices)
    P = as_polygons(faces, len(V))
    out, flipped = orient_validated(V, P)
    if not isinstance(faces, Polygons):
        out = out.as_array() if out.size else out
    return (out, flipped) if return_flipped else out


def orient_validated(V: np.ndarray, P: Polygons, topo: Topology | None = None) -> tuple[Polygons, np.ndarray]:
    """`orient` on validated arrays: the re-oriented `Polygons` and the (m,) bool mask of the
    reversed faces. ``topo``, from `analyse_validated`, saves its recomputation."""
    t = topo if topo is not None and topo.patch is not None else analyse_validated(V, P, len(V))
    n0, n1, volume = t.patches.agree, t.patches.disagree, t.patches.volume
    closed = t.patches.closed & (volume != 0.0)
    # per patch, the class to reverse: 1 keeps the first face's orientation, 0 reverses it.
    # The volume is that of the patch oriented like its first face.
    reverse_class = np.where(closed, volume > 0, n1 <= n0).astype(np.uint8)
    ok = t.patch >= 0
    flipped = np.zeros(P.n_faces, dtype=bool)
    flipped[ok] = t.flip[ok] == reverse_class[t.patch[ok]]
    if not flipped.any():
        return P, flipped
    return _reverse(P, flipped), flipped


def _reverse(P: Polygons, flipped: np.ndarray) -> Polygons:
    """Reverse the faces where ``flipped``: keep the first vertex, list the others backwards."""
    idx = P.indices.copy()
    if P.size:
        F = idx.reshape(-1, P.size)
        F[flipped, 1:] = F[flipped, :0:-1]
        return Polygons(None, idx, P.size)
    for f in np.flatnonzero(flipped):
        s, e = P.offsets[f], P.offsets[f + 1]
        idx[s + 1 : e] = idx[s + 1 : e][::-1]
    return Polygons(P.offsets, idx, P.size)
