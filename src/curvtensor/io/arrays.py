"""Our array files: ``.npz`` (every array by name) and ``.csv`` (one row per vertex).

``.npz`` is written uncompressed, as `np.savez` writes it and `np.load` reads it (by `write_npz`,
which writes each array's bytes without a copy and computes the zip's checksums on other
threads): writing at disk speed matters more for meshes of millions of vertices than the size,
and any zip tool can compress it afterwards.
"""

from __future__ import annotations

import io
import os
import struct
import time
import zipfile
import zlib

import numpy as np

from .common import MeshData, check_faces, fail, polygons_from_sizes

__all__ = ["read_npz", "write_npz", "write_csv", "crc32_combine", "CRC_PIECE"]


def read_npz(path, data: bytes) -> MeshData:
    """Vertices, faces and every other array of an ``.npz`` written by `curvtensor.save`."""
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise fail(path, "", f"cannot read as .npz: {' '.join(str(exc).split())[:200] or type(exc).__name__}") from None
    if "vertices" not in arrays:
        raise fail(path, "", f"an .npz mesh needs the array 'vertices' (it has {', '.join(arrays) or 'none'})")
    V = np.asarray(arrays.pop("vertices"))
    if V.ndim != 2 or V.shape[1] != 3 or V.dtype.kind not in "fiu":
        raise fail(path, "array 'vertices'", f"must be (n, 3) numbers, got {V.dtype} {V.shape}")
    if "faces" in arrays:
        F = arrays.pop("faces")
        if F.ndim != 2 or F.dtype.kind not in "iu" or F.shape[1] < 3:
            raise fail(path, "array 'faces'", f"must be (m, k >= 3) integers, got {F.dtype} {F.shape}")
        P = polygons_from_sizes(F.shape[1], F.reshape(-1))
    elif "face_offsets" in arrays and "face_indices" in arrays:
        off, idx = arrays.pop("face_offsets").reshape(-1), arrays.pop("face_indices").reshape(-1)
        if off.dtype.kind not in "iu" or idx.dtype.kind not in "iu" or len(off) < 1 or off[0] != 0 \
                or off[-1] != len(idx) or (np.diff(off) < 0).any():
            raise fail(path, "array 'face_offsets'", f"must rise from 0 to the length of 'face_indices' ({len(idx)})")
        P = polygons_from_sizes(np.diff(off), idx)
    else:
        raise fail(path, "", "an .npz mesh needs 'faces', or 'face_offsets' and 'face_indices'")
    check_faces(path, P, len(V))
    return MeshData(V.astype(np.float64), P, arrays)


#: Bytes of an array whose CRC-32 one thread computes at a time (`write_npz`).
CRC_PIECE = 1 << 24

try:  # ISA-L's CRC-32 (PCLMULQDQ folding): 10-17 GB/s where zlib's runs at 0.8-2.3 on our machine
    from isal.isal_zlib import crc32 as _crc32
except ImportError:  # pragma: no cover - the extra 'speed' is not installed
    from zlib import crc32 as _crc32

# the zip records (APPNOTE 6.3: local header, central header, zip64 extras and end records)
_LOCAL = struct.Struct("<IHHHHHIIIHH")
_CENTRAL = struct.Struct("<IHHHHHHIIIHHHHHII")
_ZIP64_SIZES = struct.Struct("<HHQQ")
_ZIP64_ALL = struct.Struct("<HHQQQ")
_END64 = struct.Struct("<IQHHIIQQQQ")
_LOCATOR64 = struct.Struct("<IIQI")
_END = struct.Struct("<IHHHHIIH")
_CRC_POLY = 0xEDB88320  # CRC-32's polynomial, bit-reversed


def _multmodp(a: int, b: int) -> int:
    """``a * b`` modulo CRC-32's polynomial (bit-reversed, as zlib's ``multmodp``)."""
    m, p = 1 << 31, 0
    while True:
        if a & m:
            p ^= b
            if not a & (m - 1):
                return p
        m >>= 1
        b = (b >> 1) ^ _CRC_POLY if b & 1 else b >> 1


_X2N = [1 << 30]  # x^(2^k) modulo the polynomial, k = 0..31
for _ in range(31):
    _X2N.append(_multmodp(_X2N[-1], _X2N[-1]))


def crc32_combine(crc1: int, crc2: int, len2: int) -> int:
    """The CRC-32 of ``a + b`` from ``crc1 = zlib.crc32(a)``, ``crc2 = zlib.crc32(b)`` and
    ``len2 = len(b)`` (zlib's ``crc32_combine``, which Python's `zlib` does not expose)."""
    p, k = 1 << 31, 3  # x^(8 len2): len2 bytes of zeros appended to a
    while len2:
        if len2 & 1:
            p = _multmodp(_X2N[k & 31], p)
        len2 >>= 1
        k += 1
    return _multmodp(p, crc1) ^ crc2


def _npy_header(a: np.ndarray) -> bytes:
    """The ``.npy`` header of the C-contiguous array ``a`` (format 1.0, or 2.0 when too long)."""
    head = io.BytesIO()
    info = np.lib.format.header_data_from_array_1_0(a)
    try:
        np.lib.format.write_array_header_1_0(head, info)
    except ValueError:
        head = io.BytesIO()
        np.lib.format.write_array_header_2_0(head, info)
    return head.getvalue()


