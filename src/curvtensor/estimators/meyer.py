"""``meyer``: discrete mean and Gaussian curvature over the mixed Voronoi area (Meyer et al. 2003).

M. Meyer, M. Desbrun, P. Schröder and A. H. Barr, "Discrete differential-geometry operators for
triangulated 2-manifolds", in Visualization and Mathematics III, Springer 2003, pp. 35-57,
doi:10.1007/978-3-662-05105-4_2.

For an interior vertex ``x_i`` of a triangle mesh:

* the mixed area ``A_mixed`` (their Figure 4 / Section 3.3): per incident triangle, the Voronoi
  area ``(|x_i - x_k|^2 cot(angle at j) + |x_i - x_j|^2 cot(angle at k)) / 8`` of its corner if the
  triangle is non-obtuse (their equation (7)), half the triangle's area if the angle at ``x_i`` is
  obtuse, a quarter otherwise;
* the mean curvature normal (their equation (8))
  ``K(x_i) = 1 / (2 A_mixed) sum_j (cot alpha_ij + cot beta_ij) (x_i - x_j) = 2 H n``;
  with this library's sign ``H = K(x_i) . N_i / 2`` (positive on a sphere with outward normals);
* the Gaussian curvature by the angle deficit (their equation (9))
  ``K_G = (2 pi - sum_j theta_j) / A_mixed``;
* principal curvatures (their Section 5): ``k1,2 = H +- sqrt(max(H^2 - K_G, 0))``; ``H^2 < K_G``
  (which a smooth surface never has) is clamped to an umbilic and reported by `operators`.

These are pointwise values (integrated quantities divided by ``A_mixed``). The method gives no
principal directions: ``d1, d2`` are NaN, and so is `curvtensor.Curvature.tensor`. Boundary vertices (on an edge of
a single triangle) are NaN: the cotangent formula and the ``2 pi`` deficit hold for interior
vertices only. Polygons are split into the fan of triangles from their first vertex.

`corner_areas` (the mixed area of each triangle corner) is also Rusinkiewicz's vertex weight.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..mesh.adjacency import boundary_vertices
from ..mesh.measure import fan_triangles
from ..mesh.polygons import Polygons, repeats_a_vertex
from ..mesh.topology import Corners, parallel_chunks
from ..result import Reason

__all__ = ["estimate", "estimate_indexed", "operators", "corner_areas", "SLIVER"]


@njit(cache=True, inline="always")
def _corner(vertices, p, q, r):
    """At corner p of triangle (p, q, r): cotangent of the angle, the angle, and the edge
    vectors' squared lengths."""
    ux, uy, uz = vertices[q, 0] - vertices[p, 0], vertices[q, 1] - vertices[p, 1], vertices[q, 2] - vertices[p, 2]
    vx, vy, vz = vertices[r, 0] - vertices[p, 0], vertices[r, 1] - vertices[p, 1], vertices[r, 2] - vertices[p, 2]
    dot = ux * vx + uy * vy + uz * vz
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    cross = np.sqrt(cx * cx + cy * cy + cz * cz)
    # cross == 0 only at a corner of a sliver, which the callers skip
    return (dot / cross if cross > 0.0 else 0.0), np.arctan2(cross, dot), dot


#: A triangle is a sliver for the cotangent formula when twice its area is below ``SLIVER`` times
#: its longest side squared (its smallest height below ``SLIVER`` of that side): its largest
#: cotangent, about ``1 / SLIVER``, then carries a round-off of about ``1e-16 / SLIVER^2``.
SLIVER = 1e-6


