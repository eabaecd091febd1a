"""Compiled primitives shared by the estimators, each inlined into the kernels that call it.

* `project` and `pair`: the per-pair step of Section 4 of Taubin (1995), equation (7) with the
  library's sign, ``kappa_ij = -2 N_i^t (v_j - v_i) / ||v_j - v_i||^2``, and the tangent
  projection ``(I - N_i N_i^t)(v_j - v_i)`` whose direction is ``T_ij``.
* `householder_basis`: the tangent basis ``(T~1, T~2)`` of the paper's Householder reflection
  ``Q = I - 2 W W^t``; `tangent_bases` applies it to every normal.
* A symmetric 2x2 form ``[[a, b], [b, c]]`` in that basis is the curvature form
  ``kappa(T) = T^t K T`` restricted to the tangent plane (library sign: positive where the
  surface bends away from the normal). `principal_from_form` diagonalizes it in closed form:
  ``k1 >= k2`` and unit ``d1``, with ``d2 = N x d1`` so that ``d1 x d2 = N``.
* `fit_form`, `add_form_term`, `solve_forms`: the weighted least-squares fit of such a form to
  directional curvatures ``kappa_j`` along unit tangents ``(u_j, v_j)``, from accumulated
  normal equations (``taubin-lsq`` and ``chen-schmitt``).
* `undefined`: a vertex without an estimate (NaN values).
* `face_range` and `vector_area` come from `curvtensor.mesh.kernels`, re-exported here so that an
  estimator takes its primitives from one place.
"""


from __future__ import annotations

import numpy as np
from numba import njit

from ..mesh.kernels import face_range, vector_area  # noqa: F401  (re-exported for the estimators)

__all__ = [
    "TINY",
    "DEGENERATE",
    "project",
    "pair",
    "householder_basis",
    "undefined",
    "tangent_bases",
    "principal_from_form",
    "fit_form",
    "add_form_term",
    "solve_forms",
    "face_range",
    "vector_area",
]

#: Relative determinant of the least-squares normal matrix below which the fit counts as
#: degenerate (neighbour directions not spanning the three quadratic monomials).
DEGENERATE = 1e-8


@njit(cache=True)
def _bases(normals, T1, T2):
    for i in range(normals.shape[0]):
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        if nx == 0.0 and ny == 0.0 and nz == 0.0:
            for c in range(3):
                T1[i, c] = T2[i, c] = np.nan
            continue
        T1[i, 0], T1[i, 1], T1[i, 2], T2[i, 0], T2[i, 1], T2[i, 2] = householder_basis(nx, ny, nz)


def tangent_bases(normals: np.ndarray):
    """(n, 3), (n, 3) float64: the Householder tangent basis ``T~1, T~2`` of every unit normal
    (NaN rows where the normal is a zero row)."""
    T1, T2 = np.empty_like(normals), np.empty_like(normals)
    _bases(normals, T1, T2)
    return T1, T2


@njit(cache=True, inline="always")
def principal_from_form(a, b, c, t1x, t1y, t1z, t2x, t2y, t2z, nx, ny, nz):
    """Eigen-decomposition of ``[[a, b], [b, c]]`` in the basis ``(T1, T2)``:
    ``(k1, k2, d1x, d1y, d1z, d2x, d2y, d2z)`` with ``k1 >= k2`` and ``d2 = N x d1``."""
    half = 0.5 * (a - c)
    r = np.sqrt(half * half + b * b)
    mid = 0.5 * (a + c)
    # the k1 eigenvector at the angle theta = atan2(b, half) / 2 from T1, its cosine and sine by
    # the half-angle formulas (cos 2 theta = half / r, sin 2 theta = b / r), each branch taking
    # the root that does not cancel: a quarter of the time of atan2, cos and sin, the same
    # values to round-off, theta in (-pi/2, pi/2] as atan2 gives it (cs >= 0, sn of b's sign)
    if not (0.0 < r < np.inf):  # umbilic (atan2(0, 0) = 0: T1), under- or overflow, NaN
        theta = 0.5 * np.arctan2(b, half)
        cs, sn = np.cos(theta), np.sin(theta)
    elif half >= 0.0:
        cs = np.sqrt((r + half) / (2.0 * r))
        sn = b / (2.0 * r * cs)
    else:
        sn = np.copysign(np.sqrt((r - half) / (2.0 * r)), b)
        cs = b / (2.0 * r * sn)
    ex, ey, ez = cs * t1x + sn * t2x, cs * t1y + sn * t2y, cs * t1z + sn * t2z
    fx, fy, fz = ny * ez - nz * ey, nz * ex - nx * ez, nx * ey - ny * ex
    return mid + r, mid - r, ex, ey, ez, fx, fy, fz


