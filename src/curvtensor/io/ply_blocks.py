"""Binary PLY files read and written in blocks of rows, never whole.

A binary PLY file is a text header followed by its elements' rows, element after element
(``vertex`` then ``face`` in every mesh file we know). When every row of an element has the same
size — scalar properties only, or a list property whose count is the same in every row (all
triangles, all quads) — the element is a fixed-stride table (a numpy structured dtype), and rows
``[a, b)`` are one byte range of the file: `PlyLayout.read_vertices` and `PlyLayout.read_faces`
read just that range (`numpy.fromfile` at an offset), so the memory held is that of the rows
asked for, whatever the file's size. `PlyWriter` writes a file of the same kind in pieces: the
header first, the file extended to its final size, then any rows in any order with positioned
writes (``os.pwrite``), also from several processes at once (disjoint byte ranges).

Why not `numpy.memmap` over the whole file: the pages of a map that a process touches count in its
resident memory until the map is closed, and written pages stay there until they are flushed and
unmapped, so mapping a 10 GB output and filling it would show 10 GB resident. Positioned reads and
writes go through the page cache, which the kernel reclaims, and keep the process's own memory to
the rows in hand.

What streams: binary PLY (little or big endian) whose vertices have scalar properties (``x y z``
and any others, ignored) and whose faces all have the same number of corners. ASCII PLY, faces
of mixed sizes and the other formats (OBJ, OFF, STL) are text or variable-length records that
cannot be addressed by row: read them in memory with `curvtensor.io.load` (and write them once
as binary PLY with `curvtensor.io.save` to stream them later).

`read_header` parses the header with `curvtensor.io.ply.parse_header`, the parser `curvtensor.io.load`
uses, and locates the vertex and face rows in the file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from .ply import TYPES, parse_header

__all__ = ["PlyElement", "PlyLayout", "PlyWriter", "read_header", "PLY_TYPES"]

#: PLY scalar type names (both spellings of the specification) and their numpy codes.
PLY_TYPES = TYPES  # the PLY type names as numpy codes (`curvtensor.io.ply.TYPES`)
_NAMES = {"i1": "int8", "u1": "uint8", "i2": "int16", "u2": "uint16", "i4": "int32", "u4": "uint32",
          "f4": "float", "f8": "double"}  # fmt: skip
_MAX_HEADER = 1 << 20


@dataclass(frozen=True)
class PlyElement:
    """One element of a PLY header.

    Attributes
    ----------
    name : str
        ``"vertex"``, ``"face"``, ...
    count : int
        Number of rows.
    properties : tuple of (name, numpy type code, list count type code or None)
        In file order; a list property has the type code of its count as third item.
    """

    name: str
    count: int
    properties: tuple


@dataclass(frozen=True)
class PlyLayout:
    """Where a binary PLY mesh's vertex and face rows are in its file (see `read_header`).

    Attributes
    ----------
    path : str
        The file.
    n_vertices, n_faces : int
        Row counts of the ``vertex`` and ``face`` elements.
    corners : int
        Corners of every face (3 for triangles).
    vertex_dtype, face_dtype : numpy.dtype
        One row of each element, with the file's byte order; the face row's list property is
        the fields ``count`` and ``indices`` (``corners`` values).
    vertex_offset, face_offset : int
        Byte offsets of the first vertex row and the first face row.
    """

    path: str
    n_vertices: int
    n_faces: int
    corners: int
    vertex_dtype: np.dtype
    face_dtype: np.dtype
    vertex_offset: int
    face_offset: int

    def _rows(self, offset, dtype, start, stop):
        if stop <= start:
            return np.zeros(0, dtype)
        rows = np.fromfile(self.path, dtype=dtype, count=stop - start, offset=offset + start * dtype.itemsize)
        if len(rows) != stop - start:
            raise MeshError(f"{self.path}: the file ends before row {start + len(rows)} of the element starting at byte {offset}")
        return rows

    def read_vertices(self, start: int, stop: int) -> np.ndarray:
        """Coordinates of vertices ``[start, stop)``.

        Returns
        -------
        (stop - start, 3) float64
            ``x, y, z`` of each row, converted from the file's type and byte order.

        Raises
        ------
        MeshError
            Naming the first vertex with a non-finite coordinate.
        """
        rows = self._rows(self.vertex_offset, self.vertex_dtype, start, stop)
        V = np.empty((len(rows), 3), dtype=np.float64)
        for i, c in enumerate("xyz"):
            V[:, i] = rows[c]
        bad = ~np.isfinite(V).all(axis=1)
        if bad.any():
            raise MeshError(f"{self.path}: vertex {start + int(np.argmax(bad))} has a non-finite coordinate")
        return V

    def gather_vertices(self, index: np.ndarray, *, window: int = 1 << 16) -> np.ndarray:
        """Coordinates of the vertices ``index`` (sorted, unique), read through windows of at
        most ``window`` consecutive rows around them (one window for a run of nearby indices).

        Returns
        -------
        (len(index), 3) float64
        """
        index = np.asarray(index, dtype=np.int64)
        out = np.empty((len(index), 3), dtype=np.float64)
        i = 0
        while i < len(index):
            lo = int(index[i])
            j = int(np.searchsorted(index, lo + window, side="left"))
            hi = int(index[j - 1]) + 1
            out[i:j] = self.read_vertices(lo, hi)[index[i:j] - lo]
            i = j
        return out

    def read_faces(self, start: int, stop: int) -> np.ndarray:
        """Corner indices of faces ``[start, stop)``.

        Returns
        -------
        (stop - start, corners) int64
            Zero-based vertex indices, in file order.

        Raises
        ------
        MeshError
            Naming the first face whose corner count differs from the first face's, or that
            refers to a vertex outside ``0 .. n_vertices - 1``.
        """
        rows = self._rows(self.face_offset, self.face_dtype, start, stop)
        count = rows["count"]
        if (count != self.corners).any():
            f = start + int(np.argmax(count != self.corners))
            raise MeshError(
                f"{self.path}: face {f} has {int(count[f - start])} corners and face 0 has {self.corners}: "
                "only PLY files whose faces all have the same number of corners stream (read this one in memory)"
            )
        F = rows["indices"].astype(np.int64).reshape(len(rows), self.corners)
        bad = (F < 0) | (F >= self.n_vertices)
        if bad.any():
            f = int(np.argmax(bad.any(axis=1)))
            v = int(F[f][bad[f]][0])
            raise MeshError(f"{self.path}: face {start + f} refers to vertex {v}, outside 0..{self.n_vertices - 1}")
        return F


def read_header(path) -> PlyLayout:
    """Parse the header of a binary PLY mesh file and locate its vertex and face rows.

    The header is read by `curvtensor.io.ply.parse_header`, the in-memory reader's parser.

    Parameters
    ----------
    path : str or Path
        A ``binary_little_endian`` or ``binary_big_endian`` PLY file with a ``vertex`` element
        (scalar properties including ``x y z``) and a ``face`` element with a list property
        ``vertex_indices`` (or ``vertex_index``) and, optionally, scalar properties.

    Returns
    -------
    PlyLayout

    Raises
    ------
    OSError
        If the file cannot be read.
    MeshError
        Naming the file and the problem: not PLY, ASCII, a missing element or property, an
        element of variable-size rows before the faces, faces of a size other than the first
        face's size can tell, or a file shorter than its header announces.
    """
    path = str(path)
    with open(path, "rb") as f:
        head = f.read(min(_MAX_HEADER, os.fstat(f.fileno()).st_size))
        fmt, parsed, offset = parse_header(path, head)  # the in-memory reader's parser: one PLY grammar
        elements = [PlyElement(name, count, tuple((p[0], p[2], p[1]) for p in props)) for name, count, props in parsed]
        if fmt not in ("binary_little_endian", "binary_big_endian"):
            raise MeshError(
                f"{path}: PLY format {fmt!r} does not stream (binary PLY does); read it in memory or "
                "convert it once with curvtensor.io.save"
            )
        order = "<" if fmt == "binary_little_endian" else ">"
        names = [e.name for e in elements]
        for needed in ("vertex", "face"):
            if needed not in names:
                raise MeshError(f"{path}: the PLY file has no '{needed}' element")
        vertex_dtype = face_dtype = None
        vertex_offset = face_offset = 0
        corners = 0
        for e in elements:
            if e.name == "face":
                face_dtype, corners = _face_dtype(path, f, e, order, offset)
                face_offset = offset
            elif any(p[2] is not None for p in e.properties):
                if e.name == "vertex" or vertex_dtype is None or face_dtype is None:
                    raise MeshError(f"{path}: the PLY element '{e.name}' has list properties before the faces: "
                                    "its rows cannot be addressed, the file does not stream")
                continue
            dtype = face_dtype if e.name == "face" else np.dtype([(p[0], order + p[1]) for p in e.properties])
            if e.name == "vertex":
                if not {"x", "y", "z"} <= set(dtype.names or ()):
                    raise MeshError(f"{path}: the PLY vertex element has no x, y, z properties")
                vertex_dtype, vertex_offset = dtype, offset
            offset += e.count * dtype.itemsize
            if e.name == "face":
                break
        size = os.fstat(f.fileno()).st_size
    if size < offset:
        raise MeshError(f"{path}: the file has {size} bytes, but {offset} if every face had the {corners} corners of "
                        "face 0: either it is truncated, or its faces have mixed sizes, which do not stream "
                        "(only PLY files whose faces all have the same number of corners do; read this one in memory)")
    n = next(e.count for e in elements if e.name == "vertex")
    m = next(e.count for e in elements if e.name == "face")
    return PlyLayout(path, n, m, corners, vertex_dtype, face_dtype, vertex_offset, face_offset)


def _face_dtype(path, f, element: PlyElement, order: str, offset: int):
    """The fixed row type of a face element, its list's count read from the first face."""
    lists = [p for p in element.properties if p[2] is not None]
    index = [p for p in lists if p[0] in ("vertex_indices", "vertex_index")]
    if not index or len(lists) > 1:
        raise MeshError(f"{path}: the PLY face element needs one list property 'vertex_indices' (and no other list)")
    fields, corners, before = [], None, 0
    for name, code, count_code in element.properties:
        if count_code is None:
            fields.append((name, order + code))
            before += np.dtype(code).itemsize if corners is None else 0
        else:
            if element.count:
                f.seek(offset + before)
                raw = f.read(np.dtype(count_code).itemsize)
                if len(raw) < np.dtype(count_code).itemsize:
                    raise MeshError(f"{path}: the file ends before its first face (byte {offset + before})")
                corners = int(np.frombuffer(raw, order + count_code)[0])
            else:
                corners = 3
            if corners < 3:
                raise MeshError(f"{path}: face 0 has {corners} corners; a face has at least 3")
            fields += [("count", order + count_code), ("indices", order + code, (corners,))]
    return np.dtype(fields), corners


