"""Interoperability with other mesh libraries: trimesh, PyVista, meshio and nibabel (GIfTI).

Two directions:

* **in** — `as_arrays(obj)` turns a ``trimesh.Trimesh``, a ``pyvista.PolyData``, a
  ``meshio.Mesh`` or a ``nibabel.gifti.GiftiImage`` (a surface) into the ``(vertices, faces)`` arrays every curvtensor function takes, row
  ``i`` of ``vertices`` being point ``i`` of the object (nothing is merged, dropped or
  reordered), so a result can be attached back to the object.
* **out** — `to_trimesh`, `to_pyvista` and `to_meshio` return a new object of that library with
  the curvature attached as per-vertex data named ``k1``, ``k2``, ``d1``, ``d2``, ``normals``,
  ``mean``, ``gaussian``, ``shape_index``, ``curvedness``, ``valid``, ``reason`` (and, for
  PyVista, ``tensor`` as 9 components), so that ``mesh.plot(scalars="k1")`` or a glyph filter on
  ``d1`` works directly.

The libraries are optional (``pip install 'curvtensor[interop]'``) and imported only when used:
an object can only be of a library's type once that library has been imported, so `as_arrays`
looks its types up in ``sys.modules`` and never imports anything itself.

Example (needs trimesh)::

    import trimesh, curvtensor as ct
    from curvtensor import interop
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=2.0)
    c = ct.curvature(*interop.as_arrays(mesh))        # k1 = k2 = 0.5 (outward normals)
    mesh = interop.to_trimesh(mesh, result=c)         # mesh.vertex_attributes["k1"]
"""

from __future__ import annotations

import sys

import numpy as np

from ..errors import MeshError
from ..mesh.polygons import Polygons, as_polygons, as_vertices
from ..result import Curvature

__all__ = ["as_arrays", "is_mesh_object", "point_fields", "to_trimesh", "to_pyvista", "to_meshio", "join_blocks", "meshio_cells"]


def _types(module: str, *names: str) -> tuple[type, ...]:
    mod = sys.modules.get(module)
    return tuple(getattr(mod, n) for n in names if mod is not None and hasattr(mod, n))


def _kinds() -> tuple[type, ...]:
    return (_types("trimesh", "Trimesh") + _types("pyvista", "PolyData") + _types("meshio", "Mesh")
            + _types("nibabel.gifti", "GiftiImage"))


def is_mesh_object(obj) -> bool:
    """True if ``obj`` is a ``trimesh.Trimesh``, ``pyvista.PolyData``, ``meshio.Mesh`` or
    ``nibabel.gifti.GiftiImage``."""
    kinds = _kinds()
    return bool(kinds) and isinstance(obj, kinds)


def as_arrays(obj) -> tuple[np.ndarray, np.ndarray | Polygons]:
    """The vertices and faces of a mesh object of another library.

    Parameters
    ----------
    obj : trimesh.Trimesh, pyvista.PolyData, meshio.Mesh or nibabel.gifti.GiftiImage
        ``Trimesh``: its ``vertices`` and ``faces`` as stored (trimesh may already have merged
        vertices when the object was built with ``process=True``, its default).
        ``PolyData``: its points and polygon faces (triangle strips are split into triangles;
        lines and vertex cells are ignored). ``meshio.Mesh``: its points (2-D points get
        ``z = 0``) and its ``triangle``, ``quad`` and ``polygon`` cell blocks, in order.
        ``GiftiImage``: its ``NIFTI_INTENT_POINTSET`` and ``NIFTI_INTENT_TRIANGLE`` data arrays
        (as `nibabel.load` gives a ``.surf.gii``).

    Returns
    -------
    vertices : (n, 3) float64
        One row per point of the object, in its order.
    faces : (m, k) int64, or `curvtensor.Polygons` when face sizes are mixed
        Counter-clockwise as the object stores them.

    Raises
    ------
    TypeError
        If ``obj`` is none of these types (a plain array needs its faces given separately).
    MeshError
        If the object has no polygon faces.
    """
    if _types("trimesh", "Trimesh") and isinstance(obj, _types("trimesh", "Trimesh")):
        V = np.array(obj.vertices, dtype=np.float64)
        F = np.array(obj.faces, dtype=np.int64).reshape(-1, 3)
        if not len(F):
            raise MeshError("the trimesh.Trimesh has no faces")
        return V, F
    if _types("pyvista", "PolyData") and isinstance(obj, _types("pyvista", "PolyData")):
        return _from_pyvista(obj)
    if _types("meshio", "Mesh") and isinstance(obj, _types("meshio", "Mesh")):
        return _from_meshio(obj)
    if _types("nibabel.gifti", "GiftiImage") and isinstance(obj, _types("nibabel.gifti", "GiftiImage")):
        return _from_gifti(obj)
    raise TypeError(
        "expected (vertices, faces) arrays, or a trimesh.Trimesh, pyvista.PolyData, meshio.Mesh or "
        "nibabel GiftiImage; "
        f"got {type(obj).__module__}.{type(obj).__qualname__} without faces"
    )


