"""``corrected``: interpolated corrected curvature measures summed over a ball (Lachaud et al. 2020).

J.-O. Lachaud, P. Romon, B. Thibert and D. Coeurjolly, "Interpolated corrected curvature
measures for polygonal surfaces", Computer Graphics Forum 39(5) (SGP 2020), pp. 41-54,
doi:10.1111/cgf.14067.

The surface is the mesh with a *corrected* normal field: on every triangle ``(x0, x1, x2)`` the
normal is the linear interpolation ``u(s, t)`` of the vertex normals ``u0, u1, u2`` (not the
flat face normal). The paper gives the measures of that pair in closed form per triangle, with
``ubar = (u0 + u1 + u2) / 3``:

* area ``mu0 = 1/2 <ubar, (x1 - x0) x (x2 - x0)>``
* mean ``mu1 = 1/2 <ubar, (u2 - u1) x x0 + (u0 - u2) x x1 + (u1 - u0) x x2>``
* Gaussian ``mu2 = 1/2 <u0, u1 x u2>``
* anisotropic, for unit vectors ``X, Y``:
  ``mu^{X,Y} = 1/2 <ubar, <Y, u2 - u0> X x (x1 - x0) - <Y, u1 - u0> X x (x2 - x0)>``,
  the 3x3 matrix `muXY` with ``muXY[a, b] = mu^{E_a, E_b}``.

With exact normals on a sphere of radius ``r`` (outward), ``mu1 = 2 mu0 / r`` and
``mu2 = mu0 / r^2`` exactly, for any triangle. Polygons are split into the fan of triangles
around their centroid, whose normal is the normalized mean of the corner normals (as the
paper does); the measures of the pieces add up.

Per vertex ``i`` the measures are summed over the faces inside the ball ``B(x_i, radius)``:
the walk starts at the vertex and goes from face to face through the vertices inside the ball
(so another sheet of the surface that enters the ball without being connected to the vertex
inside it is not counted); a face with all three corners inside counts fully, a face cut by the
sphere counts with the fraction of its area inside, estimated from the 16 centroids of its 4x4
subdivision (the measure is assumed spread evenly over the face: an approximation of the
paper's ``mu(B ∩ t)``, exact for the area of a flat triangle to within 1/16). Then

* ``H = mu1 / (2 mu0)`` (the paper's mean curvature; its Gaussian curvature ``mu2 / mu0`` is not
  returned: the result's ``gaussian`` is ``k1 k2`` as for every method);
* the symmetric part of ``-muXY / mu0``, restricted to the tangent plane of the vertex's
  normal, is the shape operator: its eigenvalues are the principal curvatures and its
  eigenvectors the principal directions (the minus sign gives this library's convention, a unit
  sphere with outward normals has ``k1 = k2 = +1``; ``tr muXY = -mu1`` for any triangle).

``mean="mu1"`` (default) keeps the mean curvature of the mean-curvature measure and takes only
the difference ``k1 - k2`` (and the directions) from the anisotropic measure:
``k1, k2 = H +- (lambda1 - lambda2) / 2``. ``mu1`` is exact on spheres where the anisotropic
measure is not (0.4971 instead of 0.5 on an icosphere of radius 2, level 4, with exact normals),
and it lowered the error at the best radius of every ellipsoid case measured (docs/methods.md).
``mean="anisotropic"`` gives the paper's eigenvalues unchanged.

Normals. The measures need one normal per vertex; `curvature` passes the one it chose
(``normals="area"`` by default, or the caller's, e.g. from a volume's smoothed gradient).
``field="vertex"`` uses them as given. ``field="ball"`` (default) replaces them by the mean face
normal of the same ball, ``sum of share_f * (vector area of f)`` over the faces of the ball,
normalized: the normal of the surface patch the measures are taken over. On marching-cubes
surfaces of binary masks this is what makes the method converge, and it was the best choice on
smooth fields too (docs/methods.md); it does not use the normals passed in.

Radius. ``radius`` is in the units of the vertex coordinates; by default
`DEFAULT_RADIUS_EDGES` (2) times the median edge length. A larger ball averages more noise and more
variation of the curvature (the gap ``k1 - k2`` shrinks when the ball is not small against the
radii of curvature). Measured (docs/methods.md): on marching-cubes surfaces of smooth fields 2
voxels (about 2 mean edge lengths) were best, of binary masks 4 to 8 voxels, with which the error
falls at every doubling of the resolution; on clean, coarse analytic meshes one or two edges.

Cost: one walk per vertex over the faces of its ball, so linear in the mesh size for a radius
fixed in edge lengths (quadratic in the radius in edges); two walks with ``field="ball"``.
Boundary vertices sum over their one-sided ball (no special case).
"""

