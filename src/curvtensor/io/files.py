"""`load`, `save` and `load_result`: one entry for every format, chosen by content, then extension.

`load` returns the vertices and faces exactly as the file stores them — no merging of vertices,
no dropping of unreferenced ones, polygons kept as polygons — so that row ``i`` of every result
is vertex ``i`` of the file. The one exception is STL, a triangle soup without shared vertices:
its coincident corners are welded into vertices.

A file may be gzip-compressed (``mesh.ply.gz``, or any file starting with gzip's magic bytes).
The format is recognized from the content where it says what it is (PLY, OFF, binary STL,
FreeSurfer, GIfTI, VTK, glTF, NPZ), else from the extension.

`save` picks the format from the extension and writes atomically (`atomic_path`): the data goes
to a temporary file in the target's folder, renamed onto the target only once complete, so a
failed run never leaves a half-written file. `atomic_path` is the library's one atomic writer.
"""

from __future__ import annotations

import gzip
import mmap
import os
import re
import zlib
from pathlib import Path

import numpy as np

from ..errors import MeshError
from ..mesh.polygons import Polygons, as_polygons, as_vertices
from ..result import Curvature
from . import arrays, gltf, neuro, obj, off, ply, stl, vtk
from .atomic import atomic_path, write_text_atomic
from .common import MeshData, clean, fail

__all__ = ["load", "save", "load_result", "read", "read_with_result", "sniff", "vertex_fields", "atomic_path", "write_text_atomic", "MESH_FORMATS", "OUTPUT_FORMATS"]

#: Formats `load` reads, by name, with the extensions that name them.
MESH_FORMATS = {
    "ply": (".ply",), "obj": (".obj",), "off": (".off", ".coff", ".noff", ".stoff"), "stl": (".stl",),
    "gifti": (".gii",), "freesurfer": (".white", ".pial", ".inflated", ".sphere", ".orig", ".smoothwm", ".surf"),
    "vtk": (".vtk",), "vtp": (".vtp",), "vtu": (".vtu",), "gltf": (".gltf",), "glb": (".glb",), "npz": (".npz",),
}
#: Extensions `save` writes.
OUTPUT_FORMATS = (".ply", ".npz", ".csv", ".vtk", ".vtu", ".obj", ".off", ".stl", ".shape.gii", ".func.gii", ".curv")


def sniff(data: bytes) -> str | None:
    """The format of the bytes ``data`` when their content names it, else None."""
    head = data[:4096]
    if head.startswith(b"ply") and head[3:4] in (b"\n", b"\r"):
        return "ply"
    if head[:3] in neuro.FREESURFER_MAGIC:
        return "freesurfer"
    if head.startswith(b"glTF"):
        return "glb"
    if head.startswith(b"PK\x03\x04"):
        return "npz"
    if head.startswith(b"# vtk DataFile"):
        return "vtk"
    if head.lstrip().startswith(b"<"):
        if b"<GIFTI" in head:
            return "gifti"
        kind = re.search(rb'<VTKFile[^>]*?\stype="(\w+)"', head)
        if kind:
            return {b"PolyData": "vtp", b"UnstructuredGrid": "vtu"}.get(kind.group(1))
    if head.lstrip().startswith(b"{") and b'"asset"' in data[:1 << 20]:
        return "gltf"
    if off.HEADER.match(head):
        return "off"
    if stl.is_binary(data):
        return "stl"
    if re.match(rb"\s*solid\b", head) and re.search(rb"\bfacet\b", head):
        return "stl"
    if re.search(rb"(?m)^[ \t]*v[ \t]+[-+.0-9]", head):  # 'v x y z' lines: OBJ's vertices
        return "obj"
    return None


def _by_extension(path: Path) -> str | None:
    name = path.name.lower()
    if name.endswith(".gz"):
        name = name[:-3]
    for kind, exts in MESH_FORMATS.items():
        if any(name.endswith(e) for e in exts):
            return kind
    if re.match(r"^[lr]h\.", name):  # lh.white, rh.pial: FreeSurfer's naming
        return "freesurfer"
    return None


def _bytes(path: Path):
    """The content of ``path``: bytes, gunzipped; a big binary PLY is mapped instead (`mmap`:
    its records are converted straight from the page cache, without a copy of the file)."""
    if not path.is_file():
        raise FileNotFoundError(2, "No such file", str(path))
    with open(path, "rb") as f:
        head = f.read(64)
        if head.startswith(b"ply") and b"binary" in head and os.fstat(f.fileno()).st_size > 1 << 20:
            if hasattr(mmap, "MAP_POPULATE"):  # Linux: map every page at once, not fault by fault
                return mmap.mmap(f.fileno(), 0, flags=mmap.MAP_SHARED | mmap.MAP_POPULATE, prot=mmap.PROT_READ)
            return mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    data = path.read_bytes()
    if data[:2] == b"\x1f\x8b":
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError, zlib.error) as exc:
            raise fail(path, "", f"a damaged gzip file: {clean(exc)}") from None
    if data[:3] == b"\xef\xbb\xbf":  # a UTF-8 byte order mark before a text format
        data = data[3:]
    return data


