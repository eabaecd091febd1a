"""Curvature of a mesh larger than memory: blocks of vertices with halos, in one process or on Dask.

`compute` reads a binary PLY mesh in pieces (`curvtensor.io.ply_blocks`), estimates the
curvature block after block of vertices, and writes a binary PLY file with the same vertex
properties, in the same order, as `curvtensor.io.save` (``x y z nx ny nz k1 k2 d1x ... d2z mean
gaussian shape_index curvedness valid reason quality``, the faces as in the input), so that
`curvtensor.io.load`, ``curvtensor render`` and ``view`` read it. The values equal those of the
in-memory `curvtensor.curvature` on the whole mesh (the tests compare them).

How
---
1. **Blocks** are ranges of vertex indices, ``[b B, (b + 1) B)``, with ``B`` chosen from the
   memory budget (`BYTES_PER_VERTEX` of the method per vertex of a block). Scanned and generated meshes are
   coherent (neighbours have nearby indices), so a block's halo is a thin layer around it.
2. **Face buckets** (one streaming pass over the face section): every face is appended, with
   its index, to the bucket file of each block that holds one of its corners — once per distinct
   block — in a temporary folder beside the output. A bucket therefore holds exactly the faces
   incident to its block's vertices, in file order. The pass holds one chunk of faces at a time
   (`FACE_CHUNK_BYTES` per face of a chunk); the buckets take ``(8 + 4 k) (1 + s)`` bytes of disk
   per face (``k`` corners, ``s`` the share of faces spanning two blocks, about ``1/B`` of the
   block's faces for a coherent file; 8-byte indices when there are 2^31 vertices or more).
   The same pass copies the faces to the output.
3. **Halos**: level 1 is the block's bucket, the faces incident to its vertices; level ``l + 1``
   adds the faces incident to the vertices of level ``l`` (read from the buckets of the blocks
   holding them). The block's mesh is those faces (in file order) and every vertex they use,
   plus the block's own vertices (an unreferenced own vertex stays unreferenced).
4. **Why the values are exact.** A vertex normal is a sum over the vertex's faces, and its
   topology flags (boundary, non-manifold, inconsistent orientation) depend on its edges, hence
   on its faces too: for every vertex whose incident faces are all in the block's mesh, both are
   exact, and they are summed in the same order as in the whole mesh (faces keep their file order).
   `taubin`, `taubin-lsq`, `chen-schmitt` and `meyer` use, at vertex ``i``, its own normal and its
   incident faces: level 1 suffices. `rusinkiewicz` also uses the normals of the vertices of
   ``i``'s faces: level 2. `quadric` and `jet` fit over ``rings`` rings of neighbours: level
   ``rings``. (`halo_levels` says this.) The block's own rows are taken from the estimate on the
   block's mesh; the halo's rows are discarded.
5. Each block's rows are written into the output at their place (`curvtensor.io.ply_blocks.PlyWriter`),
   so blocks may finish in any order — on a Dask cluster (``scheduler=``) each block and each
   range of the face pass is a task, and the output is identical whatever the number of workers.

Memory: one block at a time per process (per worker thread on Dask); the peak is about
``BYTES_PER_VERTEX[method] * B`` for a coherent file plus the interpreter and libraries. A file whose
vertex order is not coherent gives large halos (up to the whole mesh for a random order): the
values stay exact but the memory bound does not hold; `compute` reports the halo's size
(``halo_ratio``). Spatial re-ordering of such files is not done here.

Not streamed: ``orient=True`` and λ|μ smoothing (global operations), your own normals array,
inputs other than binary PLY with faces of one size (see `curvtensor.io.ply_blocks`), outputs
other than ``.ply``. Defects computed around are reported as counts of vertices without an
estimate, by `Reason`; the in-memory run's counts of defective faces are not gathered.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .errors import MeshError, MeshWarning
from .io.files import atomic_path, vertex_fields
from .io.ply_blocks import PlyLayout, PlyWriter, read_header
from .result import Reason

__all__ = ["compute", "parse_size", "halo_levels", "StreamPlan", "bucket_faces", "compute_block",
           "BYTES_PER_VERTEX", "FACE_CHUNK_BYTES"]

#: Memory of one block per own vertex, by method: the budget's divisor. Measured on a coherent
#: triangle mesh (a 1M-vertex torus, ``--max-memory 128MB``, the block's output rows included),
#: the peak less the interpreter's floor (210-216 MiB) was, in bytes per block vertex: taubin 500,
#: taubin-lsq 550, chen-schmitt 730-900, meyer 780, rusinkiewicz 830-890, quadric and jet (2
#: rings) 580-720 (the heap's reuse between blocks varies the peak by about 10%).
BYTES_PER_VERTEX = {"taubin": 600, "taubin-lsq": 650, "chen-schmitt": 1000, "meyer": 920, "rusinkiewicz": 1150,
                    "quadric": 800, "jet": 800}
#: Memory of the face pass per face of a chunk (measured: about 180).
FACE_CHUNK_BYTES = 220
_UNITS = {"": 1, "B": 1, "K": 2**10, "KB": 2**10, "KIB": 2**10, "M": 2**20, "MB": 2**20, "MIB": 2**20,
          "G": 2**30, "GB": 2**30, "GIB": 2**30, "T": 2**40, "TB": 2**40, "TIB": 2**40}  # fmt: skip
_MIN_BLOCK = 1024


def parse_size(size) -> int:
    """Bytes of a memory size: an integer, or a string ``"256MB"``, ``"4GB"``, ``"1.5G"``, ``"512k"``.

    Units are binary (``MB`` = 2^20 bytes), case-insensitive. Raises ValueError naming the text
    when it is not a positive size.
    """
    if isinstance(size, (int, np.integer)) and not isinstance(size, bool):
        value = int(size)
    else:
        match = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([A-Za-z]*)\s*", str(size))
        if not match or match.group(2).upper() not in _UNITS:
            raise ValueError(f"memory size must be a number with a unit (256MB, 4GB), got {size!r}")
        value = int(float(match.group(1)) * _UNITS[match.group(2).upper()])
    if value <= 0:
        raise ValueError(f"memory size must be positive, got {size!r}")
    return value


def halo_levels(method: str, options: dict | None = None) -> int:
    """Levels of faces a block needs around its vertices for ``method`` to be exact there.

    Level 1 is the faces incident to the block's vertices; level ``l + 1`` the faces incident to
    the vertices of level ``l``. See the module docstring.

    Raises
    ------
    ValueError
        For a method that is not known, or one with no streaming halo.
    """
    from .estimators.registry import METHODS, resolve_options

    if method not in METHODS:
        raise ValueError(f"method must be one of {sorted(METHODS)}, got {method!r}")
    if method in ("taubin", "taubin-lsq", "chen-schmitt", "meyer"):
        return 1
    if method == "rusinkiewicz":
        return 2
    if method in ("quadric", "jet"):
        rings = resolve_options(method, options)["rings"]
        if isinstance(rings, bool) or not isinstance(rings, (int, np.integer)) or rings < 1:
            raise ValueError(f"rings must be an integer >= 1, got {rings!r}")
        return int(rings)
    raise ValueError(f"method {method!r} has no streaming halo: it runs in memory only")  # pragma: no cover


@dataclass(frozen=True)
class StreamPlan:
    """Everything a task needs (picklable, for Dask workers: paths must be the same there).

    Attributes
    ----------
    layout : PlyLayout
        The input.
    output : str
        The file being written (a temporary path renamed onto the output at the end).
    folder : str
        The temporary folder of the face buckets.
    block : int
        Vertices per block, ``B``.
    n_blocks : int
    chunk : int
        Faces per chunk of the face pass.
    levels : int
        Halo levels (`halo_levels`).
    properties : tuple of (name, dtype str)
        The output's vertex properties.
    method, normals, strict, options
        As for `curvtensor.curvature`.
    parts : int
        Ranges of the face pass (each writes its own piece of every bucket).
    """

    layout: PlyLayout
    output: str
    folder: str
    block: int
    n_blocks: int
    chunk: int
    levels: int
    properties: tuple
    method: str
    normals: str
    strict: bool
    options: tuple
    parts: int = 1

    @property
    def record(self) -> np.dtype:
        """A bucket row: the face's index and its corners."""
        index = "<i4" if self.layout.n_vertices < 2**31 else "<i8"
        return np.dtype([("id", "<i8"), ("v", index, (self.layout.corners,))])

    def writer(self) -> PlyWriter:
        return PlyWriter.open(self.output, self.layout.n_vertices, self.layout.n_faces, self.properties,
                              corners=self.layout.corners, comment=_COMMENT)

    def bucket(self, block: int, part: int) -> str:
        return os.path.join(self.folder, f"b{block:07d}.p{part:04d}")

    def face_ranges(self) -> list[tuple[int, int]]:
        m = self.layout.n_faces
        cuts = np.linspace(0, m, self.parts + 1).astype(np.int64)
        return [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:])]


