"""``rusinkiewicz``: per-face curvature tensors from normal differences (Rusinkiewicz 2004).

S. Rusinkiewicz, "Estimating curvatures and their derivatives on triangle meshes", Proc. 3DPVT
2004, pp. 486-493, doi:10.1109/TDPVT.2004.1335277.

1. **Per face** (their Section 3.1): in an orthonormal frame ``(u_f, v_f)`` of the face's plane,
   the second fundamental form ``II = [[e, f], [f, g]]`` satisfies, for each edge ``e_k``
   (the edge opposite corner k) and the difference of the vertex normals along it,
   ``II (e_k.u, e_k.v)^t = ((n_b - n_a).u, (n_b - n_a).v)^t`` (their equation (3)): six
   equations in three unknowns, solved by least squares.
2. **Per vertex** (Section 3.2-3.3): each incident face's frame is rotated about the axis
   ``n_f x N_i`` onto the vertex's tangent plane ("rotating the coordinate system"), ``II`` is
   re-expressed in the vertex frame (their equation (5)), and the tensors are averaged with the
   face's mixed Voronoi area at that corner (Meyer et al. 2003) as the weight.
3. ``k1 >= k2`` and ``d1, d2`` are the eigenpairs of the averaged 2x2 tensor.

Sign: ``II = dN`` (the derivative of the normal), so a sphere with outward normals has
``II = I / r``: already the library's sign. The normals are the vertex normals passed in (the
paper's area weighting by default; Rusinkiewicz uses Max's weights, ``normals="max"``).
`curvtensor.Curvature.tensor` is ``M`` of equations (3)-(4) of Taubin (1995) from the result.

Boundary vertices average their one-sided faces (no special case). Polygons are split into the
fan of triangles from their first vertex. One pass over faces, one over corners (numba): linear.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..mesh.measure import fan_triangles
from ..mesh.polygons import Polygons, repeats_a_vertex
from .kernels import DEGENERATE, principal_from_form, tangent_bases, undefined
from .meyer import corner_areas

__all__ = ["estimate", "face_tensors"]


@njit(cache=True, inline="always")
def _dot(ax, ay, az, bx, by, bz):
    return ax * bx + ay * by + az * bz


@njit(cache=True)
def _face_tensors(vertices, normals, triangles, frames, forms):
    """Least-squares ``II`` per face in the frame ``(u_f, v_f, n_f)`` (rows of ``frames[f]``).
    A face with zero area, a corner without a normal, or a system whose determinant is below
    `DEGENERATE` times the cube of its mean diagonal (a sliver) gets NaN: it is left out of
    the average."""
    for f in range(triangles.shape[0]):
        bad = False
        for c in range(3):
            p = triangles[f, c]
            if normals[p, 0] == 0.0 and normals[p, 1] == 0.0 and normals[p, 2] == 0.0:
                bad = True
        i0, i1, i2 = triangles[f, 0], triangles[f, 1], triangles[f, 2]
        # edge k is opposite corner k: e0 = v2 - v1, e1 = v0 - v2, e2 = v1 - v0
        e0x, e0y, e0z = vertices[i2, 0] - vertices[i1, 0], vertices[i2, 1] - vertices[i1, 1], vertices[i2, 2] - vertices[i1, 2]
        e1x, e1y, e1z = vertices[i0, 0] - vertices[i2, 0], vertices[i0, 1] - vertices[i2, 1], vertices[i0, 2] - vertices[i2, 2]
        nx, ny, nz = e0y * e1z - e0z * e1y, e0z * e1x - e0x * e1z, e0x * e1y - e0y * e1x
        area2 = np.sqrt(nx * nx + ny * ny + nz * nz)
        le0 = np.sqrt(e0x * e0x + e0y * e0y + e0z * e0z)
        if bad or area2 == 0.0 or le0 == 0.0:
            for r in range(3):
                forms[f, r] = np.nan
                for c in range(3):
                    frames[f, r, c] = np.nan
            continue
        nx, ny, nz = nx / area2, ny / area2, nz / area2
        ux, uy, uz = e0x / le0, e0y / le0, e0z / le0
        vx, vy, vz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
        frames[f, 0, 0], frames[f, 0, 1], frames[f, 0, 2] = ux, uy, uz
        frames[f, 1, 0], frames[f, 1, 1], frames[f, 1, 2] = vx, vy, vz
        frames[f, 2, 0], frames[f, 2, 1], frames[f, 2, 2] = nx, ny, nz
        w00 = w01 = w11 = w12 = w22 = 0.0
        m0 = m1 = m2 = 0.0
        for k in range(3):
            a = triangles[f, (k + 1) % 3]
            b = triangles[f, (k + 2) % 3]
            ex, ey, ez = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
            dx, dy, dz = normals[b, 0] - normals[a, 0], normals[b, 1] - normals[a, 1], normals[b, 2] - normals[a, 2]
            eu, ev = _dot(ex, ey, ez, ux, uy, uz), _dot(ex, ey, ez, vx, vy, vz)
            dnu, dnv = _dot(dx, dy, dz, ux, uy, uz), _dot(dx, dy, dz, vx, vy, vz)
            w00 += eu * eu
            w01 += eu * ev
            w11 += eu * eu + ev * ev
            w12 += eu * ev
            w22 += ev * ev
            m0 += dnu * eu
            m1 += dnu * ev + dnv * eu
            m2 += dnv * ev
        # Solve [[w00, w01, 0], [w01, w11, w12], [0, w12, w22]] (e, f, g) = (m0, m1, m2).
        det = w00 * (w11 * w22 - w12 * w12) - w01 * w01 * w22
        scale = (w00 + w11 + w22) / 3.0
        # a sliver's edges do not span the plane: its system is singular to round-off
        if not (det > DEGENERATE * scale * scale * scale):
            forms[f, 0] = forms[f, 1] = forms[f, 2] = np.nan
            continue
        forms[f, 0] = (m0 * (w11 * w22 - w12 * w12) - w01 * (m1 * w22 - w12 * m2)) / det
        forms[f, 1] = (w00 * (m1 * w22 - w12 * m2) - m0 * w01 * w22) / det
        forms[f, 2] = (w00 * (w11 * m2 - m1 * w12) - w01 * w01 * m2 + m0 * w01 * w12) / det


@njit(cache=True)
def _average(normals, T1, T2, triangles, frames, forms, corner, acc):
    """Rotate every face's ``II`` into its corners' vertex frames and add it with the corner's
    mixed area (``acc[i] = (weight, e, f, g)`` in the basis ``T1[i], T2[i]``)."""
    for f in range(triangles.shape[0]):
        if not np.isfinite(forms[f, 0]):
            continue
        fe, ff, fg = forms[f, 0], forms[f, 1], forms[f, 2]
        ux, uy, uz = frames[f, 0, 0], frames[f, 0, 1], frames[f, 0, 2]
        vx, vy, vz = frames[f, 1, 0], frames[f, 1, 1], frames[f, 1, 2]
        ox, oy, oz = frames[f, 2, 0], frames[f, 2, 1], frames[f, 2, 2]
        for c in range(3):
            i = triangles[f, c]
            w = corner[f, c]
            if not (w > 0.0):
                continue
            # Rotate (u_f, v_f) about n_f x N_i so that n_f goes to N_i (Rusinkiewicz's
            # rot_coord_sys): subtract the component along the bisector-scaled perpendicular.
            px, py, pz = normals[i, 0], normals[i, 1], normals[i, 2]
            ndot = _dot(ox, oy, oz, px, py, pz)
            if ndot <= -1.0 + 1e-12:
                rux, ruy, ruz, rvx, rvy, rvz = -ux, -uy, -uz, -vx, -vy, -vz
            else:
                qx, qy, qz = px - ndot * ox, py - ndot * oy, pz - ndot * oz  # perp_old
                s = 1.0 / (1.0 + ndot)
                bx, by, bz = (ox + px) * s, (oy + py) * s, (oz + pz) * s  # dperp
                tu = _dot(ux, uy, uz, qx, qy, qz)
                tv = _dot(vx, vy, vz, qx, qy, qz)
                rux, ruy, ruz = ux - bx * tu, uy - by * tu, uz - bz * tu
                rvx, rvy, rvz = vx - bx * tv, vy - by * tv, vz - bz * tv
            # Re-express II in the vertex basis (their equation (5)).
            a1 = _dot(T1[i, 0], T1[i, 1], T1[i, 2], rux, ruy, ruz)
            b1 = _dot(T1[i, 0], T1[i, 1], T1[i, 2], rvx, rvy, rvz)
            a2 = _dot(T2[i, 0], T2[i, 1], T2[i, 2], rux, ruy, ruz)
            b2 = _dot(T2[i, 0], T2[i, 1], T2[i, 2], rvx, rvy, rvz)
            acc[i, 0] += w
            acc[i, 1] += w * (a1 * a1 * fe + 2.0 * a1 * b1 * ff + b1 * b1 * fg)
            acc[i, 2] += w * (a1 * a2 * fe + (a1 * b2 + b1 * a2) * ff + b1 * b2 * fg)
            acc[i, 3] += w * (a2 * a2 * fe + 2.0 * a2 * b2 * ff + b2 * b2 * fg)


@njit(cache=True)
def _principal(acc, normals, T1, T2, k1, k2, d1, d2):
    for i in range(acc.shape[0]):
        w = acc[i, 0]
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        if not (w > 0.0) or (nx == 0.0 and ny == 0.0 and nz == 0.0):
            undefined(i, k1, k2, d1, d2)
            continue
        (k1[i], k2[i], d1[i, 0], d1[i, 1], d1[i, 2],
         d2[i, 0], d2[i, 1], d2[i, 2]) = principal_from_form(
            acc[i, 1] / w, acc[i, 2] / w, acc[i, 3] / w,
            T1[i, 0], T1[i, 1], T1[i, 2], T2[i, 0], T2[i, 1], T2[i, 2], nx, ny, nz)  # fmt: skip


def _triangles(polygons: Polygons) -> np.ndarray:
    keep = ~repeats_a_vertex(polygons)
    P = polygons if keep.all() else polygons.select(keep)
    return np.ascontiguousarray(fan_triangles(P), dtype=np.int64)


def face_tensors(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray):
    """Per-face second fundamental forms (step 1).

    Returns
    -------
    triangles : (t, 3) int64
        The triangles (polygons fanned) the forms belong to.
    frames : (t, 3, 3) float64
        Rows ``u_f, v_f, n_f``: the face frame (``u_f`` along the edge opposite corner 0).
    forms : (t, 3) float64
        ``(e, f, g)`` of ``II`` in ``(u_f, v_f)``, library sign; NaN for degenerate faces.
    """
    triangles = _triangles(polygons)
    frames = np.empty((len(triangles), 3, 3))
    forms = np.empty((len(triangles), 3))
    _face_tensors(vertices, normals, triangles, frames, forms)
    return triangles, frames, forms


def estimate(vertices: np.ndarray, polygons: Polygons, normals: np.ndarray) -> dict:
    """Rusinkiewicz's estimator on validated arrays.

    Parameters
    ----------
    vertices : (n, 3) float64
    polygons : Polygons
        Triangles (other polygons are fanned into triangles).
    normals : (n, 3) float64
        Unit vertex normals, zero rows where undefined (faces touching such a vertex are skipped).

    Returns
    -------
    dict
        ``k1 >= k2`` (n,), 1/length (unit sphere, outward normals: 1); ``d1, d2`` (n, 3), ``d1 x d2 = N``;
        NaN where the vertex has no normal or no usable face.
    """
    n = len(vertices)
    triangles, frames, forms = face_tensors(vertices, polygons, normals)
    corner = corner_areas(vertices, triangles)
    T1, T2 = tangent_bases(normals)
    acc = np.zeros((n, 4))
    _average(normals, T1, T2, triangles, frames, forms, corner, acc)
    k1, k2 = np.empty(n), np.empty(n)
    d1, d2 = np.empty((n, 3)), np.empty((n, 3))
    _principal(acc, normals, T1, T2, k1, k2, d1, d2)
    return {"k1": k1, "k2": k2, "d1": d1, "d2": d2}