def read(path) -> tuple[MeshData, str]:
    """The `MeshData` of a mesh file and the name of its format (see `load`)."""
    path = Path(path)
    data = _bytes(path)
    kind = sniff(data) or _by_extension(path)
    if kind is None:
        names = ", ".join(MESH_FORMATS)
        raise fail(path, "", f"unknown mesh format (neither its content nor its extension "
                   f"{clean(path.suffix) or 'none'} is one of: {names}; any of them may be gzipped)")
    readers = {
        "ply": ply.read, "obj": obj.read, "off": off.read, "stl": stl.read, "npz": arrays.read_npz,
        "gifti": neuro.read_gifti, "freesurfer": neuro.read_freesurfer,
        "vtk": lambda p, d: vtk.read(p, d, "vtk"), "vtp": lambda p, d: vtk.read(p, d, "vtp"),
        "vtu": lambda p, d: vtk.read(p, d, "vtu"), "gltf": lambda p, d: gltf.read(p, d, "gltf"),
        "glb": lambda p, d: gltf.read(p, d, "glb"),
    }
    return readers[kind](path, data), kind


def load(path) -> tuple[np.ndarray, np.ndarray | Polygons]:
    """Read a mesh file.

    Parameters
    ----------
    path : str or Path
        PLY, OBJ, OFF, STL, GIfTI, FreeSurfer surface, VTK (``.vtk .vtp .vtu``), glTF/GLB or
        our ``.npz``; any of them gzip-compressed. See ``docs/io.md`` for the variants.

    Returns
    -------
    vertices : (n, 3) float64
        In file order (STL: the welded corners, in order of first appearance).
    faces : (m, k) int64 array, or `curvtensor.Polygons` when face sizes are mixed
        Zero-based vertex indices, in file order, each face as the file orders its corners.
        Faces of mixed sizes (an OBJ of quads and triangles, an OFF with pentagons) come as
        `Polygons`: ``indices`` (sum k_f,) int64 and ``offsets`` (m + 1,) int64, face ``f``
        being ``indices[offsets[f]:offsets[f + 1]]`` (VTK's connectivity and offsets); every
        function taking ``faces`` accepts it, and it reads like a list of faces (``len``,
        ``F[f]``, iteration).

    Raises
    ------
    OSError
        If the file does not exist or cannot be read.
    MeshError
        If the file is not a mesh of a known format, or its content is bad: the message names
        the file and the place (line, element record, face). Faces of fewer than three vertices,
        fractional indices, indices out of range or beyond 64 bits, and counts the file does not
        hold are all errors (none is dropped silently).
    """
    mesh, _ = read(path)
    return _arrays(mesh)


def _arrays(mesh: MeshData):
    P = mesh.polygons
    if P.size:
        return mesh.vertices, P.as_array()
    return mesh.vertices, P  # mixed sizes: the compressed rows themselves, no object per face


def vertex_fields(result: Curvature) -> dict[str, np.ndarray]:
    """The per-vertex scalar fields written to files, named and ordered by
    `curvtensor.Curvature.as_dict` with ``split=True`` (``nx ny nz k1 k2 d1x ... d2z mean gaussian
    shape_index curvedness`` float64, ``valid`` and ``reason`` uint8)."""
    # vector components stay views of the (n, 3) arrays: the writers copy them block by block
    return {
        name: value.astype(np.uint8) if value.dtype == bool else value
        for name, value in result.as_dict(tensor=False, split=True).items()
    }


def _output_kind(path: Path) -> str:
    name = path.name.lower()
    for ext in sorted(OUTPUT_FORMATS, key=len, reverse=True):
        if name.endswith(ext):
            return ext
    if name.endswith(".gii"):
        raise MeshError(f"{clean(path)}: GIfTI output is '.shape.gii' or '.func.gii' (one data array per field)")
    raise MeshError(f"{clean(path)}: unknown output format '{clean(path.suffix)}'; curvtensor writes {', '.join(OUTPUT_FORMATS)}")


