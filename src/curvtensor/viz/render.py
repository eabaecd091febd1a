"""Pictures of a mesh coloured by a curvature field (matplotlib's Agg canvas, without pyplot).

`render` draws one PNG: the faces projected orthographically from a chosen view, painted back to
front (painter's algorithm, no GPU or display needed), each face coloured by the mean of its
corners' values and lightly shaded by the angle of its normal to the view, with a colour bar.
Optionally the principal directions are drawn as short line crosses (``d1`` dark, ``d2`` light) at
a sample of the visible vertices.

Colour limits come from percentiles, so that a few extreme vertices (at creases, at mesh defects)
do not wash out the picture; values beyond the limits take the end colours and the colour bar
shows arrows. Signed fields (``k1, k2, mean, gaussian, shape_index``) use a diverging map centred
at zero (red where the surface bends away from its normal — convex, with outward normals — blue
where it bends towards it); ``curvedness`` (>= 0) a sequential one. Vertices without an estimate
(NaN) are grey.

`load_fields` reads a file written by ``curvtensor compute`` back (PLY, VTK, VTU: named vertex
properties; NPZ; through `curvtensor.io.files.read_with_result`) or, for a plain mesh, computes
the curvature.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import MeshError
from ..result import SCALARS, SIGNED

__all__ = ["FIELDS", "SIGNED", "load_fields", "fields_of", "color_limits", "render"]

#: Scalar fields `render` and ``curvtensor view`` can show (`curvtensor.result.SCALARS`).
FIELDS = tuple(SCALARS)
#: Units of each field, for labels.
UNITS = SCALARS

def fields_of(result) -> dict[str, np.ndarray]:
    """The fields of a `curvtensor.Curvature` as `load_fields` returns them."""
    out = result.as_dict(tensor=False)
    del out["reason"]
    return out


def load_fields(path, *, compute: bool = True):
    """Read a mesh and its curvature fields.

    Parameters
    ----------
    path : str or Path
        A file written by ``curvtensor compute`` / `curvtensor.io.save` (``.ply``, ``.vtk``,
        ``.vtu`` with per-vertex properties ``k1 k2 d1x ... valid``, or ``.npz``), or a plain
        mesh of any format `curvtensor.load` reads.
    compute : bool
        For a plain mesh, compute the curvature (default); with False, raise instead.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, k) int64 or `curvtensor.Polygons` (mixed sizes)
    fields : dict
        ``k1, k2, mean, gaussian, shape_index, curvedness`` (n,) float64, ``d1, d2, normals``
        (n, 3) float64 (NaN when the file has no directions), ``valid`` (n,) bool. Derived
        fields are computed from ``k1, k2``.
    computed : bool
        True when the curvature was computed here rather than read.
    """
    import warnings

    from ..io import files as io

    V, F, result = io.read_with_result(path)  # the file parsed once
    if result is None:
        if not compute:
            raise MeshError(f"{path}: the file has no curvature fields (k1, k2)")
        from ..estimators.estimate import curvature

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return V, F, fields_of(curvature(V, F)), True
    return V, F, fields_of(result), False


def color_limits(values, field: str, *, percentile: float = 98.0) -> tuple[float, float]:
    """``(vmin, vmax)`` for a field: symmetric ``±p`` for signed fields, where ``p`` is the
    ``percentile`` of ``|values|``; ``(0, p)`` for curvedness; ``(-1, 1)`` for the shape index.
    NaN values are ignored; a field that is all zero or NaN gets ``(-1, 1)`` (or ``(0, 1)``)."""
    if not 0 < percentile <= 100:
        raise ValueError(f"percentile must be in (0, 100], got {percentile}")
    if field == "shape_index":
        return -1.0, 1.0
    v = np.asarray(values, dtype=np.float64)
    v = np.abs(v[np.isfinite(v)])
    p = float(np.percentile(v, percentile)) if len(v) else 0.0
    if not p > 0:
        p = 1.0
    return (0.0, p) if field not in SIGNED else (-p, p)


def view_rotation(elev: float, azim: float) -> np.ndarray:
    """Rows: screen right, screen up, towards the viewer (as matplotlib's 3-D view)."""
    e, a = np.radians(elev), np.radians(azim)
    toward = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    up0 = np.array([0.0, 0.0, 1.0]) if abs(np.sin(e)) < 0.999 else np.array([-np.cos(a), -np.sin(a), 0.0])
    right = np.cross(up0, toward)
    right /= np.linalg.norm(right)
    up = np.cross(toward, right)
    return np.stack([right, up, toward])


def _visible_vertices(P2: np.ndarray, depth: np.ndarray, normals_z: np.ndarray, tol: float, cells: int = 160):
    """(n,) bool: vertices facing the viewer and not behind others (a coarse point z-buffer)."""
    lo, hi = P2.min(axis=0), P2.max(axis=0)
    span = max(float((hi - lo).max()), 1e-300)
    ij = np.minimum(((P2 - lo) / span * cells).astype(np.int64), cells - 1)
    cell = ij[:, 0] * cells + ij[:, 1]
    front = np.full(cells * cells, -np.inf)
    np.maximum.at(front, cell, depth)
    return (depth >= front[cell] - tol) & (normals_z > 0.05)


def render(
    vertices,
    faces,
    values,
    path,
    *,
    field: str = "mean",
    directions: tuple | None = None,
    normals=None,
    elev: float = 20.0,
    azim: float = -60.0,
    percentile: float = 98.0,
    limits: tuple[float, float] | None = None,
    cmap: str | None = None,
    title: str | None = None,
    size: tuple[float, float] = (8.0, 6.0),
    dpi: int = 100,
    max_crosses: int = 1500,
) -> Path:
    """Draw the mesh coloured by ``values`` into a PNG.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : faces as accepted by `curvtensor.curvature` (polygons are drawn as fans)
    values : (n,) float
        The per-vertex field; NaN is drawn grey. A face takes the mean of its corners.
    path : str or Path
        The PNG to write (atomically).
    field : str
        The field's name, for the colour map choice (see `SIGNED`), the limits and the label.
    directions : (d1, d2), each (n, 3) float, optional
        Principal directions to draw as crosses (``d1`` dark, ``d2`` light; each arm about 0.4
        mean edge lengths), at up to ``max_crosses`` visible vertices. Needs outward ``normals``
        (n, 3) to tell visible vertices; without them every vertex counts as facing the viewer.
    elev, azim : float
        View direction in degrees, as matplotlib's 3-D axes.
    percentile : float
        Colour limits from this percentile of ``|values|`` (see `color_limits`); ignored when
        ``limits`` is given.
    cmap : str, optional
        A matplotlib colour map; default ``"RdBu_r"`` for signed fields, ``"viridis"`` otherwise.
    size, dpi
        Figure size in inches and resolution.

    Returns
    -------
    Path
        The written file.
    """
    import matplotlib
    from matplotlib import colors as mcolors
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.figure import Figure

    from ..io.atomic import atomic_path
    from ..mesh.measure import fan_triangles, mean_edge_length
    from ..mesh.polygons import as_polygons, as_vertices

    V = as_vertices(vertices)
    P = as_polygons(faces, len(V))
    f = np.asarray(values, dtype=np.float64).reshape(-1)
    if len(f) != len(V):
        raise ValueError(f"values must have one entry per vertex ({len(V)}), got {len(f)}")
    vmin, vmax = limits if limits is not None else color_limits(f, field, percentile=percentile)
    if not vmin < vmax:
        raise ValueError(f"limits must be increasing, got {(vmin, vmax)}")
    if cmap is None:
        cmap = "RdBu_r" if field in SIGNED else "viridis"
    colormap = matplotlib.colormaps[cmap]
    norm = mcolors.TwoSlopeNorm(0.0, vmin, vmax) if vmin < 0 < vmax else mcolors.Normalize(vmin, vmax)

    R = view_rotation(elev, azim)
    centre = 0.5 * (V.min(axis=0) + V.max(axis=0))
    Q = (V - centre) @ R.T  # x right, y up, z towards the viewer
    tri = fan_triangles(P)
    corners = Q[tri]  # (t, 3, 3)
    order = np.argsort(corners[:, :, 2].mean(axis=1), kind="stable")  # far faces first
    tri, corners = tri[order], corners[order]
    face_value = f[tri].mean(axis=1)
    rgba = colormap(norm(np.nan_to_num(face_value, nan=0.0)))
    rgba[~np.isfinite(face_value)] = (0.6, 0.6, 0.6, 1.0)
    n = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(n, axis=1)
    cos = np.abs(n[:, 2]) / np.where(length > 0, length, 1.0)
    rgba[:, :3] *= (0.55 + 0.45 * cos)[:, None]  # light from the viewer, two-sided

    # a Figure of its own with an Agg canvas: no pyplot, so the caller's backend and figure
    # list are untouched, and nothing is left open when saving fails
    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0.02, 0.04, 0.78, 0.88])
    ax.add_collection(PolyCollection(corners[:, :, :2], facecolors=rgba, edgecolors=rgba, linewidths=0.25))
    lo, hi = Q[:, :2].min(axis=0), Q[:, :2].max(axis=0)
    pad = 0.04 * max(float((hi - lo).max()), 1e-12)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()

    if directions is not None:
        d1, d2 = (np.asarray(d, dtype=np.float64).reshape(len(V), 3) for d in directions)
        h = 0.4 * mean_edge_length(V, P)
        nz = np.ones(len(V)) if normals is None else np.asarray(normals, dtype=np.float64).reshape(-1, 3) @ R[2]
        ok = _visible_vertices(Q[:, :2], Q[:, 2], np.nan_to_num(nz, nan=-1.0), tol=2.5 * h)
        ok &= np.isfinite(d1).all(axis=1) & np.isfinite(d2).all(axis=1)
        idx = np.flatnonzero(ok)
        if len(idx) > max_crosses:
            idx = idx[np.linspace(0, len(idx) - 1, max_crosses).astype(np.int64)]
        for d, colour in ((d1, "0.05"), (d2, "0.95")):
            a = (Q[idx] - h * (d[idx] @ R.T))[:, :2]
            b = (Q[idx] + h * (d[idx] @ R.T))[:, :2]
            ax.add_collection(LineCollection(np.stack([a, b], axis=1), colors=colour, linewidths=0.7))

    beyond_hi = np.nanmax(f) > vmax if np.isfinite(f).any() else False
    beyond_lo = np.nanmin(f) < vmin if np.isfinite(f).any() else False
    extend = {(True, True): "both", (True, False): "min", (False, True): "max"}.get((bool(beyond_lo), bool(beyond_hi)), "neither")
    cax = fig.add_axes([0.84, 0.15, 0.03, 0.7])
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=colormap), cax=cax, extend=extend)
    bar.set_label(f"{field} ({UNITS.get(field, '')})")
    if title is None:
        invalid = int((~np.isfinite(f)).sum())
        title = f"{field}: {len(V)} vertices" + (f", {invalid} without a value (grey)" if invalid else "")
    fig.suptitle(title, fontsize=10)
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    return path
