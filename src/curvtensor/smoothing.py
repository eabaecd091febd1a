"""Taubin's λ|μ smoothing: a linear low-pass filter for polygon meshes that does not shrink them.

Section 5 of Taubin (1995) estimates curvature by finite differences, so noisy surfaces need a
smoothing step first, and that step must not shrink the surface. This module is the method the
paper uses, from its references [16] and [18]:

* G. Taubin, "Curve and surface smoothing without shrinkage", ICCV 1995, 852-857,
  doi:10.1109/ICCV.1995.466848.
* G. Taubin, "A signal processing approach to fair surface design", SIGGRAPH 1995, 351-358,
  doi:10.1145/218380.218473.

One iteration is a shrinking step with a positive factor ``λ`` followed by an un-shrinking step
with a negative factor ``μ``::

    v_i <- v_i + f * sum_j w_ij (v_j - v_i)        with f = λ, then f = μ,

with weights ``w_ij >= 0`` that sum to 1 over the neighbours of ``v_i``. Writing ``W`` for the
weight matrix and ``K = I - W``, one iteration is ``v <- (I - μK)(I - λK) v``: on an eigenvector of
``K`` with eigenvalue (frequency) ``k`` it multiplies by the transfer function

    f(k) = (1 - λk)(1 - μk).

``f(0) = 1`` and ``f(k_PB) = 1`` at the pass-band frequency ``k_PB = 1/λ + 1/μ``; between them f is
slightly above 1 (the lowest frequencies are amplified a little: over many iterations the surface
grows slowly), and above ``k_PB`` it falls below 1 (noise is damped). With ``μ = 0`` it is plain
Laplacian smoothing, ``f(k) = 1 - λk``, which damps every non-zero frequency and so shrinks.

Everything here is a pure function of arrays; the operator is a ``scipy.sparse`` CSR matrix built
once, so an iteration costs two sparse products with an (n, 3) array (and, with `smooth`'s
``hold_collapsing``, one pass over the edges): linear in the mesh size.
"""

from __future__ import annotations

from numbers import Integral, Real
from typing import TYPE_CHECKING

import numpy as np

from .mesh.polygons import Polygons, as_polygons, as_vertices, repeats_a_vertex, undirected_edges

if TYPE_CHECKING:  # scipy.sparse is imported where an operator is built: the command line's
    import scipy.sparse as sp  # start (`curvtensor compute`) does not pay for it

__all__ = [
    "WEIGHTS",
    "BOUNDARY",
    "DEFAULT_LAMBDA",
    "DEFAULT_KPB",
    "smooth",
    "taubin_parameters",
    "transfer",
    "laplacian_operator",
    "collapsing_pieces",
    "SMALL_PIECE",
    "HOLD_RING",
    "apply",
]

WEIGHTS = ("uniform", "fujiwara", "cotangent")
BOUNDARY = ("curve", "fixed", "free")

#: Taubin's (SIGGRAPH 1995) example: λ = 0.6307 with k_PB = 0.1 gives μ = -0.6732.
DEFAULT_LAMBDA = 0.6307
DEFAULT_KPB = 0.1


# --------------------------------------------------------------------------------------------
# parameters and the transfer function