@njit(cache=True, inline="always")
def _face_corner_areas(vertices, a, b, c):
    """``(sliver, area_a, area_b, area_c)``: the mixed Voronoi areas of the corners of triangle
    ``(a, b, c)``, zeros for a zero-area triangle or a sliver (see `SLIVER`)."""
    ux, uy, uz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
    vx, vy, vz = vertices[c, 0] - vertices[a, 0], vertices[c, 1] - vertices[a, 1], vertices[c, 2] - vertices[a, 2]
    wx, wy, wz = vertices[c, 0] - vertices[b, 0], vertices[c, 1] - vertices[b, 1], vertices[c, 2] - vertices[b, 2]
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    area = 0.5 * np.sqrt(cx * cx + cy * cy + cz * cz)
    lab = ux * ux + uy * uy + uz * uz  # |b - a|^2
    lac = vx * vx + vy * vy + vz * vz  # |c - a|^2
    lbc = wx * wx + wy * wy + wz * wz  # |c - b|^2
    if not (2.0 * area > SLIVER * max(lab, lac, lbc)):
        return True, 0.0, 0.0, 0.0
    cot_a, _, dot_a = _corner(vertices, a, b, c)
    cot_b, _, dot_b = _corner(vertices, b, c, a)
    cot_c, _, dot_c = _corner(vertices, c, a, b)
    if dot_a < 0.0:
        return False, 0.5 * area, 0.25 * area, 0.25 * area
    if dot_b < 0.0:
        return False, 0.25 * area, 0.5 * area, 0.25 * area
    if dot_c < 0.0:
        return False, 0.25 * area, 0.25 * area, 0.5 * area
    return False, (lab * cot_c + lac * cot_b) / 8.0, (lbc * cot_a + lab * cot_c) / 8.0, (lac * cot_b + lbc * cot_a) / 8.0


@njit(cache=True)
def _corner_areas(vertices, triangles, out, degenerate):
    """Mixed Voronoi area of every corner (Meyer et al. Figure 4); zero for zero-area faces and
    slivers (see `SLIVER`), whose corners are marked in ``degenerate`` (when it is not empty)."""
    mark = degenerate.shape[0] > 0
    for f in range(triangles.shape[0]):
        a, b, c = triangles[f, 0], triangles[f, 1], triangles[f, 2]
        sliver, out[f, 0], out[f, 1], out[f, 2] = _face_corner_areas(vertices, a, b, c)
        if sliver and mark:
            degenerate[a] = degenerate[b] = degenerate[c] = True


@njit(cache=True)
def _operators(vertices, triangles, corner, hvec, area, angles):
    """Accumulate sum_j (cot alpha + cot beta)(x_i - x_j), A_mixed and the angle sums."""
    for f in range(triangles.shape[0]):
        if corner[f, 0] + corner[f, 1] + corner[f, 2] == 0.0:
            continue
        for r in range(3):
            p = triangles[f, r]
            q = triangles[f, (r + 1) % 3]
            s = triangles[f, (r + 2) % 3]
            cot, angle, _ = _corner(vertices, p, q, s)
            # the angle at p is opposite the edge (q, s)
            for c in range(3):
                e = vertices[q, c] - vertices[s, c]
                hvec[q, c] += cot * e
                hvec[s, c] -= cot * e
            angles[p] += angle
            area[p] += corner[f, r]


# Triangles with the topology check's vertex-to-corner index: a pass over the faces (each writes
# its own rows), then a gather per vertex through its corners, both on every core and race-free,
# adding the same terms in the same order as `_operators`' loop over the faces (the same bits).


#: Faces or vertices handed to a thread at a time by the gathered kernels.
_ROWS_PER_CHUNK = 1 << 12