class PlyWriter:
    """A binary little-endian PLY mesh file written in pieces.

    The header and the file's final size are written on creation; then `write_vertices` and
    `write_faces` fill any rows, in any order, each with one positioned write. Several processes may write disjoint rows of the same file at once;
    each opens it with ``PlyWriter.open(path, ...)`` with the same arguments.

    Parameters
    ----------
    path : str or Path
        The file (created or truncated; for an atomic result write to a temporary path, see
        `curvtensor.io.files.atomic_path`).
    n_vertices, n_faces : int
    vertex_properties : sequence of (name, numpy dtype)
        Scalar vertex properties in order, e.g. ``[("x", "f8"), ("y", "f8"), ("z", "f8")]``.
    corners : int
        Corners of every face; faces are written as ``property list uint8 int32 vertex_indices``
        (what `curvtensor.io.save` writes).
    comment : str
        A ``comment`` line of the header.
    """

    def __init__(self, path, n_vertices: int, n_faces: int, vertex_properties, *, corners: int = 3,
                 comment: str = "written in blocks by curvtensor", create: bool = True):
        self.path = str(path)
        self.n_vertices, self.n_faces, self.corners = int(n_vertices), int(n_faces), int(corners)
        self.vertex_dtype = np.dtype([(name, "<" + np.dtype(t).str[1:]) for name, t in vertex_properties])
        self.face_dtype = np.dtype([("count", "u1"), ("indices", "<i4", (self.corners,))])
        lines = ["ply", "format binary_little_endian 1.0", f"comment {comment}", f"element vertex {self.n_vertices}"]
        lines += [f"property {_NAMES[self.vertex_dtype[name].str[1:]]} {name}" for name in self.vertex_dtype.names]
        lines += [f"element face {self.n_faces}", "property list uint8 int32 vertex_indices", "end_header"]
        header = ("\n".join(lines) + "\n").encode("ascii")
        self.vertex_offset = len(header)
        self.face_offset = self.vertex_offset + self.n_vertices * self.vertex_dtype.itemsize
        self.size = self.face_offset + self.n_faces * self.face_dtype.itemsize
        if create:
            with open(self.path, "wb") as f:
                f.write(header)
                f.truncate(self.size)

    @classmethod
    def open(cls, path, n_vertices, n_faces, vertex_properties, *, corners=3, comment="written in blocks by curvtensor"):
        """The writer of a file created by another `PlyWriter` with the same arguments."""
        return cls(path, n_vertices, n_faces, vertex_properties, corners=corners, comment=comment, create=False)

    def _write(self, offset, dtype, start, rows):
        if not len(rows):
            return
        data = np.ascontiguousarray(rows, dtype=dtype)
        fd = os.open(self.path, os.O_WRONLY)
        try:
            view, at = memoryview(data).cast("B"), offset + start * dtype.itemsize
            while len(view):  # a positioned write: other processes may write other rows at once
                done = os.pwrite(fd, view, at)
                view, at = view[done:], at + done
        finally:
            os.close(fd)

    def vertex_rows(self, count: int) -> np.ndarray:
        """An empty structured array of ``count`` vertex rows to fill and pass to `write_vertices`."""
        return np.zeros(count, dtype=self.vertex_dtype)

    def write_vertices(self, start: int, rows: np.ndarray) -> None:
        """Write vertex rows ``[start, start + len(rows))`` (a structured array of `vertex_rows`)."""
        if start < 0 or start + len(rows) > self.n_vertices:
            raise ValueError(f"vertex rows {start}..{start + len(rows)} outside 0..{self.n_vertices}")
        self._write(self.vertex_offset, self.vertex_dtype, start, rows)

    def write_faces(self, start: int, faces: np.ndarray) -> None:
        """Write faces ``[start, start + len(faces))`` from a (count, corners) integer array."""
        faces = np.asarray(faces)
        if start < 0 or start + len(faces) > self.n_faces:
            raise ValueError(f"face rows {start}..{start + len(faces)} outside 0..{self.n_faces}")
        rows = np.empty(len(faces), dtype=self.face_dtype)
        rows["count"] = self.corners
        rows["indices"] = faces.reshape(len(faces), self.corners)
        self._write(self.face_offset, self.face_dtype, start, rows)
