"""Curvature of many meshes: one output per input, a record of how each was made, a summary table;
in this process, in local worker processes, or on Dask.

`run_batch` maps `process_file` over the inputs:

* every input gets ``OUT/<stem><ext>`` (the mesh with its curvature fields, written atomically by
  `curvtensor.io.save`, so an output that exists is complete) and, beside it, its **record**
  ``OUT/<stem><ext>.json`` (`record_path`, written atomically after the output): the settings it
  was made with (`settings`: method, method options with the method's defaults filled in, normals,
  smoothing and its parameters, output format), the curvtensor version, the input's path, size, modification time and SHA-256,
  the output's size and modification time, and the output's summary row;
* a rerun skips an input only when its output and record exist and everything in the record
  still holds (`is_current`): the same settings and version, the input unchanged (same size and
  either the same modification time or the same SHA-256), the output the one the record
  describes (same size and modification time). Every other input is processed again, so a rerun
  with other settings redoes exactly the outputs made otherwise;
* a file that fails (unreadable, not a mesh, ...) gets a row with ``status = "failed"`` and the
  error; the others go on;
* ``OUT/summary.csv`` (`COLUMNS`) is rewritten, atomically, as files finish (often enough that a
  killed batch leaves one a moment old; what it lacks, the records have) and at the end, also
  when the batch is interrupted. It holds this run's rows and the rows of earlier runs that still
  stand: outputs whose records still match them, and failures of inputs that still exist and were
  not retried, sorted by file. Every text in it passes through `curvtensor.errors.printable`. An
  old summary that cannot be read (not UTF-8, not CSV, a field over 128 kB, other columns) is
  renamed ``summary.csv.unreadable`` (or ``.unreadable.2``, ...) with a `BatchWarning`, and the
  rows are rebuilt from the records.

Execution: ``workers=1`` runs in this process; ``workers=K`` in K local processes (started with
"spawn": no fork of a threaded process) that end with the batch: when it finishes, fails, is
interrupted (Ctrl-C, or SIGTERM through the command line) or is killed (on Linux each worker
asks the kernel for SIGTERM when its parent dies, ``PR_SET_PDEATHSIG``; everywhere a watcher
thread checks the parent once a second). A worker that stops removes the temporary file it was
writing. ``scheduler=ADDRESS`` (or a ``distributed.Client``) runs on a Dask distributed cluster,
whose workers must see the same file system paths (inputs and outputs are passed as absolute
paths); an interrupted batch cancels its futures.
"""

from __future__ import annotations

import contextlib
import csv
import glob
import hashlib
import io as _io
import json
import os
import time
import warnings
from pathlib import Path

import numpy as np

from .errors import printable

__all__ = [
    "COLUMNS", "BatchWarning", "expand_inputs", "output_for", "record_path", "settings", "is_current",
    "process_file", "run_batch", "read_summary", "write_summary",
]

#: Columns of ``summary.csv``. Percentiles are over the valid vertices; ``seconds`` is the wall
#: time of reading, smoothing, estimating and writing one file; ``options`` the method's options
#: as JSON (empty: none); ``smooth`` the λ|μ iterations (their parameters are in the record).
COLUMNS = (
    "file", "output", "status", "method", "options", "normals", "smooth", "vertices", "faces", "invalid",
    "k1_p5", "k1_p50", "k1_p95", "k2_p5", "k2_p50", "k2_p95", "seconds", "error",
)
OUTPUT_EXTS = (".ply", ".vtk", ".vtu", ".npz", ".csv")
SUMMARY = "summary.csv"
RECORD = ".json"  # a record is named after its output plus this
_RECORD_FORMAT = 1
_ERROR_LIMIT = 1000  # characters of an error text kept in a row


class BatchWarning(UserWarning):
    """Something of an earlier batch run could not be used (an unreadable ``summary.csv``)."""


def expand_inputs(patterns) -> list[Path]:
    """The files matching glob ``patterns`` (a string or a list; ``**`` recursive), sorted,
    each once. Raises ValueError when nothing matches."""
    if isinstance(patterns, (str, os.PathLike)):
        patterns = [patterns]
    seen, out = set(), []
    for pattern in patterns:
        pattern = str(pattern)
        matches = sorted(glob.glob(pattern, recursive=True)) if glob.has_magic(pattern) else [pattern]
        for m in matches:
            p = Path(m)
            key = p.resolve()
            if key not in seen and (p.is_file() or not glob.has_magic(pattern)):
                seen.add(key)
                out.append(p)
    if not out:
        raise ValueError(f"inputs: no file matches {printable(' '.join(map(str, patterns)))}")
    return out


