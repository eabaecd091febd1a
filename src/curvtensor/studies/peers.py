"""Other libraries' curvature estimators behind one interface, in this library's conventions.

Each peer is imported lazily and only listed by `available` when its package is installed (the
``compare`` extra); nothing here is needed by the core. Every adapter takes a triangle mesh
``(vertices (n, 3) float64, faces (m, 3) int)`` and returns the estimators' dict: ``k1 >= k2``
(n,) in 1/length with this library's sign (positive where the surface bends away from the normal;
a sphere with counter-clockwise-from-outside faces has ``k1 = k2 = +1/r``), unit ``d1, d2``
(n, 3) or NaN when the peer gives no directions, and ``tensor`` = ``M`` of Taubin's equations
(3)-(4) from them (None without directions). The signs and orders were checked on spheres of
both orientations and on a cylinder (``tests/test_peers.py``); the adapters fix them as follows.

===================  ============================================================  ==============
name                 what runs                                                     conventions
===================  ============================================================  ==============
libigl               ``igl.principal_curvature(V, F)`` (quadric fit, 5-ring)        sign as ours
pymeshlab-taubin     ``compute_curvature_principal_directions_per_vertex``,         values sorted
                     ``method="Taubin approximation"`` (VCG's Taubin 1995)          by value, no
pymeshlab-quadric    same, ``"Quadric Fitting"``                                    directions
pymeshlab-sdquadric  same, ``"Scale Dependent Quadric Fitting"``                    (see below)
pymeshlab-discrete   ``compute_scalar_by_discrete_curvature_per_vertex`` (Meyer     H, K only
                     et al. 2003: mean and Gaussian)
vtk                  PyVista ``PolyData.curvature`` (``vtkCurvatures``): mean,      H, K only
                     Gaussian
trimesh              ``trimesh.curvature.discrete_{mean,gaussian}_curvature_        H, K only
                     measure`` over a ball of radius 2 mean edge lengths, divided
                     by the ball's area ``pi r^2``
===================  ============================================================  ==============

PyMeshLab's principal directions are not used: on a cylinder, "Quadric Fitting" returned
vectors not tangent to the surface, "Scale Dependent Quadric Fitting" vectors scaled by the
curvature (zero where it vanishes), and "Taubin approximation" directions paired with the other
value at most vertices; its values are sorted so that ``k1 >= k2`` (their labels do not follow the
value order in our sign). PyMeshLab runs in a worker process (`_isolated`): its Taubin filter
intermittently aborts the process ("double free or corruption"), and on runs that survive it
has returned 0 at a few vertices of a closed sphere: treat ``pymeshlab-taubin`` numbers as
indicative.

For the "H, K only" peers ``k1, k2 = H +- sqrt(max(H^2 - K, 0))``. PyMeshLab's "Normal Cycles" and
"Principal Component Analysis" options return values that are not pointwise curvatures (they
scale with the neighbourhood's area), so they are not adapted. PyMeshLab gets vertex normals
computed before its filters (its Taubin filter aborts more often without), and no ``autoclean``
(which would renumber vertices).
"""

from __future__ import annotations

import atexit
import importlib.util

import numpy as np

from ..result import tensor_from_principal

__all__ = ["PEERS", "available", "estimate", "PACKAGES"]

#: The package (import name) each peer needs.
PACKAGES = {
    "libigl": "igl",
    "pymeshlab-taubin": "pymeshlab",
    "pymeshlab-quadric": "pymeshlab",
    "pymeshlab-sdquadric": "pymeshlab",
    "pymeshlab-discrete": "pymeshlab",
    "vtk": "pyvista",
    "trimesh": "trimesh",
}


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def available() -> list[str]:
    """The peers whose package is installed (trimesh also needs ``rtree``), in `PACKAGES` order."""
    out = []
    for name, module in PACKAGES.items():
        if not _installed(module):
            continue
        if name == "trimesh" and not _installed("rtree"):
            continue
        out.append(name)
    return out