from __future__ import annotations

import numpy as np
from numba import get_num_threads, njit, prange

from ..mesh.normals import face_vector_areas
from ..mesh.polygons import Polygons, repeats_a_vertex, undirected_edges
from ..result import Reason
from .kernels import tangent_bases

__all__ = [
    "CANCEL",
    "DEFAULT_RADIUS_EDGES",
    "FIELDS",
    "MEANS",
    "SUBDIVISION",
    "ball_sums",
    "centroid_fan",
    "default_radius",
    "estimate",
    "face_measures",
]

#: Default ball radius, in median edge lengths of the mesh.
DEFAULT_RADIUS_EDGES = 2.0

#: A face cut by the ball is weighted by the share of the centroids of its
#: ``SUBDIVISION x SUBDIVISION`` sub-triangles that lie inside the ball.
SUBDIVISION = 4

#: With ``field="ball"``, a vertex has no normal when the vector areas of its ball sum to less
#: than this share of their total area (a closed piece of surface smaller than the ball).
CANCEL = 1e-6

#: Normal fields: averaged over the ball, or the vertex normals as given.
FIELDS = ("ball", "vertex")

#: Where the mean curvature comes from: the mean-curvature measure, or the anisotropic one.
MEANS = ("mu1", "anisotropic")


# --------------------------------------------------------------------------------------------
# per face


def centroid_fan(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray):
    """Triangles of the mesh, polygons split into the fan around their centroid.

    Parameters
    ----------
    vertices : (n, 3) float64
    polygons : Polygons
        Faces repeating a vertex are dropped. Triangles are kept as they are.
    normals : (n, 3) float64
        Vertex normals; a polygon's centroid gets the normalized mean of its corners' normals.

    Returns
    -------
    points : (n + p, 3) float64
        The vertices, then the centroids of the ``p`` faces with more than three corners.
    point_normals : (n + p, 3) float64
        ``normals``, then the centroids' normals (a zero row when the corners' normals cancel).
    triangles : (t, 3) int64
        Indices into ``points``, each with the orientation of its face; for a polygon, the
        triangles ``(c_j, c_{j+1}, centroid)`` of its consecutive corners.
    """
    keep = ~repeats_a_vertex(polygons)
    P = polygons if keep.all() else polygons.select(keep)
    n = len(vertices)
    if P.size == 3:
        return vertices, normals, np.ascontiguousarray(P.as_array(), dtype=np.int64)
    sizes = P.sizes
    tri = sizes == 3
    big = np.flatnonzero(~tri)
    face = np.repeat(np.arange(P.n_faces), sizes)
    idx = P.indices
    # centroids and their normals
    corner_of_big = np.isin(face, big)
    big_id = np.full(P.n_faces, -1, dtype=np.int64)
    big_id[big] = np.arange(len(big))
    g = big_id[face[corner_of_big]]
    count = sizes[big].astype(np.float64)
    centroid = np.zeros((len(big), 3))
    cnormal = np.zeros((len(big), 3))
    np.add.at(centroid, g, vertices[idx[corner_of_big]])
    np.add.at(cnormal, g, normals[idx[corner_of_big]])
    centroid /= count[:, None]
    length = np.linalg.norm(cnormal, axis=1)
    cnormal = np.divide(cnormal, length[:, None], out=np.zeros_like(cnormal), where=length[:, None] > 0)
    # triangles: the faces that are triangles, then (c_j, c_{j+1}, centroid) of the others
    start = P.offsets[:-1]
    tris = [np.stack([idx[start[tri]], idx[start[tri] + 1], idx[start[tri] + 2]], axis=1)]
    pos = np.arange(len(idx)) - start[face]
    nxt = np.where(pos + 1 < sizes[face], np.arange(len(idx)) + 1, start[face])
    sel = corner_of_big
    tris.append(np.stack([idx[sel], idx[nxt[sel]], n + big_id[face[sel]]], axis=1))
    points = np.concatenate([vertices, centroid])
    point_normals = np.concatenate([normals, cnormal])
    return points, point_normals, np.ascontiguousarray(np.concatenate(tris), dtype=np.int64)


