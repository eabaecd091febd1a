"""The paper's implicit surface (Section 6, Figure 4): the function ``f`` with its exact
gradient and Hessian, the fixed grid rotations of surfaces B and C, the line search that puts
points on ``f = 0``, and `implicit`, which samples ``f`` on a grid, extracts ``f = 0`` by
scikit-image's marching cubes and moves the vertices onto it; and `ellipsoid_isosurface`, the
ellipsoid of issue 13 through marching cubes (its binary mask or its smooth field)."""

from __future__ import annotations

import numpy as np

from ..mesh import weld as _weld_module  # `implicit` has an option named weld
from .record import Surface, from_shape_operator
from .shape import implicit_curvature

__all__ = [
    "paper_f", "paper_f_gradient", "paper_f_hessian", "IMPLICIT_ROTATIONS", "line_search", "implicit",
    "ellipsoid_isosurface",
]  # fmt: skip


def _bump_terms(p: np.ndarray):
    """The two terms ``exp(-q1^2 - q2^2)`` of the paper's f with q's gradients and Hessians."""
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    zero = np.zeros_like(x)
    # term 1: q1 = (x - 1/2)^2 + y^2 - 1/4, q2 = z^2 / 4
    a = (x - 0.5) ** 2 + y**2 - 0.25
    ga = np.stack([2 * (x - 0.5), 2 * y, zero], 1)
    Ha = np.diag([2.0, 2.0, 0.0])
    b = z**2 / 4
    gb = np.stack([zero, zero, z / 2], 1)
    Hb = np.diag([0.0, 0.0, 0.5])
    # term 2: q1 = (x + 1/2)^2 + z^2 - 1/4, q2 = y^2 / 4
    c = (x + 0.5) ** 2 + z**2 - 0.25
    gc = np.stack([2 * (x + 0.5), zero, 2 * z], 1)
    Hc = np.diag([2.0, 0.0, 2.0])
    d = y**2 / 4
    gd = np.stack([zero, y / 2, zero], 1)
    Hd = np.diag([0.0, 0.5, 0.0])
    return [(a, ga, Ha, b, gb, Hb), (c, gc, Hc, d, gd, Hd)]


def paper_f(p) -> np.ndarray:
    """The paper's implicit function (Section 6), positive inside the surface.

    ``f = exp(-((x-1/2)^2 + y^2 - 1/4)^2 - (z^2/4)^2) + exp(-((x+1/2)^2 + z^2 - 1/4)^2 - (y^2/4)^2)
    - 0.1``.

    Parameters
    ----------
    p : (n, 3) or (..., 3) float
        Points.

    Returns
    -------
    (n,) or (...,) float64
    """
    p = np.asarray(p, dtype=np.float64)
    shape = p.shape[:-1]
    q = p.reshape(-1, 3)
    out = -0.1 + sum(np.exp(-(a**2) - b**2) for a, _, _, b, _, _ in _bump_terms(q))
    return out.reshape(shape)


def paper_f_gradient(p) -> np.ndarray:
    """(n, 3) float64: the exact gradient of `paper_f` at (n, 3) points."""
    p = np.asarray(p, dtype=np.float64).reshape(-1, 3)
    g = np.zeros_like(p)
    for a, ga, _, b, gb, _ in _bump_terms(p):
        e = np.exp(-(a**2) - b**2)
        g += e[:, None] * (-2 * a[:, None] * ga - 2 * b[:, None] * gb)
    return g


def paper_f_hessian(p) -> np.ndarray:
    """(n, 3, 3) float64: the exact Hessian of `paper_f` at (n, 3) points.

    For ``e = exp(-a^2 - b^2)``: ``grad e = e s`` with ``s = -2 a grad a - 2 b grad b`` and
    ``Hess e = e (s s^t - 2 grad a grad a^t - 2 a Hess a - 2 grad b grad b^t - 2 b Hess b)``.
    """
    p = np.asarray(p, dtype=np.float64).reshape(-1, 3)
    H = np.zeros((len(p), 3, 3))
    for a, ga, Ha, b, gb, Hb in _bump_terms(p):
        e = np.exp(-(a**2) - b**2)
        s = -2 * a[:, None] * ga - 2 * b[:, None] * gb
        inner = (
            s[:, :, None] * s[:, None, :]
            - 2 * ga[:, :, None] * ga[:, None, :]
            - 2 * a[:, None, None] * Ha
            - 2 * gb[:, :, None] * gb[:, None, :]
            - 2 * b[:, None, None] * Hb
        )
        H += e[:, None, None] * inner
    return H