def output_for(path, out_dir, ext: str = ".ply") -> Path:
    """``out_dir / (stem of path + ext)``."""
    return Path(out_dir) / (Path(path).stem + ext)


def record_path(output) -> Path:
    """The record of ``output``: ``<output>.json`` beside it; when that name would be longer than
    255 bytes, the output's name is cut and followed by ``~`` and 12 hexadecimal digits of its
    SHA-256, so that an output of any allowed name has a record (and distinct outputs distinct
    records)."""
    output = Path(output)
    name = output.name + RECORD
    if len(os.fsencode(name)) > 255:
        digest = hashlib.sha256(os.fsencode(output.name)).hexdigest()[:12]
        stem = output.name
        while len(os.fsencode(f"{stem}~{digest}{RECORD}")) > 255:
            stem = stem[:-1]
        name = f"{stem}~{digest}{RECORD}"
    return output.with_name(name)


def settings(*, method: str = "taubin", options: dict | None = None, normals: str = "area", smooth: int = 0,
             smoothing: dict | None = None, ext: str = ".ply") -> dict:
    """Everything that decides an output's content, as recorded and compared by a batch.

    Parameters
    ----------
    method : str
        A key of `curvtensor.METHODS`.
    options : dict, optional
        The method's options (``rings``, ``degree``, ...), JSON values; recorded resolved, with
        the method's defaults for those not given (`curvtensor.estimators.registry.resolve_options`),
        so that an option written out with its default value is the same setting.
    normals : {"area", "angle", "max"}
        Vertex normal weights.
    smooth : int
        λ|μ iterations before the estimate (0: none).
    smoothing : dict, optional
        Keyword arguments of `curvtensor.smooth` besides ``iterations`` (``lam``, ``mu``,
        ``kpb``, ``weights``, ``boundary``); recorded as the resolved ``lam``, ``mu``,
        ``weights``, ``boundary`` (``kpb`` and ``mu`` are two spellings of one filter).
    ext : str
        The output format.

    Returns
    -------
    dict
        JSON-serializable; two batches make the same output exactly when their settings are equal.

    Raises
    ------
    ValueError
        For an unknown method or normals, a bad smoothing option, options that are not JSON.
    """
    from .estimators.registry import resolve_options
    from .smoothing import BOUNDARY, WEIGHTS, taubin_parameters

    if normals not in ("area", "angle", "max"):
        raise ValueError(f"normals must be 'area', 'angle' or 'max', got {normals!r}")
    if isinstance(smooth, bool) or int(smooth) != smooth or smooth < 0:
        raise ValueError(f"smooth must be an integer >= 0, got {smooth!r}")
    options = resolve_options(method, options)  # the defaults written out: the same output
    try:
        options = json.loads(json.dumps(options, allow_nan=False))
    except (TypeError, ValueError):
        raise ValueError(f"options must be numbers, strings or booleans by name, got {options!r}") from None
    out = {"method": method, "options": options, "normals": normals, "smooth": {"iterations": int(smooth)}, "format": ext}
    if smooth:
        extra = dict(smoothing or {})
        unknown = set(extra) - {"lam", "mu", "kpb", "weights", "boundary"}
        if unknown:
            raise ValueError(f"smoothing takes lam, mu, kpb, weights, boundary; got {', '.join(sorted(unknown))}")
        from .smoothing import DEFAULT_KPB, DEFAULT_LAMBDA

        lam, mu = taubin_parameters(extra.get("lam", DEFAULT_LAMBDA), extra.get("mu"), extra.get("kpb", DEFAULT_KPB))
        weights, boundary = extra.get("weights", "uniform"), extra.get("boundary", "curve")
        if weights not in WEIGHTS or boundary not in BOUNDARY:
            raise ValueError(f"weights must be one of {WEIGHTS} and boundary one of {BOUNDARY}")
        out["smooth"].update(lam=float(lam), mu=float(mu), weights=weights, boundary=boundary)
    return out