_COMMENT = "curvtensor curvature, written in blocks"


def _field_properties(method: str, normals: str, options: dict) -> tuple:
    """The output's vertex properties: ``x y z``, `vertex_fields`' names and dtypes, ``quality``
    (the names and order of `curvtensor.io.save`), from the estimate of a small sphere with the
    run's method and options (which checks them before any file is touched)."""
    from .estimators.estimate import curvature
    from .surfaces import icosphere

    s = icosphere(level=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)
        fields = vertex_fields(curvature(s.vertices, s.faces, method=method, normals=normals, **options))
    return (("x", "f8"), ("y", "f8"), ("z", "f8"), *((k, v.dtype.str) for k, v in fields.items()), ("quality", "f8"))


def bucket_faces(plan: StreamPlan, part: int) -> int:
    """The face pass over range ``part`` of `StreamPlan.face_ranges`: copy its faces to the
    output and append each to the buckets of the blocks its corners are in. Returns the number
    of bucket rows written."""
    lo, hi = plan.face_ranges()[part]
    layout, writer, record = plan.layout, plan.writer(), plan.record
    files: dict[int, object] = {}
    written = 0
    try:
        for start in range(lo, hi, plan.chunk):
            stop = min(hi, start + plan.chunk)
            F = layout.read_faces(start, stop)
            writer.write_faces(start, F)
            blocks = np.sort(F // plan.block, axis=1)
            first = np.ones(blocks.shape, dtype=bool)
            first[:, 1:] = blocks[:, 1:] != blocks[:, :-1]  # each distinct block of a face once
            face = np.broadcast_to(np.arange(len(F))[:, None], blocks.shape)[first]
            owner = blocks[first]
            order = np.argsort(owner, kind="stable")  # faces in file order within a block
            owner, face = owner[order], face[order]
            cuts = np.flatnonzero(np.diff(owner)) + 1
            rows = np.empty(len(face), dtype=record)
            rows["id"] = start + face
            rows["v"] = F[face]
            for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(owner)]):
                if b > a:
                    key = int(owner[a])
                    if key not in files:
                        files[key] = open(plan.bucket(key, part), "ab")
                    rows[a:b].tofile(files[key])
            written += len(rows)
    finally:
        for f in files.values():
            f.close()
    return written


