"""Speed and memory of `curvtensor.curvature` (method "taubin"), measured side by side.

    .venv/bin/python benchmarks/speed.py [--vertices 1000000] [--sizes 250000,...,4000000]
                                         [--point 16000000] [--repeats 7] [--no-cli]

Prints, all measured in this one process after a warm-up:

* the ratio of ``ct.curvature`` (validation, topology check, normals, k, d: all of it; the
  tensor is computed from k1, k2, d1, d2 on first access of ``Curvature.tensor``, timed apart)
  to numpy's gather-and-cross of every face
  (``np.cross(V[F[:,1]] - V[F[:,0]], V[F[:,2]] - V[F[:,0]])``) on a 1M-vertex torus — the
  cheapest thing that touches every face once; the target is at most 1.0. Measured with every
  numba thread and with one, interleaved with the baseline;
* where the time goes: validation, the topology check (which builds the vertex-to-corner
  index), the gathered pass (normals, k, d) and the rest of the call; then the first access of
  ``Curvature.tensor`` (not part of the call);
* the time from 250k to 4M vertices, the fitted exponent (1 = linear; target <= 1.05), the
  ratio to the baseline at each size, and one larger point (16M by default);
* the peak extra memory per vertex during the call, outputs included (tracemalloc sees numpy's
  allocations; target <= 200 bytes);
* the cold-start time of the command line on a small mesh, with and without numba's cache.

The machine is noisy: each figure is the median of interleaved repetitions.
"""

from __future__ import annotations

import argparse
import gc
import os
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numba
import numpy as np
from _common import timed, torus_mesh

import curvtensor as ct
from curvtensor.estimators import taubin
from curvtensor.mesh import topology
from curvtensor.mesh.polygons import as_polygons, as_vertices


def baseline(V, F):
    return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])


def with_threads(n: int, fn, *args) -> float:
    """Seconds of one call of ``fn(*args)`` with ``n`` numba threads."""
    previous = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        return timed(fn, *args)
    finally:
        numba.set_num_threads(previous)


def ratio_to_baseline(V, F, repeats: int) -> dict:
    """Medians over interleaved rounds: times (s) and per-round ratios to the baseline, with
    every thread and with one."""
    threads = numba.get_num_threads()
    ct.curvature(V, F)
    baseline(V, F)
    base, ours, one = [], [], []
    for _ in range(repeats):
        base.append(timed(baseline, V, F))
        ours.append(with_threads(threads, ct.curvature, V, F))
        one.append(with_threads(1, ct.curvature, V, F))
        gc.collect()
    base, ours, one = map(np.array, (base, ours, one))
    return {
        "threads": threads,
        "base": float(np.median(base)),
        "ours": float(np.median(ours)),
        "one": float(np.median(one)),
        "ratio": float(np.median(ours / base)),
        "ratio_one": float(np.median(one / base)),
    }


def validated(V, F):
    Vv = as_vertices(V)
    return Vv, as_polygons(F, len(Vv))


def stages(V, F, repeats: int) -> dict:
    """Median seconds of the stages of ``ct.curvature`` on a triangle mesh, run one after the
    other as the call runs them, and of the whole call."""
    out: dict[str, list] = {}

    def clock(name, fn, *args):
        start = time.perf_counter()
        value = fn(*args)
        out.setdefault(name, []).append(time.perf_counter() - start)
        return value

    for _ in range(repeats):
        Vv, P = clock("validation", validated, V, F)
        _, corners = clock("topology check + corner index", topology.check_indexed, Vv, P, len(Vv))
        clock("gathered pass (normals, k, d)", taubin.estimate_indexed, Vv, P, corners)
        del corners
        clock("whole call", ct.curvature, V, F)
        gc.collect()
    times = {name: float(np.median(t)) for name, t in out.items()}
    times["rest (reasons, defects, result)"] = times["whole call"] - sum(
        t for name, t in times.items() if name != "whole call"
    )
    return times


def tensor_access(V, F, repeats: int) -> tuple[float, float]:
    """Median seconds of the first access of ``Curvature.tensor`` (equations (3)-(4) of ``k1, k2,
    d1, d2``, computed then), and its median ratio to the baseline, interleaved."""
    t, r = [], []
    for _ in range(repeats):
        c = ct.curvature(V, F)
        b = timed(baseline, V, F)
        start = time.perf_counter()
        _ = c.tensor
        t.append(time.perf_counter() - start)
        r.append(t[-1] / b)
        del c
        gc.collect()
    return float(np.median(t)), float(np.median(r))