def taubin_parameters(lam: float = DEFAULT_LAMBDA, mu: float | None = None, kpb: float = DEFAULT_KPB):
    """Check the λ|μ parameters and return ``(lam, mu)`` as floats.

    Parameters
    ----------
    lam : float
        The positive (shrinking) factor λ; ``0 < λ <= 1``.
    mu : float or None
        The negative (un-shrinking) factor μ. ``None`` derives it from the pass-band frequency:
        ``μ = 1 / (k_PB - 1/λ)``. ``0`` (explicitly) means plain Laplacian smoothing.
    kpb : float
        The pass-band frequency ``k_PB = 1/λ + 1/μ``, ``0 < k_PB < 1``; used only when ``mu`` is
        None. Taubin recommends 0.01 to 0.1: smaller values keep more of the shape and need more
        iterations.

    Returns
    -------
    (lam, mu) : tuple of float

    Raises
    ------
    ValueError
        Naming the argument, if any of these rules of the papers is broken:
        ``λ > 0``; ``μ < -λ < 0`` (equivalently ``k_PB > 0``: otherwise the filter shrinks, as
        Laplacian smoothing does); ``k_PB < 1``; and stability, ``|f(k)| <= 1`` for every frequency
        above the pass band. The frequencies of ``K = I - W`` with non-negative normalized weights
        lie in ``[0, 2]``, and f (a parabola with its top at ``k_PB/2``) decreases beyond ``k_PB/2``,
        so stability is ``f(2) >= -1``
        (``λ <= 1`` for Laplacian smoothing).

    Examples
    --------
    >>> lam, mu = taubin_parameters(0.6307, kpb=0.1)
    >>> round(mu, 4)
    -0.6732
    """
    lam = _real(lam, "lam")
    if not lam > 0:
        raise ValueError(f"lam must be > 0 (the shrinking step), got {lam}")
    if mu is None:
        kpb = _real(kpb, "kpb")
        if not 0 < kpb < 1:
            raise ValueError(f"kpb must satisfy 0 < kpb < 1 (Taubin recommends 0.01 to 0.1), got {kpb}")
        if kpb >= 1 / lam:
            raise ValueError(f"kpb must be below 1/lam = {1 / lam:.6g} so that mu is negative, got kpb={kpb}")
        mu = 1.0 / (kpb - 1.0 / lam)
    else:
        mu = _real(mu, "mu")
        if mu > 0:
            raise ValueError(f"mu must be negative (or 0 for Laplacian smoothing), got {mu}")
        if mu != 0:
            if not mu < -lam:
                raise ValueError(
                    f"mu must satisfy mu < -lam (0 < lam < -mu, i.e. k_PB = 1/lam + 1/mu > 0); got lam={lam}, mu={mu}"
                    " — with -mu <= lam the filter still shrinks the surface"
                )
            kpb_actual = 1 / lam + 1 / mu
            if not kpb_actual < 1:
                raise ValueError(f"mu gives k_PB = 1/lam + 1/mu = {kpb_actual:.6g}; it must be below 1")
    f2 = float(transfer(2.0, lam, mu))
    if f2 < -1:
        which = "lam" if mu == 0 else "lam, mu"
        raise ValueError(
            f"{which} make the filter unstable: f(2) = (1 - 2 lam)(1 - 2 mu) = {f2:.4g} < -1, so the highest"
            " frequencies grow each iteration; use a smaller lam"
        )
    return lam, mu


def transfer(k, lam: float, mu: float):
    """The transfer function ``f(k) = (1 - λk)(1 - μk)`` of one λ|μ iteration.

    Parameters
    ----------
    k : float or array of float
        Frequencies: eigenvalues of ``K = I - W``, in ``[0, 2]`` for non-negative normalized weights.
    lam, mu : float

    Returns
    -------
    float or array of float, the shape of ``k``. ``N`` iterations multiply by ``f(k) ** N``.
    """
    k = np.asarray(k, dtype=np.float64)
    return (1.0 - lam * k) * (1.0 - mu * k)


def _real(x, name: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number, got {x!r}")
    x = float(x)
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x}")
    return x


def _iterations(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (Integral, np.integer)):
        raise ValueError(f"iterations must be a non-negative integer, got {n!r}")
    if n < 0:
        raise ValueError(f"iterations must be a non-negative integer, got {n}")
    return int(n)


def _choice(value, options, name: str) -> str:
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}; got {value!r}")
    return value


# --------------------------------------------------------------------------------------------
# the operator


def _edges(polys: Polygons, n: int, with_inverse: bool = False):
    """The mesh's edges (`curvtensor.mesh.polygons.undirected_edges`; faces repeating a vertex must have
    been dropped already) and how many faces have each as a side.

    Returns ``(a, b, count, inverse)``: ``a < b`` (e,) int64, ``count`` (e,) int64, and
    ``inverse`` mapping each directed face edge (``polys.edges()`` order) to its undirected edge
    (only when ``with_inverse``, else None).
    """
    edges, count = undirected_edges(polys, return_counts=True)
    a, b = edges[:, 0], edges[:, 1]
    inverse = None
    if with_inverse:
        fe = polys.edges()
        keys = np.minimum(fe[:, 0], fe[:, 1]) * np.int64(n) + np.maximum(fe[:, 0], fe[:, 1])
        inverse = np.searchsorted(a * np.int64(n) + b, keys)  # the edges are sorted by (a, b)
    return a, b, count, inverse