def _from_h_k(H: np.ndarray, K: np.ndarray) -> dict:
    root = np.sqrt(np.maximum(H * H - K, 0.0))
    nan3 = np.full((len(H), 3), np.nan)
    return {"tensor": None, "k1": H + root, "k2": H - root, "d1": nan3, "d2": nan3.copy()}


def _from_principal(a: np.ndarray, b: np.ndarray, da: np.ndarray, db: np.ndarray) -> dict:
    """Sort two principal values (and their directions) so that ``k1 >= k2``; unit directions."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    swap = b > a
    k1, k2 = np.where(swap, b, a), np.where(swap, a, b)
    d1 = np.where(swap[:, None], db, da).astype(np.float64)
    d2 = np.where(swap[:, None], da, db).astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        d1 /= np.linalg.norm(d1, axis=1)[:, None]
        d2 /= np.linalg.norm(d2, axis=1)[:, None]
    return {"tensor": tensor_from_principal(k1, k2, d1, d2), "k1": k1, "k2": k2, "d1": d1, "d2": d2}


def _libigl(V, F):
    import igl

    got = igl.principal_curvature(V, F.astype(np.int64))
    pd1, pd2, pv1, pv2 = got[:4]  # libigl >= 2.6 also returns the list of bad vertices
    bad = got[4] if len(got) > 4 else []
    out = _from_principal(pv1, pv2, pd1, pd2)
    if len(bad):  # libigl's list of vertices it could not fit: nothing there is an estimate
        for value in out.values():
            if isinstance(value, np.ndarray):
                value[np.asarray(bad, dtype=np.int64)] = np.nan
    return out


def _meshset(V, F):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=V, face_matrix=F.astype(np.int32)))
    ms.compute_normal_per_vertex()
    return ms


def _silence_stdout():
    """In the worker process only: VCG prints fit statistics to the C-level stdout."""
    import os

    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)


def _pymeshlab_values(method, V, F):
    """(2, n): PyMeshLab's two principal values (run in the worker process)."""
    _silence_stdout()
    values = []
    for colour in ("Max Curvature", "Min Curvature"):
        ms = _meshset(V, F)
        ms.compute_curvature_principal_directions_per_vertex(method=method, curvcolormethod=colour, autoclean=False)
        m = ms.current_mesh()
        if m.vertex_number() != len(V):
            raise RuntimeError("PyMeshLab changed the number of vertices")
        values.append(np.array(m.vertex_scalar_array(), dtype=np.float64))
    return np.stack(values)


def _pymeshlab_h_k(V, F):
    """(2, n): PyMeshLab's discrete mean and Gaussian curvature (run in the worker process)."""
    _silence_stdout()
    out = []
    for kind in ("Mean Curvature", "Gaussian Curvature"):
        ms = _meshset(V, F)
        ms.compute_scalar_by_discrete_curvature_per_vertex(curvaturetype=kind)
        out.append(np.array(ms.current_mesh().vertex_scalar_array(), dtype=np.float64))
    return np.stack(out)


_WORKER = None
_ATEXIT = False


def _shutdown() -> None:
    """Stop the worker before the interpreter tears its modules down."""
    global _WORKER
    if _WORKER is not None:
        _WORKER.shutdown(wait=True, cancel_futures=True)
        _WORKER = None


def _isolated(function, *args):
    """Run ``function(*args)`` in a persistent worker process: PyMeshLab's Taubin filter
    intermittently aborts its process ("double free or corruption"), which must not take the
    caller down. Up to two retries in a fresh worker, then `RuntimeError`."""
    global _WORKER, _ATEXIT
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    for attempt in range(3):
        if _WORKER is None:
            # fork where there is one: no re-import of the caller's __main__, no start-up cost
            methods = multiprocessing.get_all_start_methods()
            context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
            _WORKER = ProcessPoolExecutor(max_workers=1, mp_context=context)
            if not _ATEXIT:
                atexit.register(_shutdown)
                _ATEXIT = True
        try:
            return _WORKER.submit(function, *args).result()
        except BrokenProcessPool:
            broken, _WORKER = _WORKER, None
            broken.shutdown(wait=False, cancel_futures=True)  # release its queues and threads
    raise RuntimeError(f"{function.__name__} crashed its process three times")