def face_measures(points: np.ndarray, normals: np.ndarray, triangles: np.ndarray):
    """The corrected measures of every triangle with the linearly interpolated normal field.

    Parameters
    ----------
    points : (n, 3) float64
        Corner positions ``x``.
    normals : (n, 3) float64
        Corner normals ``u`` (unit, or zero rows: a triangle with such a corner gets zeros).
    triangles : (t, 3) int64

    Returns
    -------
    mu0, mu1, mu2 : (t,) float64
        Area, mean-curvature and Gaussian-curvature measures (integrated: length², length,
        dimensionless). Paper's sign: a sphere of radius ``r`` with outward normals has
        ``mu1 = 2 mu0 / r``, ``mu2 = mu0 / r^2``.
    muXY : (t, 3, 3) float64
        Anisotropic measure, ``muXY[:, a, b] = mu^{E_a, E_b}`` (length); on a smooth surface
        ``sym(muXY) / mu0 -> -(shape operator)`` in the tangent plane.
    """
    x0, x1, x2 = (points[triangles[:, c]] for c in range(3))
    u0, u1, u2 = (normals[triangles[:, c]] for c in range(3))
    ubar = (u0 + u1 + u2) / 3.0
    e1, e2 = x1 - x0, x2 - x0
    mu0 = 0.5 * np.einsum("ij,ij->i", ubar, np.cross(e1, e2))
    w = np.cross(u2 - u1, x0) + np.cross(u0 - u2, x1) + np.cross(u1 - u0, x2)
    mu1 = 0.5 * np.einsum("ij,ij->i", ubar, w)
    mu2 = 0.5 * np.einsum("ij,ij->i", u0, np.cross(u1, u2))
    # <ubar, E_a x e> = (e x ubar)_a
    a1, a2 = np.cross(e1, ubar), np.cross(e2, ubar)
    muXY = 0.5 * (a1[:, :, None] * (u2 - u0)[:, None, :] - a2[:, :, None] * (u1 - u0)[:, None, :])
    missing = ~(np.any(u0 != 0, axis=1) & np.any(u1 != 0, axis=1) & np.any(u2 != 0, axis=1))
    if missing.any():
        mu0[missing] = mu1[missing] = mu2[missing] = 0.0
        muXY[missing] = 0.0
    return mu0, mu1, mu2, muXY


# --------------------------------------------------------------------------------------------
# per vertex: sums over a ball


@njit(cache=True, inline="always")
def _inside_fraction(points, triangles, f, cx, cy, cz, r2, m):
    """Share of the centroids of the m x m subdivision of triangle f inside the ball (1 when
    its three corners are inside: the ball is convex)."""
    a, b, c = triangles[f, 0], triangles[f, 1], triangles[f, 2]
    ax, ay, az = points[a, 0] - cx, points[a, 1] - cy, points[a, 2] - cz
    bx, by, bz = points[b, 0] - cx, points[b, 1] - cy, points[b, 2] - cz
    qx, qy, qz = points[c, 0] - cx, points[c, 1] - cy, points[c, 2] - cz
    if ax * ax + ay * ay + az * az <= r2 and bx * bx + by * by + bz * bz <= r2 and qx * qx + qy * qy + qz * qz <= r2:
        return 1.0
    inside = 0
    for i in range(m):
        for j in range(m - i):
            for down in range(2):
                if down == 1 and i + j == m - 1:
                    continue
                s = (i + (1.0 + down) / 3.0) / m
                t = (j + (1.0 + down) / 3.0) / m
                w = 1.0 - s - t
                px, py, pz = s * ax + t * bx + w * qx, s * ay + t * by + w * qy, s * az + t * bz + w * qz
                if px * px + py * py + pz * pz <= r2:
                    inside += 1
    return inside / (m * m)