def _cotangent_edge_weights(v: np.ndarray, polys: Polygons, inverse: np.ndarray, n_edges: int) -> np.ndarray:
    """Sum over the triangles of an edge of the cotangent of the angle opposite to it (e,)."""
    tri = polys.as_array()  # triangles: `laplacian_operator` refuses cotangent weights otherwise
    # directed face edge 3f + s is (tri[f, s], tri[f, s+1]); the opposite corner is tri[f, s+2]
    opp = np.roll(tri, -2, axis=1).reshape(-1)
    fe = polys.edges()
    u = v[fe[:, 0]] - v[opp]
    w = v[fe[:, 1]] - v[opp]
    dot = np.einsum("ij,ij->i", u, w)
    cross = np.linalg.norm(np.cross(u, w), axis=1)
    scale = np.einsum("ij,ij->i", u, u) + np.einsum("ij,ij->i", w, w)
    ok = cross > 1e-14 * scale  # degenerate triangles contribute nothing
    cot = np.zeros(len(dot))
    cot[ok] = dot[ok] / cross[ok]
    return np.bincount(inverse, weights=cot, minlength=n_edges)


def laplacian_operator(vertices, faces, *, weights: str = "uniform", boundary: str = "curve") -> sp.csr_matrix:
    """The (n, n) sparse operator ``L = W - D``: ``(L @ v)[i] = sum_j w_ij (v_j - v_i)``.

    Parameters
    ----------
    vertices : (n, 3) float
        Positions; used by the "fujiwara" and "cotangent" weights (computed once, here: the filter
        is linear, the weights do not follow the vertices as they move).
    faces : (m, k) int or sequence of index sequences
        Triangles, k-gons or mixed polygons. The neighbours of a vertex are the vertices joined to
        it by a face edge (for triangles this is the paper's V^i; for a quad it leaves out the
        opposite corner, which is across a diagonal rather than an edge). Faces that list a
        vertex more than once (``[0, 1, 1]``) are ignored: they neither join vertices nor make
        boundary edges.
    weights : {"uniform", "fujiwara", "cotangent"}
        Before normalization to sum 1 per vertex: "uniform" 1 (so ``w_ij = 1/|V^i|``);
        "fujiwara" ``1 / |v_j - v_i|`` (Fujiwara 1995, Taubin's scale-dependent weights);
        "cotangent" ``cot α_ij + cot β_ij`` over the (one or two) triangles of edge ij, clamped at 0
        so that ``w_ij >= 0`` (obtuse triangles can make it negative; Delaunay meshes never do);
        triangles only. A vertex whose clamped cotangent weights are all 0 falls back to uniform.
    boundary : {"curve", "fixed", "free"}
        "curve" (default): a boundary vertex (on an edge used by one face) is smoothed as a point
        of a curve, with its neighbours along boundary edges only, so open boundaries neither
        sink into the surface nor stay noisy; on the curve "cotangent" becomes inverse edge length
        (the 1-D finite-element Laplacian). "fixed": boundary vertices do not move. "free":
        boundary vertices are treated like interior ones (they then drift into the surface).

    Returns
    -------
    scipy.sparse.csr_matrix, (n, n) float64
        Row i holds ``w_ij`` at the neighbours and ``-1`` on the diagonal; rows of vertices that do
        not move (unreferenced vertices, fixed boundary) are empty.

    Raises
    ------
    ValueError
        Bad ``weights`` / ``boundary``, "cotangent" on polygons, or "fujiwara" on a zero-length edge.
    """
    return _operator(vertices, faces, weights, boundary)[0]