def _unpad(padded: np.ndarray) -> list[np.ndarray]:
    """Split a VTK cell array ``[k, i0, ..., ik-1, k, ...]`` into index arrays."""
    out, pos, n = [], 0, len(padded)
    while pos < n:
        k = int(padded[pos])
        out.append(padded[pos + 1 : pos + 1 + k])
        pos += 1 + k
    return out


def _pack(faces: list[np.ndarray], n_vertices: int):
    sizes = {len(f) for f in faces}
    if len(sizes) == 1:
        return np.stack(faces).astype(np.int64)
    return as_polygons(faces, n_vertices)


def _from_pyvista(poly) -> tuple[np.ndarray, np.ndarray | list]:
    if poly.n_strips:
        poly = poly.triangulate()  # strips become triangles; the points are kept as they are
    V = np.array(poly.points, dtype=np.float64).reshape(-1, 3)
    padded = np.asarray(poly.faces, dtype=np.int64)
    if not padded.size:
        raise MeshError("the pyvista.PolyData has no polygon faces (only points or lines?)")
    if poly.is_all_triangles:
        return V, padded.reshape(-1, 4)[:, 1:].copy()
    return V, _pack(_unpad(padded), len(V))


def _from_meshio(mesh) -> tuple[np.ndarray, np.ndarray | list]:
    V = np.asarray(mesh.points, dtype=np.float64)
    if V.ndim == 2 and V.shape[1] == 2:
        V = np.column_stack([V, np.zeros(len(V))])
    blocks = [np.asarray(c.data, dtype=np.int64) for c in mesh.cells if c.type in ("triangle", "quad", "polygon")]
    blocks = [b for b in blocks if b.size]
    if not blocks:
        raise MeshError("the meshio.Mesh has no triangle, quad or polygon cells")
    return V, join_blocks(blocks)


def _from_gifti(img) -> tuple[np.ndarray, np.ndarray]:
    points = img.get_arrays_from_intent("NIFTI_INTENT_POINTSET")
    tris = img.get_arrays_from_intent("NIFTI_INTENT_TRIANGLE")
    if not points or not tris:
        raise MeshError("the GiftiImage has no POINTSET and TRIANGLE arrays (not a surface: a .shape.gii or "
                        ".func.gii holds values only)")
    V = np.array(points[0].data, dtype=np.float64).reshape(-1, 3)
    F = np.array(tris[0].data, dtype=np.int64)
    if F.ndim != 2 or F.shape[1] != 3:
        raise MeshError(f"the GiftiImage's TRIANGLE array has shape {F.shape}, expected (m, 3)")
    return V, F


def join_blocks(blocks: list[np.ndarray]):
    """meshio's cell blocks (each (m_b, k_b)) joined in order: one (m, k) array when every block
    has the same k, else `Polygons`."""
    sizes = {b.shape[1] for b in blocks}
    if len(sizes) == 1:
        return np.concatenate(blocks)
    counts = np.concatenate([np.full(len(b), b.shape[1], dtype=np.int64) for b in blocks])
    offsets = np.zeros(len(counts) + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    return Polygons(offsets, np.concatenate([b.reshape(-1) for b in blocks]).astype(np.int64))


def meshio_cells(P):
    """`Polygons` as meshio cell blocks: consecutive runs of equal size, so the faces keep their order."""
    if P.size == 3:
        return [("triangle", P.as_array())]
    if P.size == 4:
        return [("quad", P.as_array())]
    sizes = P.sizes
    cuts = np.flatnonzero(np.diff(sizes)) + 1
    blocks = []
    for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, len(sizes)]):
        k = int(sizes[lo])
        data = P.indices[P.offsets[lo] : P.offsets[hi]].reshape(-1, k)
        blocks.append(({3: "triangle", 4: "quad"}.get(k, "polygon"), data))
    return blocks


# ---------------------------------------------------------------------------------------------
# out