@njit(cache=True, inline="always")
def fit_form(g00, g01, g02, g11, g12, g22, r0, r1, r2):
    """Solve the symmetric 3x3 normal equations ``G x = r`` of the fit
    ``kappa_j ~ a u_j^2 + b (2 u_j v_j) + c v_j^2`` (Cramer's rule).

    ``G = sum_j w_j phi_j phi_j^t``, ``r = sum_j w_j kappa_j phi_j``, ``phi = (u^2, 2uv, v^2)``.
    Returns ``(ok, a, b, c)``; ``ok`` is False when ``det G`` is below `DEGENERATE` times the
    cube of its mean diagonal (fewer than three distinct neighbour directions modulo pi).
    """
    c00 = g11 * g22 - g12 * g12
    c01 = g02 * g12 - g01 * g22
    c02 = g01 * g12 - g02 * g11
    det = g00 * c00 + g01 * c01 + g02 * c02
    scale = (g00 + g11 + g22) / 3.0
    if not (scale > 0.0) or not (det > DEGENERATE * scale * scale * scale):
        return False, 0.0, 0.0, 0.0
    c11 = g00 * g22 - g02 * g02
    c12 = g01 * g02 - g00 * g12
    c22 = g00 * g11 - g01 * g01
    a = (c00 * r0 + c01 * r1 + c02 * r2) / det
    b = (c01 * r0 + c11 * r1 + c12 * r2) / det
    c = (c02 * r0 + c12 * r1 + c22 * r2) / det
    return True, a, b, c


#: Relative size below which a tangent projection counts as zero: ``||t||^2 <= TINY ||d||^2``.
TINY = 1e-24


@njit(cache=True, inline="always")
def project(dx, dy, dz, nx, ny, nz):
    """Edge ``d = v_j - v_i`` at a vertex of unit normal ``N = (nx, ny, nz)``: equation (7) with
    the library's sign, ``kappa_ij = -2 N^t d / ||d||^2``, and the tangent projection
    ``t = (I - N N^t) d`` with ``tt = ||t||^2`` (so ``T_ij = t / ||t||``).

    Returns ``(kappa_ij, tx, ty, tz, tt)``; ``tt == 0`` marks a pair to skip: ``v_j`` coincides
    with ``v_i`` or lies on its normal line, where ``T_ij`` is undefined."""
    dd = dx * dx + dy * dy + dz * dz
    if dd == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    nd = nx * dx + ny * dy + nz * dz
    tx, ty, tz = dx - nd * nx, dy - nd * ny, dz - nd * nz
    tt = tx * tx + ty * ty + tz * tz
    if tt <= TINY * dd:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    return -2.0 * nd / dd, tx, ty, tz, tt


@njit(cache=True, inline="always")
def pair(vertices, i, j, nx, ny, nz):
    """`project` of the edge from ``v_i`` to its neighbour ``v_j``."""
    return project(
        vertices[j, 0] - vertices[i, 0], vertices[j, 1] - vertices[i, 1], vertices[j, 2] - vertices[i, 2], nx, ny, nz
    )