def _operator(vertices, faces, weights: str, boundary: str):
    """`laplacian_operator` and the mesh's undirected edges ``(a, b)`` (e,) int64 it was built
    from (faces repeating a vertex left out), for `smooth`'s holding rule."""
    import scipy.sparse as sp

    weights = _choice(weights, WEIGHTS, "weights")
    boundary = _choice(boundary, BOUNDARY, "boundary")
    v = as_vertices(vertices)
    n = len(v)
    polys = as_polygons(faces, n)
    if weights == "cotangent" and polys.size != 3:
        raise ValueError('weights="cotangent" needs a triangle mesh; use "uniform" or "fujiwara" for polygons')
    # a face listing a vertex twice has no area and is no face of the surface: it couples nothing
    polys = polys.select(~repeats_a_vertex(polys))
    a, b, count, inverse = _edges(polys, n, with_inverse=weights == "cotangent")
    n_edges = len(a)
    on_boundary_edge = count == 1

    length = None
    if weights == "fujiwara" or (weights == "cotangent" and boundary == "curve"):
        length = np.linalg.norm(v[b] - v[a], axis=1)
        check = np.ones(n_edges, dtype=bool) if weights == "fujiwara" else on_boundary_edge
        zero = check & ~(length > 0)
        if zero.any():
            e = int(np.flatnonzero(zero)[0])
            raise ValueError(
                f'weights="{weights}" need edges of non-zero length; edge ({int(a[e])}, {int(b[e])}) has length 0'
                f" ({int(zero.sum())} such edges): merge duplicate vertices or use weights=\"uniform\""
            )
    if weights == "uniform":
        w = np.ones(n_edges)
    elif weights == "fujiwara":
        w = 1.0 / length
    else:
        w = np.maximum(_cotangent_edge_weights(v, polys, inverse, n_edges), 0.0)

    # directed neighbour pairs (row i, column j, weight) in both directions
    rows = np.concatenate([a, b])
    cols = np.concatenate([b, a])
    wd = np.concatenate([w, w])
    bedge = np.concatenate([on_boundary_edge, on_boundary_edge])

    is_bv = np.zeros(n, dtype=bool)
    is_bv[rows[bedge]] = True
    if boundary == "curve":
        sel = ~is_bv[rows] | bedge  # a boundary vertex keeps its boundary-edge neighbours only
        if weights == "cotangent":
            lk = np.concatenate([length, length])
            curve_w = np.divide(1.0, lk, out=np.zeros_like(lk), where=lk > 0)
            wd = np.where(is_bv[rows], curve_w, wd)
        rows, cols, wd = rows[sel], cols[sel], wd[sel]
    elif boundary == "fixed":
        sel = ~is_bv[rows]
        rows, cols, wd = rows[sel], cols[sel], wd[sel]

    rowsum = np.bincount(rows, weights=wd, minlength=n)
    has_nbrs = np.bincount(rows, minlength=n) > 0
    if weights == "cotangent":  # all neighbours clamped to 0: use uniform weights there
        fallback = has_nbrs & ~(rowsum > 0)
        if fallback.any():
            wd = np.where(fallback[rows], 1.0, wd)
            rowsum = np.bincount(rows, weights=wd, minlength=n)
    active = rowsum > 0
    data = wd / np.where(active, rowsum, 1.0)[rows]
    diag = np.flatnonzero(active)
    rows = np.concatenate([rows, diag])
    cols = np.concatenate([cols, diag])
    data = np.concatenate([data, -np.ones(len(diag))])
    op = sp.csr_matrix((data, (rows, cols)), shape=(n, n))
    op.sum_duplicates()
    return op, a, b


# --------------------------------------------------------------------------------------------
# the filter


