"""Compiled scans shared by the text and binary readers: each is one pass over the file's bytes.

Only what is sequential by nature is compiled here — finding where each OBJ line's numbers are,
walking binary PLY records whose lists vary in length. Number conversion of coordinates stays
with numpy (``np.fromstring``), which rounds exactly; integer indices are parsed here, where an
overflow or a fraction can be told apart from a number.

A scan reports bad input in its ``err`` argument, (4,) int64: ``err[0]`` one of the codes below
(`OK` = 0 for none), ``err[1]`` the line (OBJ) or record (PLY), ``err[2:4]`` the byte span of the
offending token. Nothing here raises: `curvtensor.io.obj` and `curvtensor.io.ply` turn the codes
into messages naming the file.
"""

from __future__ import annotations

import numba
import numpy as np

#: error codes of `obj_scan` and `ply_record_starts`
OK, NOT_INTEGER, TOO_BIG, ZERO_INDEX, BEFORE_FIRST, TRUNCATED, NEGATIVE_COUNT = range(7)

_SP, _TAB, _CR, _NL, _HASH, _SLASH, _BSLASH = 32, 9, 13, 10, 35, 47, 92
_I64_MAX = 9223372036854775807


@numba.njit(cache=True, nogil=True)
def _parse_index(buf, ts, te):
    """(value, code) of the integer at the start of ``buf[ts:te]`` up to a '/' (OBJ ``v/vt/vn``)."""
    i = ts
    neg = False
    if i < te and (buf[i] == 45 or buf[i] == 43):  # - +
        neg = buf[i] == 45
        i += 1
    start = i
    value = 0
    while i < te and 48 <= buf[i] <= 57:
        d = buf[i] - 48
        if value > (_I64_MAX - d) // 10:
            # keep reading: a longer run of digits is still "too big", anything else "not an integer"
            while i < te and 48 <= buf[i] <= 57:
                i += 1
            if i < te and buf[i] != _SLASH:
                return 0, NOT_INTEGER
            return 0, TOO_BIG
        value = value * 10 + d
        i += 1
    if i == start or (i < te and buf[i] != _SLASH):
        return 0, NOT_INTEGER
    return (-value if neg else value), OK


@numba.njit(cache=True, nogil=True)
def obj_scan(buf, vbuf, v_ntok, v_line, f_size, f_line, f_idx, err):
    """One pass over an OBJ file's bytes.

    Writes the numbers of every ``v`` line into ``vbuf`` (space separated, one line per vertex),
    their count per vertex into ``v_ntok`` and the line number into ``v_line``; the zero-based
    vertex index of every ``f`` corner into ``f_idx`` (relative indices resolved against the
    vertices read so far), the size and line of every face into ``f_size``, ``f_line``.
    Comments (``#`` to the end of the line), tabs, CR and ``\\`` line continuations are handled;
    every other statement (``vt vn vp g o s usemtl mtllib l p``) is skipped.

    Returns ``(n_vertices, n_vbytes, n_faces, n_corners)``; on bad input sets ``err`` and stops.
    """
    n = len(buf)
    i = 0
    line = 1
    nv = 0
    vb = 0
    nf = 0
    nc = 0
    while i < n:
        c = buf[i]
        if c == _SP or c == _TAB or c == _CR:
            i += 1
            continue
        if c == _NL:
            line += 1
            i += 1
            continue
        # the statement's keyword
        ks = i
        while i < n and buf[i] != _SP and buf[i] != _TAB and buf[i] != _CR and buf[i] != _NL and buf[i] != _HASH:
            i += 1
        klen = i - ks
        mode = 0
        if klen == 1 and buf[ks] == 118:  # v
            mode = 1
        elif (klen == 1 and buf[ks] == 102) or (klen == 2 and buf[ks] == 102 and buf[ks + 1] == 111):  # f, fo
            mode = 2
        first_line = line
        ntok = 0
        while True:
            while i < n and (buf[i] == _SP or buf[i] == _TAB or buf[i] == _CR):
                i += 1
            if i >= n or buf[i] == _NL:
                break
            if buf[i] == _HASH:
                while i < n and buf[i] != _NL:
                    i += 1
                break
            if buf[i] == _BSLASH:
                j = i + 1
                while j < n and (buf[j] == _SP or buf[j] == _TAB or buf[j] == _CR):
                    j += 1
                if j >= n or buf[j] == _NL:  # continuation: the statement goes on
                    i = j + 1
                    line += 1
                    continue
            ts = i
            while i < n and buf[i] != _SP and buf[i] != _TAB and buf[i] != _CR and buf[i] != _NL and buf[i] != _HASH:
                if buf[i] == _BSLASH:
                    j = i + 1
                    while j < n and (buf[j] == _SP or buf[j] == _TAB or buf[j] == _CR):
                        j += 1
                    if j >= n or buf[j] == _NL:
                        break
                i += 1
            if mode == 1:
                for j in range(ts, i):
                    vbuf[vb] = buf[j]
                    vb += 1
                vbuf[vb] = _SP
                vb += 1
            elif mode == 2:
                value, code = _parse_index(buf, ts, i)
                if code == OK and value == 0:
                    code = ZERO_INDEX
                if code == OK:
                    value = value - 1 if value > 0 else nv + value
                    if value < 0:
                        code = BEFORE_FIRST
                if code != OK:
                    err[0] = code
                    err[1] = line
                    err[2] = ts
                    err[3] = i
                    return nv, vb, nf, nc
                f_idx[nc] = value
                nc += 1
            ntok += 1
        if mode == 1:
            vbuf[vb] = _NL
            vb += 1
            v_ntok[nv] = ntok
            v_line[nv] = first_line
            nv += 1
        elif mode == 2:
            f_size[nf] = ntok
            f_line[nf] = first_line
            nf += 1
    return nv, vb, nf, nc


