"""Face vector areas and vertex normals (Section 4 of Taubin 1995, first task).

The vector area of a face is ``A_f = |f| N_f``: its length is the face's area and its direction
the face's unit normal, following the orientation of the face's vertex order (counter-clockwise
seen from the side the normal points to). For a triangle ``(a, b, c)`` it is
``(v_b - v_a) x (v_c - v_a) / 2``; for a polygon the sum of the triangles of a fan from its first
vertex, which is exact for planar polygons and the least-squares plane normal for the others.

The paper's vertex normal is the normalized sum of the incident faces' normals weighted by the
faces' areas, that is the normalized sum of their vector areas::

    N_i = sum_{f in F^i} A_f / || sum_{f in F^i} A_f ||

Where that sum vanishes (an unreferenced vertex, only degenerate faces, faces that cancel) the
normal is undefined: `vertex_normals` returns a zero row there, and the estimators mark the
vertex invalid.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernels import SMALL_FACE, face_range, vector_area
from .polygons import Polygons, repeats_a_vertex
from .topology import parallel_chunks

__all__ = ["face_vector_areas", "vertex_normals", "area_normal", "normalized", "NORMAL_WEIGHTS"]

#: The vertex-normal weightings `vertex_normals` knows ("area" is the paper's).
NORMAL_WEIGHTS = ("area", "angle", "max")


@njit(cache=True)
def _face_vector_areas(vertices, offsets, indices, k, n_faces):
    out = np.empty((n_faces, 3))
    for f in range(n_faces):
        start, end = face_range(offsets, k, f)
        out[f, 0], out[f, 1], out[f, 2] = vector_area(vertices, indices, start, end)
    return out


@njit(cache=True)
def _area_weighted_normals(vertices, offsets, indices, k, n_faces, normals):
    """Add each face's vector area to its corners' rows of ``normals``, then normalize rows."""
    for f in range(n_faces):
        start, end = face_range(offsets, k, f)
        ax, ay, az = vector_area(vertices, indices, start, end)
        for c in range(start, end):
            i = indices[c]
            normals[i, 0] += ax
            normals[i, 1] += ay
            normals[i, 2] += az
    _normalize_rows(normals)


@njit(cache=True)
def _angle_weighted_normals(vertices, offsets, indices, k, n_faces, normals, max_weights):
    """Add each face's unit normal times the corner angle (Thürmer-Wüthrich 1998), or, with
    ``max_weights``, ``(e1 x e2) / (|e1|^2 |e2|^2)`` per corner (Max 1999), then normalize."""
    for f in range(n_faces):
        start, end = face_range(offsets, k, f)
        ax, ay, az = vector_area(vertices, indices, start, end)
        area = np.sqrt(ax * ax + ay * ay + az * az)
        if area == 0.0:
            continue
        nx, ny, nz = ax / area, ay / area, az / area
        size = end - start
        for c in range(size):
            i = indices[start + c]
            p = indices[start + (c + size - 1) % size]
            q = indices[start + (c + 1) % size]
            ux, uy, uz = vertices[q, 0] - vertices[i, 0], vertices[q, 1] - vertices[i, 1], vertices[q, 2] - vertices[i, 2]
            vx, vy, vz = vertices[p, 0] - vertices[i, 0], vertices[p, 1] - vertices[i, 1], vertices[p, 2] - vertices[i, 2]
            uu = ux * ux + uy * uy + uz * uz
            vv = vx * vx + vy * vy + vz * vz
            if uu == 0.0 or vv == 0.0:
                continue
            if max_weights:
                # Max's weight: the corner's cross product divided by both squared edge lengths,
                # exact for vertices on a sphere.
                cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
                s = 1.0 / (uu * vv)
                normals[i, 0] += cx * s
                normals[i, 1] += cy * s
                normals[i, 2] += cz * s
            else:
                cos = (ux * vx + uy * vy + uz * vz) / np.sqrt(uu * vv)
                angle = np.arccos(min(1.0, max(-1.0, cos)))
                normals[i, 0] += angle * nx
                normals[i, 1] += angle * ny
                normals[i, 2] += angle * nz
    _normalize_rows(normals)


@njit(cache=True, inline="always")
def normalized(x, y, z):
    """``(x, y, z)`` divided by its length; unchanged (zero) where the length is zero."""
    length = np.sqrt(x**2 + y**2 + z**2)
    if length > 0.0:
        return x / length, y / length, z / length
    return x, y, z


@njit(cache=True)
def _normalize_rows(normals):
    for i in range(normals.shape[0]):
        normals[i, 0], normals[i, 1], normals[i, 2] = normalized(normals[i, 0], normals[i, 1], normals[i, 2])


@njit(cache=True, inline="always")
def area_normal(vertices, indices, k, corner, lo, hi):
    """The paper's normal of one vertex, gathered through its corners ``corner[lo:hi]`` of a
    `curvtensor.mesh.topology.Corners` index (faces of ``k`` vertices): the normalized sum of
    the faces' vector areas, added in face order — the same sum, to the last bit, as
    `vertex_normals`' loop over the faces. Zero where the sum is zero."""
    sx = sy = sz = 0.0
    if k == 3:  # written out: half the time of `vector_area`'s loops (the index has no face repeating a vertex)
        for p in range(lo, hi):
            s = corner[p] - corner[p] % 3
            a, b, c = indices[s], indices[s + 1], indices[s + 2]
            ux, uy, uz = vertices[b, 0] - vertices[a, 0], vertices[b, 1] - vertices[a, 1], vertices[b, 2] - vertices[a, 2]
            vx, vy, vz = vertices[c, 0] - vertices[a, 0], vertices[c, 1] - vertices[a, 1], vertices[c, 2] - vertices[a, 2]
            sx += 0.5 * (uy * vz - uz * vy)
            sy += 0.5 * (uz * vx - ux * vz)
            sz += 0.5 * (ux * vy - uy * vx)
        return normalized(sx, sy, sz)
    for p in range(lo, hi):
        c = corner[p]
        s = c - c % k
        ax, ay, az = vector_area(vertices, indices, s, s + k)
        sx += ax
        sy += ay
        sz += az
    return normalized(sx, sy, sz)