def smooth(
    vertices,
    faces,
    iterations: int = 10,
    *,
    lam: float = DEFAULT_LAMBDA,
    mu: float | None = None,
    kpb: float = DEFAULT_KPB,
    weights: str = "uniform",
    boundary: str = "curve",
    hold_collapsing: bool = True,
) -> np.ndarray:
    """Smooth a mesh with Taubin's λ|μ filter, without shrinking it; returns new positions.

    Each iteration is a λ step then a μ step, ``v_i <- v_i + f sum_j w_ij (v_j - v_i)`` with
    ``f = λ`` then ``f = μ`` (Taubin, ICCV 1995 and SIGGRAPH 1995). Frequencies below the pass band
    ``k_PB = 1/λ + 1/μ`` pass (amplified by at most ``f(k_PB/2) = 1 + λ|μ| k_PB²/4`` per
    iteration: 1.001 with the defaults, so the surface grows very slowly over many iterations),
    frequencies above are damped as ``f(k) = (1 - λk)(1 - μk)``.

    Parameters
    ----------
    vertices : (n, 3) float
        Positions; not modified.
    faces : (m, k) int or sequence of index sequences
        Triangles, k-gons or mixed polygons; neighbours are joined by face edges (see
        `laplacian_operator`). The faces are the same after smoothing.
    iterations : int, >= 0
        Number of λ|μ iterations (``0`` returns a copy).
    lam : float
        λ, ``0 < λ <= 1``; default 0.6307 (Taubin's example).
    mu : float or None
        μ, ``μ < -λ``; ``None`` (default) derives it from ``kpb``: ``μ = 1/(k_PB - 1/λ)``, -0.6732
        with the defaults. ``mu=0`` gives plain Laplacian smoothing (``λ`` steps only), which
        shrinks: allowed only when asked for explicitly, for comparisons.
    kpb : float
        The pass-band frequency, ``0 < k_PB < 1``; default 0.1. Ignored when ``mu`` is given.
    weights : {"uniform", "fujiwara", "cotangent"}
        Neighbour weights, each normalized to sum 1 per vertex; see `laplacian_operator`.
    boundary : {"curve", "fixed", "free"}
        "curve" (default) smooths the boundary as a curve along boundary edges; "fixed" holds it;
        "free" treats boundary vertices like interior ones. Unreferenced vertices never move.
    hold_collapsing : bool
        True (default): what the filter would shrink to a point or a line is held instead, by
        two rules. (1) Connected pieces with no frequency in the pass band (their lowest
        non-zero frequency above ``k_PB``; see `collapsing_pieces`) do not move: the filter damps
        every mode of such a piece, so it would shrink it to a point and its curvature would grow
        without bound (a single voxel's octahedron of marching cubes keeps 5e-5 of its size
        after 20 iterations). (2) From the second iteration on, a vertex whose mean edge length
        falls below `HOLD_RING` (0.6) of its value after the first iteration is put back where
        it was before that iteration and does not move any more: a feature narrower than the
        pass band (a tube or sheet one voxel thick in a marching-cubes surface) shrinking onto
        its axis. Rule (2) makes the filter non-linear where it acts; elsewhere (and on every
        mesh where no ring shrinks so far, e.g. noise up to half an edge length on a sphere)
        it is the plain filter. False: the plain, linear filter everywhere.
        No effect with ``mu=0``.

    Returns
    -------
    (n, 3) float64
        The smoothed positions, a new array.

    Raises
    ------
    ValueError
        Naming the argument: bad ``iterations``, ``lam``, ``mu``, ``kpb`` (see `taubin_parameters`),
        ``weights`` or ``boundary``; `MeshError` (a ValueError) for a bad mesh.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.]])
    >>> f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> smooth(v, f, iterations=2).shape
    (4, 3)
    """
    import scipy.sparse as sp

    iterations = _iterations(iterations)
    lam, mu = taubin_parameters(lam, mu, kpb)
    op, a, b = _operator(vertices, faces, weights, boundary)
    v = np.array(as_vertices(vertices), dtype=np.float64, copy=True)
    if not (hold_collapsing and mu != 0):
        return apply(op, v, iterations, lam, mu, out=v)
    held = collapsing_pieces(op, 1.0 / lam + 1.0 / mu)
    if held.any():
        op = sp.diags((~held).astype(np.float64)) @ op  # their rows empty: they do not move
    return _apply_holding(op, v, a, b, iterations, lam, mu)


#: `smooth` holds a vertex (rule 2 of ``hold_collapsing``) once its mean edge length falls below
#: this fraction of its value after the first iteration.
HOLD_RING = 0.6