def point_fields(result: Curvature, *, tensor: bool = False) -> dict[str, np.ndarray]:
    """Per-vertex arrays of ``result`` by name, vectors kept as (n, 3).

    ``normals, d1, d2`` (n, 3) float64; ``k1, k2, mean, gaussian, shape_index, curvedness``
    (n,) float64; ``valid`` (n,) uint8 (1 where valid), ``reason`` (n,) uint8; with
    ``tensor=True`` also ``tensor`` as (n, 9) float64, row-major ``result.tensor``: for ``taubin`` the paper's estimated ``M~`` (equation (2)); for the other
    methods the matrix ``M`` of equations (3)-(4) built from their ``k1, k2, d1, d2``.
    """
    out = {
        name: value.astype(np.uint8) if value.dtype == bool else np.ascontiguousarray(value)
        for name, value in result.as_dict(tensor=False).items()
    }
    if tensor:
        out["tensor"] = np.ascontiguousarray(result.tensor.reshape(len(result), 9))
    return out


def _mesh_and_result(mesh, faces, result):
    if is_mesh_object(mesh):
        if faces is not None:
            raise ValueError("faces: give either a mesh object or (vertices, faces), not both")
        V, F = as_arrays(mesh)
    else:
        if faces is None:
            raise ValueError("faces: required when the first argument is an array of vertices")
        V = as_vertices(mesh)
        F = faces
    P = as_polygons(F, len(V))
    if result is not None and len(result) != len(V):
        raise MeshError(f"result has {len(result)} rows but the mesh has {len(V)} vertices")
    return V, P


def to_trimesh(mesh, faces=None, result: Curvature | None = None):
    """A ``trimesh.Trimesh`` with the curvature in ``vertex_attributes``.

    Parameters
    ----------
    mesh : (n, 3) array-like, or a trimesh.Trimesh / pyvista.PolyData / meshio.Mesh
        The vertices (then ``faces`` is required), or a mesh object; a ``Trimesh`` is copied,
        never modified.
    faces : faces as accepted by `curvtensor.curvature`, optional
        Polygons are split into triangle fans (trimesh stores triangles only); the vertices and
        so the per-vertex data are unchanged.
    result : Curvature, optional
        Attached as ``vertex_attributes`` named as in `point_fields` (no ``tensor``).

    Returns
    -------
    trimesh.Trimesh
        Built with ``process=False``: vertex ``i`` is row ``i`` of the result.
    """
    import trimesh

    from ..mesh.measure import fan_triangles

    if isinstance(mesh, trimesh.Trimesh) and faces is None:
        out = mesh.copy()
        if result is not None and len(result) != len(out.vertices):
            raise MeshError(f"result has {len(result)} rows but the mesh has {len(out.vertices)} vertices")
    else:
        V, P = _mesh_and_result(mesh, faces, result)  # checks the result's length
        out = trimesh.Trimesh(vertices=V, faces=fan_triangles(P).copy(), process=False)
    if result is not None:
        out.vertex_attributes.update(point_fields(result))
    return out


def to_pyvista(mesh, faces=None, result: Curvature | None = None):
    """A ``pyvista.PolyData`` with the curvature as point data.

    Parameters
    ----------
    mesh : (n, 3) array-like, or a trimesh.Trimesh / pyvista.PolyData / meshio.Mesh
        The vertices (then ``faces`` is required), or a mesh object; a ``PolyData`` is copied,
        never modified.
    faces : faces as accepted by `curvtensor.curvature`, optional
    result : Curvature, optional
        Attached as ``point_data`` named as in `point_fields`, vectors ``normals, d1, d2`` as
        (n, 3) arrays (so ``poly.glyph(orient="d1")`` draws principal directions) and
        ``tensor`` as (n, 9); ``mean`` is made the active scalars.

    Returns
    -------
    pyvista.PolyData
    """
    import pyvista as pv

    if isinstance(mesh, pv.PolyData) and faces is None:
        out = mesh.copy()
        n = out.n_points
    else:
        V, P = _mesh_and_result(mesh, faces, result)
        cells = np.concatenate([np.r_[len(P.face(f)), P.face(f)] for f in range(P.n_faces)]) if not P.size else (
            np.column_stack([np.full(P.n_faces, P.size), P.as_array()]).ravel()
        )
        out = pv.PolyData(V, cells.astype(np.int64))
        n = len(V)
    if result is not None:
        if len(result) != n:
            raise MeshError(f"result has {len(result)} rows but the mesh has {n} points")
        for name, value in point_fields(result, tensor=True).items():
            out.point_data[name] = value
        out.set_active_scalars("mean")
    return out


def to_meshio(mesh, faces=None, result: Curvature | None = None):
    """A ``meshio.Mesh`` with the curvature as ``point_data`` (vectors as (n, 3), as in `to_pyvista`)."""
    import meshio

    V, P = _mesh_and_result(mesh, faces, result)
    data = point_fields(result) if result is not None else {}
    return meshio.Mesh(V, meshio_cells(P), point_data=data)