@njit(cache=True)
def _ball_range(points, triangles, offsets, faces_of, values, radius, m, lo, hi, out):
    n = points.shape[0]
    k = values.shape[1]
    seen_vertex = np.full(n, -1, dtype=np.int64)
    seen_face = np.full(triangles.shape[0], -1, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    r2 = radius * radius
    for v in range(lo, hi):
        cx, cy, cz = points[v, 0], points[v, 1], points[v, 2]
        head, tail = 0, 1
        queue[0] = v
        seen_vertex[v] = v
        while head < tail:
            w = queue[head]
            head += 1
            for p in range(offsets[w], offsets[w + 1]):
                f = faces_of[p]
                if seen_face[f] == v:
                    continue
                seen_face[f] = v
                share = _inside_fraction(points, triangles, f, cx, cy, cz, r2, m)
                if share > 0.0:
                    for q in range(k):
                        out[v, q] += share * values[f, q]
                for c in range(3):
                    u = triangles[f, c]
                    if seen_vertex[u] == v:
                        continue
                    seen_vertex[u] = v
                    dx, dy, dz = points[u, 0] - cx, points[u, 1] - cy, points[u, 2] - cz
                    if dx * dx + dy * dy + dz * dz <= r2:
                        queue[tail] = u
                        tail += 1


@njit(cache=True, parallel=True)
def _ball_sums(points, triangles, offsets, faces_of, values, radius, m, n_centres, n_chunks, out):
    # each chunk of centres has its own marks and queue, and writes only its own rows of out
    step = (n_centres + n_chunks - 1) // n_chunks
    for chunk in prange(n_chunks):
        lo = chunk * step
        hi = min(n_centres, lo + step)
        if lo < hi:
            _ball_range(points, triangles, offsets, faces_of, values, radius, m, lo, hi, out)


def _faces_of_points(triangles: np.ndarray, n_points: int):
    """CSR ``offsets (n_points + 1,), faces_of``: the triangles of every point."""
    corner = triangles.ravel()
    order = np.argsort(corner, kind="stable")
    offsets = np.zeros(n_points + 1, dtype=np.int64)
    offsets[1:] = np.cumsum(np.bincount(corner, minlength=n_points))
    return offsets, np.ascontiguousarray(order // 3, dtype=np.int64)


def ball_sums(points: np.ndarray, triangles: np.ndarray, values: np.ndarray, radius: float, *, n_centres=None, adjacency=None):
    """Sum per-triangle values over the ball of ``radius`` around each of the first points.

    Parameters
    ----------
    points : (n, 3) float64
    triangles : (t, 3) int64
    values : (t, k) float64
        Integrated quantities of the triangles (they are scaled by the share of the triangle
        inside the ball).
    radius : float > 0
    n_centres : int, optional
        Sum around points ``0 .. n_centres - 1`` (default all).
    adjacency : (offsets, faces_of), optional
        The point-to-triangle CSR, if already built.

    Returns
    -------
    (n_centres, k) float64
        Row ``i``: the sum over the triangles reached from point ``i`` through points inside the
        ball, each weighted by the share of its area inside (see the module docstring).
    """
    n = len(points) if n_centres is None else int(n_centres)
    offsets, faces_of = _faces_of_points(triangles, len(points)) if adjacency is None else adjacency
    values = np.ascontiguousarray(values, dtype=np.float64)
    out = np.zeros((n, values.shape[1]))
    chunks = max(1, min(get_num_threads(), n))
    _ball_sums(points, triangles, offsets, faces_of, values, float(radius), SUBDIVISION, n, chunks, out)
    return out


def default_radius(vertices: np.ndarray, polygons: Polygons) -> float:
    """`DEFAULT_RADIUS_EDGES` times the median edge length of the faces with non-zero area (faces
    without area carry no weight anywhere, so their edges do not set the scale either). The
    median, not the mean: one far outlier vertex must not blow the ball up to the whole mesh."""
    weighty = np.any(face_vector_areas(vertices, polygons) != 0, axis=1)
    if not weighty.any():
        raise ValueError("radius: every face has zero area; there is no edge length to scale a default radius")
    edges = undirected_edges(polygons if weighty.all() else polygons.select(weighty))
    return DEFAULT_RADIUS_EDGES * float(np.median(np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)))


def _unit_rows(a: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(a, axis=1)
    return np.divide(a, length[:, None], out=np.zeros_like(a), where=length[:, None] > 0)


# --------------------------------------------------------------------------------------------
# the estimator


def estimate(
    vertices: np.ndarray,
    polygons: Polygons,
    normals: np.ndarray,
    *,
    radius: float | None = None,
    field: str = "ball",
    mean: str = "mu1",
) -> dict:
    """Corrected curvature measures over a ball, on validated arrays.

    Parameters
    ----------
    vertices : (n, 3) float64
    polygons : Polygons
        Triangles or polygons (split around their centroid); faces repeating a vertex dropped.
    normals : (n, 3) float64
        Unit vertex normals, zero rows where undefined.
    radius : float > 0, optional
        Ball radius in the units of ``vertices``; default `DEFAULT_RADIUS_EDGES` (2) times the
        median edge length (of the faces with non-zero area). For marching-cubes surfaces: 2-3
        voxels for smooth fields, 4-8 for binary masks (docs/methods.md).
    field : {"ball", "vertex"}
        ``"ball"`` (default): the vertex normals are replaced by the normalized sum of the
        vector areas of the faces in the ball (``normals`` is then not used); ``"vertex"``: the
        normals as given (e.g. ``curvature(..., normals=gradient_normals)``).
    mean : {"mu1", "anisotropic"}
        ``"mu1"`` (default): ``(k1 + k2) / 2 = mu1 / (2 mu0)`` and ``k1 - k2`` from the
        anisotropic measure; ``"anisotropic"``: ``k1, k2`` its eigenvalues (the paper's).

    Returns
    -------
    dict
        ``k1 >= k2`` (n,), 1/length (unit sphere, outward normals: 1); ``d1, d2`` (n, 3), unit,
        ``d1 x d2 = normals``; ``normals`` (n, 3): the field at the vertices (with
        ``field="ball"`` the averaged normals), whose tangent plane holds ``d1, d2``;
        ``reason`` (n,) uint8: `Reason.NO_NORMAL` where the averaged normals cancel (a closed piece of
        surface smaller than the ball), `Reason.UNDEFINED` where the area measure of the ball
        is not positive. NaN there.

    Raises
    ------
    ValueError
        Naming the option: ``radius`` not a finite positive number, ``field`` or ``mean`` not
        one of `FIELDS`, `MEANS`.
    """
    if field not in FIELDS:
        raise ValueError(f"field must be one of {FIELDS}, got {field!r}")
    if mean not in MEANS:
        raise ValueError(f"mean must be one of {MEANS}, got {mean!r}")
    if radius is None:
        radius = default_radius(vertices, polygons)
    elif isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer, np.floating)):
        raise ValueError(f"radius must be a positive number, got {radius!r}")
    radius = float(radius)
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be a finite positive number, got {radius!r}")

    n = len(vertices)
    points, point_normals, triangles = centroid_fan(vertices, polygons, normals)
    adjacency = _faces_of_points(triangles, len(points))
    if field == "ball":
        x0, x1, x2 = (points[triangles[:, c]] for c in range(3))
        vector_area = 0.5 * np.cross(x1 - x0, x2 - x0)
        area = np.linalg.norm(vector_area, axis=1)
        summed = ball_sums(points, triangles, np.column_stack([vector_area, area]), radius, n_centres=n, adjacency=adjacency)
        # a closed piece inside the ball: its vector areas cancel (to round-off), no normal
        cancel = ~(np.linalg.norm(summed[:, :3], axis=1) > CANCEL * summed[:, 3])
        summed[cancel, :3] = 0.0
        U = _unit_rows(summed[:, :3])
        points, point_normals, triangles = centroid_fan(vertices, polygons, U)
    else:
        U = normals
    mu0, mu1, _, muXY = face_measures(points, point_normals, triangles)
    values = np.concatenate([mu0[:, None], mu1[:, None], muXY.reshape(-1, 9)], axis=1)
    S = ball_sums(points, triangles, values, radius, n_centres=n, adjacency=adjacency)

    has_normal = np.any(U != 0, axis=1)
    m0 = S[:, 0]
    ok = has_normal & (m0 > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        H = S[:, 1] / (2.0 * m0)
        A = -S[:, 2:].reshape(-1, 3, 3) / m0[:, None, None]
    A = 0.5 * (A + np.swapaxes(A, 1, 2))
    T1, T2 = tangent_bases(np.where(has_normal[:, None], U, np.array([0.0, 0.0, 1.0])))
    a = np.einsum("ni,nij,nj->n", T1, A, T1)
    b = np.einsum("ni,nij,nj->n", T1, A, T2)
    c = np.einsum("ni,nij,nj->n", T2, A, T2)
    half = 0.5 * (a - c)
    gap = np.sqrt(half * half + b * b)  # (lambda1 - lambda2) / 2
    middle = H if mean == "mu1" else 0.5 * (a + c)
    k1, k2 = middle + gap, middle - gap
    theta = 0.5 * np.arctan2(b, half)
    d1 = np.cos(theta)[:, None] * T1 + np.sin(theta)[:, None] * T2
    d2 = np.cross(U, d1)

    reason = np.zeros(n, dtype=np.uint8)
    reason[~ok] = Reason.UNDEFINED
    reason[~has_normal] = Reason.NO_NORMAL
    k1[~ok] = k2[~ok] = np.nan
    d1[~ok] = d2[~ok] = np.nan
    return {
        "normals": U,
        "k1": k1,
        "k2": k2,
        "d1": d1,
        "d2": d2,
        "reason": reason,
    }
