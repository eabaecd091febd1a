"""What ``curvtensor compare`` compares: our methods (`OURS`) and the meshes (`clean_cases`,
`noise_plan`), grouped into the kinds of mesh of the recommendation (`KINDS`).

To add one of our methods (or a variant of one), add a line to `OURS`; the peers are found by
`curvtensor.studies.peers.available`. To add a clean mesh, add a `Case` to `clean_cases` (its
``kind`` one of `KINDS`; a ``family`` shared by several cases of different resolutions becomes a
curve of the convergence figure); noisy meshes come from the noise study (`noise_plan`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ... import surfaces as S
from ...mesh.measure import mean_edge_length

__all__ = [
    "OURS", "SMOOTH_ITERATIONS", "SEED", "KINDS", "CONVERGENCE_KINDS", "Case", "clean_cases", "noise_plan", "meshes",
    "T1_RESOLUTIONS", "T1_LEVEL", "T1_ABOVE", "t1_meshes",
]  # fmt: skip

#: Our methods in the comparison: key -> (method name, options for the module's estimate, each a
#: value or a function ``(vertices, faces) -> value``, vertex normals). Every registered method
#: with the paper's area-weighted normals, plus the variants the measurements single out (ring
#: sizes; Max's normals where they matter; a larger ball for binary masks).
OURS = {
    "taubin": ("taubin", {}, "area"),
    "taubin-lsq": ("taubin-lsq", {}, "area"),
    "chen-schmitt": ("chen-schmitt", {}, "area"),
    "rusinkiewicz": ("rusinkiewicz", {}, "area"),
    "quadric": ("quadric", {}, "area"),
    "jet": ("jet", {}, "area"),
    "meyer": ("meyer", {}, "area"),
    "corrected": ("corrected", {}, "area"),
    # an option may be a function of the mesh: here the ball radius, 3 mean edge lengths
    "corrected(radius=3 edges)": ("corrected", {"radius": lambda V, F: 3.0 * mean_edge_length(V, F)}, "area"),
    # the radius `isosurface --curvature` takes for a two-valued volume (a mask): 6 voxels
    "corrected(radius=6 edges)": ("corrected", {"radius": lambda V, F: 6.0 * mean_edge_length(V, F)}, "area"),
    "quadric(rings=1)": ("quadric", {"rings": 1}, "area"),
    "quadric(rings=3)": ("quadric", {"rings": 3}, "area"),
    "quadric(rings=5)": ("quadric", {"rings": 5}, "area"),
    "jet(rings=3)": ("jet", {"rings": 3}, "area"),
    "jet(degree=3)": ("jet", {"degree": 3}, "area"),
    "taubin-lsq+max": ("taubin-lsq", {}, "max"),
    "chen-schmitt+max": ("chen-schmitt", {}, "max"),
    "rusinkiewicz+max": ("rusinkiewicz", {}, "max"),
}
SMOOTH_ITERATIONS = 10
SEED = 20260
#: The kinds of mesh the recommendation is stated for.
KINDS = {
    "regular": "clean, regular sampling (icosphere, torus and cylinder grids, regular saddle)",
    "irregular": "clean, jittered or random sampling (jittered torus, random and jittered saddles, ellipsoid)",
    "implicit": "clean, marching cubes (the paper's implicit surfaces A, B, C)",
    "mask": "binary mask, marching cubes at level 0.5 of the 0/1 volume (the paper's surface A; issue 13's ellipsoid)",
    "noisy": "noisy, not smoothed",
    "smoothed": "noisy, then λ|μ smoothed",
}
#: The kinds of mesh whose families are drawn and fitted as convergence series.
CONVERGENCE_KINDS = ("regular", "irregular", "mask")


@dataclass(frozen=True)
class Case:
    """One clean mesh of the comparison.

    Attributes
    ----------
    make : callable() -> curvtensor.surfaces.Surface
        Builds the mesh with its exact curvature (called once, when the case is run).
    family : str
        The curve it belongs to in the convergence figure (e.g. ``"torus"``).
    kind : str
        A key of `KINDS`.
    sampling : str
        ``"regular"``, ``"jittered"``, ``"random"`` or ``"marching cubes"``.
    label : str or None
        The mesh's name in the report; None uses the surface's own name.
    """

    make: Callable[[], S.Surface]
    family: str
    kind: str
    sampling: str
    label: str | None = None


def clean_cases(quick: bool) -> list[Case]:
    """The clean meshes, in the order they are run and reported; ``quick``: five small ones."""
    R, I = "regular", "irregular"
    if quick:
        return [
            Case(lambda: S.icosphere(2), "sphere", R, "regular"),
            Case(lambda: S.icosphere(3), "sphere", R, "regular"),
            Case(lambda: S.torus(9), "torus", R, "regular"),
            Case(lambda: S.torus(18), "torus", R, "regular"),
            Case(lambda: S.saddle(11, sampling="random"), "saddle random", I, "random", "saddle random n=11"),
        ]
    plan = [Case(lambda lv=lv: S.icosphere(lv), "sphere", R, "regular") for lv in (1, 2, 3, 4)]
    plan += [Case(lambda n=n: S.torus(n), "torus", R, "regular") for n in (9, 18, 36, 72)]
    plan += [Case(lambda n=n: S.torus(n, jitter=0.25, seed=1), "torus jittered", I, "jittered", f"torus {n}x{n} jittered")
             for n in (18, 36, 72)]  # fmt: skip
    plan += [Case(lambda lv=lv: S.ellipsoid(level=lv), "ellipsoid", I, "regular", f"ellipsoid level {lv}") for lv in (2, 3, 4)]
    plan += [Case(lambda n=n: S.cylinder(n, n // 2), "cylinder", R, "regular") for n in (16, 32, 64)]
    for sampling, kind in (("regular", R), ("jittered", I), ("random", I)):
        plan += [Case(lambda n=n, sm=sampling: S.saddle(n, sampling=sm), f"saddle {sampling}", kind, sampling, f"saddle {sampling} n={n}")
                 for n in (11, 21, 41)]  # fmt: skip
    plan += [Case(lambda name=name: S.implicit(name), "implicit", "implicit", "marching cubes", f"implicit {name}") for name in "ABC"]
    plan += [Case(lambda n=n: S.implicit("A", n, mask=True), "implicit A mask", "mask", "marching cubes", f"implicit A mask {n}")
             for n in (51, 101)]  # fmt: skip
    plan += [Case(lambda n=n: S.ellipsoid_isosurface(n, mask=True), "ellipsoid mask", "mask", "marching cubes")
             for n in (40, 80, 160)]  # fmt: skip
    return plan


def noise_plan(quick: bool):
    """``(name, surface, sigmas, seed)`` of the noisy surfaces: those of the noise study
    (`curvtensor.studies.noise`: its surfaces, sigmas and seeds); quick: the 18x18 torus at
    sigma 0.25."""
    from .. import noise

    if quick:
        return [("torus", S.torus(18), (0.25,), SEED)]
    return [(name, noise.surface(name), tuple(noise.SIGMAS), noise.SEED) for name in noise.SURFACES]


def meshes(quick: bool):
    """Yield ``(entry, surface, vertices)``: the mesh description (a dict: ``name``, ``family``,
    ``kind``, ``sampling``, and ``noise``, ``smoothed`` for the noisy ones), the exact surface
    and the (n, 3) positions to estimate on (noisy, or noisy then smoothed, for the noise
    entries; compared with the clean surface's exact values at the same vertex)."""
    for case in clean_cases(quick):
        s = case.make()
        yield {"name": case.label or s.name, "family": case.family, "kind": case.kind, "sampling": case.sampling}, s, s.vertices

    from ...smoothing import smooth

    for si, (sname, s, sigmas, seed0) in enumerate(noise_plan(quick)):
        h = mean_edge_length(s.vertices, s.faces)
        for k, sigma in enumerate(sigmas):
            rng = np.random.default_rng(seed0 + 10 * si + k)  # the noise study's seeds
            V = s.vertices + rng.normal(scale=sigma * h, size=s.vertices.shape)
            base = {"family": f"{sname} noisy", "sampling": "regular", "noise": sigma}
            yield {**base, "name": f"{s.name} noise {sigma}", "kind": "noisy", "smoothed": False}, s, V
            Vs = smooth(V, s.faces, iterations=SMOOTH_ITERATIONS)
            yield {**base, "name": f"{s.name} noise {sigma} smoothed", "kind": "smoothed", "smoothed": True}, s, Vs


#: The T1 case: nilearn's MNI152 T1 template at these resolutions (mm), iso-surface at `T1_LEVEL`.
#: It has no exact curvature; the proxies are the share of vertices whose max(|k1|, |k2|) is
#: above `T1_ABOVE` (1/mm: a cortex at this resolution stays below about 1.5/mm) and the 99th
#: percentile of max(|k1|, |k2|) (issue 13).
T1_RESOLUTIONS = (2,)
T1_LEVEL = 0.5
T1_ABOVE = 5.0


def t1_meshes():
    """``(meshes, missing)``: ``meshes`` a list of ``(entry, vertices, faces)`` of the T1 case
    (entry: ``name``, ``resolution_mm``, ``level``); ``missing`` None, or why there is no (or
    only part of the) T1 case: nilearn or its packaged template not available."""
    try:
        from nilearn import datasets
    except ImportError:
        return [], "nilearn is not installed"
    from ...io.volume import isosurface

    out = []
    for mm in T1_RESOLUTIONS:
        try:
            img = datasets.load_mni152_template(resolution=mm)
        except Exception as exc:  # noqa: BLE001 - nilearn without its data: say so, run the rest
            return out, f"nilearn's MNI152 template is not available: {type(exc).__name__}: {exc}"
        V, F = isosurface(np.asarray(img.get_fdata(), dtype=np.float64), T1_LEVEL, affine=img.affine)
        entry = {"name": f"MNI152 T1 {mm} mm, level {T1_LEVEL:g}", "resolution_mm": mm, "level": T1_LEVEL}
        out.append((entry, V, F))
    return out, None
