"""The computation of ``curvtensor compare``: every method on every case, scored.

`run` estimates with each of `OURS` and each installed peer on each mesh of
`curvtensor.studies.compare.cases.meshes` and scores them (`score`); the recommendation is
computed from the scores (`curvtensor.studies.compare.recommend.recommend`). The measures are
described in `curvtensor.studies.compare`.
"""

from __future__ import annotations

import platform
import time
import warnings

import numpy as np

from ...mesh.measure import mean_edge_length
from .. import json_float as _f
from . import cases
from .cases import OURS, SMOOTH_ITERATIONS
from .recommend import recommend

__all__ = ["estimate_ours", "score", "t1_proxy", "run_t1", "run"]


def estimate_ours(key: str, V, F, normals: str | None = None) -> dict:
    """Our method `OURS` ``[key]`` on (n, 3) vertices ``V`` and faces ``F``, with its own vertex
    normals or the ``normals`` weighting given; warnings silenced. Returns the fields `score`
    reads: ``tensor`` (n, 3, 3) or None, ``k1``, ``k2`` (n,), ``d1``, ``d2`` (n, 3)."""
    from ... import estimators as api

    method, options, default = OURS[key]
    options = {name: value(V, F) if callable(value) else value for name, value in options.items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = api.curvature(V, F, method=method, normals=normals or default, **options)
    return {"tensor": c.tensor, "k1": c.k1, "k2": c.k2, "d1": c.d1, "d2": c.d2}


def score(surface, est: dict, inner: np.ndarray) -> dict:
    """The errors of one estimate ``est`` (the dict of `estimate_ours` or
    `curvtensor.studies.peers.estimate`) against the exact ``surface`` over the vertices where
    ``inner`` (n,) bool is True: ``principal``, ``k1``, ``k2``, ``H``, ``K``, ``valid`` and, for
    an estimate with a tensor, ``eps_mean``, ``eps_max``, ``dir_deg`` (see the package
    docstring). JSON-ready: undefined values are None."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # means of empty slices are None
        return _score_quiet(surface, est, inner)


def _score_quiet(surface, est: dict, inner: np.ndarray) -> dict:
    from ..accuracy import curvature_errors, direction_error, tensor_error

    k1, k2 = surface.k1[inner], surface.k2[inner]
    e1, e2 = est["k1"][inner], est["k2"][inner]
    kmax = np.maximum(np.abs(k1), np.abs(k2))
    with np.errstate(invalid="ignore", divide="ignore"):
        principal = (np.abs(e1 - k1) + np.abs(e2 - k2)) / (2 * kmax)
    principal[~(kmax > 0)] = np.nan

    class _View:
        pass

    truth, guess = _View(), _View()
    for name in ("k1", "k2", "d1", "d2"):
        setattr(truth, name, getattr(surface, name)[inner])
        setattr(guess, name, est[name][inner])
    truth.tensor = surface.tensor[inner]
    guess.tensor = est["tensor"][inner] if est["tensor"] is not None else np.full_like(truth.tensor, np.nan)
    errs = curvature_errors(truth, guess)
    # relative errors of k1, k2 where the exact value is zero up to round-off (the torus's
    # k2 = cos(u) / (R + r cos(u)) at u = pi/2 is 1e-17, not 0) are left out, not 1e14
    for name, k in (("k1", k1), ("k2", k2)):
        errs[name][np.abs(k) <= 1e-8 * kmax] = np.nan
    out = {
        "principal": _f(np.nanmean(principal)),
        "k1": _f(np.nanmean(errs["k1"])),
        "k2": _f(np.nanmean(errs["k2"])),
        "H": _f(np.nanmean(errs["mean"])),
        "K": _f(np.nanmean(errs["gaussian"])),
        "valid": _f(np.isfinite(e1).mean()),
    }
    if est["tensor"] is not None:
        eps = tensor_error(truth.tensor, guess.tensor)
        out["eps_mean"] = _f(np.nanmean(eps))
        out["eps_max"] = _f(np.nanmax(eps)) if np.isfinite(eps).any() else None
        out["dir_deg"] = _f(np.nanmean(direction_error(truth.d1, guess.d1)))
    return out


def t1_proxy(k1, k2, *, above: float = cases.T1_ABOVE) -> dict:
    """The T1 case's proxies for an estimate without an exact curvature to compare with.

    Parameters
    ----------
    k1, k2 : (n,) float
        The estimated principal curvatures (1/mm); NaN where the method gives no estimate.
    above : float
        The threshold (1/mm) of ``above``.

    Returns
    -------
    dict
        ``above``: the share (0-1) of the vertices with an estimate whose max(|k1|, |k2|) exceeds
        ``above``; ``p99``: the 99th percentile of max(|k1|, |k2|) over them (1/mm); ``valid``:
        the share of the vertices with an estimate. JSON-ready (None when no vertex has one).
    """
    m = np.maximum(np.abs(np.asarray(k1, dtype=np.float64)), np.abs(np.asarray(k2, dtype=np.float64)))
    ok = np.isfinite(m)
    if not ok.any():
        return {"above": None, "p99": None, "valid": 0.0}
    return {"above": _f(np.mean(m[ok] > above)), "p99": _f(np.percentile(m[ok], 99)), "valid": _f(ok.mean())}


def run_t1(meshes, peer_names=(), progress=None) -> list:
    """Every method of `OURS` and every peer of ``peer_names`` on the T1 ``meshes`` (the list of
    `curvtensor.studies.compare.cases.t1_meshes`), scored by `t1_proxy`; ``progress`` as for `run`.
    Returns one dict per mesh: its entry, ``n_vertices`` and ``results`` (method -> proxies and
    ``time_s``, ``peer`` for peers, or ``error``)."""
    from .. import peers

    out = []
    for entry, V, F in meshes:
        results = {}
        for key in OURS:
            est, dt = _timed(estimate_ours, key, V, F)
            results[key] = {**t1_proxy(est["k1"], est["k2"]), "time_s": dt}
        for name in peer_names:
            try:
                est, dt = _timed(peers.estimate, name, V, F)
            except Exception as exc:  # noqa: BLE001 - record, do not fake
                results[name] = {"error": f"{type(exc).__name__}: {exc}", "peer": True}
                continue
            results[name] = {**t1_proxy(est["k1"], est["k2"]), "time_s": dt, "peer": True}
        out.append({**entry, "n_vertices": int(len(V)), "results": results})
        if progress:
            progress(f"{entry['name']:40s} {len(V):6d} vertices")
    return out


def _timed(function, *args):
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = function(*args)
    return out, time.perf_counter() - t


def _warm_up(peer_names):
    """Compile (or load) every numba kernel and start the peers' libraries once, so that the
    timings measure the estimators, not the first call."""
    from ... import surfaces
    from .. import peers

    s = surfaces.icosphere(1)
    for key in OURS:
        for weighting in ("area", "angle", "max"):
            estimate_ours(key, s.vertices, s.faces, weighting)
    for name in peer_names:
        try:
            peers.estimate(name, s.vertices, s.faces)
        except Exception:  # noqa: BLE001 - a failing peer is recorded per mesh later
            pass


def run(*, quick: bool = False, with_peers: bool = True, t1: bool | None = None, progress=None) -> dict:
    """Run the comparison; returns the JSON-ready result (see the module docstring).

    Parameters
    ----------
    quick : bool
        A handful of small meshes and one noise level (seconds; for tests).
    with_peers : bool
        Include the installed peers (`curvtensor.studies.peers.available`).
    t1 : bool or None
        Run the T1 case (`curvtensor.studies.compare.cases.t1_meshes`: nilearn's MNI152
        template, when installed with its data). None (default): in the full run, not in the
        quick one.
    progress : callable(str) or None
        Called with a line per mesh.
    """
    from ...mesh.adjacency import boundary_vertices
    from .. import peers

    peer_names = peers.available() if with_peers else []
    _warm_up(peer_names)
    t0 = time.perf_counter()
    meshes = []
    for entry, surface, V in cases.meshes(quick):
        F = surface.faces
        inner = ~boundary_vertices(V, F)
        entry = {**entry, "n_vertices": int(len(V)), "edge": mean_edge_length(surface.vertices, F), "results": {}, "normals": {}}
        entry.setdefault("noise", 0.0)
        entry.setdefault("smoothed", False)
        for key in OURS:
            est, dt = _timed(estimate_ours, key, V, F)
            entry["results"][key] = {**score(surface, est, inner), "time_s": dt}
            if OURS[key][1] or OURS[key][2] != "area":
                continue
            for weighting in ("angle", "max"):
                est = estimate_ours(key, V, F, weighting)
                entry["normals"].setdefault(key, {})[weighting] = score(surface, est, inner)["principal"]
            entry["normals"][key]["area"] = entry["results"][key]["principal"]
        for name in peer_names:
            try:
                est, dt = _timed(peers.estimate, name, V, F)
            except Exception as exc:  # noqa: BLE001 - record, do not fake
                entry["results"][name] = {"error": f"{type(exc).__name__}: {exc}"}
                continue
            entry["results"][name] = {**score(surface, est, inner), "time_s": dt, "peer": True}
        meshes.append(entry)
        if progress:
            best = min((r["principal"], k) for k, r in entry["results"].items() if r.get("principal") is not None)
            progress(f"{entry['name']:40s} {entry['n_vertices']:6d} vertices  best {best[1]} ({best[0]:.2e})")
    result = {
        "study": "compare",
        "quick": quick,
        "python": platform.python_version(),
        "ours": list(OURS),
        "peers": peer_names,
        "peers_missing": [p for p in peers.PEERS if p not in peer_names],
        "smoothing_iterations": SMOOTH_ITERATIONS,
        "meshes": meshes,
    }
    if (not quick) if t1 is None else t1:
        t1_list, result["t1_missing"] = cases.t1_meshes()
    else:
        t1_list, result["t1_missing"] = [], "not in the quick run" if t1 is None else "not asked for"
    result["t1"] = run_t1(t1_list, peer_names, progress)
    result["seconds"] = time.perf_counter() - t0
    result["recommendation"] = recommend(result)
    return result
