"""``taubin-lsq``: Taubin's ingredients, the curvature form fitted by weighted least squares.

Not in the paper; an improvement of its Section 4, kept apart from the faithful `taubin`.

The paper estimates ``M~_i = sum_j w_ij kappa_ij T_ij T_ij^t`` and reads the principal
curvatures off its eigenvalues by equation (5), ``k1 = 3 m11 - m22``. Equation (5) comes from
the integral (2) over *all* tangent directions evenly; the discrete sum only agrees with it when
the neighbours' directions ``T_ij`` are evenly spread (weighted by ``w_ij``), which a torus grid
or a jittered mesh does not give: that is the bias the paper observes on its torus (Section 6,
errors "do not decrease significantly as the resolution increases").

Here the same ``kappa_ij`` (equation (7), library sign ``-2 N_i^t (v_j - v_i) / |v_j - v_i|^2``),
``T_ij`` and ``w_ij`` (summed area of the faces shared by ``v_i`` and ``v_j``) are used, but the
2x2 curvature form ``K_i = [[a, b], [b, c]]`` in the tangent basis ``(T~1, T~2)`` of the paper's
Householder reflection is fitted to Euler's formula ``kappa_ij = T_ij^t K_i T_ij`` by weighted
least squares::

    minimize  sum_j w_ij (a u_ij^2 + 2 b u_ij v_ij + c v_ij^2 - kappa_ij)^2,
    T_ij = u_ij T~1 + v_ij T~2.

The right-hand side of its normal equations is exactly ``(m11, 2 m12, m22)`` of the paper's
``M~_i`` (times ``sum_j w_ij``); with evenly spread directions the normal matrix becomes
``[[3/8, 0, 1/8], [0, 1/2, 0], [1/8, 0, 3/8]]`` and the solution is equation (5): the fit
generalizes the paper's formula to uneven neighbourhoods. Principal curvatures and directions
are the eigenpairs of ``K_i`` (no 3/8-1/8 relation). `curvtensor.Curvature.tensor` is the matrix
``M`` built from them by equations (3)-(4), comparable with the paper's ``M~``.

Where the neighbours' directions do not determine a quadratic form (fewer than three distinct
directions modulo pi, e.g. some boundary corners) the paper's closed form is used instead,
``K = 4 M~ - trace(M~) I`` in the tangent plane, which is equation (5).

Limits (measured by ``curvtensor compare``): the fit inverts the neighbours' direction moments,
so where they are nearly degenerate it amplifies the error of ``kappa_ij`` (about ``2 delta /
|v_j - v_i|`` for a normal error ``delta``). On marching-cubes meshes (the paper's implicit
surfaces: short edges, skewed fans) with the paper's area-weighted normals the mean principal
error is 1.3 (implicit A; taubin: 0.25); with ``normals="max"`` it is 0.047. Use Max's normals with
this method on such meshes. The option ``ridge`` (default 0) adds ``ridge`` times the paper's
isotropic normal matrix to the fit, blending it toward equation (5) (``ridge -> inf`` is the
paper's method): 0.01 halves the error on implicit A with area normals but costs accuracy on
every clean grid (cylinder 5e-6 -> 2.4e-3), so it is off by default.

Cost: one pass over the face corners accumulating ten numbers per vertex (numba), then a
closed-form 3x3 solve per vertex: linear in the mesh size.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..mesh.polygons import Polygons
from .kernels import add_form_term, face_range, pair, solve_forms, tangent_bases, vector_area

__all__ = ["estimate"]


@njit(cache=True)
def _accumulate(vertices, normals, T1, T2, offsets, indices, k, n_faces, acc):
    """For every ordered pair (i, j) of distinct vertices of every face of area ``|f|``, add the
    least-squares terms of ``kappa_ij`` with weight ``|f|`` (so the pair's total weight is the
    paper's ``w_ij`` before normalization) into ``acc[i]``."""
    for f in range(n_faces):
        start, end = face_range(offsets, k, f)
        ax, ay, az = vector_area(vertices, indices, start, end)
        area = np.sqrt(ax * ax + ay * ay + az * az)
        if area == 0.0:
            continue
        for a in range(start, end):
            i = indices[a]
            nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
            if nx == 0.0 and ny == 0.0 and nz == 0.0:
                continue
            for b in range(start, end):
                if b == a:
                    continue
                kappa, tx, ty, tz, tt = pair(vertices, i, indices[b], nx, ny, nz)
                if tt == 0.0:
                    continue
                s = 1.0 / np.sqrt(tt)
                u = (tx * T1[i, 0] + ty * T1[i, 1] + tz * T1[i, 2]) * s
                v = (tx * T2[i, 0] + ty * T2[i, 1] + tz * T2[i, 2]) * s
                add_form_term(acc, i, area, kappa, u, v)


def fit(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray, *, ridge: float = 0.0):
    """The least-squares fit, with the vertices where it fell back to equation (5).

    ``ridge`` as in `estimate`.

    Returns
    -------
    k1, k2 : (n,) float64
    d1, d2 : (n, 3) float64
    fallback : (n,) bool
        True where the neighbour directions were degenerate and the paper's equation (5) was
        used instead of the fit.
    """
    if not (np.isfinite(ridge) and ridge >= 0):
        raise ValueError(f"ridge must be a finite number >= 0, got {ridge!r}")
    n = len(vertices)
    T1, T2 = tangent_bases(normals)
    acc = np.zeros((n, 10))
    P = polygons
    _accumulate(vertices, normals, T1, T2, P.offsets, P.indices, P.size, P.n_faces, acc)
    k1, k2 = np.empty(n), np.empty(n)
    d1, d2 = np.empty((n, 3)), np.empty((n, 3))
    fallback = np.zeros(n, dtype=bool)
    solve_forms(acc, normals, T1, T2, k1, k2, d1, d2, fallback, float(ridge))
    return k1, k2, d1, d2, fallback


def estimate(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray, *, ridge: float = 0.0) -> dict:
    """``taubin-lsq`` on validated arrays.

    Parameters
    ----------
    vertices : (n, 3) float64
        Validated vertex coordinates.
    polygons : Polygons
        Validated faces (triangles or polygons; in a polygon all vertices are neighbours).
    normals : (n, 3) float64
        Unit vertex normals, zero rows where undefined; the curvature sign follows them.
    ridge : float >= 0
        Weight of the paper's isotropic normal matrix added to the fit (0: plain least squares;
        large: the paper's equation (5)). See the module notes.

    Returns
    -------
    dict
        ``k1 >= k2`` (n,) in 1/length (unit sphere, outward normals: 1); ``d1, d2`` (n, 3) with
        ``d1 x d2 = N``. NaN where the vertex has no normal or no usable neighbour. At a
        boundary vertex the fit uses the one-sided neighbourhood (no special case).
        ``flags["fallback"]`` (n,) bool: True where the directions were degenerate and the
        paper's equation (5) was used instead of the fit.

    References
    ----------
    G. Taubin, ICCV 1995, Section 4, equations (2)-(7); the least-squares fit of Euler's formula
    as in Chen & Schmitt (ECCV 1992), here with the paper's area weights ``w_ij``.
    """
    k1, k2, d1, d2, fallback = fit(vertices, polygons, normals, ridge=ridge)
    return {
        "k1": k1, "k2": k2, "d1": d1, "d2": d2,
        "flags": {"fallback": fallback},
    }  # fmt: skip