def write_npz(f, vertices, P, arrays: dict) -> None:
    """``vertices``, ``faces`` (or ``face_offsets`` and ``face_indices`` for mixed polygons; int32
    indices below 2**31 vertices) and ``arrays`` into the open, seekable binary file ``f``: an
    uncompressed (stored) zip of ``.npy`` members, as `np.savez` writes and `np.load` reads.

    Each array's own bytes are written, never a copy of them (`np.savez` copies every array
    through ``tobytes``), and their CRC-32, the zip format's checksum, is computed on other
    threads meanwhile (the CRC releases the GIL), pieces of `CRC_PIECE` bytes at a time joined
    by `crc32_combine`; the local headers' CRCs are filled in once known. The CRC is ISA-L's
    (package ``isal``, extra ``curvtensor[speed]``) when installed, else zlib's, which costs as
    much as the writing itself."""
    from concurrent.futures import ThreadPoolExecutor  # (5 ms of import: only here)

    out = {"vertices": vertices}
    index = np.int32 if len(vertices) < 2**31 else np.int64  # half the bytes for the usual mesh
    if P.size:
        out["faces"] = P.as_array().astype(index)
    else:
        out["face_offsets"], out["face_indices"] = P.offsets, P.indices.astype(index)
    out.update(arrays)
    members = []
    for name, value in out.items():
        a = np.asarray(value)
        if not a.flags.c_contiguous:  # (np.ascontiguousarray would make a 0-d array 1-d)
            a = a.copy(order="C")
        if a.dtype.hasobject:
            raise ValueError(f"array {name!r}: an .npz holds no Python objects")
        head = _npy_header(a)
        data = memoryview(a.reshape(-1).view(np.uint8))
        members.append((f"{name}.npy".encode("ascii"), head, data))
    stamp = time.localtime(time.time())
    dos_time = stamp.tm_hour << 11 | stamp.tm_min << 5 | stamp.tm_sec // 2
    dos_date = max(stamp.tm_year - 1980, 0) << 9 | stamp.tm_mon << 5 | stamp.tm_mday
    workers = min(2, os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pieces = [[pool.submit(_crc32, data[lo : lo + CRC_PIECE]) for lo in range(0, len(data), CRC_PIECE)]
                  for _, _, data in members]
        start = f.tell()
        entries = []
        for (name, head, data), crcs in zip(members, pieces):
            size = len(head) + len(data)
            at = f.tell() - start
            f.write(_LOCAL.pack(0x04034B50, 45, 0, 0, dos_time, dos_date, 0, 0xFFFFFFFF, 0xFFFFFFFF, len(name), 20))
            f.write(name)
            f.write(_ZIP64_SIZES.pack(1, 16, size, size))
            f.write(head)
            f.write(data)
            entries.append((name, at, size, head, data, crcs))
        end = f.tell()
        central = []
        for name, at, size, head, data, crcs in entries:
            crc = zlib.crc32(head)
            for i, piece in enumerate(crcs):
                crc = crc32_combine(crc, piece.result(), min(CRC_PIECE, len(data) - i * CRC_PIECE))
            f.seek(start + at + 14)
            f.write(struct.pack("<I", crc))
            central.append(_CENTRAL.pack(0x02014B50, 3 << 8 | 45, 45, 0, 0, dos_time, dos_date, crc, 0xFFFFFFFF,
                                         0xFFFFFFFF, len(name), 28, 0, 0, 0, 0o600 << 16, 0xFFFFFFFF)
                           + name + _ZIP64_ALL.pack(1, 24, size, size, at))
    f.seek(end)
    directory = b"".join(central)
    n = len(entries)
    at = end - start
    f.write(directory)
    # zip64 end records (entries, sizes and offsets beyond the 32-bit fields), then the classic one
    f.write(_END64.pack(0x06064B50, 44, 45, 45, 0, 0, n, n, len(directory), at))
    f.write(_LOCATOR64.pack(0x07064B50, 0, at + len(directory), 1))
    f.write(_END.pack(0x06054B50, 0, 0, min(n, 0xFFFF), min(n, 0xFFFF), min(len(directory), 0xFFFFFFFF),
                      min(at, 0xFFFFFFFF), 0))


def write_csv(f, vertices, fields: dict) -> None:
    """One row per vertex: ``x, y, z`` and the fields (17 significant digits; uint8 as integers)."""
    names = ["x", "y", "z", *fields]
    columns = [vertices[:, 0], vertices[:, 1], vertices[:, 2], *fields.values()]
    f.write((",".join(names) + "\n").encode("ascii"))
    kinds = ["%d" if np.asarray(c).dtype.kind in "iub" else "%.17g" for c in columns]
    line = ",".join(kinds) + "\n"
    step = 1 << 15
    n = len(vertices)
    for lo in range(0, n, step):
        block = np.column_stack([np.asarray(c[lo : lo + step], dtype=np.float64) for c in columns])
        f.write(((line * len(block)) % tuple(block.ravel().tolist())).encode("ascii"))