@njit(cache=True, parallel=True)
def _corner_values(vertices, indices, corner, cot, angle, sliver):
    """Per triangle ``f`` (``indices[3 f:3 f + 3]``): its corners' mixed areas, cotangents and
    angles, and whether it is a sliver."""
    for f in prange(indices.shape[0] // 3):
        a, b, c = indices[3 * f], indices[3 * f + 1], indices[3 * f + 2]
        sliver[f], corner[f, 0], corner[f, 1], corner[f, 2] = _face_corner_areas(vertices, a, b, c)
        cot[f, 0], angle[f, 0], _ = _corner(vertices, a, b, c)
        cot[f, 1], angle[f, 1], _ = _corner(vertices, b, c, a)
        cot[f, 2], angle[f, 2], _ = _corner(vertices, c, a, b)


@njit(cache=True, parallel=True)
def _gathered_operators(vertices, indices, start, corner_id, corner, cot, angle, sliver, hvec, area, angles, degenerate):
    """`_operators` and the sliver marks of `_corner_areas`, vertex by vertex through the corner
    index ``start``, ``corner_id`` (`curvtensor.mesh.topology.Corners`, in face order)."""
    for p in prange(start.shape[0] - 1):
        hx = hy = hz = 0.0
        total = turned = 0.0
        bad = False
        for j in range(start[p], start[p + 1]):
            k = corner_id[j]
            f = k // 3
            r = k - 3 * f
            if sliver[f]:
                bad = True
            if corner[f, 0] + corner[f, 1] + corner[f, 2] == 0.0:
                continue
            rq, rs = (r + 1) % 3, (r + 2) % 3
            q, s = indices[3 * f + rq], indices[3 * f + rs]
            # the face loop's two terms at p, in its corner order: -cot_q (x_s - x_p) from the
            # corner at q (opposite the edge (s, p)), +cot_s (x_p - x_q) from the one at s
            cq, cs = cot[f, rq], cot[f, rs]
            if rq < rs:
                hx -= cq * (vertices[s, 0] - vertices[p, 0])
                hy -= cq * (vertices[s, 1] - vertices[p, 1])
                hz -= cq * (vertices[s, 2] - vertices[p, 2])
                hx += cs * (vertices[p, 0] - vertices[q, 0])
                hy += cs * (vertices[p, 1] - vertices[q, 1])
                hz += cs * (vertices[p, 2] - vertices[q, 2])
            else:
                hx += cs * (vertices[p, 0] - vertices[q, 0])
                hy += cs * (vertices[p, 1] - vertices[q, 1])
                hz += cs * (vertices[p, 2] - vertices[q, 2])
                hx -= cq * (vertices[s, 0] - vertices[p, 0])
                hy -= cq * (vertices[s, 1] - vertices[p, 1])
                hz -= cq * (vertices[s, 2] - vertices[p, 2])
            turned += angle[f, r]
            total += corner[f, r]
        hvec[p, 0], hvec[p, 1], hvec[p, 2] = hx, hy, hz
        area[p], angles[p], degenerate[p] = total, turned, bad


def corner_areas(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(m, 3) float64: the mixed Voronoi area of each corner of each triangle (Meyer et al. 2003,
    Figure 4). A vertex's rows sum to its ``A_mixed``; each triangle's row sums to its area."""
    out = np.empty((len(triangles), 3))
    _corner_areas(vertices, np.ascontiguousarray(triangles, dtype=np.int64), out, np.zeros(0, dtype=np.bool_))
    return out


def operators(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray, *, corners: Corners | None = None,
              boundary: np.ndarray | None = None) -> dict:  # fmt: skip
    """Meyer et al.'s pointwise mean and Gaussian curvature and what they are computed from.

    With triangles, ``corners`` (the `curvtensor.mesh.topology.Corners` index of ``polygons``)
    and ``boundary`` ((n,) bool, `curvtensor.mesh.topology.Topology.on_boundary_edge`), as
    `curvtensor.curvature` has them from its topology check, the sums are gathered vertex by
    vertex on every core; the same values to the last bit as without.

    Returns
    -------
    dict of (n,) arrays
        ``mean`` H (library sign, 1/length), ``gaussian`` K_G (1/length^2), ``area`` A_mixed,
        ``boundary`` (bool; H and K_G NaN there), ``clamped`` (bool: ``H^2 < K_G``, so
        ``k1 = k2 = H`` was forced), ``degenerate`` (bool: a corner of a zero-area triangle or a
        sliver, see `SLIVER`, whose angles are round-off; H and K_G NaN there). NaN also where
        ``A_mixed`` is zero or the normal undefined.
    """
    n = len(vertices)
    hvec = np.zeros((n, 3))
    area = np.zeros(n)
    angles = np.zeros(n)
    degenerate = np.zeros(n, dtype=np.bool_)
    if corners is not None and boundary is not None and polygons.size == 3:
        m = polygons.n_faces
        corner, cot, angle = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        sliver = np.zeros(m, dtype=np.bool_)
        with parallel_chunks(_ROWS_PER_CHUNK, n):  # chunks of faces, then of vertices, to whichever thread is free
            _corner_values(vertices, polygons.indices, corner, cot, angle, sliver)
            _gathered_operators(vertices, polygons.indices, corners.start, corners.corner, corner, cot, angle, sliver,
                                hvec, area, angles, degenerate)  # fmt: skip
    else:
        keep = ~repeats_a_vertex(polygons)
        triangles = fan_triangles(polygons.select(keep) if not keep.all() else polygons)
        triangles = np.ascontiguousarray(triangles, dtype=np.int64)
        corner = np.empty((len(triangles), 3))
        _corner_areas(vertices, triangles, corner, degenerate)
        _operators(vertices, triangles, corner, hvec, area, angles)
        boundary = boundary_vertices(n, polygons)
    has_normal = np.any(normals != 0.0, axis=1)
    good = (area > 0.0) & ~boundary & has_normal & ~degenerate
    with np.errstate(divide="ignore", invalid="ignore"):
        H = np.where(good, np.einsum("ij,ij->i", hvec, normals) / (4.0 * area), np.nan)
        K = np.where(good, (2.0 * np.pi - angles) / area, np.nan)
    clamped = good & (H * H < K)
    return {
        "mean": H, "gaussian": K, "area": area, "boundary": boundary, "clamped": clamped, "degenerate": degenerate & ~boundary,
    }  # fmt: skip


def estimate(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray) -> dict:
    """Meyer et al.'s ``k1, k2`` from the mixed-area mean and Gaussian curvature.

    Returns
    -------
    dict
        ``k1 >= k2`` (n,) float64 (unit sphere, outward normals: 1), NaN at boundary vertices and
        where there is no normal or no area; ``d1, d2`` (n, 3) all NaN (the method gives no
        directions, so no matrix ``M``). ``reason`` (n,) uint8: ``Reason.BOUNDARY`` at boundary
        vertices, ``Reason.DEGENERATE`` at the corners of zero-area triangles and slivers (see
        `SLIVER`). Where ``H^2 < K_G`` the root is clamped to zero (``k1 = k2 = H``) and
        ``flags["clamped"]`` (n,) bool is True.
    """
    return estimate_indexed(vertices, polygons, normals, None, None)


def estimate_indexed(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray, corners: Corners | None,
                     boundary: np.ndarray | None) -> dict:  # fmt: skip
    """`estimate` with the topology check's corner index and boundary vertices at hand (see
    `operators`; None for either: computed here), as `curvtensor.curvature` calls it on
    triangles."""
    ops = operators(vertices, polygons, normals, corners=corners, boundary=boundary)
    H, K = ops["mean"], ops["gaussian"]
    root = np.sqrt(np.maximum(H * H - K, 0.0))
    nan3 = np.full((len(vertices), 3), np.nan)
    reason = np.where(ops["boundary"], np.uint8(Reason.BOUNDARY), np.uint8(0))
    reason[ops["degenerate"]] = Reason.DEGENERATE
    return {
        "k1": H + root, "k2": H - root, "d1": nan3, "d2": nan3.copy(),
        "reason": reason, "flags": {"clamped": ops["clamped"]},
    }  # fmt: skip