@njit(cache=True, inline="always")
def householder_basis(nx, ny, nz):
    """The tangent basis ``(T~1, T~2)`` of Section 4: the second and third columns of the
    Householder matrix ``Q = I - 2 W W^t``, ``W = (E1 +- N) / ||E1 +- N||`` with the minus sign
    where ``||E1 - N|| > ||E1 + N||`` (that is ``N_x < 0``), the plus sign otherwise — the larger
    of the two, so that the division is well conditioned. ``Q E1 = -+N``."""
    if nx < 0.0:
        wx, wy, wz = 1.0 - nx, -ny, -nz
    else:
        wx, wy, wz = 1.0 + nx, ny, nz
    ww = np.sqrt(wx * wx + wy * wy + wz * wz)
    wx, wy, wz = wx / ww, wy / ww, wz / ww
    return (
        -2.0 * wx * wy, 1.0 - 2.0 * wy * wy, -2.0 * wz * wy,
        -2.0 * wx * wz, -2.0 * wy * wz, 1.0 - 2.0 * wz * wz,
    )  # fmt: skip


@njit(cache=True, inline="always")
def undefined(i, k1, k2, d1, d2):
    """Vertex ``i`` has no estimate: NaN principal curvatures and directions."""
    k1[i] = k2[i] = np.nan
    for c in range(3):
        d1[i, c] = d2[i, c] = np.nan


@njit(cache=True, inline="always")
def add_form_term(acc, i, w, kappa, u, v):
    """Add ``w (phi phi^t, kappa phi)`` with ``phi = (u^2, 2uv, v^2)`` and ``w`` to row ``i``."""
    uu, uv, vv = u * u, u * v, v * v
    acc[i, 0] += w * uu * uu
    acc[i, 1] += w * 2.0 * uu * uv
    acc[i, 2] += w * uu * vv
    acc[i, 3] += w * 4.0 * uv * uv
    acc[i, 4] += w * 2.0 * uv * vv
    acc[i, 5] += w * vv * vv
    acc[i, 6] += w * kappa * uu
    acc[i, 7] += w * kappa * 2.0 * uv
    acc[i, 8] += w * kappa * vv
    acc[i, 9] += w


@njit(cache=True)
def solve_forms(acc, normals, T1, T2, k1, k2, d1, d2, fallback, ridge):
    """Fit the form per vertex and diagonalize it; the paper's equation (5) where the fit is
    degenerate (``fallback[i]`` set True); NaN where there is no weight."""
    for i in range(acc.shape[0]):
        w = acc[i, 9]
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        if not (w > 0.0) or (nx == 0.0 and ny == 0.0 and nz == 0.0):
            undefined(i, k1, k2, d1, d2)
            continue
        # ridge toward the paper's isotropic normal matrix w [[3/8, 0, 1/8], [0, 1/2, 0], [1/8, 0, 3/8]],
        # whose solution is equation (5): (G + ridge G0) x = (1 + ridge) r
        g = ridge * w
        s = 1.0 + ridge
        ok, a, b, c = fit_form(acc[i, 0] + 0.375 * g, acc[i, 1], acc[i, 2] + 0.125 * g, acc[i, 3] + 0.5 * g,
                                acc[i, 4], acc[i, 5] + 0.375 * g, s * acc[i, 6], s * acc[i, 7], s * acc[i, 8])  # fmt: skip
        if not ok:
            fallback[i] = True
            m11, m12, m22 = acc[i, 6] / w, 0.5 * acc[i, 7] / w, acc[i, 8] / w
            a, b, c = 3.0 * m11 - m22, 4.0 * m12, 3.0 * m22 - m11  # equation (5) as a form
        (k1[i], k2[i], d1[i, 0], d1[i, 1], d1[i, 2],
         d2[i, 0], d2[i, 1], d2[i, 2]) = principal_from_form(
            a, b, c, T1[i, 0], T1[i, 1], T1[i, 2], T2[i, 0], T2[i, 1], T2[i, 2], nx, ny, nz)  # fmt: skip