def _read_bucket(plan: StreamPlan, block: int, *, keep=None, chunk: int = 1 << 20) -> np.ndarray:
    """The bucket of ``block`` (every part, in order); with ``keep`` (sorted vertex indices) only
    the rows with a corner among them, read ``chunk`` rows at a time."""
    out = []
    for part in range(plan.parts):
        path = plan.bucket(block, part)
        if not os.path.exists(path):
            continue
        rows_total = os.path.getsize(path) // plan.record.itemsize
        for start in range(0, rows_total, chunk if keep is not None else max(rows_total, 1)):
            rows = np.fromfile(path, dtype=plan.record, count=min(chunk, rows_total - start) if keep is not None else -1,
                               offset=start * plan.record.itemsize)
            if keep is not None:
                rows = rows[np.isin(rows["v"], keep).any(axis=1)]
            out.append(rows)
    return np.concatenate(out) if out else np.zeros(0, dtype=plan.record)


def block_mesh(plan: StreamPlan, block: int):
    """The mesh of ``block``: its halo faces and the vertices they use, plus its own vertices.

    Returns
    -------
    vertices : (n_b, 3) float64
        Sorted by index in the input.
    faces : (m_b, k) int64
        Indices into ``vertices``, the faces in their input order.
    index : (n_b,) int64
        Input index of each row of ``vertices``.
    own : slice
        The rows of ``vertices`` that are the block's own vertices ``[block B, (block + 1) B)``.
    """
    a = block * plan.block
    b = min(plan.layout.n_vertices, a + plan.block)
    rows = _read_bucket(plan, block)
    done = np.arange(a, b, dtype=np.int64)  # vertices whose incident faces are all in `rows`
    for _ in range(plan.levels - 1):
        frontier = np.setdiff1d(np.unique(rows["v"]), done, assume_unique=True)
        if not len(frontier):
            break
        more = [_read_bucket(plan, int(c), keep=frontier) for c in np.unique(frontier // plan.block)]
        rows = np.concatenate([rows, *more])
        rows = rows[np.unique(rows["id"], return_index=True)[1]]  # each face once, in file order
        done = np.union1d(done, frontier)
    # the block's vertices, then the few others, without sorting the many: rows of the block's
    # mesh are the input's vertices in input order
    corners = rows["v"].astype(np.int64)
    outside = (corners < a) | (corners >= b)
    halo = np.unique(corners[outside])
    below = int(np.searchsorted(halo, a))
    index = np.concatenate([halo[:below], np.arange(a, b, dtype=np.int64), halo[below:]])
    faces = corners - (a - below)
    faces[outside] = np.searchsorted(index, corners[outside])
    lo = below
    return plan.layout.gather_vertices(index), faces, index, slice(lo, lo + (b - a))


def compute_block(plan: StreamPlan, block: int) -> dict:
    """Estimate the curvature of ``block``'s vertices and write their output rows.

    Returns
    -------
    dict
        ``block``, ``vertices`` (own), ``halo_vertices``, ``halo_faces``, ``reasons`` ((len(Reason),)
        int64 counts), ``k1_min k1_max k2_min k2_max`` over its valid vertices (NaN when none),
        ``seconds``.
    """
    from .estimators.estimate import curvature

    start = time.perf_counter()
    V, F, index, own = block_mesh(plan, block)
    n_own = own.stop - own.start
    writer = plan.writer()
    rows = writer.vertex_rows(n_own)
    for i, c in enumerate("xyz"):
        rows[c] = V[own, i]
    if len(F):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MeshWarning)  # counted once for the whole mesh by `compute`
            try:
                result = curvature(V, F, method=plan.method, normals=plan.normals, strict=plan.strict,
                                   **dict(plan.options))
            except MeshError as exc:
                a = block * plan.block
                raise MeshError(f"around vertices {a}..{a + n_own - 1}: {exc}") from None
        fields = result.as_dict(tensor=False, split=True)  # the names and order of vertex_fields
        fields["quality"] = fields["mean"]
        del result
        for s in range(0, n_own, 8192):  # the rows a piece at a time: it stays in the cache
            e = min(n_own, s + 8192)
            for name, value in fields.items():
                rows[name][s:e] = value[own.start + s : own.start + e]
    else:  # a block of unreferenced vertices only: what the in-memory run gives them
        if plan.strict:
            raise MeshError(f"vertices {block * plan.block}..{block * plan.block + n_own - 1} are unreferenced (strict=True)")
        for name, _ in plan.properties[3:]:
            rows[name] = np.nan if rows.dtype[name].kind == "f" else 0
        rows["reason"] = Reason.UNREFERENCED
    writer.write_vertices(int(index[own.start]), rows)
    ok = rows["valid"].astype(bool)
    stats = {"block": block, "vertices": n_own, "halo_vertices": len(index) - n_own, "halo_faces": len(F),
             "reasons": np.bincount(rows["reason"], minlength=len(Reason)).astype(np.int64)}
    for name in ("k1", "k2"):
        v = rows[name][ok]
        stats[f"{name}_min"] = float(v.min()) if len(v) else np.nan
        stats[f"{name}_max"] = float(v.max()) if len(v) else np.nan
    stats["seconds"] = time.perf_counter() - start
    return stats


def compute(
    input,
    output,
    *,
    max_memory="1GB",
    method: str = "taubin",
    normals: str = "area",
    strict: bool = False,
    scheduler=None,
    block_vertices: int | None = None,
    progress=None,
    **options,
) -> dict:
    """Estimate the curvature of a binary PLY mesh in blocks and write it to a binary PLY file.

    Parameters
    ----------
    input : str or Path
        A binary PLY mesh whose faces all have the same number of corners (see
        `curvtensor.io.ply_blocks`).
    output : str or Path
        A ``.ply`` file, written atomically (a temporary file beside it, renamed when complete):
        the input's vertices and faces and, per vertex, float64 ``nx ny nz k1 k2 d1x d1y d1z d2x
        d2y d2z mean gaussian shape_index curvedness``, uint8 ``valid reason``, float64 ``quality``
        (= ``mean``) — the properties of `curvtensor.io.save`, in its order. Values are those of
        `curvtensor.curvature` on the whole mesh (same sign conventions: unit sphere with outward
        normals ``k1 = k2 = 1``, ``k1 >= k2``, NaN and ``valid`` 0 where undefined).
    max_memory : int or str
        Memory for mesh data per process (per task on Dask), e.g. ``"256MB"``; sets the block
        size (`BYTES_PER_VERTEX` of the method). The interpreter and libraries (about 210 MB
        measured) come on top.
    method, normals, strict, **options
        As for `curvtensor.curvature` (``normals`` by name only; ``orient`` is not streamed).
        Every method streams, with the halo of `halo_levels`.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:8786"``) or client: the face pass and the blocks
        become tasks. Workers must see the input, the output's folder and the same paths.
    block_vertices : int, optional
        Vertices per block, in place of the size `max_memory` gives (for tests and tuning).
    progress : callable, optional
        Called with each block's statistics (`compute_block`) as it finishes.

    Returns
    -------
    dict
        ``vertices``, ``faces``, ``blocks``, ``block_vertices``, ``halo_ratio`` (halo vertices per
        own vertex, summed over blocks), ``invalid``, ``reasons`` (counts by `Reason` name, invalid
        ones only), ``k1_min k1_max k2_min k2_max``, ``seconds``.

    Raises
    ------
    MeshError
        For an input that is not a streamable mesh (naming the file and the problem) or, with
        ``strict``, a defect.
    ValueError
        For a bad option.

    Warns
    -----
    MeshWarning
        Once, counting the vertices without an estimate by reason.
    """
    start = time.perf_counter()
    input, output = Path(input), Path(output)
    if input.suffix.lower() != ".ply":
        raise MeshError(f"{input}: only binary PLY streams; read {input.suffix or 'this file'} in memory "
                        "(curvtensor.io.load) or convert it once to binary PLY")
    if output.suffix.lower() != ".ply":
        raise ValueError(f"{output}: streamed output is binary PLY; use a .ply path")
    if output.resolve() == input.resolve():
        raise ValueError(f"{output}: the output would overwrite the input; choose another path")
    if not isinstance(normals, str):
        raise ValueError("normals must be a name ('area', 'angle', 'max') when streaming")
    if options.get("orient"):
        raise ValueError("orient=True needs the whole mesh; it is not streamed")
    budget = parse_size(max_memory)
    levels = halo_levels(method, options)
    properties = _field_properties(method, normals, options)
    layout = read_header(input)
    if layout.n_faces == 0:
        raise MeshError(f"{input}: the file has no faces")
    n = layout.n_vertices
    if block_vertices is None:
        block = max(_MIN_BLOCK, budget // BYTES_PER_VERTEX.get(method, max(BYTES_PER_VERTEX.values())))
    elif isinstance(block_vertices, bool) or not isinstance(block_vertices, (int, np.integer)) or block_vertices < 1:
        raise ValueError(f"block_vertices must be an integer >= 1, got {block_vertices!r}")
    else:
        block = int(block_vertices)
    block = min(block, n)
    n_blocks = -(-n // block)
    chunk = max(_MIN_BLOCK, budget // FACE_CHUNK_BYTES)
    output.parent.mkdir(parents=True, exist_ok=True)
    folder = tempfile.mkdtemp(prefix=f".{output.stem}.blocks.", dir=output.parent)
    try:
        with atomic_path(output) as tmp:
            plan = StreamPlan(layout, str(tmp), folder, int(block), int(n_blocks), int(chunk), levels,
                              properties, method, normals, bool(strict), tuple(sorted(options.items())))
            PlyWriter(tmp, n, layout.n_faces, plan.properties, corners=layout.corners, comment=_COMMENT)
            stats = list(_run(plan, scheduler, progress))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    reasons = np.sum([s["reasons"] for s in stats], axis=0)
    summary = {
        "vertices": n, "faces": layout.n_faces, "blocks": n_blocks, "block_vertices": int(block),
        "halo_ratio": sum(s["halo_vertices"] for s in stats) / n,
        "invalid": int(reasons[1:].sum()),
        "reasons": {Reason(r).name.lower(): int(c) for r, c in enumerate(reasons) if r and c},
    }
    for key in ("k1_min", "k2_min"):
        summary[key] = float(np.nanmin([s[key] for s in stats] + [np.inf]))
    for key in ("k1_max", "k2_max"):
        summary[key] = float(np.nanmax([s[key] for s in stats] + [-np.inf]))
    summary["seconds"] = time.perf_counter() - start
    if summary["invalid"]:
        kinds = ", ".join(f"{c} {name.replace('_', ' ')}" for name, c in summary["reasons"].items())
        warnings.warn(f"{summary['invalid']} vertices have no estimate ({kinds}); their values are NaN",
                      MeshWarning, stacklevel=2)
    return summary


def _run(plan: StreamPlan, scheduler, progress):
    """Yield each block's statistics: here, or as tasks on a Dask cluster."""
    if scheduler is None:
        bucket_faces(plan, 0)
        for b in range(plan.n_blocks):
            s = compute_block(plan, b)
            if progress:
                progress(s)
            yield s
        return
    from distributed import Client, as_completed, wait

    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    try:
        threads = max(1, sum(client.nthreads().values()))
        plan = replace(plan, parts=max(1, min(2 * threads, plan.layout.n_faces)))  # the face pass: tasks too
        passes = [client.submit(bucket_faces, plan, p, pure=False) for p in range(plan.parts)]
        wait(passes)
        for f in passes:
            f.result()  # raises the first failure
        blocks = [client.submit(compute_block, plan, b, pure=False) for b in range(plan.n_blocks)]
        for fut in as_completed(blocks):
            s = fut.result()
            if progress:
                progress(s)
            yield s
    finally:
        if own:
            client.close()
