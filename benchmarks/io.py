"""Mesh files, side by side in one process, on a torus of about a million vertices.

Prints, each as the fastest of a few interleaved runs (the machine may be shared):

* ``ct.load`` of a binary PLY and of an OBJ written by trimesh, against
  ``trimesh.load(path, process=False)`` on the same file (target: ratio <= 1), and of the
  same torus with a third of it in quads (faces of mixed sizes: `curvtensor.Polygons`);
* ``ct.save`` of a PLY, as a new file, against ``ct.load`` of that file (target <= 1.5), and of
  an NPZ against the PLY (target <= 1), for the mesh alone and with a curvature result; and the
  PLY's save onto an existing file of the same size (the file system frees the old one's blocks);
* ``curvtensor compute big.ply -o out.ply`` end to end (a fresh process, as a user runs it)
  against ``ct.curvature`` in process (target <= 4), and the command's peak resident memory
  from ``/usr/bin/time -v`` against 150 MB + 400 bytes per vertex; beside it, the time of a
  process that does nothing but import numba and call one cached kernel (numba's fixed start).

Run: ``python benchmarks/io.py [n_vertices]`` (default 1,000,000).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import torus_grid

import curvtensor as ct


def fastest(fns: dict, repeat: int, setup: dict | None = None) -> dict:
    """The fastest of ``repeat`` rounds of each function, the functions interleaved in each round
    (``setup[name]``, when given, runs untimed before each call of ``fns[name]``)."""
    out = {name: np.inf for name in fns}
    for _ in range(repeat):
        for name, fn in fns.items():
            if setup and name in setup:
                setup[name]()
            start = time.perf_counter()
            fn()
            out[name] = min(out[name], time.perf_counter() - start)
    return out


def compute_end_to_end(src: Path, out: Path, pycache: Path) -> tuple[float, float | None]:
    """Seconds and peak RSS (MB, None without GNU time) of ``curvtensor compute src -o out``.

    Python's bytecode is cached under ``pycache`` (``PYTHONPYCACHEPREFIX``) even where the
    environment forbids writing it beside the sources (``PYTHONDONTWRITEBYTECODE``): an installed
    package has its ``.pyc`` files, and compiling every imported module anew would be measured
    otherwise."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(pycache)
    cmd = [sys.executable, "-m", "curvtensor", "compute", str(src), "-o", str(out), "-q"]
    timer = Path("/usr/bin/time")
    if timer.exists():
        cmd = [str(timer), "-v", *cmd]
    out.unlink(missing_ok=True)  # a new output, as in the save timings (untimed)
    start = time.perf_counter()
    run = subprocess.run(cmd, capture_output=True, text=True, env=env)
    seconds = time.perf_counter() - start
    if run.returncode:
        raise SystemExit(f"curvtensor compute failed: {run.stderr.strip()}")
    peak = re.search(r"Maximum resident set size \(kbytes\): (\d+)", run.stderr)
    return seconds, int(peak.group(1)) / 1024 if peak else None


_FLOOR = """import os
import numba
import numpy as np


@numba.njit(cache=True)
def total(a):
    s = 0.0
    for x in a:
        s += x
    return s


total(np.ones(3))
os._exit(0)
"""


def numba_floor(folder: Path, pycache: Path) -> float:
    """Seconds of a fresh process that imports numpy and numba and calls one cached kernel (the
    fixed start of any program whose compiled code is numba's: importing it, and its first use,
    which registers its typing and imports ``scipy.linalg``), fastest of 5 after a first run."""
    script = folder / "floor.py"
    script.write_text(_FLOOR)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(pycache)
    times = []
    for _ in range(6):
        start = time.perf_counter()
        subprocess.run([sys.executable, str(script)], check=True, env=env, cwd=folder)
        times.append(time.perf_counter() - start)
    return min(times[1:])


def mixed_load(tmp: Path, V: np.ndarray, F: np.ndarray, trimesh) -> None:
    """``ct.load`` of a mesh of mixed quads and triangles (each pair of triangles of the first
    third of the torus merged into a quad), as an OBJ and a binary PLY, against trimesh (which
    triangulates; its binary PLY reader refuses lists of varying length)."""
    third = len(F) // 3 // 2 * 2
    quads = np.column_stack([F[0:third:2], F[1:third:2, 2]])
    sizes = np.r_[np.full(len(quads), 4), np.full(len(F) - third, 3)]
    P = ct.Polygons(np.r_[0, np.cumsum(sizes)], np.concatenate([quads.ravel(), F[third:].ravel()]))
    print(f"\nload, mixed faces ({len(quads)} quads, {len(F) - third} triangles)  curvtensor   trimesh   ratio")
    for ext, repeat in ((".ply", 5), (".obj", 3)):
        path = ct.save(tmp / f"mixed{ext}", V, P)
        ct.load(path)

        def tm():
            try:
                trimesh.load(path, process=False)
            except ValueError:  # "PLY is unexpected length!"
                tm.failed = True

        tm.failed = False
        t = fastest({"ct": lambda: ct.load(path), "trimesh": tm}, repeat)
        other = "  fails" if tm.failed else f"{t['trimesh']:8.3f} s {t['ct'] / t['trimesh']:7.2f}"
        print(f"  {ext:<49}{t['ct']:8.3f} s {other}  (ours: Polygons of {P.n_faces} faces)")


