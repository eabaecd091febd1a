"""What the format readers share: the record a reader returns, the one face check, safe
messages, and the text helpers.

Every reader returns a `MeshData`; every error about a file's content is a `MeshError` whose
message starts with the file's name and then names the place (``line 12``, ``element 'face'
record 7``, ``face 3``), made safe for a terminal by `clean`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import MeshError, printable
from ..mesh.polygons import Polygons

__all__ = ["MeshData", "clean", "fail", "check_faces", "polygons_from_sizes", "needs", "text_lines", "numbers", "from_text"]


@dataclass
class MeshData:
    """A mesh as a file stores it.

    Attributes
    ----------
    vertices : (n, 3) float64
        In file order.
    polygons : Polygons
        In file order, each face's corners in file order.
    point_data : dict of str to (n,) or (n, c) arrays
        Per-vertex properties found in the file (PLY properties besides ``x y z``, VTK point
        data, GIfTI data arrays), by name.
    """

    vertices: np.ndarray
    polygons: Polygons
    point_data: dict = field(default_factory=dict)


def clean(text, limit: int = 60) -> str:
    """``text`` (str or bytes taken from a file) made safe to print by `curvtensor.errors.printable`
    (escape sequences dropped, other non-printing characters escaped, one line, at most
    ``limit`` characters); bytes that are not UTF-8 are escaped too (``\\udcff``)."""
    if isinstance(text, (bytes, bytearray, memoryview)):
        text = bytes(text).decode("utf-8", errors="surrogateescape")
    return printable(text, limit=limit)


def fail(path, where: str, what: str) -> MeshError:
    """The `MeshError` ``"{path}: {where}: {what}"`` (``where`` may be empty); raise it."""
    name = clean(str(path), 200)
    return MeshError(f"{name}: {where}: {what}" if where else f"{name}: {what}")


def polygons_from_sizes(sizes, indices: np.ndarray) -> Polygons:
    """`Polygons` of faces of ``sizes`` (m,) vertices (or an int ``k``: every face), ``indices``
    concatenated (int64)."""
    indices = np.ascontiguousarray(indices, dtype=np.int64)
    if np.ndim(sizes) == 0:
        k = int(sizes)
        if k > 0:
            return Polygons(None, indices, k)  # offsets built on first use, if ever
        return Polygons(np.zeros(len(indices) + 1, dtype=np.int64), indices, 0)
    sizes = np.asarray(sizes, dtype=np.int64)
    offsets = np.zeros(len(sizes) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    k = int(sizes[0]) if len(sizes) and (sizes == sizes[0]).all() else 0
    return Polygons(offsets, indices, k)


def check_faces(path, P: Polygons, n_vertices: int, place=None, raw=None, bounds=None) -> Polygons:
    """The same face policy for every format: raise a `MeshError` for a face of fewer than
    three vertices (naming the first and counting all), or an index that is fractional, beyond
    64 bits, negative or not below ``n_vertices`` (naming the face and the value).

    Returns the checked `Polygons` (with ``raw`` converted to int64 when given).

    Parameters
    ----------
    P : Polygons
        The faces (when ``raw`` is given, only their ``offsets`` and ``size`` are used).
    place : callable, optional
        ``place(f)`` -> str: where face ``f`` is in the file (``"line 12"``); default ``"face f"``.
    raw : (P.offsets[-1],) float64, optional
        The indices as the file gave them, when it stores them as floating point or text.
    bounds : (int, int), optional
        The smallest and largest index, when the reader has found them already.
    """
    where = place or (lambda f: f"face {f}")
    if P.n_faces == 0:
        raise fail(path, "", "the file has no polygon faces")
    sizes = P.sizes if not P.size else None
    short = sizes < 3 if sizes is not None else None
    if P.size and P.size < 3 or short is not None and short.any():
        sizes = P.sizes
        short = sizes < 3
        f = int(np.argmax(short))
        raise fail(path, where(f), f"a face of {int(sizes[f])} vertices; faces need at least 3 "
                   f"({int(short.sum())} such face(s) in the file, none read)")
    if raw is not None:
        frac = raw != np.floor(raw)
        big = np.abs(raw) >= 2.0**63
        for mask, what in ((~np.isfinite(raw) | frac, "is not an integer"), (big, "is beyond 64 bits")):
            if mask.any():
                c = int(np.argmax(mask))
                f = int(np.searchsorted(P.offsets, c, side="right") - 1)
                raise fail(path, where(f), f"vertex index {float(raw[c])!r} {what}")
        P = Polygons(P.offsets, raw.astype(np.int64), P.size)
    idx = P.indices
    lo, hi = bounds if bounds is not None else (idx.min(), idx.max()) if len(idx) else (0, 0)
    if lo < 0 or hi >= n_vertices:
        bad = (idx < 0) | (idx >= n_vertices)
        c = int(np.argmax(bad))
        f = int(np.searchsorted(P.offsets, c, side="right") - 1)
        count = int(bad.sum())
        raise fail(path, where(f), f"face {f} refers to vertex {int(idx[c])}, but there are {n_vertices} vertices"
                   + (f" ({count} indices out of range)" if count > 1 else ""))
    return P


def needs(package: str, extra: str, what: str):
    """Import ``package``, or raise a `ModuleNotFoundError` of one line saying which extra
    provides it."""
    import importlib

    try:
        return importlib.import_module(package)
    except ModuleNotFoundError:
        raise ModuleNotFoundError(f"{what} need the package '{package}': pip install 'curvtensor[{extra}]'",
                                  name=package) from None


def text_lines(body: np.ndarray):
    """The lines of ``body`` (uint8 bytes of text) that hold something, as arrays:
    ``number`` (0-based line number), ``start``, ``end`` (byte span) and ``ntok`` (the number of
    whitespace-separated tokens), all int64."""
    space = (body == 32) | (body == 9) | (body == 13) | (body == 10) | (body == 12) | (body == 11)
    tok = np.flatnonzero(~space & np.r_[True, space[:-1]]) if len(body) else np.zeros(0, np.int64)
    ends = np.flatnonzero(body == 10)
    line = np.searchsorted(ends, tok)  # non-decreasing: runs of one line's tokens
    first = np.flatnonzero(np.r_[True, line[1:] != line[:-1]]) if len(line) else np.zeros(0, np.int64)
    number = line[first]
    ntok = np.diff(np.r_[first, len(line)])
    start = np.r_[0, ends + 1][number]
    end = np.r_[ends, len(body)][number]
    return number, start, end, ntok


def numbers(path, data, start, end, ntok, lines=None) -> tuple[np.ndarray, np.ndarray]:
    """The float64 values of the lines ``start:end`` of ``data`` (contiguous, in order) and the
    offset of each line's first value (len(start) + 1,); a `MeshError` naming the line (from
    ``lines``, 1-based line numbers) for a value that is not a number."""
    off = np.zeros(len(start) + 1, dtype=np.int64)
    np.cumsum(ntok, out=off[1:])
    if not len(start):
        return np.zeros(0), off
    values = from_text(data[start[0] : end[-1]])
    if values is None or len(values) != off[-1]:
        for i, (a, b) in enumerate(zip(start, end)):  # the error path: find the line
            for word in data[a:b].split():
                try:
                    float(word)
                except ValueError:
                    raise fail(path, f"line {lines[i]}" if lines is not None else "", f"'{clean(word)}' is not a number") from None
        raise fail(path, "", "cannot read the numbers")
    return values, off


def from_text(text) -> np.ndarray | None:
    """The numbers of ``text`` (bytes, whitespace separated) as float64, exactly rounded; None
    when some word is not a number."""
    try:
        return np.fromstring(text, sep=" ")
    except ValueError:  # numpy >= 2.3 raises where older versions warned and stopped
        return None