@njit(cache=True, parallel=True)
def _gathered_area_normals(vertices, indices, k, start, corner, normals):
    for i in prange(normals.shape[0]):
        normals[i, 0], normals[i, 1], normals[i, 2] = area_normal(vertices, indices, k, corner, start[i], start[i + 1])


def face_vector_areas(vertices: np.ndarray, polygons: Polygons) -> np.ndarray:
    """Vector areas of the faces.

    Parameters
    ----------
    vertices : (n, 3) float64
        Validated vertex coordinates (`curvtensor.mesh.as_vertices`).
    polygons : Polygons
        Validated faces (`curvtensor.mesh.as_polygons`).

    Returns
    -------
    (m, 3) float64
        ``|f| N_f`` per face: its norm is the area, its direction the unit normal of the face's
        orientation. Zero for faces that repeat a vertex or have no area.
    """
    out = _face_vector_areas(vertices, polygons.kernel_offsets, polygons.indices, polygons.size, polygons.n_faces)
    if _has_large_faces(polygons):
        out[repeats_a_vertex(polygons)] = 0.0
    return out


def _has_large_faces(P: Polygons) -> bool:
    """Faces that `vector_area` does not search for repeated vertices (more than `SMALL_FACE`)."""
    return P.size > SMALL_FACE or (P.size == 0 and P.n_faces > 0 and int(P.sizes.max()) > SMALL_FACE)


def vertex_normals(vertices: np.ndarray, polygons: Polygons, *, weighting: str = "area", corners=None) -> np.ndarray:
    """Unit vertex normals.

    Parameters
    ----------
    vertices : (n, 3) float64
        Validated vertex coordinates.
    polygons : Polygons
        Validated faces; their vertex order fixes the side the normals point to
        (counter-clockwise seen from outside gives outward normals).
    weighting : {"area", "angle", "max"}
        ``"area"``: the paper's normal, the incident face normals weighted by face area.
        ``"angle"``: weighted by the face's interior angle at the vertex (Thürmer & Wüthrich 1998).
        ``"max"``: Max's weights (N. Max, "Weights for computing vertex normals from facet normals",
        J. Graphics Tools 4(2), 1999), exact for vertices lying on a sphere.
    corners : Corners, optional
        The vertex-to-corner index of `curvtensor.mesh.topology.check_indexed` (faces of one
        size): the ``"area"`` normals are then gathered vertex by vertex on every core, the same
        values to the last bit.

    Returns
    -------
    (n, 3) float64
        Unit normals; a row of zeros where the normal is undefined (an unreferenced vertex, or
        incident faces whose weighted normals sum to zero).
    """
    if weighting == "area" and corners is not None and polygons.size:
        normals = np.empty_like(vertices, dtype=np.float64)
        with parallel_chunks(1 << 12, len(vertices)):
            _gathered_area_normals(vertices, polygons.indices, polygons.size, corners.start, corners.corner, normals)
        return normals
    normals = np.zeros_like(vertices, dtype=np.float64)
    if _has_large_faces(polygons):  # faces repeating a vertex are dropped
        polygons = polygons.select(~repeats_a_vertex(polygons))
    args = (vertices, polygons.kernel_offsets, polygons.indices, polygons.size, polygons.n_faces, normals)
    if weighting == "area":
        _area_weighted_normals(*args)
    elif weighting in ("angle", "max"):
        _angle_weighted_normals(*args, weighting == "max")
    else:
        raise ValueError(f"normals must be one of {NORMAL_WEIGHTS} or an (n, 3) array, got {weighting!r}")
    return normals