def _version() -> str:
    from . import __version__

    return __version__


def _stamp(path: Path, *, digest: bool) -> dict:
    st = path.stat()
    out = {"size": st.st_size, "mtime_ns": st.st_mtime_ns}
    if digest:
        out["sha256"] = _sha256(path)
    return out


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_record(path: Path) -> dict | None:
    try:
        if path.stat().st_size > 1 << 20:  # ours are a few kB
            return None
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = (isinstance(record, dict) and record.get("record") == _RECORD_FORMAT
          and all(isinstance(record.get(k), dict) for k in ("settings", "input", "output", "row")))
    return record if ok else None


def is_current(path, output, made_with: dict) -> bool:
    """Whether ``output`` exists and its record says it was made from ``path`` as it is now, by
    this version of curvtensor, with the settings ``made_with`` (`settings`), and the output is
    still the file the record describes. See the module docstring."""
    path, output = Path(path), Path(output)
    record = _read_record(record_path(output))
    if record is None or record["settings"] != made_with or record.get("curvtensor") != _version():
        return False
    if record["input"].get("path") != str(path) or record["output"].get("name") != output.name:
        return False
    try:
        made, now = record["output"], output.stat()
        if (made.get("size"), made.get("mtime_ns")) != (now.st_size, now.st_mtime_ns):
            return False
        was, st = record["input"], path.stat()
        if was.get("size") != st.st_size:
            return False
        return was.get("mtime_ns") == st.st_mtime_ns or was.get("sha256") == _sha256(path)
    except OSError:
        return False


def _stats(V, F, result, seconds):
    from .mesh.polygons import as_polygons

    ok = np.asarray(result.valid)
    row = {"vertices": len(V), "faces": as_polygons(F, len(V)).n_faces, "invalid": int((~ok).sum())}
    for name in ("k1", "k2"):
        v = np.asarray(getattr(result, name))[ok]
        p = np.percentile(v, [5, 50, 95]) if len(v) else [np.nan] * 3
        row.update({f"{name}_p5": float(p[0]), f"{name}_p50": float(p[1]), f"{name}_p95": float(p[2])})
    row["seconds"] = round(float(seconds), 4)
    return row


def _describe(made_with: dict) -> dict:
    """The settings columns of a summary row."""
    options = made_with["options"]
    return {"method": made_with["method"], "options": json.dumps(options, sort_keys=True) if options else "",
            "normals": made_with["normals"], "smooth": made_with["smooth"]["iterations"]}


def process_file(path, output, *, made_with: dict | None = None, record: bool = True) -> dict:
    """Read ``path``, optionally smooth it, estimate its curvature, write ``output`` and its
    record; return its summary row.

    Parameters
    ----------
    path, output : str or Path
    made_with : dict, optional
        `settings` (default: ``settings()``, the defaults).
    record : bool
        Write the record (`record_path`) after the output.

    Returns
    -------
    dict
        The row (`COLUMNS`). Never raises for a bad file: the row then has
        ``status = "failed"`` and ``error`` (`curvtensor.errors.printable`, at most 1000
        characters). `KeyboardInterrupt` propagates (the temporary output is removed).
    """
    path, output = Path(path), Path(output)
    made_with = settings() if made_with is None else made_with
    row = {"file": str(path), "output": str(output), "status": "ok", **_describe(made_with), "error": ""}
    start = time.perf_counter()
    try:
        from .estimators.estimate import curvature
        from .io import files as io

        stamp = _stamp(path, digest=True)  # before reading: a change while we work makes it stale
        V, F = io.load(path)
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            n = made_with["smooth"]["iterations"]
            if n:
                from .smoothing import smooth as smooth_mesh

                s = made_with["smooth"]
                V = smooth_mesh(V, F, n, lam=s["lam"], mu=s["mu"], weights=s["weights"], boundary=s["boundary"])
            result = curvature(V, F, method=made_with["method"], normals=made_with["normals"], **made_with["options"])
        io.save(output, V, F, result)
        row.update(_stats(V, F, result, time.perf_counter() - start))
        if record:
            _write_record(path, output, made_with, stamp, row)
    except Exception as exc:  # a per-file failure is data, not a reason to stop the batch
        row.update(status="failed", error=printable(f"{type(exc).__name__}: {exc}", limit=_ERROR_LIMIT),
                   seconds=round(time.perf_counter() - start, 4))
    return row