def _apply_holding(op: sp.csr_matrix, v: np.ndarray, a: np.ndarray, b: np.ndarray, iterations: int, lam: float, mu: float):
    """`apply` with rule (2) of `smooth`'s ``hold_collapsing``, in place on ``v``; ``(a, b)`` the
    mesh's undirected edges.

    The reference is each vertex's mean edge length after the first iteration, not before it:
    noise makes edges long and the first iteration removes most of it (f(k) < 0.62 for k >= 1),
    so a ring that shrinks then is noise going, while a feature below the pass band shrinks
    slowly and steadily (a tube of 4-8 vertices around: its radial mode has k of about 0.1-0.3,
    f(k) of 0.9-1.0 per iteration).
    """
    import scipy.sparse as sp

    n = len(v)
    ends = np.concatenate([a, b])
    count = np.maximum(np.bincount(ends, minlength=n), 1)
    # (n, e): the mean over a vertex's edges
    averaging = sp.csr_matrix((1.0 / count[ends], (ends, np.tile(np.arange(len(a)), 2))), shape=(n, len(a)))

    def mean_edge(w):
        columns = np.ascontiguousarray(w.T)  # one gather per coordinate: faster than w[a] - w[b]
        squared = np.zeros(len(a))
        for x in columns:
            d = x.take(a) - x.take(b)
            squared += d * d
        return averaging @ np.sqrt(squared)

    op = op.copy()
    row_of_entry = np.repeat(np.arange(n), np.diff(op.indptr))
    moving = np.ones(n, dtype=bool)
    reference = None
    for _ in range(iterations):
        before = None if reference is None else v.copy()
        v += lam * (op @ v)
        v += mu * (op @ v)
        if reference is None:
            reference = HOLD_RING * mean_edge(v)
            continue
        back = (mean_edge(v) < reference) & moving
        if back.any():  # back to where they were before this iteration, and held from now on
            v[back] = before[back]
            moving &= ~back
            op.data[back[row_of_entry]] = 0.0  # their rows empty: they do not move
    return v


#: Pieces of at most this many vertices are checked by `collapsing_pieces` (a dense eigenvalue
#: problem each); larger pieces of a surface have frequencies far below any k_PB of Taubin's range.
SMALL_PIECE = 500


def collapsing_pieces(op: sp.csr_matrix, kpb: float) -> np.ndarray:
    """(n,) bool: the vertices of the pieces the λ|μ filter of pass band ``kpb`` shrinks to a point.

    A piece is a connected block of the operator (vertices coupled through its non-zero
    weights). Its frequencies are the eigenvalues of its block of ``K = -op``; ``0`` is the
    piece's translation, which the filter keeps. When the next one lies above ``kpb`` every other
    mode is damped, ``|f(k)| < 1``, so after many iterations the piece is a point: the small
    closed pieces that marching cubes makes around isolated voxels are such pieces. Pieces of
    more than `SMALL_PIECE` vertices are not checked (never flagged).

    Parameters
    ----------
    op : (n, n) scipy.sparse.csr_matrix
        From `laplacian_operator`.
    kpb : float
        The pass-band frequency ``1/λ + 1/μ``.

    Returns
    -------
    (n,) bool
    """
    from scipy.sparse.csgraph import connected_components

    n = op.shape[0]
    _, label = connected_components(op, directed=False)
    size = np.bincount(label)
    out = np.zeros(n, dtype=bool)
    order = np.argsort(label, kind="stable")
    start = np.concatenate([[0], np.cumsum(size)])
    for piece in np.flatnonzero((size > 1) & (size <= SMALL_PIECE)):
        idx = order[start[piece] : start[piece + 1]]
        block = -op[idx][:, idx].toarray()
        if not block.any():  # a piece that does not move (fixed boundary)
            continue
        frequencies = np.sort(np.linalg.eigvals(block).real)
        if frequencies[1] > kpb:
            out[idx] = True
    return out


def apply(op: sp.csr_matrix, positions: np.ndarray, iterations: int, lam: float, mu: float, *, out=None) -> np.ndarray:
    """Run ``iterations`` λ|μ iterations of the operator ``op`` (from `laplacian_operator`).

    Parameters
    ----------
    op : (n, n) scipy.sparse.csr_matrix
    positions : (n, d) float64
        Any number of columns (coordinates, or a scalar field on the vertices).
    iterations : int
    lam, mu : float
        Already checked (see `taubin_parameters`); ``mu == 0`` skips the μ steps.
    out : (n, d) float64, optional
        Where to write the result (may be ``positions`` itself); a new array by default.

    Returns
    -------
    (n, d) float64
    """
    v = np.array(positions, dtype=np.float64, copy=True) if out is None else out
    if out is not None and out is not positions:
        v[...] = positions
    for _ in range(iterations):
        v += lam * (op @ v)
        if mu != 0:
            v += mu * (op @ v)
    return v
