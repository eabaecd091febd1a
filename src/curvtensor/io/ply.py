"""PLY (Turk 1994): ASCII and binary of either byte order, read with numpy structured dtypes.

Every element is read — ``camera``, ``edge``, ``material`` or any other, before, between or after
``vertex`` and ``face`` — so that the bytes of ``vertex`` and ``face`` are found wherever they
are; only those two are kept. ``vertex`` gives ``x y z`` and its other scalar properties (as
``point_data``); ``face`` gives its list ``vertex_indices`` (or ``vertex_index``) of any count and
index type, beside any other per-face properties, which are skipped.

Binary elements of fixed-size records are one `np.frombuffer`. A ``face`` element whose lists
all have the count of its first record (triangles, quads) is read the same way with a fixed
sub-array, after checking every count (so a file of mixed faces cannot be misread); other list
elements are walked once by `curvtensor.io.kernels.ply_record_starts` and gathered by numpy.
ASCII elements are one record per line, converted by `np.fromstring`.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .common import MeshData, check_faces, clean, fail, from_text, polygons_from_sizes

__all__ = ["read", "write", "parse_header", "TYPES", "WRITE_ROWS"]

#: PLY scalar types and their numpy codes (the names of the 1994 spec and their sized aliases).
TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
    "int64": "i8", "uint64": "u8",
}
_FACE_LISTS = ("vertex_indices", "vertex_index")
#: Records `write` assembles at a time (about 1 MB for a result's 154-byte vertex records).
WRITE_ROWS = 1 << 13


def parse_header(path, data: bytes):
    """The header of the PLY file ``path`` whose bytes (at least the header's) are ``data``.

    Returns
    -------
    format : str
        ``"ascii"``, ``"binary_little_endian"`` or ``"binary_big_endian"``.
    elements : list of (name, count, properties)
        In file order; each property ``(name, list count type or None, value type)``, types as
        numpy codes (`TYPES`: ``"u1"``, ``"i4"``, ``"f4"``, ...).
    stop : int
        The offset of the first byte after the header.

    Raises
    ------
    MeshError
        Naming the file and the header line.
    """
    end = data.find(b"end_header", 0, 1 << 20)
    if data[:3] != b"ply" or end < 0:
        raise fail(path, "line 1", "not a PLY file (no 'ply' ... 'end_header' header)")
    stop = data.find(b"\n", end)
    stop = len(data) if stop < 0 else stop + 1
    fmt, elements = None, []
    for number, raw in enumerate(data[:end].split(b"\n")[1:], start=2):
        words = raw.decode("utf-8", errors="surrogateescape").split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        where = f"header line {number}"
        if words[0] == "format":
            if len(words) < 2 or words[1] not in ("ascii", "binary_little_endian", "binary_big_endian"):
                raise fail(path, where, f"unknown format '{clean(' '.join(words[1:]))}'")
            fmt = words[1]
        elif words[0] == "element":
            try:
                name, count = words[1], int(words[2])
                if count < 0:
                    raise ValueError
            except (IndexError, ValueError):
                raise fail(path, where, f"expected 'element NAME COUNT', got '{clean(raw)}'") from None
            elements.append((name, count, []))
        elif words[0] == "property":
            if not elements:
                raise fail(path, where, "a property before any element")
            try:
                if words[1] == "list":
                    prop = (words[4], TYPES[words[2]], TYPES[words[3]])
                else:
                    prop = (words[2], None, TYPES[words[1]])
            except (IndexError, KeyError):
                raise fail(path, where, f"cannot read the property '{clean(raw)}'") from None
            elements[-1][2].append(prop)
        else:
            raise fail(path, where, f"unknown header keyword '{clean(words[0])}'")
    if fmt is None:
        raise fail(path, "header", "no 'format' line")
    return fmt, elements, stop


def read(path, data) -> MeshData:
    """Read a PLY file's ``vertex`` and ``face`` elements from its bytes ``data`` (bytes or a
    read-only `mmap`)."""
    fmt, elements, pos = parse_header(path, data)
    names = [e[0] for e in elements]
    for need in ("vertex", "face"):
        if need not in names:
            raise fail(path, "header", f"no '{need}' element (elements: {clean(', '.join(names)) or 'none'})")
    face_props = elements[names.index("face")][2]
    lists = [p[0] for p in face_props if p[1] is not None]
    key = next((n for n in _FACE_LISTS if n in lists), lists[0] if len(lists) == 1 else None)
    if key is None:
        raise fail(path, "header", f"the face element has no list 'vertex_indices' (lists: {clean(', '.join(lists)) or 'none'})")
    vprops = [p for p in elements[names.index("vertex")][2] if p[1] is None]
    if not {"x", "y", "z"} <= {p[0] for p in vprops}:
        raise fail(path, "header", "the vertex element lacks one of the properties x, y, z")
    reader = _read_ascii if fmt == "ascii" else _read_binary
    columns = reader(path, data, pos, elements, ">" if fmt == "binary_big_endian" else "<", key)
    vertex, face = columns["vertex"], columns["face"]
    sizes, raw, bounds = face if len(face) == 3 else (*face, None)
    if "xyz" in columns:
        V = columns["xyz"].astype(np.float64)
    else:
        V = np.empty((len(vertex["x"]), 3), dtype=np.float64)
        for i, c in enumerate("xyz"):
            V[:, i] = vertex[c]
    integral = raw.dtype.kind in "iu"
    P = polygons_from_sizes(sizes, raw if integral else np.zeros(len(raw), dtype=np.int64))
    if not integral:
        P = check_faces(path, P, len(V), _place_of(elements), raw=raw.astype(np.float64))
    elif raw.dtype == np.uint64 and len(raw) and raw.max() > np.iinfo(np.int64).max:
        c = int(np.argmax(raw > np.iinfo(np.int64).max))
        f = int(np.searchsorted(P.offsets, c, side="right") - 1)
        raise fail(path, _place_of(elements)(f), f"vertex index {int(raw[c])} is beyond 64 bits")
    check_faces(path, P, len(V), _place_of(elements), bounds=bounds)
    # copies: nothing returned may point into the file's bytes (a mapped file is closed after)
    point_data = {k: np.array(v) for k, v in vertex.items() if k not in ("x", "y", "z")}
    return MeshData(V, P, point_data)


def _place_of(elements):
    return lambda f: f"element 'face' record {f}"


# --------------------------------------------------------------------------------------------
# binary


def _read_binary(path, data, pos, elements, order, key):
    """{'vertex': {name: column}, 'face': (sizes, indices)} of a binary PLY."""
    buf = np.frombuffer(data, dtype=np.uint8)
    out = {}
    for name, count, props in elements:
        where = f"element '{clean(name)}'"
        if all(p[1] is None for p in props):
            dt = np.dtype([(f"p{i}", order + p[2]) for i, p in enumerate(props)])
            if pos + count * dt.itemsize > len(data):
                raise fail(path, where, f"{count} records of {dt.itemsize} bytes announced from byte {pos}; "
                           f"the file ends at byte {len(data)}")
            if name == "vertex":
                block = np.frombuffer(data, dtype=dt, count=count, offset=pos)
                out["vertex"] = {p[0]: block[f"p{i}"] for i, p in enumerate(props)}
                where_xyz = [next(i for i, p in enumerate(props) if p[0] == c) for c in "xyz"]
                kinds = {props[i][2] for i in where_xyz}
                first = dt.fields[f"p{where_xyz[0]}"]
                step = first[0].itemsize
                if len(kinds) == 1 and [dt.fields[f"p{i}"][1] for i in where_xyz] == [first[1] + j * step for j in range(3)]:
                    # x y z side by side (the usual layout): one (n, 3) strided view, one conversion
                    out["xyz"] = np.ndarray((count, 3), dtype=first[0], buffer=data, offset=pos + first[1],
                                            strides=(dt.itemsize, step))
            pos += count * dt.itemsize
            continue
        if name == "vertex":
            raise fail(path, where, "a vertex element with list properties is not read (write the lists on another element)")
        if name == "face":
            out["face"], pos = _binary_lists(path, data, buf, pos, count, props, order, key, where)
        else:
            pos = _binary_lists(path, data, buf, pos, count, props, order, None, where)[1]
    return out


def _binary_lists(path, data, buf, pos, count, props, order, key, where):
    """(sizes, values) of the list ``key`` of an element with list properties, and the end."""
    if count == 0:
        return (np.zeros(0, np.int64), np.zeros(0, np.int64)), pos
    # the first record's counts: if every record has them, the element is one structured array
    fields, p, first = [], pos, {}
    for i, (pname, ctype, vtype) in enumerate(props):
        if ctype is None:
            fields.append((f"p{i}", order + vtype))
            p += np.dtype(vtype).itemsize
            continue
        cdt = np.dtype(order + ctype)
        if p + cdt.itemsize > len(data):
            raise fail(path, f"{where} record 0", "the file ends inside the record")
        k = int(np.frombuffer(data, dtype=cdt, count=1, offset=p)[0])
        first[i] = k
        fields.append((f"c{i}", order + ctype))
        if k > 0:
            fields.append((f"p{i}", order + vtype, (k,)))
        p += cdt.itemsize + max(k, 0) * np.dtype(vtype).itemsize
    dt = np.dtype(fields)
    fits = all(k > 0 for k in first.values()) and pos + count * dt.itemsize <= len(data)
    i = next(iter(first)) if len(first) == 1 else None
    if fits and key is not None and i is not None and props[i][0] == key \
            and np.dtype(props[i][2]).kind in "iu" and np.dtype(props[i][2]) != np.uint64 \
            and np.dtype(order + props[i][1]).isnative and np.dtype(order + props[i][2]).isnative:
        # the usual face element (one integer list, maybe per-face scalars, the machine's byte
        # order): one compiled pass over views of the records checks every count, converts
        # the indices and finds their range
        block = np.frombuffer(data, dtype=dt, count=count, offset=pos)
        k = first[i]
        out = np.empty(count * k, dtype=np.int64)
        bad, lo, hi = kernels.ply_fixed_lists(block[f"c{i}"], block[f"p{i}"], out)
        if bad < 0:
            return (k, out, (lo, hi)), pos + count * dt.itemsize
    if fits:
        block = np.frombuffer(data, dtype=dt, count=count, offset=pos)
        if all((block[f"c{i}"] == k).all() for i, k in first.items()):
            result = None
            if key is not None:
                i = next(i for i, pr in enumerate(props) if pr[0] == key)
                values = block[f"p{i}"]
                values = np.array(values, dtype=np.int64 if values.dtype.kind in "iu" and values.dtype != np.uint64 else values.dtype)
                result = (first[i], values.reshape(-1))
            return result, pos + count * dt.itemsize
    # records of varying length: find where each starts, then read property by property
    is_list = np.array([pr[1] is not None for pr in props])
    sizes = np.array([np.dtype(pr[2]).itemsize for pr in props], dtype=np.int64)
    csizes = np.array([np.dtype(pr[1]).itemsize if pr[1] else 0 for pr in props], dtype=np.int64)
    csigned = np.array([bool(pr[1]) and np.dtype(pr[1]).kind == "i" for pr in props])
    starts = np.empty(count + 1, dtype=np.int64)
    err = np.zeros(4, dtype=np.int64)
    kernels.ply_record_starts(buf, pos, count, is_list, sizes, csizes, csigned, order == ">", starts, err)
    if err[0] == kernels.TRUNCATED:
        raise fail(path, f"{where} record {err[1]}", f"the file ends inside the record ({count} announced)")
    if err[0] == kernels.NEGATIVE_COUNT:
        raise fail(path, f"{where} record {err[1]}", "a negative list count")
    result = None
    if key is not None:
        at = starts[:-1].copy()
        for pname, ctype, vtype in props:
            if ctype is None:
                at += np.dtype(vtype).itemsize
                continue
            counts = _gather(buf, at, np.dtype(order + ctype)).astype(np.int64)
            if pname == key:
                cum = np.zeros(count + 1, dtype=np.int64)
                np.cumsum(counts, out=cum[1:])
                isz = np.dtype(vtype).itemsize
                corner = np.repeat(at + np.dtype(ctype).itemsize - cum[:-1] * isz, counts) + np.arange(cum[-1]) * isz
                result = (counts, _gather(buf, corner, np.dtype(order + vtype)))
                break
            at += np.dtype(ctype).itemsize + counts * np.dtype(vtype).itemsize
    return result, int(starts[-1])


def _gather(buf: np.ndarray, at: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """The values of ``dtype`` starting at the byte offsets ``at`` of ``buf``."""
    out = np.empty((len(at), dtype.itemsize), dtype=np.uint8)
    for b in range(dtype.itemsize):
        out[:, b] = buf[at + b]
    return out.view(dtype).reshape(-1)


# --------------------------------------------------------------------------------------------
# ASCII


def _read_ascii(path, data, pos, elements, order, key):
    body = np.frombuffer(data, dtype=np.uint8, offset=pos)
    # lines holding something; one record per line, as every writer does
    space = (body == 32) | (body == 9) | (body == 13) | (body == 10)
    tok = np.flatnonzero(~space & np.r_[True, space[:-1]])
    ends = np.flatnonzero(body == 10)
    line_of_tok = np.searchsorted(ends, tok)
    lines, ntok = np.unique(line_of_tok, return_counts=True)
    line_start = np.r_[0, ends + 1][lines]
    line_end = np.r_[ends, len(body)][lines]
    tok_off = np.zeros(len(lines) + 1, dtype=np.int64)
    np.cumsum(ntok, out=tok_off[1:])
    header_lines = data[:pos].count(b"\n")
    out, row = {}, 0
    for name, count, props in elements:
        where = f"element '{clean(name)}'"
        if row + count > len(lines):
            raise fail(path, where, f"{count} records announced, {len(lines) - row} lines left in the file")
        if name not in ("vertex", "face"):
            row += count
            continue
        lo, hi = row, row + count
        text = data[pos + line_start[lo] : pos + line_end[hi - 1]] if count else b""
        values = from_text(text) if count else np.zeros(0)
        first = tok_off[lo]
        if values is None or len(values) != tok_off[hi] - first:
            bad, word = _first_bad_line(data[pos:], line_start[lo:hi], line_end[lo:hi])
            raise fail(path, f"line {header_lines + 1 + int(lines[lo + bad])}", f"'{clean(word)}' is not a number")
        at = tok_off[lo:hi] - first
        columns, faces = {}, None
        for pname, ctype, vtype in props:
            if at.size and (at >= len(values)).any():
                r = int(np.argmax(at >= len(values)))
                raise fail(path, f"line {header_lines + 1 + int(lines[lo + r])}", f"too few values for {where}")
            if ctype is None:
                columns[pname] = values[at] if count else values[:0]
                at = at + 1
                continue
            k = values[at] if count else values[:0]
            if ((k != np.floor(k)) | (k < 0)).any():
                r = int(np.argmax((k != np.floor(k)) | (k < 0)))
                raise fail(path, f"line {header_lines + 1 + int(lines[lo + r])}", f"list count {float(k[r])!r} is not a count")
            k = k.astype(np.int64)
            over = at + 1 + k > tok_off[lo + 1 : hi + 1] - first
            if over.any():
                r = int(np.argmax(over))
                raise fail(path, f"line {header_lines + 1 + int(lines[lo + r])}",
                           f"a list of {int(k[r])} values where the line holds {int(ntok[lo + r]) - 1 - int(at[r] - tok_off[lo + r] + first)}")
            if pname == key and name == "face":
                cum = np.zeros(count + 1, dtype=np.int64)
                np.cumsum(k, out=cum[1:])
                corner = np.repeat(at + 1 - cum[:-1], k) + np.arange(cum[-1])
                faces = (k, values[corner])
            at = at + 1 + k
        if count and (at != tok_off[lo + 1 : hi + 1] - first).any():
            r = int(np.argmax(at != tok_off[lo + 1 : hi + 1] - first))
            have, want = int(ntok[lo + r]), int(at[r] - (tok_off[lo + r] - first))
            raise fail(path, f"line {header_lines + 1 + int(lines[lo + r])}",
                       f"{have} values where the properties of {where} take {want}")
        if name == "vertex":
            # as declared (a 'float' is float32 in text too, so both encodings of a mesh read the same)
            out["vertex"] = {p[0]: columns[p[0]].astype(p[2]) for p in props if p[1] is None}
        else:
            out["face"] = faces
        row = hi
    return out  # face indices as float64: `read` checks that they are integers


def _first_bad_line(body: bytes, starts, ends) -> tuple[int, bytes]:
    """The first line that does not convert to numbers and its bad word (the error path only)."""
    for i, (a, b) in enumerate(zip(starts, ends)):
        for word in body[a:b].split():
            try:
                float(word)
            except ValueError:
                return i, word
    return 0, b""


# --------------------------------------------------------------------------------------------
# writing


def write(f, vertices: np.ndarray, P, fields: dict, *, comment: str = "written by curvtensor") -> None:
    """Write a binary little-endian PLY to the open binary file ``f``.

    ``vertices`` (n, 3) float64 as ``double x y z``; ``fields`` by name, one value per vertex
    (float64 as ``double``, uint8 as ``uchar``); faces as ``list uchar int vertex_indices``
    (``list int int`` when a face has more than 255 vertices).
    """
    n, m = len(vertices), P.n_faces
    if n >= 2**31:
        raise ValueError("PLY stores indices as 32-bit integers: at most 2**31 - 1 vertices")
    columns = {"x": vertices[:, 0], "y": vertices[:, 1], "z": vertices[:, 2], **fields}
    codes = {name: np.asarray(col).dtype for name, col in columns.items()}
    ply_name = {np.dtype("f8"): "double", np.dtype("f4"): "float", np.dtype("u1"): "uchar",
                np.dtype("i4"): "int", np.dtype("i8"): "double"}
    sizes = P.sizes if not P.size else None
    big = P.size > 255 if P.size else bool(m) and int(sizes.max()) > 255
    head = ["ply", "format binary_little_endian 1.0", f"comment {comment}", f"element vertex {n}"]
    head += [f"property {ply_name[codes[c]]} {c}" for c in columns]
    head += [f"element face {m}", f"property list {'int' if big else 'uchar'} int vertex_indices", "end_header"]
    f.write(("\n".join(head) + "\n").encode("ascii"))
    vdt = np.dtype([(c, "<f8" if codes[c] == np.dtype("i8") else "<" + codes[c].str[1:]) for c in columns])
    # in blocks: the output never holds a second copy of every field, and a block of
    # `WRITE_ROWS` records stays in the cache while each field is copied into it (blocks of
    # 65,536 records made writing a result 2-3 times slower)
    step = WRITE_ROWS
    if not fields and vertices.dtype == np.float64 and vertices.flags.c_contiguous:
        f.write(memoryview(vertices).cast("B"))  # double x y z: the array's own bytes
    else:
        block = np.empty(min(n, step), dtype=vdt)
        for lo in range(0, n, step):
            part = block[: min(step, n - lo)]
            for c, col in columns.items():
                part[c] = col[lo : lo + len(part)]
            f.write(memoryview(part).cast("B"))
    cdt = "<i4" if big else "u1"
    if P.size:
        k = P.size
        F = P.as_array()
        block = np.empty(min(m, step), dtype=[("count", cdt), ("index", "<i4", (k,))])  # packed records
        block["count"] = k
        native = block["index"].dtype.isnative
        for lo in range(0, m, step):
            part = block[: min(step, m - lo)]
            if native:
                kernels.copy_rows(part["index"], F, lo)
            else:
                part["index"] = F[lo : lo + len(part)]
            f.write(memoryview(part.view(np.uint8)).cast("B"))
        return
    csz = np.dtype(cdt).itemsize
    out = np.empty(m * csz + 4 * len(P.indices), dtype=np.uint8)
    at = P.offsets[:-1] * 4 + np.arange(m) * csz
    counts = sizes.astype(cdt).view(np.uint8).reshape(m, csz)
    for b in range(csz):
        out[at + b] = counts[:, b]
    corner = np.repeat(at + csz - P.offsets[:-1] * 4, sizes) + np.arange(len(P.indices)) * 4
    idx = P.indices.astype("<i4").view(np.uint8).reshape(-1, 4)
    for b in range(4):
        out[corner + b] = idx[:, b]
    f.write(out)
