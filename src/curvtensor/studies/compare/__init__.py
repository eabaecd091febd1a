"""``curvtensor compare``: every estimator, ours and the peers', on the same analytic meshes.

The paper closes hoping its accuracy "is not worse than the accuracy of other available
algorithms, and perhaps much better" (Taubin 1995, Section 7). This study measures it. For each
mesh (the paper's sphere, torus and implicit surfaces; ellipsoid, saddle and cylinder; regular,
jittered and random samplings at several resolutions; noisy surfaces, raw and after λ|μ
smoothing) and each method it records, over the mesh's interior vertices (boundary vertices are
excluded for every method alike: several methods are undefined there):

* ``eps_mean``, ``eps_max``: the paper's error (Section 6, `curvtensor.studies.accuracy.tensor_error`)
  between the exact ``M`` and the method's matrix (for methods without their own matrix, ``M``
  built from ``k1, k2, d1, d2`` by equations (3)-(4)); absent for methods without directions;
* ``k1``, ``k2``: mean relative errors ``|k - k_true| / |k_true|`` (vertices with ``k_true = 0``,
  up to ``1e-8 max(|k1|, |k2|)``, left out); ``H``, ``K``: mean errors of the mean and Gaussian curvature relative to
  ``max(|k1|, |k2|)`` and its square (`curvtensor.studies.accuracy.curvature_errors`);
* ``principal``: the mean of ``(|k1 - k1_true| + |k2 - k2_true|) / (2 max(|k1_true|, |k2_true|))``,
  defined for every method and every curved vertex; the ranking and the plots use it;
* ``dir_deg``: the mean angle between the estimated and exact ``d1`` (degrees; non-umbilic
  vertices of methods with directions);
* ``time_s``: wall time of the call (ours through `curvtensor.curvature`, including validation
  and normals; peers through `curvtensor.studies.peers.estimate`, including PyMeshLab's worker process);
* ``valid``: the fraction of the interior vertices with a finite estimate.

The T1 case (full run, when nilearn and its packaged MNI152 template are installed): the
iso-surface at level 0.5 of the 2 mm template, which has no exact curvature; every method and peer
is scored by proxies (`t1_proxy`): the share of vertices with max(|k1|, |k2|) above 5/mm (a cortex
at this resolution stays below about 1.5/mm) and the 99th percentile of max(|k1|, |k2|), in
``result["t1"]`` and a table of its own (``t1_missing`` says why it is absent).

Noisy meshes are those of the noise study (`curvtensor.studies.noise`, when present: its
surfaces, sigmas and seeds): Gaussian noise of standard deviation ``sigma`` mean edge lengths on
every coordinate, compared with the clean surface's exact values at the same vertex;
"smoothed" applies `curvtensor.smoothing.smooth` (Taubin's λ|μ filter, default parameters) for
`SMOOTH_ITERATIONS` iterations when that module is present.

The recommendation in the report is computed from these numbers (`recommend`): per kind of mesh,
the method with the lowest mean ``principal`` error, the best one that gives directions, and the
fastest; and the check of the goal of issue 6 (our best beats every peer on every clean analytic
mesh; the faithful ``taubin`` is faster than every peer). "Our best" on a mesh is picked after
seeing that mesh's results, which flatters us; so the goal is also checked for one method fixed
per kind of mesh (``goal.accuracy_fixed``: the kind's most accurate method of ours on average).

=========  ======================================================================================
module     concern
=========  ======================================================================================
cases      what is compared: our methods (`OURS`), the meshes (`Case`, `clean_cases`), the kinds
compute    running and scoring every method on every mesh (`run`, `score`)
recommend  the recommendation and the goal's checks, from the scores (`recommend`)
figures    convergence.png and noise.png
report     compare.md, and `write` (compare.json, compare.md and the figures)
=========  ======================================================================================

A new method of ours is one line of `OURS`; a new clean mesh is one `Case` in `clean_cases`.

"""

from .cases import (
    CONVERGENCE_KINDS, KINDS, OURS, SEED, SMOOTH_ITERATIONS, T1_ABOVE, T1_LEVEL, T1_RESOLUTIONS, Case, clean_cases,
    meshes, noise_plan, t1_meshes,
)  # fmt: skip
from .compute import estimate_ours, run, run_t1, score, t1_proxy
from .figures import plot_convergence, plot_noise
from .recommend import convergence_orders, recommend
from .report import report_markdown, write

__all__ = [
    "run", "write", "recommend", "convergence_orders", "CONVERGENCE_KINDS", "report_markdown", "score", "estimate_ours", "plot_convergence", "plot_noise",
    "OURS", "KINDS", "SEED", "SMOOTH_ITERATIONS", "Case", "clean_cases", "noise_plan", "meshes",
    "T1_RESOLUTIONS", "T1_LEVEL", "T1_ABOVE", "t1_meshes", "t1_proxy", "run_t1",
]  # fmt: skip