def main(n_vertices: int = 1_000_000) -> None:
    import trimesh

    side = int(round(np.sqrt(n_vertices)))
    V, F = torus_grid(side, side)
    n = len(V)
    print(f"torus of {n} vertices, {len(F)} triangles")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        mesh = trimesh.Trimesh(V, F, process=False)
        ply, obj = tmp / "big.ply", tmp / "big.obj"
        ply.write_bytes(trimesh.exchange.ply.export_ply(mesh, encoding="binary"))
        obj.write_text(trimesh.exchange.obj.export_obj(mesh, include_normals=False, include_texture=False))
        ct.load(ply), ct.load(obj)  # the compiled scans loaded once (numba's cache)

        print("\nload, the user's file (written by trimesh)         curvtensor   trimesh   ratio (target <= 1)")
        for path, repeat in ((ply, 7), (obj, 3)):
            t = fastest({"ct": lambda: ct.load(path), "trimesh": lambda: trimesh.load(path, process=False)}, repeat)
            print(f"  {path.suffix:<49}{t['ct']:8.3f} s {t['trimesh']:8.3f} s {t['ct'] / t['trimesh']:7.2f}")

        mixed_load(tmp, V, F, trimesh)

        c = ct.curvature(V, F)
        # A save makes a new file (the previous output removed untimed before each call, as a
        # user writing a new output); overwriting an existing file adds the file system's
        # release of the old one's blocks when the new file is renamed onto it (about 0.6 ms per
        # MB here), whichever program writes it: shown apart.
        print("\nsave (a new file)                                  save        load      ratio")
        for label, result in (("mesh alone", None), ("with the curvature", c)):
            ours, npz, kept = tmp / "ours.ply", tmp / "ours.npz", tmp / "kept.ply"
            ct.save(kept, V, F, result)

            def remove(*paths):
                return lambda: [p.unlink(missing_ok=True) for p in paths]

            t = fastest({"save_ply": lambda: ct.save(ours, V, F, result), "load_ply": lambda: ct.load(ours),
                         "save_npz": lambda: ct.save(npz, V, F, result),
                         "overwrite_ply": lambda: ct.save(kept, V, F, result)}, 5,
                        setup={"save_ply": remove(ours), "save_npz": remove(npz)})
            print(f"  .ply, {label:<43}{t['save_ply']:8.3f} s {t['load_ply']:8.3f} s "
                  f"{t['save_ply'] / t['load_ply']:7.2f}  (target <= 1.5; {ours.stat().st_size / 1e6:.0f} MB; "
                  f"overwriting {t['overwrite_ply']:.3f} s)")
            print(f"  .npz against .ply, {label:<30}{t['save_npz']:8.3f} s {t['save_ply']:8.3f} s "
                  f"{t['save_npz'] / t['save_ply']:7.2f}  (target <= 1; {npz.stat().st_size / 1e6:.0f} MB)")

        t = fastest({"curvature": lambda: ct.curvature(V, F)}, 3)["curvature"]
        compute_end_to_end(ply, tmp / "out.ply", tmp / "pycache")  # bytecode and kernels cached once
        runs = [compute_end_to_end(ply, tmp / "out.ply", tmp / "pycache") for _ in range(3)]
        seconds = min(r[0] for r in runs)
        peak = min((r[1] for r in runs if r[1] is not None), default=None)
        floor = numba_floor(tmp, tmp / "pycache")
        print(f"\ncurvtensor compute big.ply -o out.ply: {seconds:.2f} s end to end, ct.curvature in process "
              f"{t:.2f} s: ratio {seconds / t:.1f} (target <= 4)")
        print(f"  a process that only imports numba and calls one cached kernel: {floor:.2f} s = "
              f"{floor / t:.1f} x ct.curvature; the rest of the command {seconds - floor:.2f} s = {(seconds - floor) / t:.1f} x")
        if peak is not None:
            budget = 150 + 400 * n / 2**20
            print(f"  peak resident memory {peak:.0f} MB = {(peak - 150) * 2**20 / n:.0f} B/vertex above 150 MB "
                  f"(target <= {budget:.0f} MB: 150 MB + 400 B/vertex)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000)