def scaling(sizes, repeats: int):
    """Per size: vertices, median time (s), median ratio to the baseline; rounds interleave the
    sizes so that load changes hit every size alike. Returns the rows and the log-log slope."""
    meshes = [torus_mesh(n) for n in sizes]
    for V, F in meshes:
        ct.curvature(V, F)
    ours: list[list] = [[] for _ in meshes]
    ratios: list[list] = [[] for _ in meshes]
    for _ in range(repeats):
        for j, (V, F) in enumerate(meshes):
            b = timed(baseline, V, F)
            t = timed(ct.curvature, V, F)
            ours[j].append(t)
            ratios[j].append(t / b)
            gc.collect()
    rows = [(len(V), float(np.median(t)), float(np.median(r))) for (V, _), t, r in zip(meshes, ours, ratios)]
    x, y = np.log([r[0] for r in rows]), np.log([r[1] for r in rows])
    return rows, float(np.polyfit(x, y, 1)[0])


def one_point(n: int, repeats: int):
    V, F = torus_mesh(n)
    ct.curvature(V, F)
    t, r = [], []
    for _ in range(repeats):
        b = timed(baseline, V, F)
        gc.collect()
        t.append(timed(ct.curvature, V, F))
        gc.collect()
        r.append(t[-1] / b)
    return len(V), float(np.median(t)), float(np.median(r))


def peak_memory_per_vertex(V, F) -> float:
    ct.curvature(V, F)
    gc.collect()
    tracemalloc.start()
    tracemalloc.reset_peak()
    before = tracemalloc.get_traced_memory()[0]
    result = ct.curvature(V, F)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    del result
    return (peak - before) / len(V)


def cli_cold_start(repeats: int = 3) -> tuple[float, float]:
    from curvtensor.io.files import save
    from curvtensor import surfaces

    with tempfile.TemporaryDirectory() as tmp:
        s = surfaces.icosphere(3)
        mesh = save(Path(tmp) / "small.ply", s.vertices, s.faces)
        command = [sys.executable, "-m", "curvtensor", "compute", str(mesh), "-o", str(Path(tmp) / "out.npz"), "-q"]

        def run(env):
            start = time.perf_counter()
            subprocess.run(command, check=True, env=env)
            return time.perf_counter() - start

        cached = dict(os.environ)
        run(cached)  # make sure numba's cache is filled
        warm = float(np.median([run(cached) for _ in range(repeats)]))
        cold = []
        for _ in range(repeats):
            with tempfile.TemporaryDirectory() as empty:
                cold.append(run({**os.environ, "NUMBA_CACHE_DIR": empty}))
        return warm, float(np.median(cold))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--vertices", type=int, default=1_000_000)
    p.add_argument("--sizes", default="250000,500000,1000000,2000000,4000000", help="comma-separated vertex counts")
    p.add_argument("--point", type=int, default=16_000_000, help="one larger size (0: none)")
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--no-cli", action="store_true", help="skip the command line's cold start")
    args = p.parse_args(argv)

    V, F = torus_mesh(args.vertices)
    print(f"torus: {len(V)} vertices, {len(F)} faces; {numba.get_num_threads()} numba threads, {os.cpu_count()} cores")
    r = ratio_to_baseline(V, F, args.repeats)
    print(
        f"ct.curvature {r['ours'] * 1e3:.1f} ms ({r['threads']} threads), {r['one'] * 1e3:.1f} ms (1 thread);"
        f" numpy gather+cross {r['base'] * 1e3:.1f} ms"
    )
    print(f"ratio {r['ratio']:.2f} with {r['threads']} threads (target <= 1.0), {r['ratio_one']:.2f} with 1")

    print("where the time goes (median ms, stages run one after the other):")
    for name, t in stages(V, F, args.repeats).items():
        print(f"  {name:<40} {t * 1e3:8.1f}")
    t, ratio = tensor_access(V, F, args.repeats)
    print(f"first access of Curvature.tensor (not in the call): {t * 1e3:.1f} ms, {ratio:.2f} of the baseline, 72 bytes/vertex")

    sizes = [int(s) for s in args.sizes.split(",") if s]
    rows, exponent = scaling(sizes, max(3, args.repeats // 2))
    for n, t, ratio in rows:
        print(f"  {n:>9} vertices  {t * 1e3:9.2f} ms  {t / n * 1e9:6.1f} ns/vertex  ratio {ratio:.2f}")
    print(f"scaling exponent {rows[0][0]}-{rows[-1][0]} vertices (log-log fit, 1 = linear): {exponent:.3f} (target <= 1.05)")
    if args.point:
        n, t, ratio = one_point(args.point, 3)
        print(f"  {n:>9} vertices  {t * 1e3:9.2f} ms  {t / n * 1e9:6.1f} ns/vertex  ratio {ratio:.2f}")

    print(f"peak extra memory: {peak_memory_per_vertex(V, F):.0f} bytes/vertex, outputs included (target <= 200)")
    if not args.no_cli:
        warm, cold = cli_cold_start()
        print(f"CLI cold start on a 642-vertex mesh: {warm:.2f} s with numba's cache, {cold:.2f} s without")
    return 0


if __name__ == "__main__":
    sys.exit(main())
