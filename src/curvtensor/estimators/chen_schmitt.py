"""``chen-schmitt``: Chen & Schmitt (1992), the method Taubin (1995) compares itself to ([3]).

X. Chen and F. Schmitt, "Intrinsic surface properties from surface triangulation", Proc.
ECCV 1992, LNCS 588, pp. 739-743, doi:10.1007/3-540-55426-2_83.

At each vertex ``v_i`` with unit normal ``N_i``:

* each neighbour ``v_j`` (a vertex sharing a face with ``v_i``, counted once) gives the normal
  curvature of the circle through ``v_i`` and ``v_j`` tangent to the tangent plane,
  ``kappa_j = -2 N_i^t (v_j - v_i) / |v_j - v_i|^2`` (library sign; the same estimate as the
  paper's equation (7)), along the angle ``theta_j`` of the projection of ``v_j - v_i`` onto the
  tangent plane;
* Euler's theorem, ``kappa(theta) = k1 cos^2(theta - theta_1) + k2 sin^2(theta - theta_1)``,
  written as the quadratic form ``kappa_j = a cos^2 theta_j + 2 b cos theta_j sin theta_j +
  c sin^2 theta_j``, is fitted to the ``kappa_j`` by ordinary (unweighted) least squares over the
  neighbours;
* ``k1, k2`` and the directions are the eigenpairs of ``[[a, b], [b, c]]``.

The differences from ``taubin-lsq`` are the weights: one per neighbour, whatever the size of the
faces it shares with ``v_i``. Chen & Schmitt measure the angles from a reference edge; here they
are coordinates in the Householder tangent basis of Taubin's Section 4, which gives the same fit.
Taubin notes the original construction is quadratic in the number of neighbours; accumulating the
3x3 normal equations makes it linear. Where the neighbour directions are degenerate (fewer than
three distinct directions modulo pi) the vertex falls back to Taubin's equation (5) with uniform
weights. `curvtensor.Curvature.tensor` is ``M`` of equations (3)-(4) built from the result.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..mesh.adjacency import vertex_adjacency
from ..mesh.polygons import Polygons
from .kernels import add_form_term, pair, solve_forms, tangent_bases

__all__ = ["estimate"]


@njit(cache=True)
def _accumulate(vertices, normals, T1, T2, offsets, neighbours, acc):
    """Gather per vertex over its CSR neighbours: the least-squares terms with weight 1."""
    for i in range(vertices.shape[0]):
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        if nx == 0.0 and ny == 0.0 and nz == 0.0:
            continue
        for a in range(offsets[i], offsets[i + 1]):
            kappa, tx, ty, tz, tt = pair(vertices, i, neighbours[a], nx, ny, nz)
            if tt == 0.0:
                continue
            s = 1.0 / np.sqrt(tt)
            u = (tx * T1[i, 0] + ty * T1[i, 1] + tz * T1[i, 2]) * s
            v = (tx * T2[i, 0] + ty * T2[i, 1] + tz * T2[i, 2]) * s
            add_form_term(acc, i, 1.0, kappa, u, v)


def estimate(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray) -> dict:
    """Chen & Schmitt's least-squares fit of Euler's formula, on validated arrays.

    Parameters
    ----------
    vertices : (n, 3) float64
    polygons : Polygons
        Any polygons (all vertices of a face are neighbours of each other).
    normals : (n, 3) float64
        Unit normals (zero rows where undefined); the sign of the curvatures follows them.

    Returns
    -------
    dict
        ``k1 >= k2`` (n,), 1/length
        (unit sphere, outward normals: 1); ``d1, d2`` (n, 3), ``d1 x d2 = N``; NaN where there is
        no normal or no usable neighbour. Boundary vertices use their one-sided neighbourhood.
        ``flags["fallback"]`` (n,) bool: True where the neighbour directions were degenerate
        and the paper's equation (5) was used instead of the fit.
    """
    n = len(vertices)
    offsets, neighbours = vertex_adjacency(polygons, n, vertices)
    T1, T2 = tangent_bases(normals)
    acc = np.zeros((n, 10))
    _accumulate(vertices, normals, T1, T2, offsets, neighbours, acc)
    k1, k2 = np.empty(n), np.empty(n)
    d1, d2 = np.empty((n, 3)), np.empty((n, 3))
    fallback = np.zeros(n, dtype=bool)
    solve_forms(acc, normals, T1, T2, k1, k2, d1, d2, fallback, 0.0)
    return {
        "k1": k1, "k2": k2, "d1": d1, "d2": d2,
        "flags": {"fallback": fallback},
    }  # fmt: skip