def save(path, vertices, faces, result: Curvature | None = None, *, field: str = "mean") -> Path:
    """Write a mesh and, optionally, its curvature.

    Parameters
    ----------
    path : str or Path
        The output; its extension picks the format:

        ``.ply``
            binary PLY; per-vertex float64 properties ``nx ny nz k1 k2 d1x d1y d1z d2x d2y d2z
            mean gaussian shape_index curvedness quality`` and uint8 ``valid``, ``reason``.
            ``quality`` repeats ``mean``: MeshLab reads only the properties it knows, and shows
            ``quality`` (with ``nx ny nz``) as its per-vertex scalar.
        ``.vtk``, ``.vtu``
            VTK files with every field as named point data, for ParaView.
        ``.npz``
            every array by name: ``vertices``, ``faces`` (or ``face_offsets`` and
            ``face_indices`` for mixed polygons), ``normals``, ``k1``, ``k2``, ``d1``, ``d2``,
            ``mean``, ``gaussian``, ``shape_index``, ``curvedness``, ``valid``, ``reason``, the
            method's flags as ``flag_<name>`` and ``method``; uncompressed.

        ``.csv``
            one row per vertex: ``x, y, z`` and the per-vertex fields, with a header line.
        ``.shape.gii``, ``.func.gii``
            GIfTI, one named data array per field (``normals``, ``d1``, ``d2`` as (n, 3)
            vectors), for FreeSurfer, Connectome Workbench, nilearn; no mesh (pair it with the
            surface it was computed on).
        ``.curv``
            a FreeSurfer morph file of the one field ``field`` (float32; 0 where invalid).
        ``.obj``, ``.off``, ``.stl``
            the mesh alone (STL: triangles only, float32).

        No format stores ``tensor``: it is ``k1, k2, d1, d2`` by equations (3)-(4) of the paper
        (`curvtensor.result.tensor_from_principal`; for ``taubin``, whose matrix is
        estimated first, to within 2e-15 of its largest entry), and `load_result` rebuilds it.
    vertices : (n, 3) array-like
    faces : faces as accepted by `curvtensor.curvature`
    result : Curvature, optional
        Per-vertex values to write with the mesh; must have one row per vertex. Required for
        ``.shape.gii``, ``.func.gii`` and ``.curv``.
    field : str
        For ``.curv``: the field written, one of ``k1 k2 mean gaussian shape_index curvedness``.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    ext = _output_kind(path)
    V = as_vertices(vertices)
    P = as_polygons(faces, len(V))
    if result is not None and len(result) != len(V):
        raise MeshError(f"the result has {len(result)} rows but the mesh has {len(V)} vertices")
    if ext in (".shape.gii", ".func.gii", ".curv") and result is None:
        raise MeshError(f"{clean(path)}: {ext} stores per-vertex values: give the curvature result")
    if ext in (".stl",) and P.size != 3:
        raise MeshError(f"{clean(path)}: STL stores triangles only; these faces are polygons (use .ply or .obj)")
    # the per-vertex scalars of the formats that store them (computed once: mean, gaussian,
    # shape_index and curvedness are derived on each call of as_dict)
    fields = vertex_fields(result) if result is not None and ext in (".ply", ".vtk", ".vtu", ".csv") else {}
    method = f"curvtensor method={result.method}" if result is not None else "written by curvtensor"
    with atomic_path(path) as tmp:
        if ext == ".curv":
            if field not in ("k1", "k2", "mean", "gaussian", "shape_index", "curvedness"):
                raise MeshError(f"field '{clean(field)}': a .curv file holds one of k1, k2, mean, gaussian, shape_index, curvedness")
            neuro.write_curv(tmp, getattr(result, field))
            return path
        if ext in (".shape.gii", ".func.gii"):
            gii = {name: value.astype(np.uint8) if value.dtype == bool else value
                   for name, value in result.as_dict(tensor=False).items()}
            neuro.write_gifti(tmp, gii, intent=ext.split(".")[1], method=result.method)
            return path
        with open(tmp, "wb") as f:
            if ext == ".ply":
                if "mean" in fields:
                    fields = {**fields, "quality": fields["mean"]}
                ply.write(f, V, P, fields, comment=method)
            elif ext == ".vtk":
                vtk.write_legacy(f, V, P, fields, title=method)
            elif ext == ".vtu":
                vtk.write_vtu(f, V, P, fields, comment=method)
            elif ext == ".npz":
                extra = {}
                if result is not None:  # the fields of the other formats, the flags, the method
                    extra = result.as_dict(tensor=False)
                    extra.update({f"flag_{name}": value for name, value in result.flags.items()})
                    extra["method"] = np.array(result.method)
                arrays.write_npz(f, V, P, extra)
            elif ext == ".csv":
                arrays.write_csv(f, V, fields)
            elif ext == ".obj":
                obj.write(f, V, P)
            elif ext == ".off":
                off.write(f, V, P)
            elif ext == ".stl":
                stl.write(f, V, P)
    return path


def read_with_result(path) -> tuple[np.ndarray, np.ndarray | Polygons, Curvature | None]:
    """``(vertices, faces, result)`` of a mesh file, parsed once: ``result`` is the curvature
    the file carries (see `load_result`), or None for a plain mesh."""
    path = Path(path)
    mesh, kind = read(path)
    V, F = _arrays(mesh)
    fields = dict(mesh.point_data)
    if "k1" not in fields or "k2" not in fields:
        return V, F, None
    return V, F, _curvature(path, fields, _method(path, kind, fields), len(V))


def _method(path: Path, kind: str, fields: dict) -> str:
    if kind == "npz" and "method" in fields:
        return str(fields.pop("method"))
    with open(path, "rb") as f:
        head = f.read(4096)
    if head[:2] == b"\x1f\x8b":
        head = gzip.decompress(path.read_bytes())[:4096]
    found = re.search(rb"curvtensor method=([\w.-]+)", head)
    return found.group(1).decode("ascii") if found else "unknown"


def load_result(path) -> Curvature:
    """Read a curvature result written by `save` / ``curvtensor compute`` back.

    Parameters
    ----------
    path : str or Path
        ``.ply``, ``.vtk``, ``.vtu`` (per-vertex ``nx ny nz k1 k2 d1x ... valid reason``),
        ``.npz`` (every array) or ``.shape.gii`` / ``.func.gii`` (named data arrays); gzipped too.

    Returns
    -------
    Curvature
        ``k1, k2`` and, when the file has them, ``normals, d1, d2`` (else NaN), ``valid`` (else
        where ``k1`` is finite), ``reason``, the flags (``.npz``) and ``method`` (as recorded in
        the file, else ``"unknown"``); ``tensor`` rebuilt from ``k1, k2, d1, d2`` (see `save`),
        or read from an ``.npz`` of an earlier version that stored it.

    Raises
    ------
    MeshError
        If the file holds no ``k1`` and ``k2`` of one value per vertex.
    """
    path = Path(path)
    data = _bytes(path)
    kind = sniff(data) or _by_extension(path)
    if kind == "gifti":
        img = neuro.gifti_image(path, data)
        fields = neuro.read_gifti_arrays(path, data, img)
        return _curvature(path, fields, (img.meta or {}).get("curvtensor_method", "unknown"))
    if kind in ("ply", "vtk", "vtu", "vtp", "npz"):
        _, _, result = read_with_result(path)
        if result is None:
            fields = read(path)[0].point_data
            raise fail(path, "", f"no curvature fields k1, k2 (it has {clean(', '.join(fields), 200) or 'none'})")
        return result
    raise fail(path, "", "holds no curvature fields; results are read from .ply, .vtk, .vtu, .npz, .shape.gii, .func.gii")


def _curvature(path, fields: dict, method: str, n: int | None = None) -> Curvature:
    if "k1" not in fields or "k2" not in fields:
        raise fail(path, "", f"no curvature fields k1, k2 (it has {clean(', '.join(fields), 200) or 'none'})")
    n = len(np.asarray(fields["k1"]).reshape(-1)) if n is None else n

    def vector(name):
        if name in fields:
            a = np.asarray(fields[name], dtype=np.float64)
        elif all(f"{name[0] if name == 'normals' else name}{c}" in fields for c in "xyz"):
            a = np.column_stack([fields[f"{name[0] if name == 'normals' else name}{c}"] for c in "xyz"]).astype(np.float64)
        else:
            return np.full((n, 3), np.nan)
        if a.shape != (n, 3):
            raise fail(path, f"array {name!r}", f"shape {a.shape}, expected ({n}, 3)")
        return a

    def scalar(name, dtype):
        a = np.asarray(fields[name]).reshape(-1)
        if len(a) != n:
            raise fail(path, f"array {name!r}", f"{len(a)} values, expected {n} (one per vertex)")
        return a.astype(dtype)

    k1, k2 = scalar("k1", np.float64), scalar("k2", np.float64)
    valid = scalar("valid", np.float64) != 0 if "valid" in fields else np.isfinite(k1)
    reason = scalar("reason", np.uint8) if "reason" in fields else np.where(valid, 0, 4).astype(np.uint8)
    d1, d2 = vector("d1"), vector("d2")
    if "tensor" in fields:
        tensor = np.asarray(fields["tensor"], dtype=np.float64)
        if tensor.shape != (n, 3, 3):
            raise fail(path, "array 'tensor'", f"shape {tensor.shape}, expected ({n}, 3, 3)")
    else:
        tensor = None  # `Curvature.tensor` computes it from k1, k2, d1, d2 when asked
    flags = {k[5:]: scalar(k, bool) for k in fields if k.startswith("flag_")}
    return Curvature(normals=vector("normals"), k1=k1, k2=k2, d1=d1, d2=d2, tensor=tensor,
                     valid=valid, reason=reason, method=method, flags=flags)
