"""Taubin's estimator of the tensor of curvature (Section 4 of Taubin 1995), the paper's method.

G. Taubin, "Estimating the tensor of curvature of a surface from a polyhedral approximation",
Proc. ICCV 1995, pp. 902-907, doi:10.1109/ICCV.1995.466840. Read it beside this file.

For each vertex ``v_i`` with unit normal ``N_i`` (see `curvtensor.mesh.normals`):

* every neighbour ``v_j`` in ``V^i`` (the vertices sharing a face with ``v_i``; in a polygon all
  its vertices are neighbours of each other) gives a directional curvature, equation (7),
  with the library's sign (the paper's kappa negated, see ``docs/conventions.md``)::

      kappa_ij = -2 N_i^t (v_j - v_i) / ||v_j - v_i||^2

  and the unit tangent ``T_ij = (I - N_i N_i^t)(v_j - v_i) / ||(I - N_i N_i^t)(v_j - v_i)||``;
* the weight ``w_ij`` is proportional to the summed area of the faces containing both vertices,
  normalized so that ``sum_j w_ij = 1``;
* ``M~_i = sum_j w_ij kappa_ij T_ij T_ij^t`` (the matrix of equation (2), estimated);
* the Householder reflection ``Q_i = I - 2 W_i W_i^t``, ``W_i = (E1 +- N_i) / ||E1 +- N_i||``
  (minus where ``||E1 - N_i|| > ||E1 + N_i||``) restricts ``M~_i`` to the tangent plane: the
  2x2 minor of ``Q_i^t M~_i Q_i`` in the basis ``(T~1, T~2)`` (the second and third columns of
  ``Q_i``), which a Givens rotation diagonalizes in closed form;
* the eigenvalues ``m11, m22`` of that minor give the principal curvatures by equation (5):
  ``k1 = 3 m11 - m22``, ``k2 = 3 m22 - m11``.

Implementation: because ``M~_i`` is linear in ``w_ij``, the sum over neighbours is accumulated
face by face — each face ``f`` containing ``v_i`` and ``v_j`` adds ``|f| kappa_ij T_ij T_ij^t`` —
which is exactly the sum over ``V^i`` with ``w_ij`` the summed area of the shared faces, without
building a neighbour list. Cost and memory are linear in the number of face corners. The
face pass has a triangle kernel (each edge computed once for both its ends) and a general
polygon kernel, which agree to the last bit; a second pass over the vertices normalizes the
weights and diagonalizes. ``M~_i`` is kept in registers and not stored: its normal is a null
vector and its tangent eigenpairs are ``(m1, d1), (m2, d2)``, so ``M~_i = m1 d1 d1^t + m2 d2 d2^t``
is equations (3)-(4) of ``k1, k2, d1, d2``, which `curvtensor.Curvature.tensor` computes when
asked (72 bytes per vertex fewer to write).

Neighbours that coincide with ``v_i`` (a zero-length edge) or lie on its normal line (no tangent
direction) are skipped, their weight left out of the normalization.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..mesh.normals import area_normal, normalized
from ..mesh.polygons import Polygons
from ..mesh.topology import Corners, parallel_chunks
from .kernels import TINY, face_range, householder_basis, project, undefined, vector_area

__all__ = ["estimate", "estimate_indexed", "tensor", "principal", "TINY"]


# Per-vertex accumulator: the upper triangle of sum_j |f| kappa_ij T_ij T_ij^t (m00 m01 m02 m11
# m12 m22), then the summed weight; 8 float64 = one 64-byte cache line per vertex, so that the
# scatter of the face pass touches one line per corner.
_M00, _M01, _M02, _M11, _M12, _M22, _W = range(7)
_ACC = 8


@njit(cache=True, inline="always")
def _term(m, dx, dy, dz, nx, ny, nz, area):
    """``m`` (the 6 upper-triangle sums and the weight of one corner) plus the neighbour along
    edge ``d``: ``|f| kappa_ij T_ij T_ij^t`` and ``|f|``; unchanged for a pair to skip."""
    kappa, tx, ty, tz, tt = project(dx, dy, dz, nx, ny, nz)
    if tt == 0.0:
        return m
    s = area * kappa / tt  # |f| kappa_ij / |t|^2, with T_ij = t / |t|
    m00, m01, m02, m11, m12, m22, w = m
    return (
        m00 + s * tx * tx, m01 + s * tx * ty, m02 + s * tx * tz,
        m11 + s * ty * ty, m12 + s * ty * tz, m22 + s * tz * tz, w + area,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _add(acc, i, m):
    """Add one corner's sums ``m`` to vertex ``i``'s accumulator (one cache line)."""
    acc[i, _M00] += m[0]
    acc[i, _M01] += m[1]
    acc[i, _M02] += m[2]
    acc[i, _M11] += m[3]
    acc[i, _M12] += m[4]
    acc[i, _M22] += m[5]
    acc[i, _W] += m[6]


@njit(cache=True)
def _accumulate(vertices, normals, offsets, indices, k, n_faces, acc):
    """For every corner ``v_i`` of every face ``f``, add ``|f| kappa_ij T_ij T_ij^t`` over the
    face's other vertices ``v_j`` (summed in registers first) and ``|f|`` per usable pair into
    ``acc[i]``."""
    for f in range(n_faces):
        start, end = face_range(offsets, k, f)
        ax, ay, az = vector_area(vertices, indices, start, end)
        area = np.sqrt(ax * ax + ay * ay + az * az)
        if area == 0.0:  # zero-area faces (and faces repeating a vertex) carry no weight
            continue
        for a in range(start, end):
            i = indices[a]
            nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
            if nx == 0.0 and ny == 0.0 and nz == 0.0:
                continue
            m = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for b in range(start, end):
                if b != a:
                    j = indices[b]
                    dx, dy, dz = vertices[j, 0] - vertices[i, 0], vertices[j, 1] - vertices[i, 1], vertices[j, 2] - vertices[i, 2]
                    m = _term(m, dx, dy, dz, nx, ny, nz, area)
            _add(acc, i, m)


@njit(cache=True, inline="always")
def _add_corner(acc, i, normals, area, ux, uy, uz, vx, vy, vz):
    """Triangles: corner ``v_i`` with edges ``u = v_j - v_i`` and ``v = v_k - v_i``: the terms of
    `_accumulate`, in the same order and with the same operations (both kernels agree to the
    last bit)."""
    nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
    if nx == 0.0 and ny == 0.0 and nz == 0.0:
        return
    m = _term((0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), ux, uy, uz, nx, ny, nz, area)
    _add(acc, i, _term(m, vx, vy, vz, nx, ny, nz, area))


@njit(cache=True)
def _accumulate_triangles(vertices, normals, faces, acc):
    """`_accumulate` for an (m, 3) array of triangles, the common case: each edge vector is
    computed once and serves both of its ends. (Faces repeating a vertex
    have zero area and are skipped like zero-area faces.)"""
    for f in range(faces.shape[0]):
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        abx, aby, abz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
        acx, acy, acz = vertices[c, 0] - vertices[a, 0], vertices[c, 1] - vertices[a, 1], vertices[c, 2] - vertices[a, 2]
        bcx, bcy, bcz = vertices[c, 0] - vertices[b, 0], vertices[c, 1] - vertices[b, 1], vertices[c, 2] - vertices[b, 2]
        # the vector area as `vector_area` computes it
        cx, cy, cz = 0.5 * (aby * acz - abz * acy), 0.5 * (abz * acx - abx * acz), 0.5 * (abx * acy - aby * acx)
        area = np.sqrt(cx * cx + cy * cy + cz * cz)
        if area == 0.0:  # zero-area faces (and faces repeating a vertex) carry no weight
            continue
        _add_corner(acc, a, normals, area, abx, aby, abz, acx, acy, acz)
        _add_corner(acc, b, normals, area, -abx, -aby, -abz, bcx, bcy, bcz)
        _add_corner(acc, c, normals, area, -acx, -acy, -acz, -bcx, -bcy, -bcz)


@njit(cache=True, inline="always")
def _eigen(m00, m01, m02, m11, m12, m22, nx, ny, nz):
    """Householder restriction of the symmetric ``M~`` to the tangent plane of ``N``, Givens
    diagonalization of the 2x2 minor, equation (5). Returns ``k1, k2`` and ``d1, d2``."""
    t1x, t1y, t1z, t2x, t2y, t2z = householder_basis(nx, ny, nz)
    # The 2x2 minor of Q^t M~ Q in the basis (T~1, T~2).
    mt1x = m00 * t1x + m01 * t1y + m02 * t1z
    mt1y = m01 * t1x + m11 * t1y + m12 * t1z
    mt1z = m02 * t1x + m12 * t1y + m22 * t1z
    mt2x = m00 * t2x + m01 * t2y + m02 * t2z
    mt2y = m01 * t2x + m11 * t2y + m12 * t2z
    mt2z = m02 * t2x + m12 * t2y + m22 * t2z
    a = t1x * mt1x + t1y * mt1y + t1z * mt1z
    b = t1x * mt2x + t1y * mt2y + t1z * mt2z
    c = t2x * mt2x + t2y * mt2y + t2z * mt2z
    # Givens rotation (Golub & Van Loan, sym.schur2): with tan(theta) = t, the vectors
    # T1 = cos T~1 - sin T~2 and T2 = sin T~1 + cos T~2 diagonalize the minor.
    if b != 0.0:
        tau = (c - a) / (2.0 * b)
        if tau >= 0.0:
            t = 1.0 / (tau + np.sqrt(1.0 + tau * tau))
        else:
            t = -1.0 / (-tau + np.sqrt(1.0 + tau * tau))
        cs = 1.0 / np.sqrt(1.0 + t * t)
        sn = t * cs
        m1 = a - t * b
        m2 = c + t * b
    else:
        cs, sn = 1.0, 0.0
        m1, m2 = a, c
    e1x, e1y, e1z = cs * t1x - sn * t2x, cs * t1y - sn * t2y, cs * t1z - sn * t2z
    e2x, e2y, e2z = sn * t1x + cs * t2x, sn * t1y + cs * t2y, sn * t1z + cs * t2z
    if m1 < m2:  # order k1 >= k2 (k1 - k2 = 4 (m1 - m2))
        m1, m2 = m2, m1
        e1x, e1y, e1z, e2x, e2y, e2z = e2x, e2y, e2z, e1x, e1y, e1z
    # Right-handed frame: d1 x d2 = N.
    if (e1y * e2z - e1z * e2y) * nx + (e1z * e2x - e1x * e2z) * ny + (e1x * e2y - e1y * e2x) * nz < 0.0:
        e2x, e2y, e2z = -e2x, -e2y, -e2z
    # equation (5)
    return 3.0 * m1 - m2, 3.0 * m2 - m1, e1x, e1y, e1z, e2x, e2y, e2z


@njit(cache=True, inline="always")
def _store(i, m00, m01, m02, m11, m12, m22, nx, ny, nz, k1, k2, d1, d2):
    """Vertex ``i``'s principal curvatures and directions where its tensor and normal are
    defined, NaN otherwise."""
    if not np.isfinite(m00) or (nx == 0.0 and ny == 0.0 and nz == 0.0):
        undefined(i, k1, k2, d1, d2)
        return
    k1[i], k2[i], d1[i, 0], d1[i, 1], d1[i, 2], d2[i, 0], d2[i, 1], d2[i, 2] = _eigen(
        m00, m01, m02, m11, m12, m22, nx, ny, nz
    )


@njit(cache=True)
def _finish(acc, normals, k1, k2, d1, d2):
    """Per vertex: normalize the weights to sum 1 (NaN where there is none), then the principal
    curvatures and directions of ``M~`` (kept in registers, not stored)."""
    for i in range(acc.shape[0]):
        w = acc[i, _W]
        s = 1.0 / w if w > 0.0 else np.nan
        m00, m01, m02 = acc[i, _M00] * s, acc[i, _M01] * s, acc[i, _M02] * s
        m11, m12, m22 = acc[i, _M11] * s, acc[i, _M12] * s, acc[i, _M22] * s
        _store(i, m00, m01, m02, m11, m12, m22, normals[i, 0], normals[i, 1], normals[i, 2], k1, k2, d1, d2)


@njit(cache=True)
def _principal(tensor, normals, k1, k2, d1, d2):
    """Principal curvatures and directions of given matrices (their upper triangles)."""
    for i in range(tensor.shape[0]):
        m = tensor[i]
        _store(
            i, m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2], normals[i, 0], normals[i, 1], normals[i, 2],
            k1, k2, d1, d2,
        )  # fmt: skip


#: Vertices per chunk of `_gathered_triangles` (each chunk has its own scratch).
_CHUNK = 1 << 12


@njit(cache=True, parallel=True)
def _gathered_triangles(vertices, faces, start, corner, area_normals, normals, k1, k2, d1, d2):
    """`_gathered` for triangles, chunks of vertices on every core: per corner of vertex ``i``,
    the face's edges and vector area as `_accumulate_triangles` computes them (from the face's
    first vertex), kept in a scratch row so that the normal (their sum, which is
    `area_normal`'s) and the tensor read them without recomputing. Same values to the last bit."""
    n = start.shape[0] - 1
    dmax = 0
    for v in range(n):
        dmax = max(dmax, start[v + 1] - start[v])
    n_chunks = (n + _CHUNK - 1) // _CHUNK
    for chunk in prange(n_chunks):
        # per corner: u = v_j - v_i, w = v_k - v_i (the face's other vertices, in face order), |f|
        edge = np.empty((max(dmax, 1), 7))
        for i in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
            lo, hi = start[i], start[i + 1]
            sx = sy = sz = 0.0
            for q in range(hi - lo):
                c = corner[lo + q]
                f = c // 3
                pos = c - 3 * f
                a, b, cc = faces[f, 0], faces[f, 1], faces[f, 2]
                abx, aby, abz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
                acx, acy, acz = vertices[cc, 0] - vertices[a, 0], vertices[cc, 1] - vertices[a, 1], vertices[cc, 2] - vertices[a, 2]
                cx, cy, cz = 0.5 * (aby * acz - abz * acy), 0.5 * (abz * acx - abx * acz), 0.5 * (abx * acy - aby * acx)
                sx += cx
                sy += cy
                sz += cz
                edge[q, 6] = np.sqrt(cx * cx + cy * cy + cz * cz)
                if pos == 0:
                    edge[q, 0], edge[q, 1], edge[q, 2], edge[q, 3], edge[q, 4], edge[q, 5] = abx, aby, abz, acx, acy, acz
                else:
                    bcx, bcy, bcz = vertices[cc, 0] - vertices[b, 0], vertices[cc, 1] - vertices[b, 1], vertices[cc, 2] - vertices[b, 2]
                    if pos == 1:
                        edge[q, 0], edge[q, 1], edge[q, 2], edge[q, 3], edge[q, 4], edge[q, 5] = -abx, -aby, -abz, bcx, bcy, bcz
                    else:
                        edge[q, 0], edge[q, 1], edge[q, 2], edge[q, 3], edge[q, 4], edge[q, 5] = -acx, -acy, -acz, -bcx, -bcy, -bcz
            if area_normals:
                nx, ny, nz = normalized(sx, sy, sz)
                normals[i, 0], normals[i, 1], normals[i, 2] = nx, ny, nz
            else:
                nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
            acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            if not (nx == 0.0 and ny == 0.0 and nz == 0.0):
                for q in range(hi - lo):
                    area = edge[q, 6]
                    if area == 0.0:  # zero-area faces carry no weight
                        continue
                    m = _term((0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), edge[q, 0], edge[q, 1], edge[q, 2], nx, ny, nz, area)
                    m = _term(m, edge[q, 3], edge[q, 4], edge[q, 5], nx, ny, nz, area)
                    acc = (
                        acc[0] + m[0], acc[1] + m[1], acc[2] + m[2], acc[3] + m[3], acc[4] + m[4], acc[5] + m[5],
                        acc[6] + m[6],
                    )  # fmt: skip
            _finish_vertex(i, acc, nx, ny, nz, k1, k2, d1, d2)


@njit(cache=True, inline="always")
def _finish_vertex(i, acc, nx, ny, nz, k1, k2, d1, d2):
    """`_finish` for one vertex whose sums ``acc`` (the 6 upper-triangle sums, the weight) are
    in registers: ``M~`` stays there too."""
    w = acc[6]
    s = 1.0 / w if w > 0.0 else np.nan
    m00, m01, m02 = acc[0] * s, acc[1] * s, acc[2] * s
    m11, m12, m22 = acc[3] * s, acc[4] * s, acc[5] * s
    _store(i, m00, m01, m02, m11, m12, m22, nx, ny, nz, k1, k2, d1, d2)


@njit(cache=True, parallel=True)
def _gathered(vertices, indices, k, start, corner, area_normals, normals, k1, k2, d1, d2):
    """Both passes at once, vertex by vertex on every core, for faces of ``k`` vertices: gather
    vertex ``i``'s corners through the `Corners` index (``start``, ``corner``), sum
    ``|f| kappa_ij T_ij T_ij^t`` over each face's other vertices in face order — the additions of
    `_accumulate`, in its order, so the same values to the last bit — then normalize and
    diagonalize as `_finish`. With ``area_normals`` the paper's normal is gathered first
    (`curvtensor.mesh.normals.area_normal`) and written to ``normals``; otherwise ``normals`` is
    read. Each iteration writes row ``i`` only: race-free, and the same whatever the number of
    threads."""
    for i in prange(start.shape[0] - 1):
        lo, hi = start[i], start[i + 1]
        if area_normals:
            nx, ny, nz = area_normal(vertices, indices, k, corner, lo, hi)
            normals[i, 0], normals[i, 1], normals[i, 2] = nx, ny, nz
        else:
            nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        if not (nx == 0.0 and ny == 0.0 and nz == 0.0):
            for p in range(lo, hi):
                a = corner[p]
                first = a - a % 3 if k == 3 else a - a % k
                ax, ay, az = vector_area(vertices, indices, first, first + k)
                area = np.sqrt(ax * ax + ay * ay + az * az)
                if area == 0.0:  # zero-area faces carry no weight
                    continue
                m = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
                for b in range(first, first + k):
                    if b != a:
                        j = indices[b]
                        dx, dy, dz = vertices[j, 0] - vertices[i, 0], vertices[j, 1] - vertices[i, 1], vertices[j, 2] - vertices[i, 2]
                        m = _term(m, dx, dy, dz, nx, ny, nz, area)
                acc = (
                    acc[0] + m[0], acc[1] + m[1], acc[2] + m[2], acc[3] + m[3], acc[4] + m[4], acc[5] + m[5],
                    acc[6] + m[6],
                )  # fmt: skip
        _finish_vertex(i, acc, nx, ny, nz, k1, k2, d1, d2)


def estimate_indexed(vertices: np.ndarray, polygons: Polygons, corners: Corners, normals: np.ndarray | None = None):
    """`estimate` for faces of one size, gathered through the vertex-to-corner index of
    `curvtensor.mesh.topology.check_indexed`: one pass over the vertices on every core, no
    per-vertex accumulator, the same values as `estimate` to the last bit.

    Parameters
    ----------
    vertices : (n, 3) float64
    polygons : Polygons
        Validated faces with ``polygons.size > 0``.
    corners : Corners
        Their vertex-to-corner index.
    normals : (n, 3) float64 or None
        Unit normals (zero rows where undefined); None: the paper's area-weighted normals
        (`curvtensor.mesh.normals.vertex_normals`), computed in the same pass.

    Returns
    -------
    normals : (n, 3) float64
        ``normals`` itself, or the area-weighted normals computed.
    fields : dict
        As `estimate`'s.
    """
    n = len(vertices)
    area_normals = normals is None
    N = np.empty((n, 3)) if area_normals else normals
    k1, k2 = np.empty(n), np.empty(n)
    d1, d2 = np.empty((n, 3)), np.empty((n, 3))
    if polygons.size == 3:
        with parallel_chunks(1, n):  # chunks of vertices, one at a time
            _gathered_triangles(
                vertices, polygons.as_array(), corners.start, corners.corner, area_normals, N, k1, k2, d1, d2
            )
    else:
        with parallel_chunks(_CHUNK, n):
            _gathered(
                vertices, polygons.indices, polygons.size, corners.start, corners.corner, area_normals, N, k1, k2, d1,
                d2,
            )  # fmt: skip
    return N, {"k1": k1, "k2": k2, "d1": d1, "d2": d2}


def _accumulated(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray) -> np.ndarray:
    acc = np.zeros((len(vertices), _ACC))
    P = polygons
    if P.size == 3:
        _accumulate_triangles(vertices, normals, P.as_array(), acc)
    else:
        _accumulate(vertices, normals, P.kernel_offsets, P.indices, P.size, P.n_faces, acc)
    return acc


def tensor(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray) -> np.ndarray:
    """The matrices ``M~_i = sum_j w_ij kappa_ij T_ij T_ij^t`` of Section 4.

    Parameters
    ----------
    vertices : (n, 3) float64
        Validated vertex coordinates.
    polygons : Polygons
        Validated faces.
    normals : (n, 3) float64
        Unit vertex normals; a zero row marks a vertex without a normal.

    Returns
    -------
    (n, 3, 3) float64
        Symmetric; the normal is a null vector; its tangent eigenvalues ``m1, m2`` relate to the
        principal curvatures by ``k1 = 3 m1 - m2``, ``k2 = 3 m2 - m1`` (library sign: a unit sphere
        with outward normals has ``M~ = (I - N N^t) / 2``). NaN where no neighbour has weight.
    """
    acc = _accumulated(vertices, polygons, normals)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = acc[:, _W, None]
        m = np.where(w > 0.0, acc[:, :6] / w, np.nan)
    upper = m[:, [[_M00, _M01, _M02], [_M01, _M11, _M12], [_M02, _M12, _M22]]]
    return np.ascontiguousarray(upper)


def principal(tensor: np.ndarray, normals: np.ndarray):
    """Principal curvatures and directions from ``M~`` (Householder, Givens, equation (5)).

    Parameters
    ----------
    tensor : (n, 3, 3) float64
        Symmetric matrices with the normals as null vectors (NaN rows where undefined).
    normals : (n, 3) float64
        Unit normals (zero rows where undefined).

    Returns
    -------
    k1, k2 : (n,) float64
        Principal curvatures, ``k1 >= k2``; NaN where the tensor or the normal is undefined.
    d1, d2 : (n, 3) float64
        Unit principal directions, orthogonal to each other and to the normal, with
        ``d1 x d2 = N``; NaN where undefined. At an umbilic (``k1 == k2``) any tangent pair is
        an answer: the basis ``(T~1, T~2)`` of the Householder reflection is returned.
    """
    n = len(tensor)
    k1, k2 = np.empty(n), np.empty(n)
    d1, d2 = np.empty((n, 3)), np.empty((n, 3))
    _principal(tensor, normals, k1, k2, d1, d2)
    return k1, k2, d1, d2


def estimate(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray) -> dict:
    """The paper's method on validated arrays: `tensor`, then `principal`, in two passes (one
    over the faces, one over the vertices).

    Returns
    -------
    dict
        ``k1``, ``k2`` (n,), ``d1``, ``d2`` (n, 3), float64, NaN where the vertex has no normal or
        no usable neighbour. ``M~`` itself is not returned (`tensor` computes it): it is
        ``m1 d1 d1^t + m2 d2 d2^t`` with ``m1 = (3 k1 + k2) / 8``, ``m2 = (k1 + 3 k2) / 8``, which
        `curvtensor.Curvature.tensor` rebuilds to round-off on first access.
    """
    acc = _accumulated(vertices, polygons, normals)
    n = len(vertices)
    k1, k2 = np.empty(n), np.empty(n)
    d1, d2 = np.empty((n, 3)), np.empty((n, 3))
    _finish(acc, normals, k1, k2, d1, d2)
    return {"k1": k1, "k2": k2, "d1": d1, "d2": d2}