@numba.njit(cache=True, nogil=True)
def _read_uint(buf, pos, size, big):
    value = 0
    for b in range(size):
        byte = np.int64(buf[pos + (b if big else size - 1 - b)])
        value = (value << 8) | byte
    return value


@numba.njit(cache=True, nogil=True)
def ply_record_starts(buf, start, count, is_list, sizes, count_sizes, count_signed, big, starts, err):
    """Byte offsets of the ``count`` records of a binary PLY element from ``start``.

    Each property ``p`` is a scalar of ``sizes[p]`` bytes, or (``is_list[p]``) a count of
    ``count_sizes[p]`` bytes (signed if ``count_signed[p]``) followed by that many items of
    ``sizes[p]`` bytes. ``starts`` (count + 1,) receives the offsets, the last one the element's
    end. Sets ``err`` (`TRUNCATED` or `NEGATIVE_COUNT`, the record) on bad input.
    """
    n = len(buf)
    pos = start
    for r in range(count):
        starts[r] = pos
        for p in range(len(is_list)):
            if is_list[p]:
                cs = count_sizes[p]
                if pos + cs > n:
                    err[0] = TRUNCATED
                    err[1] = r
                    return
                k = _read_uint(buf, pos, cs, big)
                if count_signed[p] and k >= (np.int64(1) << (8 * cs - 1)):
                    err[0] = NEGATIVE_COUNT
                    err[1] = r
                    return
                pos += cs + k * sizes[p]
            else:
                pos += sizes[p]
        if pos > n:
            err[0] = TRUNCATED
            err[1] = r
            return
    starts[count] = pos


@numba.njit(cache=True, nogil=True)
def ply_fixed_lists(counts, items, out):
    """Check and convert the face lists of a binary PLY element whose records all have one size.

    ``counts`` (m,) is each record's list count and ``items`` (m, k) its ``k`` integers, both
    strided views into the file's bytes (native byte order, any integer types). Copies the
    items into ``out`` (m * k,) int64 when every count is ``k``.

    Returns ``(record, lo, hi)``: ``record`` is the first record whose count is not ``k`` (-1 if
    none; ``out`` is then not filled), ``lo, hi`` the smallest and largest index read.
    """
    m, k = items.shape
    # counts first, in a loop of its own (no branch in the copy below)
    for r in range(m):
        if counts[r] != k:
            return r, np.int64(0), np.int64(-1)
    lo = np.int64(_I64_MAX)
    hi = np.int64(-_I64_MAX - 1)
    for r in range(m):
        for j in range(k):
            v = np.int64(items[r, j])
            out[r * k + j] = v
            lo = min(lo, v)
            hi = max(hi, v)
    return -1, lo, hi


@numba.njit(cache=True, nogil=True)
def copy_rows(dst, src, lo):
    """``dst[:] = src[lo:lo + len(dst)]`` for 2-D integer arrays of any layout and types (a
    binary PLY's face records: the strided int32 field of a structured block), converting in
    one pass where numpy's assignment casts into a temporary first."""
    for r in range(dst.shape[0]):
        for j in range(dst.shape[1]):
            dst[r, j] = src[lo + r, j]