def _write_record(path: Path, output: Path, made_with: dict, stamp: dict, row: dict) -> None:
    from .io.atomic import write_text_atomic

    record = {
        "record": _RECORD_FORMAT,
        "curvtensor": _version(),
        "settings": made_with,
        "input": {"path": str(path), **stamp},
        "output": {"name": output.name, **_stamp(output, digest=False)},
        "row": {k: v for k, v in row.items() if k in COLUMNS},
        "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    write_text_atomic(record_path(output), json.dumps(record, indent=1, allow_nan=True) + "\n")


# -- the summary table ---------------------------------------------------------------------------


def read_summary(path) -> dict[str, dict]:
    """Rows of a ``summary.csv`` by their ``file`` column ({} when there is none).

    A file that cannot be read as a summary (not UTF-8, not CSV, a field over 128 kB, a row of
    another length, no ``file`` column) is renamed ``<name>.unreadable`` (``.unreadable.2``, ...)
    with a `BatchWarning`, and {} is returned: it can never stop a batch."""
    path = Path(path)
    if not path.is_file():
        return {}
    try:
        with open(path, "rb") as f:
            text = f.read().decode("utf-8-sig")
        reader = csv.DictReader(_io.StringIO(text, newline=""), restkey=_EXTRA, restval=None)
        rows = {}
        for row in reader:
            if _EXTRA in row or None in row.values():
                raise ValueError(f"line {reader.line_num} does not have {len(reader.fieldnames)} fields")
            rows[row["file"]] = row
        if reader.fieldnames is not None and "file" not in reader.fieldnames:
            raise ValueError("no 'file' column")
        return rows
    except (UnicodeDecodeError, csv.Error, ValueError, KeyError) as exc:
        aside = _set_aside(path)
        warnings.warn(f"{printable(path)}: not a readable summary ({printable(exc, limit=200)}); "
                      f"set aside as {printable(aside.name if aside else 'nothing (it could not be renamed)')}, "
                      "rows rebuilt from the outputs' records", BatchWarning, stacklevel=2)
        return {}


_EXTRA = "\0extra"  # where DictReader puts the fields of a row longer than the header


def _set_aside(path: Path) -> Path | None:
    for k in range(1, 1000):
        aside = path.with_name(path.name + ".unreadable" + (f".{k}" if k > 1 else ""))
        if not aside.exists():
            try:
                os.replace(path, aside)
            except OSError:
                return None
            return aside
    return None


def write_summary(rows, path) -> Path:
    """Write the rows to ``path`` (CSV with `COLUMNS`), atomically; every text passes through
    `curvtensor.errors.printable` (errors at most 1000 characters, other fields 4000)."""
    from .io.atomic import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
            w.writeheader()
            for row in rows:
                w.writerow({k: _cell(k, row.get(k)) for k in COLUMNS})
    return path


def _cell(key: str, value):
    if value is None:
        return ""
    if isinstance(value, str):
        return printable(value, limit=_ERROR_LIMIT if key == "error" else 4000)
    return value


class _Summary:
    """The summary table of one run: earlier rows that still stand, then this run's, rewritten as
    rows arrive (at most about 5 % of the time spent writing it)."""

    def __init__(self, path: Path | None, out_dir: Path, files, outputs):
        self.path, self.rows, self.last, self.cost = path, {}, 0.0, 0.0
        if path is None:
            return
        ours = {str(o) for o in outputs}
        mine = {str(p) for p in files}
        for key, row in read_summary(path).items():  # failures of inputs not retried, still there
            if (row.get("status") == "failed" and key not in mine and row.get("output") not in ours
                    and Path(key).is_file() and row.get("output") and not Path(row["output"]).exists()):
                self.rows[key] = row
        for rec in sorted(out_dir.glob(f"*{RECORD}")):  # earlier outputs whose records still match them
            if rec.name.startswith("."):  # a temporary
                continue
            record = _read_record(rec)
            if record is None or not isinstance(record["output"].get("name"), str):
                continue
            output = out_dir / record["output"]["name"]
            key = record["input"].get("path")
            if not isinstance(key, str) or str(output) in ours or key in mine or record_path(output) != rec:
                continue
            try:
                st = output.stat()
            except OSError:
                continue
            if (st.st_size, st.st_mtime_ns) == (record["output"].get("size"), record["output"].get("mtime_ns")):
                self.rows[key] = {**record["row"], "output": str(output)}

    def add(self, row: dict, *, write: bool = True) -> None:
        self.rows[row["file"]] = row
        if write and time.perf_counter() - self.last >= 20 * self.cost:
            self.write()

    def write(self) -> None:
        if self.path is None:
            return
        t0 = time.perf_counter()
        write_summary([self.rows[k] for k in sorted(self.rows)], self.path)
        self.last = time.perf_counter()
        self.cost = self.last - t0


def _skipped_row(path, output) -> dict:
    record = _read_record(record_path(output))
    return {**record["row"], "file": str(path), "output": str(output), "status": "skipped", "error": ""}


def run_batch(
    inputs,
    out_dir,
    *,
    method: str = "taubin",
    options: dict | None = None,
    normals: str = "area",
    smooth: int = 0,
    smoothing: dict | None = None,
    workers: int = 1,
    scheduler=None,
    ext: str = ".ply",
    progress: bool = False,
    summary: str | None = SUMMARY,
) -> list[dict]:
    """Estimate the curvature of every input mesh; see the module docstring.

    Parameters
    ----------
    inputs : str, path or list of them
        Files or glob patterns (`expand_inputs`).
    out_dir : str or Path
        Created if needed; outputs ``<stem><ext>``, their records and ``summary.csv`` go there.
    method : str
        The estimator (`curvtensor.METHODS`).
    options : dict, optional
        The method's options (e.g. ``{"rings": 2}`` for ``quadric``).
    normals : {"area", "angle", "max"}
        Vertex normal weights.
    smooth : int
        λ|μ smoothing iterations before estimating (0: none).
    smoothing : dict, optional
        The filter's parameters (``lam``, ``mu`` or ``kpb``, ``weights``, ``boundary``), as
        for `curvtensor.smooth`.
    workers : int
        Local processes; 1 (default) runs here, 0 means one per CPU.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:8786"``) or client; overrides ``workers``.
    ext : str
        Output format, one of `OUTPUT_EXTS`.
    progress : bool
        Show a progress bar (rich, on stderr).
    summary : str or None
        File name of the summary table in ``out_dir``; None writes none.

    Returns
    -------
    list of dict
        One row per input, in input order, keyed by `COLUMNS`; ``status`` is ``"ok"`` (made
        now), ``"skipped"`` (the output is current, `is_current`) or ``"failed"``.

    Raises
    ------
    ValueError
        When nothing matches, ``ext`` or a setting is unknown (the method's options are tried on
        a tetrahedron first), two inputs would write the same output, an output or record would
        overwrite an input, or an output and the summary table would be the same file.
    KeyboardInterrupt
        Ctrl-C (or SIGTERM through the command line): the workers are stopped first and the
        summary written.
    """
    if ext not in OUTPUT_EXTS:
        raise ValueError(f"ext must be one of {', '.join(OUTPUT_EXTS)}, got {ext!r}")
    if isinstance(workers, bool) or int(workers) != workers or workers < 0:
        raise ValueError(f"workers must be an integer >= 0, got {workers!r}")
    made_with = settings(method=method, options=options, normals=normals, smooth=smooth, smoothing=smoothing, ext=ext)
    _try_options(made_with)
    files = [p.resolve() for p in expand_inputs(inputs)]
    out_dir = Path(out_dir).resolve()
    outputs = [output_for(p, out_dir, ext) for p in files]
    owners: dict[Path, Path] = {}
    for p, o in zip(files, outputs):
        if o in owners:
            raise ValueError(f"inputs {owners[o]} and {p} would both write {o}; process them into different --out folders")
        owners[o] = p
    inputs_set = set(files)
    clash = inputs_set & (set(outputs) | {record_path(o) for o in outputs})
    if clash:
        raise ValueError(f"the output {sorted(clash)[0]} would overwrite its input; choose another --out")
    table = None
    if summary:
        table = out_dir / summary
        if table in owners:
            raise ValueError(f"the output of input {owners[table]} would be overwritten by the summary {table}; "
                             "rename the input or choose another --format")
        if table in inputs_set:
            raise ValueError(f"the summary {table} would overwrite an input; choose another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    # temporaries a batch killed with SIGKILL (which nothing can catch) left beside the files
    # this batch writes: this run owns those files now
    from .io.atomic import temporaries_of

    for target in ([table] if table else []) + [t for o in outputs for t in (o, record_path(o))]:
        for tmp in temporaries_of(target):
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()

    rows: list[dict | None] = [None] * len(files)
    book = _Summary(table, out_dir, files, outputs)
    todo = []
    for i, (p, o) in enumerate(zip(files, outputs)):
        if is_current(p, o, made_with):
            rows[i] = _skipped_row(p, o)
            book.add(rows[i], write=False)
        else:
            todo.append(i)
    book.write()

    bar = _Progress(len(files), done=len(files) - len(todo), enabled=progress)
    try:
        with bar, contextlib.closing(_execute(todo, files, outputs, made_with, workers, scheduler)) as results:
            for i, row in results:
                rows[i] = row
                book.add(row)
                bar.advance(row)
    finally:
        book.write()
    return rows


def _try_options(made_with: dict) -> None:
    """Raise ValueError now when the method refuses its options, not once per file."""
    if not made_with["options"]:
        return
    from .estimators.estimate import curvature

    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        try:
            curvature(V, F, method=made_with["method"], **made_with["options"])
        except TypeError as exc:
            raise ValueError(str(exc)) from None


# -- execution -----------------------------------------------------------------------------------


def _execute(todo, files, outputs, made_with, workers, scheduler):
    """Yield ``(index, row)`` as files finish."""
    if not todo:
        return
    if scheduler is not None:
        yield from _execute_dask(todo, files, outputs, made_with, scheduler)
        return
    if workers == 0:
        workers = os.cpu_count() or 1
    if workers == 1 or len(todo) == 1:
        for i in todo:
            yield i, process_file(files[i], outputs[i], made_with=made_with)
        return
    yield from _execute_local(todo, files, outputs, made_with, min(workers, len(todo)))


def _execute_local(todo, files, outputs, made_with, workers):
    """K spawned worker processes, one task at a time each, over a pipe per worker. They are
    started with SIGINT ignored (Ctrl-C reaches the whole process group; this process decides)
    and stopped, whatever ends the batch, by closing their pipes and sending SIGTERM."""
    import multiprocessing
    import signal
    from multiprocessing.connection import wait

    ctx = multiprocessing.get_context("spawn")
    queue = list(todo)
    pool: dict = {}  # connection -> [process, index being worked on or None]
    retired = []  # processes told to stop (EOF on their pipe), joined at the end

    def start():
        here, there = ctx.Pipe(duplex=True)
        proc = ctx.Process(target=_worker, args=(there, os.getpid()), daemon=True)
        try:
            old = signal.signal(signal.SIGINT, signal.SIG_IGN)  # inherited through exec
        except ValueError:  # not the main thread
            old = None
        try:
            proc.start()
        finally:
            if old is not None:
                signal.signal(signal.SIGINT, old)
        there.close()
        pool[here] = [proc, None]

    def died(conn) -> tuple[int, dict] | None:
        proc, i = pool.pop(conn)
        conn.close()
        proc.join(timeout=5)
        if i is None:
            return None
        from .io.atomic import temporaries_of

        for tmp in temporaries_of(outputs[i]) + temporaries_of(record_path(outputs[i])):  # killed mid-write
            with contextlib.suppress(OSError):
                tmp.unlink()
        return i, {"file": str(files[i]), "output": str(outputs[i]), "status": "failed", **_describe(made_with),
                   "error": f"worker died (exit code {proc.exitcode}) while processing this file"}

    try:
        for _ in range(workers):
            start()
        while pool:
            for conn, slot in list(pool.items()):
                if slot[1] is None:
                    if not queue:
                        retired.append(pool.pop(conn)[0])
                        conn.close()
                        continue
                    slot[1] = queue.pop(0)
                    try:
                        conn.send((str(files[slot[1]]), str(outputs[slot[1]]), made_with))
                    except OSError:
                        pass  # it died: its sentinel or EOF says so below
            if not pool:
                break
            sentinels = {slot[0].sentinel: conn for conn, slot in pool.items()}
            for ready in wait([*pool, *sentinels]):
                conn = sentinels.get(ready, ready)
                if conn not in pool:
                    continue
                try:
                    row = conn.recv() if conn.poll() else None
                except (EOFError, OSError):  # the worker is gone
                    row = None
                if row is not None:
                    i, pool[conn][1] = pool[conn][1], None
                    yield i, row
                if row is None or ready is not conn:  # EOF, or the process ended: replace it
                    lost = died(conn)
                    if lost:
                        yield lost
                    if queue:
                        start()
    finally:
        _stop(pool, retired)


def _stop(pool: dict, retired: list) -> None:
    """End every worker: EOF on its pipe and SIGTERM (it removes its temporary and exits); SIGKILL
    for one still there after 10 s."""
    procs = [*retired, *(proc for proc, _ in pool.values())]
    for conn in pool:
        conn.close()
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    deadline = time.monotonic() + 10
    for proc in procs:
        proc.join(timeout=max(0.0, deadline - time.monotonic()))
        if proc.is_alive():
            proc.kill()
            proc.join(timeout=5)
    pool.clear()


def _worker(conn, parent: int) -> None:
    """A worker process: tasks from ``conn`` until EOF, the parent's end, or SIGTERM."""
    import signal

    def terminate(signum, frame):
        signal.signal(signal.SIGTERM, signal.SIG_IGN)  # once: a second one must not cut the clean-up
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, terminate)
    try:
        _end_with_parent(parent)
        while True:
            try:
                task = conn.recv()
            except (EOFError, OSError):
                return
            path, output, made_with = task
            row = process_file(path, output, made_with=made_with)
            try:
                conn.send(row)
            except OSError:
                return
    except KeyboardInterrupt:
        return
    finally:  # nothing left to clean up: a late SIGTERM may end the process as it likes, quietly
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _end_with_parent(parent: int) -> None:
    """Have this process get SIGTERM when ``parent`` ends: the kernel's parent-death signal on
    Linux, and everywhere a daemon thread that checks the parent each second."""
    import signal
    import sys
    import threading

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
        except (OSError, AttributeError):
            pass

    def watch():
        while os.getppid() == parent:
            time.sleep(1.0)
        os.kill(os.getpid(), signal.SIGTERM)

    if os.getppid() != parent:  # it ended before we could ask
        os.kill(os.getpid(), signal.SIGTERM)
    threading.Thread(target=watch, name="curvtensor-parent-watch", daemon=True).start()


def _execute_dask(todo, files, outputs, made_with, scheduler):
    from distributed import Client, as_completed

    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    futures = {}
    try:
        futures = {
            client.submit(process_file, str(files[i]), str(outputs[i]), made_with=made_with, pure=False): i
            for i in todo
        }
        for fut in as_completed(list(futures)):
            i = futures[fut]
            yield i, _result_or_failure(fut, files[i], outputs[i], made_with)
    finally:
        pending = [f for f in futures if not f.done()]
        if pending:
            client.cancel(pending)
        if own:
            client.close()


def _result_or_failure(fut, path, output, made_with) -> dict:
    try:
        return fut.result()
    except Exception as exc:  # the worker itself died (killed, out of memory, ...)
        return {"file": str(path), "output": str(output), "status": "failed", **_describe(made_with),
                "error": printable(f"worker failed: {type(exc).__name__}: {exc}", limit=_ERROR_LIMIT)}


class _Progress:
    """A rich progress bar on stderr, or nothing."""

    def __init__(self, total: int, done: int, enabled: bool):
        self.enabled, self.total, self.done = enabled, total, done
        self.failed = 0

    def __enter__(self):
        if self.enabled:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(
                TextColumn("[bold]curvature"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                TextColumn("{task.fields[status]}"), console=Console(stderr=True),
            )
            self.bar.__enter__()
            self.task = self.bar.add_task("batch", total=self.total, completed=self.done, status="")
        return self

    def advance(self, row: dict) -> None:
        self.failed += row.get("status") == "failed"
        if self.enabled:
            from rich.markup import escape

            name = escape(printable(Path(row["file"]).name, limit=80))
            status = name + (f"  [red]{self.failed} failed" if self.failed else "")
            self.bar.update(self.task, advance=1, status=status)

    def __exit__(self, *exc):
        if self.enabled:
            self.bar.__exit__(*exc)
        return False