def _rotation_from_seed(seed: int) -> np.ndarray:
    """A uniformly random rotation matrix (scipy's ``Rotation.random``) for a seed."""
    from scipy.spatial.transform import Rotation

    return Rotation.random(random_state=seed).as_matrix()


#: The fixed grid rotations of the paper's surfaces B and C, as unit quaternions (x, y, z, w),
#: None for the identity (docs/reproduction.md). They are scipy's ``Rotation.random`` for seeds 0
#: and 18, written out so they do not depend on scipy's generator. B (seed 0) has 1.061 x the
#: vertices of A, as the paper's 6198 / 5842; C (seed 18) has the fewest vertices among seeds
#: 0-39, 1.019 x A (no rotation tried gave fewer than A; the paper's C has 0.987 x A).
IMPLICIT_ROTATIONS: dict[str, tuple[float, float, float, float] | None] = {
    "A": None,
    "B": (0.5799686609772982, 0.13155995106814494, 0.3217803368403166, 0.7367399448801996),
    "C": (0.03607680121579069, 0.9948009967761351, -0.06126869576636169, 0.07290808011690812),
}


def _rotation_from_quaternion(q) -> np.ndarray:
    """(3, 3) rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def line_search(p0: np.ndarray, *, tol: float = 1e-13, max_iter: int = 50) -> np.ndarray:
    """Move each point onto ``f = 0`` along the line through it in the direction of
    ``grad f(p0)``: Newton's method on ``t -> f(p0 + t g)``, bisection where Newton fails.

    Parameters
    ----------
    p0 : (n, 3) float
        Points near ``f = 0`` (within about 0.1 along the gradient), where ``grad f != 0``.
    tol : float
        Newton stops when every step is below ``tol`` (length units).
    max_iter : int
        Newton steps at the most (each clipped to 0.1).

    Returns
    -------
    (n, 3) float64
        The foot points, ``|f| <= 1e-10`` at each.

    Raises
    ------
    RuntimeError
        No sign change of ``f`` within distance 1 along the line (never seen for the vertices
        of `implicit`).
    """
    g = paper_f_gradient(p0)
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    t = np.zeros(len(p0))
    for _ in range(max_iter):
        p = p0 + t[:, None] * g
        val = paper_f(p)
        slope = np.einsum("ij,ij->i", paper_f_gradient(p), g)
        step = np.where(np.abs(slope) > 1e-12, val / np.where(slope == 0, 1.0, slope), 0.0)
        step = np.clip(step, -0.1, 0.1)
        t = t - step
        if np.max(np.abs(step)) < tol:
            break
    p = p0 + t[:, None] * g
    bad = np.abs(paper_f(p)) > 1e-10
    if bad.any():  # fall back to bisection on a bracket around the start (never seen so far)
        for k in np.flatnonzero(bad):
            p[k] = _bisect(p0[k], g[k])
    return p


def _bisect(p0: np.ndarray, g: np.ndarray) -> np.ndarray:
    f0 = paper_f(p0[None])[0]
    h = 1e-3
    while h < 1.0:
        for s in (h, -h):
            if np.sign(paper_f((p0 + s * g)[None])[0]) != np.sign(f0):
                lo, hi = 0.0, s
                for _ in range(200):
                    mid = 0.5 * (lo + hi)
                    if np.sign(paper_f((p0 + mid * g)[None])[0]) == np.sign(f0):
                        lo = mid
                    else:
                        hi = mid
                return p0 + 0.5 * (lo + hi) * g
        h *= 2
    raise RuntimeError("line search found no zero of f near a marching-cubes vertex")


def implicit(
    name: str = "A",
    resolution: int = 51,
    *,
    rotation: np.ndarray | int | str | None = "default",
    half_width: float = 3.0,
    grid: str = "nodes",
    method: str = "lewiner",
    allow_degenerate: bool = False,
    weld: bool = True,
    project: bool = True,
    mask: bool = False,
) -> Surface:
    """The paper's implicit surface ``f = 0`` by marching cubes and a line search (Figure 4).

    ``f`` (`paper_f`) is sampled on a grid over the cube ``[-h, h]^3`` (``h = half_width = 3``),
    possibly rotated; scikit-image's marching cubes extracts ``f = 0``; each vertex is then moved
    onto ``f = 0`` along the line through it in the direction of ``grad f`` (Newton's method,
    ``|f| < 1e-10`` after). Ground truth comes from the exact gradient and Hessian of ``f``.

    Parameters
    ----------
    name : {"A", "B", "C"} or str
        ``"A"``: the grid aligned with the axes; ``"B"``, ``"C"``: the fixed rotations of
        `IMPLICIT_ROTATIONS` (unless ``rotation`` is given).
    resolution : int
        With ``grid="nodes"``, the number of grid nodes per axis (51 nodes = 50 cells of 0.12);
        with ``grid="cells"``, the number of cells (51 cells = 52 nodes).
    rotation : (3, 3) float, int seed, None, or "default"
        Rotation of the grid: the cube's point ``q`` is sampled at ``R q``. An int is a seed for
        scipy's uniformly random ``Rotation.random``; None is the identity; "default" uses
        `IMPLICIT_ROTATIONS[name]` (identity for names not in it).
    method : {"lewiner", "lorensen"}
        scikit-image's marching-cubes variant.
    allow_degenerate : bool
        Passed to scikit-image: keep zero-area triangles.
    weld : bool
        Merge vertices with equal coordinates (the Lorensen variant emits one per face corner).
    project : bool
        Do the paper's line search (False leaves the marching-cubes vertices, which lie off the
        surface by O(h^2); their ground truth is then that of the line-search foot point).
    mask : bool
        Extract level 0.5 of the binary volume ``f > 0`` (0/1) instead of ``f = 0``: the
        staircase surface of a segmentation. The vertices are then left where marching cubes puts
        them (``project`` is ignored), off the surface by up to a voxel; their ground truth is that
        of the line-search foot point.

    Returns
    -------
    Surface
        Closed, outward normals ``N = -grad f / |grad f|`` (f is positive inside),
        shape operator ``K = -P Hess(f) P / |grad f|``.
    """
    from skimage import measure

    if isinstance(rotation, str) and rotation == "default":
        q = IMPLICIT_ROTATIONS.get(name)
        rotation = None if q is None else _rotation_from_quaternion(q)
    if rotation is None:
        Rm = np.eye(3)
    elif isinstance(rotation, (int, np.integer)):
        Rm = _rotation_from_seed(int(rotation))
    else:
        Rm = np.asarray(rotation, dtype=np.float64)
        if Rm.shape != (3, 3) or not np.allclose(Rm @ Rm.T, np.eye(3), atol=1e-9):
            raise ValueError("rotation must be a (3, 3) orthogonal matrix, an int seed or None")
        if np.linalg.det(Rm) < 0:
            raise ValueError("rotation must be proper (det = +1)")
    if grid == "nodes":
        nodes = int(resolution)
    elif grid == "cells":
        nodes = int(resolution) + 1
    else:
        raise ValueError(f"grid must be 'nodes' or 'cells', got {grid!r}")
    if nodes < 3:
        raise ValueError(f"resolution too small: {resolution}")
    axis = np.linspace(-half_width, half_width, nodes)
    spacing = axis[1] - axis[0]
    q = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    vol = paper_f(q @ Rm.T).reshape(nodes, nodes, nodes)
    level = 0.0
    if mask:
        vol, level, project = (vol > 0).astype(np.float64), 0.5, False
    verts, faces, _, _ = measure.marching_cubes(
        vol, level=level, spacing=(spacing,) * 3, method=method, allow_degenerate=allow_degenerate
    )
    verts = verts.astype(np.float64) - half_width
    faces = faces.astype(np.int64)
    if weld:
        verts, faces = _weld_module.weld(verts, faces, drop_zero_area=False)
    used = np.zeros(len(verts), dtype=bool)
    used[faces.ravel()] = True
    if not used.all():
        remap = np.cumsum(used) - 1
        verts, faces = verts[used], remap[faces]
    p = verts @ Rm.T
    foot = line_search(p)
    if project:
        p = foot
    N, K = implicit_curvature(paper_f_gradient(foot), paper_f_hessian(foot), outward="descent")
    # marching cubes orientation depends on its gradient_direction convention: make it outward
    corners = p[faces]
    fn = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])  # area vectors
    if np.einsum("ij,ij->", fn, N[faces].sum(axis=1)) < 0:
        faces = faces[:, ::-1].copy()
    return from_shape_operator(f"implicit {name}" + (" mask" if mask else ""), p, faces, N, K)


def ellipsoid_isosurface(
    n: int = 40, *, axes=(1.0, 0.7, 0.5), half_width: float = 1.2, mask: bool = True
) -> Surface:
    """The ellipsoid ``sum x_i^2 / a_i^2 = 1`` through marching cubes on ``n^3`` nodes over
    ``[-half_width, half_width]^3`` (issue 13's construction: semi-axes 1, 0.7, 0.5).

    Parameters
    ----------
    n : int, >= 3
        Grid nodes per axis (voxel ``2 half_width / (n - 1)``).
    axes : (3,) positive floats
        The semi-axes ``a_i``, each below ``half_width``.
    half_width : float
    mask : bool
        True (default): level 0.5 of the 0/1 volume ``sum x_i^2 / a_i^2 < 1`` (a segmentation's
        staircase); False: level 0 of the smooth field ``1 - sum x_i^2 / a_i^2``.

    Returns
    -------
    Surface
        The vertices of `curvtensor.io.volume.isosurface` (closed, outward), left where marching
        cubes puts them; the exact normals and curvature are those of the ellipsoid's closest
        point to each vertex (``x_i = a_i^2 p_i / (a_i^2 + t)``, ``t`` by bisection).
    """
    from ..io.volume import isosurface

    a = np.asarray(axes, dtype=np.float64)
    if a.shape != (3,) or not (a > 0).all() or not (a < half_width).all() or int(n) != n or n < 3:
        raise ValueError(f"need 3 positive axes below half_width and n >= 3, got axes={axes}, half_width={half_width}, n={n}")
    t = np.linspace(-half_width, half_width, int(n))
    h = t[1] - t[0]
    x, y, z = np.meshgrid(t, t, t, indexing="ij")
    g = (x / a[0]) ** 2 + (y / a[1]) ** 2 + (z / a[2]) ** 2 - 1.0
    A = np.diag([h, h, h, 1.0])
    A[:3, 3] = -half_width
    V, F = isosurface((g < 0).astype(np.float64), 0.5, affine=A) if mask else isosurface(-g, 0.0, affine=A)
    a2 = a**2
    lo = np.full(len(V), -a2.min() * (1 - 1e-12))
    hi = np.full(len(V), 3.0 * half_width**2)  # sum a_i^2 p_i^2 / (a_i^2 + t)^2 < 1 there
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        above = (a2 * V**2 / (a2 + mid[:, None]) ** 2).sum(axis=1) > 1.0
        lo, hi = np.where(above, mid, lo), np.where(above, hi, mid)
    foot = a2 * V / (a2 + 0.5 * (lo + hi)[:, None])
    N, K = implicit_curvature(2 * foot / a2, np.broadcast_to(np.diag(2 / a2), (len(V), 3, 3)))
    name = f"ellipsoid {'mask' if mask else 'isosurface'} {int(n)}"
    return from_shape_operator(name, V, F, N, K)
