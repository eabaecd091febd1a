"""`curvature`: the library's entry point — validate, compute normals, run one estimator.

The estimators are pure functions ``estimate(vertices, polygons, normals, **options)`` on
validated arrays, each in a module of its own; this module only checks the input, chooses the
vertex normals, calls the method and assembles a `Curvature`.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import MeshError, MeshWarning
from ..mesh.adjacency import snap_near_coincident, vertex_adjacency_indexed
from ..mesh.measure import fan_triangles
from ..mesh.normals import NORMAL_WEIGHTS, vertex_normals
from ..mesh.kernels import SMALL_FACE
from ..mesh.polygons import Polygons, as_polygons, as_vertices, repeats_a_vertex
from ..mesh.topology import Topology, analyse_validated, check_indexed, check_validated, minority_faces, orient_validated
from ..result import Curvature, Reason
from .registry import lookup, resolve_options

__all__ = ["curvature", "SAFE_EXTENT", "POLYGON_LIMIT"]

#: Meshes whose largest coordinate magnitude lies in this range are estimated as given; others in
#: a copy scaled by a power of two (exact) to a median edge of about 1, so that squares and
#: fourth powers of lengths (areas, normals' lengths) neither overflow nor underflow.
#: Method options measured in the unit of length (``corrected``'s ``radius``): scaled with the
#: vertices when the estimate runs in a scaled frame.
LENGTH_OPTIONS = ("radius",)
SAFE_EXTENT = (2.0**-64, 2.0**64)

#: Faces of more vertices than this are given to the estimators as the fan of triangles from their
#: first vertex (their normals still come from the whole face): "every vertex of a polygon a
#: neighbour of every other" is quadratic in the polygon's size.
POLYGON_LIMIT = 64

def curvature(
    vertices,
    faces=None,
    *,
    method: str = "taubin",
    normals="area",
    strict: bool = False,
    orient: bool = False,
    **options,
) -> Curvature:
    """Estimate the normal, principal curvatures and principal directions at every vertex.

    Parameters
    ----------
    vertices : (n, 3) array-like of real numbers, or a mesh object
        Vertex coordinates, any real dtype, computed in float64 (float32 input limits the
        accuracy to float32's: coordinates carry about 7 digits, so a mesh whose edges are
        1e-4 of its distance from the origin keeps about 3 digits of curvature). Or a
        ``trimesh.Trimesh``, ``pyvista.PolyData``, ``meshio.Mesh`` or ``nibabel`` ``GiftiImage`` (a
        surface) with ``faces`` omitted
        (see `curvtensor.io.interop`).
    faces : (m, 3) or (m, k) integer array-like, or a sequence of index sequences
        Triangles, k-gons, or mixed polygons, each listing vertex indices counter-clockwise seen
        from the side its normal points to (outward for closed surfaces); any integer dtype.
        Surfaces with boundary are fine. In a polygon every vertex is a neighbour of every
        other (the paper's "trivial extension"), and a face's normal and area come from its
        vector area.
    method : str
        ``"taubin"`` (default): Section 4 of Taubin (1995), unchanged. See `METHODS`.
    normals : {"area", "angle", "max"} or (n, 3) array-like
        Vertex normals: the paper's area-weighted normals (default), another weighting of
        `curvtensor.mesh.normals.vertex_normals`, or your own (normalized here; rows of zeros, NaN or
        infinity mark vertices without a normal). Curvature signs follow the normals.
    strict : bool
        Raise `MeshError` instead of issuing a `MeshWarning` for defects computed around.
    orient : bool
        First re-orient the faces consistently with `curvtensor.mesh.topology.orient`: each patch of
        faces connected through manifold edges made consistent, closed ones with outward normals
        (positive volume), open ones following the majority of their faces.
    **options
        Options of the method, e.g. ``rings`` and ``degree`` for ``"quadric"`` and ``"jet"``,
        ``ridge`` for ``"taubin-lsq"`` (see each method's ``estimate``). ``"taubin"`` has none.

    Returns
    -------
    Curvature
        Frozen per-vertex arrays (``k1 >= k2``; unit sphere with outward normals:
        ``k1 = k2 = 1``); ``valid`` is False, values NaN and ``reason`` set (see `Reason`)
        where nothing could be estimated or the estimate is meaningless: unreferenced
        vertices, vertices without normal or usable neighbour, vertices on an edge shared by
        three or more faces, and vertices on an edge whose two faces disagree in orientation.
        Other non-manifold vertices (sheets touching at a vertex, a T-junction) keep the
        paper's estimate over all their faces and are counted in the warning.

    Raises
    ------
    MeshError
        For input that is not a mesh (shapes, dtypes, non-finite coordinates, indices out of
        range, no faces), before any compiled code runs; with ``strict``, for any defect below.

    Warns
    -----
    MeshWarning
        Once, counting each kind of defect computed around: faces repeating a vertex (dropped),
        zero-area faces (no weight), vertices coinciding with a neighbour (the zero-length edge
        skipped), vertices nearly coinciding with one (an edge shorter than
        `curvtensor.mesh.adjacency.NEAR` = 1e-8 of the median edge at both ends: moved onto
        it, so that the edge is skipped likewise), unreferenced vertices, non-manifold edges
        and vertices, inconsistently oriented faces, and the vertices left without an estimate
        by `Reason` (``DEGENERATE`` where a method's system is singular or its faces are
        slivers to it). See ``docs/robustness.md``.

    Notes
    -----
    The topology check (`curvtensor.mesh.topology.check`) is linear in the mesh size and runs on
    every call. Meshes whose largest coordinate is outside `SAFE_EXTENT` are estimated in a
    copy scaled by an exact power of two (median edge about 1) and the curvatures scaled back,
    so that the unit of length does not matter (1e-150 ... 1e150). Faces of more than
    `POLYGON_LIMIT` vertices reach the method as the fan of triangles from their first vertex.
    Every step is linear in the input, whatever the valences and face sizes.

    Examples
    --------
    >>> import curvtensor as ct
    >>> s = ct.surfaces.icosphere(level=3, radius=2.0)
    >>> c = ct.curvature(s.vertices, s.faces)
    >>> bool(abs(c.mean - 0.5).max() < 1e-2)
    True
    """
    if faces is None:  # a trimesh.Trimesh, pyvista.PolyData, meshio.Mesh or nibabel GiftiImage
        from ..io.interop import as_arrays

        vertices, faces = as_arrays(vertices)
    V = as_vertices(vertices)
    P = as_polygons(faces, len(V))
    estimate = _method(method, options)
    if orient:
        P, _ = orient_validated(V, P)
    # Overflow (a far outlier's squared edges) and 0/0 are handled by the checks below, not
    # reported by numpy: only MeshError and MeshWarning leave this function.
    with np.errstate(all="ignore"):
        V, shift = _frame(V, P)
        V, near = snap_near_coincident(V, P)
        if shift:  # options that are lengths follow the frame (exact powers of two)
            options = {k: np.ldexp(v, -shift) if k in LENGTH_OPTIONS and v is not None else v for k, v in options.items()}
        topo, N, fields = _estimate(V, P, estimate, normals, options)
        if shift:  # back to the caller's unit of length: exact powers of two
            for key in ("k1", "k2"):  # (`Curvature.tensor` follows: it is computed from them)
                fields[key] = np.ldexp(fields[key], -shift)
        flags = fields.pop("flags", {})
        # a method may use normals of its own (``corrected`` averages them over its ball)
        used = fields.pop("normals", None)
        reason = _reasons(V, P, N, fields, topo, fields.pop("reason", None))
    defects = _defects(P, topo, near)
    if strict:
        _raise_defects(reason, defects)
    elif defects or not (reason == 0).all():
        _warn_defects(reason, defects)
    valid = reason == 0
    normals_out = N if used is None else used  # this call's own arrays (`_normals` copies the caller's)
    normals_out[~valid] = np.nan
    # the estimator gave values there; the topology check did not
    flagged = (reason == Reason.NON_MANIFOLD) | (reason == Reason.INCONSISTENT)
    if flagged.any():
        for value in fields.values():
            if isinstance(value, np.ndarray) and value.dtype.kind == "f" and value.shape[:1] == (len(V),):
                value[flagged] = np.nan
    return Curvature(normals=normals_out, valid=valid, reason=reason, method=method, flags=flags, **fields)


def _frame(V: np.ndarray, P: Polygons) -> tuple[np.ndarray, int]:
    """``(V 2^-e, e)``: the vertices in a frame whose median face-side length is about 1, or
    ``(V, 0)`` when the coordinates lie in `SAFE_EXTENT` (the common case: no copy). The
    median side (not the extent) sets the scale, so that one far outlier does not shrink the rest
    of the mesh out of range; the largest coordinate is kept below ``2^500`` (its squares finite)."""
    top = max(float(V.max()), -float(V.min()))  # no temporary array
    if top == 0.0 or SAFE_EXTENT[0] <= top <= SAFE_EXTENT[1]:
        return V, 0
    e0 = int(np.frexp(top)[1])
    W = np.ldexp(V, -e0)  # |coordinates| < 1: differences cannot overflow
    first = P.indices[P.offsets[:-1]] if not P.size else P.as_array()[:, 0]
    second = P.indices[P.offsets[:-1] + 1] if not P.size else P.as_array()[:, 1]
    side = np.abs(W[second] - W[first]).max(axis=1)  # the max norm: no squares, no underflow
    side = side[side > 0.0]
    e = e0 + (int(np.frexp(np.median(side))[1]) if len(side) else 0)
    e = max(e, e0 - 500)  # and the largest coordinate below 2^500: its squares stay finite
    return (np.ldexp(V, -e), e) if e else (V, 0)


def _for_estimators(P: Polygons) -> Polygons:
    """``P`` itself, or without the faces of more than `SMALL_FACE` vertices that repeat a vertex
    (every face repeating a vertex is dropped; `vector_area` searches only the smaller ones), and
    with every face of more than `POLYGON_LIMIT` vertices replaced by its fan of triangles
    (appended after the other faces)."""
    if 0 < P.size <= SMALL_FACE:
        return P
    sizes = P.sizes
    if not (sizes > SMALL_FACE).any():
        return P
    P = P.select(~repeats_a_vertex(P))
    sizes = P.sizes
    large = sizes > POLYGON_LIMIT
    if not large.any():
        return P
    kept = P.select(~large)
    fan = fan_triangles(P.select(large))
    sizes = np.concatenate([kept.sizes, np.full(len(fan), 3)])
    offsets = np.zeros(len(sizes) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    size = 3 if (sizes == 3).all() else 0
    return Polygons(offsets, np.concatenate([kept.indices, fan.ravel()]).astype(np.int64), size)


def _method(name: str, options: dict):
    resolve_options(name, options)  # names the unknown options
    return lookup(name)


def _estimate(V: np.ndarray, P: Polygons, estimate, normals, options: dict):
    """``(topology, normals, fields)``: the topology check, the vertex normals and the method's
    fields, computed on validated arrays.

    Faces of one size (triangles, quads) get the vertex-to-corner index of
    `curvtensor.mesh.topology.check_indexed`, built once by the topology check; the paper's
    method then gathers through it (`taubin.estimate_indexed`: its normals, tensor and
    principal values in one pass over the vertices on every core, no accumulator), and the
    other methods' area normals likewise; ``quadric`` and ``jet`` read their neighbours through
    it too (`curvtensor.mesh.adjacency.vertex_adjacency_indexed`), and ``meyer`` on triangles
    gathers its sums through it, with the check's boundary vertices. Same values to the last bit as
    the face loops, whatever the number of threads."""
    Q = _for_estimators(P)
    if not P.size or Q is not P:  # mixed polygons, or faces the methods get as fans
        topo = check_validated(V, P, len(V))
        N = _normals(V, P, normals)
        return topo, N, estimate(V, Q, N, **options)
    from . import taubin

    topo, corners = check_indexed(V, P, len(V))
    if estimate is taubin.estimate and not options:
        given = None if isinstance(normals, str) and normals == "area" else _normals(V, P, normals)
        N, fields = taubin.estimate_indexed(V, P, corners, given)
        return topo, N, fields
    N = _normals(V, P, normals, corners)
    from . import meyer, quadric

    if estimate is meyer.estimate and P.size == 3:  # its sums gathered through the index, its boundary the check's
        return topo, N, meyer.estimate_indexed(V, P, N, corners, topo.on_boundary_edge, **options)

    if estimate is quadric.estimate or estimate is quadric.estimate_jet:  # their neighbours from the index
        adjacency = vertex_adjacency_indexed(P, corners, topo.zero_area_faces)
        del corners
        if estimate is quadric.estimate_jet:
            options = {"degree": quadric.JET_DEGREE, **options}
        return topo, N, quadric.estimate_indexed(V, P, N, adjacency, **options)
    del corners
    return topo, N, estimate(V, P, N, **options)


def _normals(V: np.ndarray, P: Polygons, normals, corners=None) -> np.ndarray:
    if isinstance(normals, str):
        return vertex_normals(V, P, weighting=normals, corners=corners)
    try:
        N = np.array(normals, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"normals must be one of {NORMAL_WEIGHTS} or an (n, 3) array") from None
    if N.shape != V.shape:
        raise MeshError(f"normals must have the shape of vertices {V.shape}, got {N.shape}")
    length = np.linalg.norm(N, axis=1)
    ok = np.isfinite(length) & (length > 0)
    N[ok] /= length[ok, None]
    N[~ok] = 0.0
    return np.ascontiguousarray(N)


def _reasons(
    V: np.ndarray, P: Polygons, N: np.ndarray, fields: dict, topo: Topology, method_reason: np.ndarray | None
) -> np.ndarray:
    """(n,) uint8 `Reason` codes: the method's NaN vertices by cause (its own codes where it
    gives them), then the vertices the topology check flags (non-manifold, on an
    inconsistently oriented edge). A value that overflowed (``k1`` or ``k2`` infinite) is no
    estimate either: every field is set to NaN there, with `Reason.DEGENERATE`."""
    reason = np.zeros(len(V), dtype=np.uint8)
    k1, k2 = fields["k1"], fields["k2"]
    inf = np.isinf(k1) | np.isinf(k2)
    if inf.any():
        for value in fields.values():
            if isinstance(value, np.ndarray) and value.dtype.kind == "f" and value.shape[:1] == (len(V),):
                value[inf] = np.nan
        method_reason = np.zeros(len(V), dtype=np.uint8) if method_reason is None else method_reason.copy()
        method_reason[inf] = Reason.DEGENERATE
    bad = np.isnan(k1) | np.isnan(k2)
    if bad.any():
        no_normal = ~np.any(N != 0.0, axis=1)
        reason[bad] = Reason.UNDEFINED
        reason[bad & ~no_normal] = Reason.NO_NEIGHBOURS
        if method_reason is not None:
            own = bad & (method_reason != 0)
            reason[own] = method_reason[own]
        reason[bad & no_normal] = Reason.NO_NORMAL
        # Faces that repeat a vertex are dropped: they refer to nothing.
        reason[bad & topo.unreferenced_vertices] = Reason.UNREFERENCED
    if topo.inconsistent_edges:
        reason[~bad & topo.on_inconsistent_edge] = Reason.INCONSISTENT
    if topo.non_manifold_edges:
        reason[~bad & topo.on_non_manifold_edge] = Reason.NON_MANIFOLD
    return reason


def _defects(P: Polygons, topo: Topology, near: np.ndarray) -> list[tuple[int, str, str]]:
    """The defects computed around: (count, singular, plural) for each kind present."""
    kinds = [
        (np.count_nonzero(topo.repeating_faces), "face repeating a vertex (dropped)", "faces repeating a vertex (dropped)"),
        (np.count_nonzero(topo.zero_area_faces), "zero-area face (no weight)", "zero-area faces (no weight)"),
        (
            np.count_nonzero(topo.coincident_vertices & ~near),
            "vertex coinciding with a neighbour (zero-length edges skipped)",
            "vertices coinciding with a neighbour (zero-length edges skipped)",
        ),
        (
            np.count_nonzero(near),
            "vertex nearly coinciding with a neighbour (moved onto it, the edge skipped)",
            "vertices nearly coinciding with a neighbour (moved onto it, the edge skipped)",
        ),
        (np.count_nonzero(topo.unreferenced_vertices), "unreferenced vertex", "unreferenced vertices"),
        (topo.non_manifold_edges, "non-manifold edge (3+ faces)", "non-manifold edges (3+ faces)"),
        (np.count_nonzero(topo.non_manifold), "non-manifold vertex", "non-manifold vertices"),
    ]
    n = topo.n_faces - np.count_nonzero(topo.repeating_faces)  # the faces kept
    if topo.boundary_edges and n > 1:
        sides = P.size * n if P.size else int(P.sizes[~topo.repeating_faces].sum())
        if topo.boundary_edges == sides:
            # every edge is used by one face only: no face has a neighbour, every estimate is 0
            soup = "sharing no edge with another (a triangle soup? merge coincident vertices)"
            kinds.append((n, f"face {soup}", f"faces {soup}"))
    if topo.inconsistent_edges:
        # the fewest faces whose reversal makes the orientation consistent (a breadth-first
        # search, run only when some edge is inconsistent)
        full = analyse_validated(None, P, topo.n_vertices)
        kinds.append(
            (
                int(minority_faces(full).sum()),
                "inconsistently oriented face (pass orient=True)",
                "inconsistently oriented faces (pass orient=True)",
            )
        )
        kinds.append((int((~full.patches.orientable).sum()), "non-orientable patch", "non-orientable patches"))
    return [kind for kind in kinds if kind[0]]


def _summary(reason: np.ndarray, defects: list | None = None) -> str:
    parts = []
    if defects:
        parts.append("mesh defects: " + ", ".join(f"{n} {one if n == 1 else many}" for n, one, many in defects))
    bad = int((reason != 0).sum())
    if bad:
        counts = np.bincount(reason, minlength=len(Reason))
        kinds = [f"{counts[r]} {r.name.lower().replace('_', ' ')}" for r in Reason if r and counts[r]]
        noun = "vertex has" if bad == 1 else "vertices have"
        parts.append(f"{bad} {noun} no estimate ({', '.join(kinds)}); {'its' if bad == 1 else 'their'} values are NaN")
    return "; ".join(parts)


def _warn_defects(reason: np.ndarray, defects: list | None = None) -> None:
    warnings.warn(_summary(reason, defects), MeshWarning, stacklevel=3)


def _raise_defects(reason: np.ndarray, defects: list | None = None) -> None:
    if defects or not (reason == 0).all():
        raise MeshError(_summary(reason, defects) + " (strict=True)")
