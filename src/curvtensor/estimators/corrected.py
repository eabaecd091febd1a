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
paper's ``mu(B ∩ t)``, exact for the area of a flat triangle to within 1/16). A vertex whose
ball holds no such centroid of any face (a ball small against the faces around it: the rim and
apex of a fan of long thin faces) takes a third of each of its faces instead, its barycentric
cell. Then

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
`DEFAULT_RADIUS_EDGES` (2) times the median edge length with each vertex weighing alike
(`default_radius`: on a fan the plain median over the edges is half a spoke). A larger ball
averages more noise and more variation of the curvature (the gap ``k1 - k2`` shrinks when the
ball is not small against the radii of curvature). Measured (docs/methods.md): on
marching-cubes surfaces of smooth fields 2 voxels (about 2 mean edge lengths) were best, of
binary masks 4 to 8 voxels, with which the error falls at every doubling of the resolution; on
clean, coarse analytic meshes one or two edges.

Cost. One walk per vertex over the faces of its ball (a ball of ``r`` edges holds about
``2 pi r^2`` faces, about ``4 pi r`` of them cut by the sphere): linear in the mesh size for a
radius fixed in edge lengths, quadratic in that radius. A cut face is tested at its 16
centroids (`_inside_count`) unless a cheaper exact test settles it: with one corner inside, no
centroid inside when its three outer centroids lie beyond a plane outside the ball
(`_none_inside`); with two, all inside when those three are (`_all_inside`). With
``field="ball"`` the first pass keeps each ball's list of faces and counts (4 bytes an entry, at
most `KEPT_PER_VERTEX` = 60 a vertex on average: 240 bytes a vertex, enough for the default
radius on regular meshes; 43 entries a vertex on a torus grid) and the second pass sums the
kept lists instead of walking again; balls that do not fit are walked again (with a radius of
``rho`` default radii about ``1 - 60 / (43 rho^2)`` of them on such a grid). Both cores take
chunks of vertices, each thread walking with marks of its own (stamped by the ball, never
reset); each vertex's sums are its own walk's, in its order, so the result does not depend on
the number of threads. For triangle meshes the default radius reads the balls' faces by vertex
and vector areas instead of sorting the edges again. Measured (``python benchmarks/methods.py
--n 500 --no-peers``, a 250,000-vertex torus, 2 cores shared with other work): 4.3-10.9x the
time of ``taubin`` in single runs (its best of 3, and taubin's own, vary that much); in six
pairs of alternating runs of both versions (best of 5 calls each) 7.95-8.69x before this
version's changes to the walk, the kept entries and the default radius, 5.76-6.02x after;
side by side in one process (best of 25 alternating calls) 7.95x -> 5.87x, the estimate
itself 606 ms -> 424 ms, with the same results to the bit. Of the estimate, the first pass's
walks are about 70 %, the default radius 9 % (half of it the serial median), the faces by
vertex 6 %, the second pass 7 %. An explicit radius of ``rho`` default radii costs about
``rho^2`` times as much, and more with ``field="ball"`` as the second pass walks again. Hostile
meshes (``benchmarks/robustness.py``, 100,000 vertices against a torus grid of the same size,
before these changes): a fan of valence 100,000 0.7x, one polygon of 100,000 corners 0.7x, a UV
sphere 2.5x (before: 220 s on the fan, whose default ball covered most of it).
Boundary vertices sum over their one-sided ball (no special case).
"""

from __future__ import annotations

import numpy as np
from numba import get_num_threads, get_thread_id, njit, prange

from ..mesh.adjacency import faces_by_vertex, faces_with_area
from ..mesh.polygons import Polygons, repeats_a_vertex
from ..mesh.topology import parallel_chunks
from ..result import Reason
from .kernels import (
    householder_basis,
    principal_from_form,
    undefined,
)

__all__ = [
    "CANCEL",
    "DEFAULT_RADIUS_EDGES",
    "FIELDS",
    "KEPT_PER_VERTEX",
    "MEANS",
    "SUBDIVISION",
    "ball_sums",
    "centroid_fan",
    "default_radius",
    "estimate",
    "face_measures",
]

#: Default ball radius, in median edge lengths of the mesh (each vertex weighing alike: `default_radius`).
DEFAULT_RADIUS_EDGES = 2.0

#: A face cut by the ball is weighted by the share of the centroids of its
#: ``SUBDIVISION x SUBDIVISION`` sub-triangles that lie inside the ball.
SUBDIVISION = 4

#: With ``field="ball"``, a vertex has no normal when the vector areas of its ball sum to less
#: than this share of their total area (a closed piece of surface smaller than the ball).
CANCEL = 1e-6

_NO_NORMAL = np.uint8(Reason.NO_NORMAL)
_UNDEFINED = np.uint8(Reason.UNDEFINED)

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


@njit(cache=True, inline="always")
def _triangle_measures(points, normals, triangles, f):
    """The corrected measures of triangle ``f``: ``(ok, mu0, mu1, mu2, muXY)``, ``muXY`` a tuple
    of its 9 entries row by row; ``ok`` False (and zeros) when a corner's normal is a zero row."""
    a, b, c = triangles[f, 0], triangles[f, 1], triangles[f, 2]
    x0x, x0y, x0z = points[a, 0], points[a, 1], points[a, 2]
    x1x, x1y, x1z = points[b, 0], points[b, 1], points[b, 2]
    x2x, x2y, x2z = points[c, 0], points[c, 1], points[c, 2]
    u0x, u0y, u0z = normals[a, 0], normals[a, 1], normals[a, 2]
    u1x, u1y, u1z = normals[b, 0], normals[b, 1], normals[b, 2]
    u2x, u2y, u2z = normals[c, 0], normals[c, 1], normals[c, 2]
    z = 0.0
    if (
        (u0x == 0.0 and u0y == 0.0 and u0z == 0.0)
        or (u1x == 0.0 and u1y == 0.0 and u1z == 0.0)
        or (u2x == 0.0 and u2y == 0.0 and u2z == 0.0)
    ):
        return False, z, z, z, (z, z, z, z, z, z, z, z, z)
    ux, uy, uz = (u0x + u1x + u2x) / 3.0, (u0y + u1y + u2y) / 3.0, (u0z + u1z + u2z) / 3.0
    e1x, e1y, e1z = x1x - x0x, x1y - x0y, x1z - x0z
    e2x, e2y, e2z = x2x - x0x, x2y - x0y, x2z - x0z
    # area: <ubar, e1 x e2> / 2
    mu0 = 0.5 * (ux * (e1y * e2z - e1z * e2y) + uy * (e1z * e2x - e1x * e2z) + uz * (e1x * e2y - e1y * e2x))
    # mean: <ubar, (u2 - u1) x x0 + (u0 - u2) x x1 + (u1 - u0) x x2> / 2
    ax, ay, az = u2x - u1x, u2y - u1y, u2z - u1z
    bx, by, bz = u0x - u2x, u0y - u2y, u0z - u2z
    cx, cy, cz = u1x - u0x, u1y - u0y, u1z - u0z
    wx = (ay * x0z - az * x0y) + (by * x1z - bz * x1y) + (cy * x2z - cz * x2y)
    wy = (az * x0x - ax * x0z) + (bz * x1x - bx * x1z) + (cz * x2x - cx * x2z)
    wz = (ax * x0y - ay * x0x) + (bx * x1y - by * x1x) + (cx * x2y - cy * x2x)
    mu1 = 0.5 * (ux * wx + uy * wy + uz * wz)
    # Gaussian: <u0, u1 x u2> / 2
    mu2 = 0.5 * (u0x * (u1y * u2z - u1z * u2y) + u0y * (u1z * u2x - u1x * u2z) + u0z * (u1x * u2y - u1y * u2x))
    # anisotropic: muXY[a, b] = ((e1 x ubar)_a (u2 - u0)_b - (e2 x ubar)_a (u1 - u0)_b) / 2
    p0, p1, p2 = e1y * uz - e1z * uy, e1z * ux - e1x * uz, e1x * uy - e1y * ux
    q0, q1, q2 = e2y * uz - e2z * uy, e2z * ux - e2x * uz, e2x * uy - e2y * ux
    s0, s1, s2 = -bx, -by, -bz  # u2 - u0
    t0, t1, t2 = cx, cy, cz  # u1 - u0
    return True, mu0, mu1, mu2, (
        0.5 * (p0 * s0 - q0 * t0), 0.5 * (p0 * s1 - q0 * t1), 0.5 * (p0 * s2 - q0 * t2),
        0.5 * (p1 * s0 - q1 * t0), 0.5 * (p1 * s1 - q1 * t1), 0.5 * (p1 * s2 - q1 * t2),
        0.5 * (p2 * s0 - q2 * t0), 0.5 * (p2 * s1 - q2 * t1), 0.5 * (p2 * s2 - q2 * t2),
    )  # fmt: skip


@njit(cache=True, parallel=True)
def _face_measures(points, normals, triangles, mu, muXY):
    for f in prange(triangles.shape[0]):
        _, mu[f, 0], mu[f, 1], mu[f, 2], M = _triangle_measures(points, normals, triangles, f)
        for q in range(9):
            muXY[f, q // 3, q % 3] = M[q]


@njit(cache=True, parallel=True)
def _ball_values(points, normals, triangles, out):
    # the 9 values the estimate sums: mu0, mu1, the symmetric part of muXY (xx, yy, zz, xy, xz,
    # yz) and the area (the first 8 when out has 8 columns)
    for f in prange(triangles.shape[0]):
        _, mu0, mu1, _, M = _triangle_measures(points, normals, triangles, f)
        if out.shape[1] > 8:  # the area, for a first pass (which finds the balls holding none)
            x, y, z = _vector_area(points, triangles, f)
            out[f, 8] = np.sqrt(x * x + y * y + z * z)
        out[f, 0], out[f, 1] = mu0, mu1
        out[f, 2], out[f, 3], out[f, 4] = M[0], M[4], M[8]
        out[f, 5], out[f, 6], out[f, 7] = 0.5 * (M[1] + M[3]), 0.5 * (M[2] + M[6]), 0.5 * (M[5] + M[7])


@njit(cache=True, inline="always")
def _vector_area(points, triangles, f):
    # half the cross product of two sides of triangle f
    a, b, c = triangles[f, 0], triangles[f, 1], triangles[f, 2]
    e1x, e1y, e1z = points[b, 0] - points[a, 0], points[b, 1] - points[a, 1], points[b, 2] - points[a, 2]
    e2x, e2y, e2z = points[c, 0] - points[a, 0], points[c, 1] - points[a, 1], points[c, 2] - points[a, 2]
    return 0.5 * (e1y * e2z - e1z * e2y), 0.5 * (e1z * e2x - e1x * e2z), 0.5 * (e1x * e2y - e1y * e2x)


@njit(cache=True, parallel=True)
def _nonzero_rows(vector_area, out):
    # out[f]: face f has a non-zero vector area
    for f in prange(out.shape[0]):
        out[f] = vector_area[f, 0] != 0.0 or vector_area[f, 1] != 0.0 or vector_area[f, 2] != 0.0


@njit(cache=True, parallel=True)
def _vector_areas(points, triangles, out):
    # the vector area, then its length: (t, 4)
    for f in prange(triangles.shape[0]):
        x, y, z = _vector_area(points, triangles, f)
        out[f, 0], out[f, 1], out[f, 2] = x, y, z
        out[f, 3] = np.sqrt(x * x + y * y + z * z)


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
    points = np.ascontiguousarray(points, dtype=np.float64)
    normals = np.ascontiguousarray(normals, dtype=np.float64)
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    mu = np.empty((len(triangles), 3))
    muXY = np.empty((len(triangles), 3, 3))
    _face_measures(points, normals, triangles, mu, muXY)
    return mu[:, 0].copy(), mu[:, 1].copy(), mu[:, 2].copy(), muXY


# --------------------------------------------------------------------------------------------
# per vertex: sums over a ball


def _subdivision_centroids(m: int) -> np.ndarray:
    """(6, m * m) float64: rows ``s, t, w, s^2, s t, t^2`` of the centroids of the m x m subdivision
    of a triangle, ``(s, t, w = 1 - s - t)`` their barycentric weights."""
    rows = []
    for i in range(m):
        for j in range(m - i):
            for down in range(2):
                if down == 1 and i + j == m - 1:
                    continue
                s, t = (i + (1.0 + down) / 3.0) / m, (j + (1.0 + down) / 3.0) / m
                rows.append((s, t, 1.0 - s - t, s * s, s * t, t * t))
    return np.ascontiguousarray(np.array(rows).T)


_CENTROIDS = _subdivision_centroids(SUBDIVISION)

#: A centroid whose squared distance by the quadratic form is within this share of the form's
#: scale from ``radius^2`` is decided by the distance of the point itself (round-off of either is
#: below 1e-14 of the scale): the decisions are those of the point's distance, exactly.
_AMBIGUOUS = 1e-10


@njit(cache=True, inline="always")
def _inside_count(points, triangles, f, cx, cy, cz, r2):
    """How many of the centroids of the subdivision of the cut triangle f lie inside the ball.

    The squared distance from the centre of ``s a + t b + w q`` is a quadratic form in ``(s, t)``:
    six scalars per face, then five products per centroid. Where it is too close to ``r2`` to
    tell (a centroid on the sphere to round-off, as happens on the quantized corners of
    marching-cubes surfaces) the point is formed and its distance taken, as the plain test does,
    so that the count is the plain test's."""
    a, b, c = triangles[f, 0], triangles[f, 1], triangles[f, 2]
    ax, ay, az = points[a, 0] - cx, points[a, 1] - cy, points[a, 2] - cz
    bx, by, bz = points[b, 0] - cx, points[b, 1] - cy, points[b, 2] - cz
    qx, qy, qz = points[c, 0] - cx, points[c, 1] - cy, points[c, 2] - cz
    gx, gy, gz = ax - qx, ay - qy, az - qz
    hx, hy, hz = bx - qx, by - qy, bz - qz
    k0 = qx * qx + qy * qy + qz * qz
    ks = 2.0 * (qx * gx + qy * gy + qz * gz)
    kt = 2.0 * (qx * hx + qy * hy + qz * hz)
    kss = gx * gx + gy * gy + gz * gz
    kst = 2.0 * (gx * hx + gy * hy + gz * hz)
    ktt = hx * hx + hy * hy + hz * hz
    tol = _AMBIGUOUS * (k0 + abs(ks) + abs(kt) + kss + abs(kst) + ktt)
    below, above = r2 - tol, r2 + tol
    inside = 0
    unsure = 0
    C = _CENTROIDS
    for i in range(C.shape[1]):  # branch-free: vectorized
        d = k0 + ks * C[0, i] + kt * C[1, i] + kss * C[3, i] + kst * C[4, i] + ktt * C[5, i]
        inside += d < below
        unsure += d <= above
    if unsure != inside:  # some centroid within round-off of the sphere: its point's distance decides
        inside = 0
        for i in range(C.shape[1]):
            d = k0 + ks * C[0, i] + kt * C[1, i] + kss * C[3, i] + kst * C[4, i] + ktt * C[5, i]
            if d < below:
                inside += 1
            elif d <= above:
                s, t, w = C[0, i], C[1, i], C[2, i]
                px, py, pz = s * ax + t * bx + w * qx, s * ay + t * by + w * qy, s * az + t * bz + w * qz
                if px * px + py * py + pz * pz <= r2:
                    inside += 1
    return inside


@njit(cache=True, inline="always")
def _none_inside(points, triangles, f, corner, m, cx, cy, cz, r2):
    """True when no centroid of the subdivision of triangle f lies inside the ball (f with
    one corner, ``corner``, inside): a cheaper test than `_inside_count` for most such faces,
    False where it cannot tell.

    The centroids' barycentric weights are all at least ``1 / (3 m)``: they lie in the triangle
    of the three with weights ``(3 m - 2, 1, 1) / (3 m)`` ((10, 1, 1) / 12 for ``m = 4``), h_a
    next to the inside corner a and h_b, h_q. When the
    plane through h_a normal to it leaves the three beyond, with h_a outside the ball, so do all
    the centroids (their distance exceeds the radius by a margin of 5e-7 of it, far above the
    round-off of this test and of `_inside_count` for corners within 100 radii of the centre:
    farther ones are left to `_inside_count`); then `_inside_count` would return 0 as well."""
    i0, i1, i2 = triangles[f, corner], triangles[f, (corner + 1) % 3], triangles[f, (corner + 2) % 3]
    ax, ay, az = points[i0, 0] - cx, points[i0, 1] - cy, points[i0, 2] - cz
    bx, by, bz = points[i1, 0] - cx, points[i1, 1] - cy, points[i1, 2] - cz
    qx, qy, qz = points[i2, 0] - cx, points[i2, 1] - cy, points[i2, 2] - cz
    far = 1e4 * r2
    if not (bx * bx + by * by + bz * bz <= far and qx * qx + qy * qy + qz * qz <= far):
        return False  # (a is inside)
    e = 3.0 * m - 2.0
    hx, hy, hz = e * ax + bx + qx, e * ay + by + qy, e * az + bz + qz  # 3 m h_a
    ux, uy, uz = ax + e * bx + qx, ay + e * by + qy, az + e * bz + qz  # 3 m h_b
    wx, wy, wz = ax + bx + e * qx, ay + by + e * qy, az + bz + e * qz  # 3 m h_q
    hh = hx * hx + hy * hy + hz * hz
    R2 = 9.0 * m * m * r2 * (1.0 + 1e-6)
    if not hh > R2:
        return False
    du = ux * hx + uy * hy + uz * hz
    dw = wx * hx + wy * hy + wz * hz
    return du > 0.0 and dw > 0.0 and du * du > R2 * hh and dw * dw > R2 * hh


@njit(cache=True, inline="always")
def _all_inside(points, triangles, f, m, cx, cy, cz, r2):
    """True when every centroid of the subdivision of triangle f lies inside the ball (f with
    two corners inside), False where this cannot tell: the three outer centroids (weights
    ``(3 m - 2, 1, 1) / (3 m)``, see `_none_inside`) are inside with a margin of 1e-6 of
    ``r2``, and the ball is convex; then `_inside_count` would return ``m * m`` as well."""
    i0, i1, i2 = triangles[f, 0], triangles[f, 1], triangles[f, 2]
    ax, ay, az = points[i0, 0] - cx, points[i0, 1] - cy, points[i0, 2] - cz
    bx, by, bz = points[i1, 0] - cx, points[i1, 1] - cy, points[i1, 2] - cz
    qx, qy, qz = points[i2, 0] - cx, points[i2, 1] - cy, points[i2, 2] - cz
    e = 3.0 * m - 2.0
    R2 = 9.0 * m * m * r2 * (1.0 - 1e-6)
    hx, hy, hz = e * ax + bx + qx, e * ay + by + qy, e * az + bz + qz
    if not hx * hx + hy * hy + hz * hz < R2:
        return False
    hx, hy, hz = ax + e * bx + qx, ay + e * by + qy, az + e * bz + qz
    if not hx * hx + hy * hy + hz * hz < R2:
        return False
    hx, hy, hz = ax + bx + e * qx, ay + by + e * qy, az + bz + e * qz
    return hx * hx + hy * hy + hz * hz < R2


@njit(cache=True, inline="always")
def _walk(points, triangles, offsets, faces_of, r2, m, shift, v, stamp, mark, seen_face, queue, ent):
    """The faces of the ball of centre ``v`` with a part inside, in walk order: writes
    ``ent[:k]`` and returns ``k``, an entry ``f << shift | (count - 1)`` with ``count`` the
    centroids of the subdivision inside (``m * m`` for a face with its three corners inside: the
    ball is convex). The marks are this walk's ``stamp``: ``mark[u] == stamp`` for a vertex
    found inside, ``-2 - stamp`` for one found outside, ``seen_face[f] == stamp``."""
    cx, cy, cz = points[v, 0], points[v, 1], points[v, 2]
    full = m * m
    outside = -2 - stamp
    head, tail, k = 0, 1, 0
    queue[0] = v
    mark[v] = stamp
    while head < tail:
        w = queue[head]
        head += 1
        for p in range(offsets[w], offsets[w + 1]):
            f = faces_of[p]
            if seen_face[f] == stamp:
                continue
            seen_face[f] = stamp
            corners_inside = 0
            corner = 0  # (one inside)
            for c in range(3):
                u = triangles[f, c]
                mk = mark[u]
                if mk == stamp:
                    corners_inside += 1
                    corner = c
                elif mk != outside:
                    dx, dy, dz = points[u, 0] - cx, points[u, 1] - cy, points[u, 2] - cz
                    if dx * dx + dy * dy + dz * dz <= r2:
                        mark[u] = stamp
                        queue[tail] = u
                        tail += 1
                        corners_inside += 1
                        corner = c
                    else:
                        mark[u] = outside
            if corners_inside == 3:
                count = full
            elif corners_inside == 1 and _none_inside(points, triangles, f, corner, m, cx, cy, cz, r2):
                count = 0
            elif corners_inside == 2 and _all_inside(points, triangles, f, m, cx, cy, cz, r2):
                count = full
            else:
                count = _inside_count(points, triangles, f, cx, cy, cz, r2)
            if count > 0:
                ent[k] = (f << shift) | (count - 1)
                k += 1
    return k


@njit(cache=True, inline="always")
def _add(values, ent, lo, hi, shares, shift, out, row):
    # row += share * values[f] over the entries ent[lo:hi], in their order (in registers for the
    # 4, 8 and 9 columns the estimate sums: the same operations, the same bits); the share of an
    # entry of count c is shares[c - 1] = c / (m * m)
    low = (1 << shift) - 1
    k = values.shape[1]
    if k == 4:
        s0 = s1 = s2 = s3 = 0.0
        for e in range(lo, hi):
            x = ent[e]
            f = x >> shift
            share = shares[x & low]
            s0 += share * values[f, 0]
            s1 += share * values[f, 1]
            s2 += share * values[f, 2]
            s3 += share * values[f, 3]
        out[row, 0] += s0
        out[row, 1] += s1
        out[row, 2] += s2
        out[row, 3] += s3
    elif k == 8:
        s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
        for e in range(lo, hi):
            x = ent[e]
            f = x >> shift
            share = shares[x & low]
            s0 += share * values[f, 0]
            s1 += share * values[f, 1]
            s2 += share * values[f, 2]
            s3 += share * values[f, 3]
            s4 += share * values[f, 4]
            s5 += share * values[f, 5]
            s6 += share * values[f, 6]
            s7 += share * values[f, 7]
        out[row, 0] += s0
        out[row, 1] += s1
        out[row, 2] += s2
        out[row, 3] += s3
        out[row, 4] += s4
        out[row, 5] += s5
        out[row, 6] += s6
        out[row, 7] += s7
    elif k == 9:
        s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = s8 = 0.0
        for e in range(lo, hi):
            x = ent[e]
            f = x >> shift
            share = shares[x & low]
            s0 += share * values[f, 0]
            s1 += share * values[f, 1]
            s2 += share * values[f, 2]
            s3 += share * values[f, 3]
            s4 += share * values[f, 4]
            s5 += share * values[f, 5]
            s6 += share * values[f, 6]
            s7 += share * values[f, 7]
            s8 += share * values[f, 8]
        out[row, 0] += s0
        out[row, 1] += s1
        out[row, 2] += s2
        out[row, 3] += s3
        out[row, 4] += s4
        out[row, 5] += s5
        out[row, 6] += s6
        out[row, 7] += s7
        out[row, 8] += s8
    else:
        for e in range(lo, hi):
            x = ent[e]
            f = x >> shift
            share = shares[x & low]
            for q in range(k):
                out[row, q] += share * values[f, q]


@njit(cache=True, parallel=True)
def _ball_pass(points, triangles, offsets, faces_of, values, centres, r2, m, shift, rows_per_chunk, out, mode, start, length, buf, per_centre, stamp0, mark, seen_face, queue, ent):
    """One pass of ball sums: row ``i`` of ``out`` over the ball of squared radius ``r2[i]``
    around point ``centres[i]``, by chunks of ``rows_per_chunk`` rows handed to whichever thread
    is free. Each thread walks with its own row of the scratch (``mark``, ``seen_face``,
    ``queue``, ``ent``), the marks stamped ``stamp0 + i`` so that they need no reset, from
    pass to pass either; a chunk writes only its own rows of ``out``, ``start``, ``length`` and
    its own part ``[lo * per_centre, hi * per_centre)`` of the buffer.

    mode 0: walk every ball; 1: walk, and keep each ball's entries in the buffer while the
    chunk's part has room (``start[i] = -1`` for the balls that did not fit); 2: sum the kept
    balls from the buffer, walk the others. The sums are the same in every mode and on any
    thread, to the bit: the kept lists are the walks' own, in their order."""
    n = points.shape[0]
    t = triangles.shape[0]
    rows = centres.shape[0]
    full = m * m
    shares = np.empty(full)
    for c in range(full):
        shares[c] = (c + 1) / full
    threads = mark.shape[0]
    n_chunks = (rows + rows_per_chunk - 1) // rows_per_chunk
    for chunk in prange(n_chunks):
        lo = chunk * rows_per_chunk
        hi = min(rows, lo + rows_per_chunk)
        pos = lo * per_centre
        end = hi * per_centre
        tid = get_thread_id()
        if tid < threads:
            own_mark, own_face, own_queue, own_ent = mark[tid], seen_face[tid], queue[tid], ent[tid]
        else:  # not expected: scratch of its own
            own_mark, own_face = np.full(n, -1, dtype=np.int64), np.full(t, -1, dtype=np.int64)
            own_queue, own_ent = np.empty(n, dtype=np.int64), np.empty(t, dtype=np.int64)
        for i in range(lo, hi):
            if mode == 2 and start[i] >= 0:
                _add(values, buf, start[i], start[i] + length[i], shares, shift, out, i)
                continue
            k = _walk(points, triangles, offsets, faces_of, r2[i], m, shift, centres[i], stamp0 + i, own_mark, own_face, own_queue, own_ent)
            _add(values, own_ent, 0, k, shares, shift, out, i)
            if mode == 1:
                if pos + k <= end:
                    start[i], length[i] = pos, k
                    for e in range(k):
                        buf[pos + e] = own_ent[e]
                    pos += k
                else:
                    start[i], length[i] = -1, 0


@njit(cache=True)
def _scratch(threads, n, t):
    # each thread's marks (never equal to a stamp: stamps are >= 0, -2 - stamp <= -2), queue and entries
    return (np.full((threads, n), -1, dtype=np.int64), np.full((threads, t), -1, dtype=np.int64),
            np.empty((threads, n), dtype=np.int64), np.empty((threads, t), dtype=np.int64))  # fmt: skip


@njit(cache=True, parallel=True)
def _star_sums(values, offsets, faces_of, centres, out):
    # row i: a third of the values of every face of point centres[i] (its barycentric cell)
    for i in prange(centres.shape[0]):
        v = centres[i]
        for p in range(offsets[v], offsets[v + 1]):
            for q in range(values.shape[1]):
                out[i, q] += values[faces_of[p], q] / 3.0


#: With ``field="ball"`` the second pass reuses the first pass's list of (face, share) of each
#: ball, kept in a buffer of this many entries (4 bytes each: the face and the count of
#: centroids inside in one integer) per vertex; the balls that do not fit are walked again.
KEPT_PER_VERTEX = 60

#: Bits of a kept entry that hold its count of centroids inside, less one (1 to 16).
_SHIFT = int(SUBDIVISION * SUBDIVISION - 1).bit_length()

#: Chunks of centres per thread in the ball passes (a thread takes the next chunk when it is
#: done, so a thread slowed by other work takes fewer).
_CHUNKS_PER_THREAD = 4

#: Faces or vertices per chunk of the per-face and per-vertex kernels.
_ROWS_PER_CHUNK = 1 << 12


class _Balls:
    """Ball sums over the same balls, any number of times: the first call walks them and keeps
    (within `KEPT_PER_VERTEX` entries per centre) their lists of faces and shares for the next.

    With ``star``, the first call's values must end with the faces' areas: the centres whose
    ball holds none of it (no centroid of the subdivision of any face inside: a ball small
    against the faces around the centre, as on the rim of a fan of long thin faces and at its
    apex) take, in this call and the next, a third of each of their faces (their barycentric
    cell) instead; linear, where a ball grown to hold a centroid would cover most of such a fan."""

    def __init__(self, points, triangles, radius, n_centres, *, keep, star=False, fan=None):
        self.points = np.ascontiguousarray(points, dtype=np.float64)
        self.triangles = np.ascontiguousarray(triangles, dtype=np.int64)
        if fan is None:
            fan = faces_by_vertex(Polygons(None, self.triangles.reshape(-1), 3), len(points))
        self.offsets, self.faces_of = fan
        self.keep, self.star = keep, star
        self.main = self._group(np.arange(int(n_centres), dtype=np.int64), np.full(int(n_centres), float(radius) ** 2))
        self.empty = None
        self.scratch = None
        self.stamp = 0

    def _group(self, centres, r2):
        narrow = len(self.triangles) << _SHIFT <= 2**32
        # 4 bytes an entry; twice as wide for more than 2**28 faces, then half as many
        per = (KEPT_PER_VERTEX if narrow else KEPT_PER_VERTEX // 2) if self.keep else 0
        return {
            "centres": centres, "r2": r2, "walked": False, "start": np.full(len(centres), -1, dtype=np.int64),
            "length": np.zeros(len(centres), dtype=np.int64), "per": per,
            "buf": np.empty(len(centres) * per, dtype=np.uint32 if narrow else np.int64),
        }  # fmt: skip

    def _sums(self, g, values):
        out = np.zeros((len(g["centres"]), values.shape[1]))
        if len(out) == 0:
            return out
        mode = 2 if g["walked"] else (1 if g["per"] else 0)
        with parallel_chunks(1, len(out)):  # chunks of centres, one at a time
            threads = get_num_threads()
            if self.scratch is None or self.scratch[0].shape[0] < threads:
                self.scratch = _scratch(threads, len(self.points), len(self.triangles))
            _ball_pass(
                self.points, self.triangles, self.offsets, self.faces_of, values, g["centres"], g["r2"], SUBDIVISION, _SHIFT,
                -(-len(out) // (_CHUNKS_PER_THREAD * threads)), out, mode, g["start"], g["length"], g["buf"], g["per"],
                self.stamp, *self.scratch,
            )  # fmt: skip
        self.stamp += len(out)
        g["walked"] = g["walked"] or mode == 1
        return out

    def sums(self, values):
        values = np.ascontiguousarray(values, dtype=np.float64)
        out = self._sums(self.main, values)
        if self.star and self.empty is None:
            self.empty = np.flatnonzero(~(out[:, -1] > 0))
        if self.empty is not None and len(self.empty):
            cell = np.zeros((len(self.empty), values.shape[1]))
            _star_sums(values, self.offsets, self.faces_of, self.empty, cell)
            out[self.empty] = cell
        return out


def ball_sums(points: np.ndarray, triangles: np.ndarray, values: np.ndarray, radius: float, *, n_centres=None):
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

    Returns
    -------
    (n_centres, k) float64
        Row ``i``: the sum over the triangles reached from point ``i`` through points inside the
        ball, each weighted by the share of its area inside (see the module docstring).
    """
    n = len(points) if n_centres is None else int(n_centres)
    return _Balls(points, triangles, radius, n, keep=False).sums(np.ascontiguousarray(values, dtype=np.float64))


@njit(cache=True)
def _sorted_unique(a):
    # sorts a slice in place (insertion sort up to 16 entries, else a merge sort: numba's
    # quicksort is quadratic on the nearly sorted, repetitive neighbour lists of a fan's apex)
    # and returns its number of distinct values, moved to its front
    d = a.shape[0]
    if d <= 16:
        for j in range(1, d):
            x = a[j]
            k = j - 1
            while k >= 0 and a[k] > x:
                a[k + 1] = a[k]
                k -= 1
            a[k + 1] = x
    else:
        a[:] = a[np.argsort(a, kind="mergesort")]
    u = 0
    for j in range(d):
        if j == 0 or a[j] != a[u - 1]:
            a[u] = a[j]
            u += 1
    return u


@njit(cache=True, parallel=True)
def _edge_lists(n, offsets, indices, keep):
    """The distinct other ends of the edges of the kept faces at each vertex ``v``, sorted:
    ``nb[start[v]:start[v] + degree[v]]``; returns ``(start, nb, degree)``."""
    start = np.zeros(n + 1, dtype=np.int64)
    for f in range(offsets.shape[0] - 1):
        if keep[f]:
            for p in range(offsets[f], offsets[f + 1]):
                start[indices[p] + 1] += 2
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    nb = np.empty(start[n], dtype=np.int64)
    for f in range(offsets.shape[0] - 1):
        if keep[f]:
            lo, hi = offsets[f], offsets[f + 1]
            for p in range(lo, hi):
                a, b = indices[p], indices[p + 1 if p + 1 < hi else lo]
                nb[fill[a]] = b
                fill[a] += 1
                nb[fill[b]] = a
                fill[b] += 1
    degree = np.zeros(n, dtype=np.int64)
    for v in prange(n):
        degree[v] = _sorted_unique(nb[start[v]:start[v + 1]])
    return start, nb, degree


@njit(cache=True, parallel=True)
def _edge_ends(vertices, first, stride, nb, degree, lengths, weights):
    """Every edge from each of its two ends ``v``, its other end ``nb[stride first[v] + j]`` for
    ``j < degree[v]``: its length and ``1 / deg v``, vertex by vertex into ``lengths`` and
    ``weights``; returns the number of entries written."""
    n = vertices.shape[0]
    at = np.zeros(n + 1, dtype=np.int64)
    for v in range(n):
        at[v + 1] = at[v] + degree[v]
    for v in prange(n):
        lo = stride * first[v]
        for j in range(degree[v]):
            u = nb[lo + j]
            dx, dy, dz = vertices[u, 0] - vertices[v, 0], vertices[u, 1] - vertices[v, 1], vertices[u, 2] - vertices[v, 2]
            lengths[at[v] + j] = np.sqrt(dx * dx + dy * dy + dz * dz)
            weights[at[v] + j] = 1.0 / degree[v]
    return at[n]


@njit(cache=True)
def _weighted_median(x, w):
    """The weighted median of ``x`` (reordered in place with ``w``): the smallest value whose
    cumulated weight (values up to it) reaches half the total, or, when that weight is half the
    total (to 1e-9), its mean with the next larger value (numpy's median for equal weights).
    A quickselect: three-way partitions around the median of three entries picked by a
    fixed pseudo-random sequence (expected linear time whatever the order; the same picks on
    every run)."""
    total = 0.0
    for i in range(w.shape[0]):
        total += w[i]
    half = 0.5 * total
    target = half * (1.0 - 1e-9)
    lo, hi, below = 0, x.shape[0], 0.0
    state = np.uint64(0x9E3779B97F4A7C15)
    while True:
        picks = np.empty(3, dtype=np.int64)
        for j in range(3):  # xorshift64
            state ^= state << np.uint64(13)
            state ^= state >> np.uint64(7)
            state ^= state << np.uint64(17)
            picks[j] = lo + np.int64(state % np.uint64(hi - lo))
        a, b, c = x[picks[0]], x[picks[1]], x[picks[2]]
        pivot = max(min(a, b), min(max(a, b), c))
        # [lo, lt) < pivot, [lt, i) == pivot, (gt, hi) > pivot
        lt, i, gt = lo, lo, hi - 1
        w_lt, w_eq = 0.0, 0.0
        while i <= gt:
            if x[i] < pivot:
                x[lt], x[i] = x[i], x[lt]
                w[lt], w[i] = w[i], w[lt]
                w_lt += w[lt]
                lt += 1
                i += 1
            elif x[i] > pivot:
                x[gt], x[i] = x[i], x[gt]
                w[gt], w[i] = w[i], w[gt]
                gt -= 1
            else:
                w_eq += w[i]
                i += 1
        if below + w_lt >= target:
            hi = lt
        elif below + w_lt + w_eq >= target:
            up_to = below + w_lt + w_eq
            if abs(up_to - half) <= 1e-9 * half and gt + 1 < x.shape[0]:
                nxt = np.inf  # the next larger value: everything above is to the right of gt
                for j in range(gt + 1, x.shape[0]):
                    nxt = min(nxt, x[j])
                if nxt < np.inf:
                    return 0.5 * (pivot + nxt)
            return pivot
        else:
            below += w_lt + w_eq
            lo = gt + 1


def default_radius(vertices: np.ndarray, polygons: Polygons) -> float:
    """`DEFAULT_RADIUS_EDGES` times the typical edge length: the median edge length with each
    vertex given the same weight, spread evenly over its edges (an edge ``(a, b)`` weighs
    ``1 / deg a + 1 / deg b``), over the faces with non-zero area (faces without area carry no
    weight anywhere, so their edges do not set the scale either).

    A median, not a mean: one far outlier vertex must not blow the ball up to the whole mesh.
    Weighted by vertex, not by edge: on a fan (a cone apex, a pole, a fan-triangulated cap of
    valence ``d``) half the edges are the long spokes, so the plain median over the edges is
    half a spoke, a ball over most of the fan for every vertex, and a cost quadratic in ``d``;
    with the weights the ``d`` spokes weigh about ``d / 3`` against ``2 d / 3`` for the rim
    edges, and the median is a rim edge. Where every vertex has the same valence (a torus or
    plane grid) the weights are equal and the rule is the plain median over the edges; on
    marching-cubes surfaces the two differ by less than 1 %, on scanned meshes by 1-3 %, on a
    level-3 icosphere by 4 % (its median falls between two classes of edge lengths; see
    docs/methods.md). Linear time: a counting sort of the edges by vertex and a quickselect."""
    return _default_radius(vertices, polygons)


def _default_radius(vertices, polygons, fan=None, weighty=None):
    """`default_radius`; ``fan``: the faces of every vertex (`faces_by_vertex`) of ``polygons``
    when they are triangles and the caller has them (the ball sums need them too), read instead
    of a counting sort of the edges: the same edges, lengths and weights, in the same order;
    ``weighty``: their faces of non-zero vector area, when the caller has them."""
    P = polygons
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    keep = weighty
    if keep is None:
        keep = faces_with_area(V, P)
    if not keep.any():
        raise ValueError("radius: every face has zero area; there is no edge length to scale a default radius")
    lengths = np.empty(2 * len(P.indices))
    weights = np.empty(2 * len(P.indices))
    if fan is not None and P.size == 3:
        offsets, faces_of = fan
        wide = np.empty(2 * len(faces_of), dtype=np.int64)
        degree = np.empty(len(V), dtype=np.int64)
        _triangle_neighbours(P.indices.reshape(-1, 3), offsets, faces_of, keep, wide, degree)
        k = _edge_ends(V, offsets, 2, wide, degree, lengths, weights)
    else:
        start, nb, degree = _edge_lists(len(V), P.offsets, P.indices, keep)
        k = _edge_ends(V, start, 1, nb, degree, lengths, weights)
    return DEFAULT_RADIUS_EDGES * float(_weighted_median(lengths[:k], weights[:k]))


@njit(cache=True, parallel=True)
def _triangle_neighbours(triangles, offsets, faces_of, keep, wide, degree):
    """The distinct vertices sharing a kept triangle with ``v``, sorted, to
    ``wide[2 offsets[v]:2 offsets[v] + degree[v]]`` (the lists `_edge_lists` sorts)."""
    for v in prange(degree.shape[0]):
        lo = 2 * offsets[v]
        d = 0
        few = offsets[v + 1] - offsets[v] <= 8  # the common valences: repeats dropped as they come
        for p in range(offsets[v], offsets[v + 1]):
            f = faces_of[p]
            if keep[f]:
                for c in range(3):
                    u = triangles[f, c]
                    if u == v:
                        continue
                    if few:
                        j = lo
                        while j < lo + d and wide[j] != u:
                            j += 1
                        if j < lo + d:
                            continue
                    wide[lo + d] = u
                    d += 1
        if few:  # distinct already: sorted by insertion (no slice: no reference counting)
            for j in range(lo + 1, lo + d):
                x = wide[j]
                q = j - 1
                while q >= lo and wide[q] > x:
                    wide[q + 1] = wide[q]
                    q -= 1
                wide[q + 1] = x
            degree[v] = d
        else:
            degree[v] = _sorted_unique(wide[lo:lo + d])


@njit(cache=True, parallel=True)
def _principal(S, U, use_mu1, k1, k2, d1, d2, reason):
    # per vertex: the shape operator -sym(muXY) / mu0 in the tangent plane of U, its eigen-pairs
    for i in prange(S.shape[0]):
        nx, ny, nz = U[i, 0], U[i, 1], U[i, 2]
        m0 = S[i, 0]
        if nx == 0.0 and ny == 0.0 and nz == 0.0:
            reason[i] = _NO_NORMAL
            undefined(i, k1, k2, d1, d2)
            continue
        if not m0 > 0.0:
            reason[i] = _UNDEFINED
            undefined(i, k1, k2, d1, d2)
            continue
        reason[i] = 0
        t1x, t1y, t1z, t2x, t2y, t2z = householder_basis(nx, ny, nz)
        # A = -sym(muXY) / mu0, entries xx, yy, zz, xy, xz, yz
        axx, ayy, azz = -S[i, 2] / m0, -S[i, 3] / m0, -S[i, 4] / m0
        axy, axz, ayz = -S[i, 5] / m0, -S[i, 6] / m0, -S[i, 7] / m0
        # A t1, A t2
        p0 = axx * t1x + axy * t1y + axz * t1z
        p1 = axy * t1x + ayy * t1y + ayz * t1z
        p2 = axz * t1x + ayz * t1y + azz * t1z
        q0 = axx * t2x + axy * t2y + axz * t2z
        q1 = axy * t2x + ayy * t2y + ayz * t2z
        q2 = axz * t2x + ayz * t2y + azz * t2z
        a = t1x * p0 + t1y * p1 + t1z * p2
        b = t1x * q0 + t1y * q1 + t1z * q2
        c = t2x * q0 + t2y * q1 + t2z * q2
        K1, K2, ex, ey, ez, fx, fy, fz = principal_from_form(a, b, c, t1x, t1y, t1z, t2x, t2y, t2z, nx, ny, nz)
        if use_mu1:
            half = 0.5 * (a - c)
            gap = np.sqrt(half * half + b * b)  # (lambda1 - lambda2) / 2
            H = S[i, 1] / (2.0 * m0)
            K1, K2 = H + gap, H - gap
        k1[i], k2[i] = K1, K2
        d1[i, 0], d1[i, 1], d1[i, 2] = ex, ey, ez
        d2[i, 0], d2[i, 1], d2[i, 2] = fx, fy, fz


@njit(cache=True, parallel=True)
def _ball_normals(summed, cancel, U):
    # row i: summed[i, :3] normalized, or zero where its length is not above cancel * summed[i, 3]
    # (numpy's norm: sqrt((x x + y y) + z z))
    for i in prange(U.shape[0]):
        x, y, z = summed[i, 0], summed[i, 1], summed[i, 2]
        length = np.sqrt((x * x + y * y) + z * z)
        if length > cancel * summed[i, 3] and length > 0.0:
            U[i, 0], U[i, 1], U[i, 2] = x / length, y / length, z / length
        else:
            U[i, 0], U[i, 1], U[i, 2] = 0.0, 0.0, 0.0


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
        median edge length, each vertex weighing alike (`default_radius`). For marching-cubes
        surfaces: 2-3 voxels for smooth fields, 4-8 for binary masks (docs/methods.md).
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
    if radius is not None:  # (the default is chosen below, from the faces by vertex the balls need too)
        if isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer, np.floating)):
            raise ValueError(f"radius must be a positive number, got {radius!r}")
        radius = float(radius)
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be a finite positive number, got {radius!r}")

    n = len(vertices)
    with parallel_chunks(_ROWS_PER_CHUNK, n):  # per-face and per-vertex kernels: chunks to whichever thread is free
        points, point_normals, triangles = centroid_fan(vertices, polygons, normals)
        fan = faces_by_vertex(Polygons(None, triangles.reshape(-1), 3), len(points))
        own = polygons.size == 3 and len(triangles) == polygons.n_faces  # the polygons' own triangles
        if field == "ball":
            vector_area = np.empty((len(triangles), 4))
            _vector_areas(points, triangles, vector_area)
        if radius is None:  # with the polygons' own triangles, their faces by vertex are the fan's
            weighty = None
            if own and field == "ball":  # and their faces of non-zero area those of non-zero vector area
                weighty = np.empty(len(triangles), dtype=np.bool_)
                _nonzero_rows(vector_area, weighty)
            radius = _default_radius(vertices, polygons, fan if own else None, weighty)
        balls = _Balls(points, triangles, radius, n, keep=field == "ball", star=True, fan=fan)
        if field == "ball":
            summed = balls.sums(vector_area)
            # a closed piece inside the ball: its vector areas cancel (to round-off), no normal
            U = np.empty((n, 3))
            _ball_normals(summed, CANCEL, U)
            if polygons.size == 3:  # no centroids
                point_normals = U
            else:
                points, point_normals, triangles = centroid_fan(vertices, polygons, U)
        else:
            U = np.ascontiguousarray(normals, dtype=np.float64)
        values = np.empty((len(triangles), 8 if field == "ball" else 9))  # the areas: to find the balls holding none
        _ball_values(points, np.ascontiguousarray(point_normals, dtype=np.float64), triangles, values)
        S = balls.sums(values)

        k1, k2 = np.empty(n), np.empty(n)
        d1, d2 = np.empty((n, 3)), np.empty((n, 3))
        reason = np.empty(n, dtype=np.uint8)
        _principal(S, U, mean == "mu1", k1, k2, d1, d2, reason)

    return {
        "normals": U,
        "k1": k1,
        "k2": k2,
        "d1": d1,
        "d2": d2,
        "reason": reason,
    }