def _pymeshlab(method):
    def run(V, F):
        # Values only: in our checks on a cylinder PyMeshLab's directions were not usable as
        # principal directions ("Quadric Fitting": not tangent to the surface; "Scale Dependent
        # Quadric Fitting": scaled by the curvature, zero where it vanishes; "Taubin
        # approximation": paired with the other value at most vertices).
        a, b = _isolated(_pymeshlab_values, method, V, F)
        k1, k2 = np.maximum(a, b), np.minimum(a, b)
        nan3 = np.full((len(V), 3), np.nan)
        return {"tensor": None, "k1": k1, "k2": k2, "d1": nan3, "d2": nan3.copy()}

    return run


def _pymeshlab_discrete(V, F):
    return _from_h_k(*_isolated(_pymeshlab_h_k, V, F))


def _vtk(V, F):
    import pyvista as pv

    mesh = pv.PolyData(V, np.hstack([np.full((len(F), 1), 3), F]).ravel().astype(np.int64))
    H = np.array(mesh.curvature(curv_type="mean"), dtype=np.float64)
    K = np.array(mesh.curvature(curv_type="gaussian"), dtype=np.float64)
    return _from_h_k(H, K)


def _trimesh(V, F):
    import trimesh

    tm = trimesh.Trimesh(V, F, process=False)
    r = 2.0 * float(tm.edges_unique_length.mean())
    area = np.pi * r * r
    H = trimesh.curvature.discrete_mean_curvature_measure(tm, V, r) / area
    K = trimesh.curvature.discrete_gaussian_curvature_measure(tm, V, r) / area
    return _from_h_k(np.asarray(H, dtype=np.float64), np.asarray(K, dtype=np.float64))


#: Adapters by name: ``callable(vertices, faces) -> dict``.
PEERS = {
    "libigl": _libigl,
    "pymeshlab-taubin": _pymeshlab("Taubin approximation"),
    "pymeshlab-quadric": _pymeshlab("Quadric Fitting"),
    "pymeshlab-sdquadric": _pymeshlab("Scale Dependent Quadric Fitting"),
    "pymeshlab-discrete": _pymeshlab_discrete,
    "vtk": _vtk,
    "trimesh": _trimesh,
}


def estimate(name: str, vertices, faces) -> dict:
    """Run peer ``name`` on a triangle mesh, in this library's conventions.

    Parameters
    ----------
    name : str
        One of `PEERS` (see `available` for the installed ones).
    vertices : (n, 3) array-like of float
    faces : (m, 3) array-like of int
        Triangles, counter-clockwise seen from the normal side.

    Returns
    -------
    dict
        ``k1 >= k2`` (n,), ``d1, d2`` (n, 3) (NaN when the peer has no directions), ``tensor``
        (n, 3, 3) or None.

    Raises
    ------
    ValueError
        For an unknown name, or faces that are not triangles.
    ImportError
        When the peer's package is not installed.
    """
    if name not in PEERS:
        raise ValueError(f"peer must be one of {sorted(PEERS)}, got {name!r}")
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    F = np.ascontiguousarray(faces)
    if F.ndim != 2 or F.shape[1] != 3:
        raise ValueError(f"peers need triangles: faces must be (m, 3), got shape {F.shape}")
    if name not in available():
        raise ImportError(f"peer {name!r} needs the package {PACKAGES[name]!r} (pip install 'curvtensor[compare]')")
    return PEERS[name](V, F.astype(np.int64))
