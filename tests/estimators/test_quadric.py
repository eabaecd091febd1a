"""quadric: least-squares height function over the k-ring in the tangent frame; closed forms."""

import numpy as np
import pytest
from _closed_forms import CYLINDER, SADDLE, SPHERE, TORUS, random_rotation, run, signed_errors

import curvtensor as ct
from curvtensor.estimators import quadric
from curvtensor.mesh.normals import vertex_normals
from curvtensor.mesh.polygons import as_polygons
from curvtensor.studies.accuracy import tensor_error
from curvtensor import surfaces

M = "quadric"


@pytest.mark.parametrize("flip", [False, True])
def test_sphere_both_orientations(flip):
    e1, e2 = signed_errors(SPHERE, M, flip=flip)
    # radius 2 (k = +-0.5): a quadric over the 2-ring overestimates |k| by about 2% (the
    # sphere's quartic term, fitted by the quadratic over a wide patch)
    sign = -1.0 if flip else 1.0
    assert (sign * e1 > 0).all() and (sign * e2 > 0).all()
    assert max(np.abs(e1).max(), np.abs(e2).max()) < 0.015


def test_ring_size_trades_bias():
    """On the sphere the bias grows with the patch: 1 ring < 2 rings < 3 rings."""
    P = as_polygons(SPHERE.faces, len(SPHERE.vertices))
    N = vertex_normals(SPHERE.vertices, P)
    err = [np.abs(quadric.fit(SPHERE.vertices, P, N, rings=r)[0] - 0.5).mean() for r in (1, 2, 3)]
    assert err[0] < err[1] < err[2] < 0.03


def test_rings_validated():
    P = as_polygons(SPHERE.faces, len(SPHERE.vertices))
    N = vertex_normals(SPHERE.vertices, P)
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="rings"):
            quadric.estimate(SPHERE.vertices, P, N, rings=bad)


def test_exact_on_a_paraboloid_with_exact_normal_at_the_apex():
    """z = -(x^2 + 3 y^2) / 2 is its own quadric: at the apex k1 = 3, k2 = 1 (library sign,
    normal +z), d1 along y, whatever the ring size."""
    s = surfaces.plane(9, extent=0.3)
    V = s.vertices.copy()
    V[:, 2] = -(V[:, 0] ** 2 + 3 * V[:, 1] ** 2) / 2
    apex = int(np.argmin(np.linalg.norm(V[:, :2], axis=1)))
    P = as_polygons(s.faces, len(V))
    N = vertex_normals(V, P)
    N[apex] = [0, 0, 1]
    for r in (1, 2, 3):
        k1, k2, d1, _, _ = quadric.fit(V, P, N, rings=r)
        assert abs(k1[apex] - 3) < 1e-9 and abs(k2[apex] - 1) < 1e-9
        assert abs(abs(d1[apex, 1]) - 1) < 1e-9


def test_cylinder():
    e1, e2 = signed_errors(CYLINDER, M)
    assert np.abs(e1).max() < 0.05 and np.abs(e2).max() < 0.03
    assert e1.mean() > 0  # measured: overestimates 1/r by 3.7% on the 2-ring


def test_saddle():
    e1, e2 = signed_errors(SADDLE, M)
    assert np.abs(e1).mean() < 0.01 and np.abs(e1).max() < 0.05


def test_torus_and_invariance():
    c, _ = run(TORUS, M)
    assert np.nanmean(tensor_error(TORUS.tensor, c.tensor)) < 5e-4
    assert np.abs(c.k1 - TORUS.k1).mean() < 0.05
    c1, _ = run(TORUS, M, scale=5.0, rotation=random_rotation(4))
    np.testing.assert_allclose(c1.k1 * 5.0, c.k1, atol=1e-8)
    np.testing.assert_allclose(np.cross(c1.d1, c1.d2), c1.normals, atol=1e-12)
    assert (c1.k1 >= c1.k2).all()


def test_too_few_neighbours_is_nan():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    with pytest.warns(ct.MeshWarning):
        c = ct.curvature(V, [[0, 1, 2]], method=M)
    assert np.isnan(c.k1).all()  # two neighbours cannot fit three coefficients


def _graph_patch(height, shift=0.0):
    """The 9 x 9 plane grid over [-0.3, 0.3]^2 moved by ``shift`` along x and lifted to
    ``z = height(x, y)``; returns ``(V, P, N, apex)`` with the apex the vertex nearest the
    origin, whose normal is set to the exact +z (the graph's slope is zero there)."""
    s = surfaces.plane(9, extent=0.3)
    V = s.vertices.copy()
    V[:, 0] += shift
    V[:, 2] = height(V[:, 0], V[:, 1])
    apex = int(np.argmin(np.linalg.norm(V[:, :2], axis=1)))
    P = as_polygons(s.faces, len(V))
    N = vertex_normals(V, P)
    N[apex] = [0, 0, 1]
    return V, P, N, apex


def test_jet_exact_on_a_cubic_graph_and_better_on_random_samplings():
    """The cubic jet reproduces z = -(x^2 + 3 y^2)/2 + x^3 - x y^2 exactly at the apex (the
    quadric does not: the cubic terms alias into it on a one-sided patch), and on the random
    saddle it is several times more accurate than the quadric."""
    # apex at a corner-side vertex: a one-sided neighbourhood
    V, P, N, apex = _graph_patch(lambda x, y: -(x**2 + 3 * y**2) / 2 + x**3 - x * y**2, shift=0.3)
    k1, k2, *_ = quadric.fit(V, P, N, rings=3, degree=3)
    assert abs(k1[apex] - 3) < 1e-8 and abs(k2[apex] - 1) < 1e-8
    q1, q2, *_ = quadric.fit(V, P, N, rings=3, degree=2)
    assert abs(q1[apex] - 3) > 1e-3

    s = surfaces.saddle(41, sampling="random")
    err = {}
    for m in ("quadric", "jet"):
        e1, e2 = signed_errors(s, m)
        err[m] = np.abs(np.concatenate([e1, e2])).mean()
    # measured: quadric 5.6e-2, jet (degree 4) 9e-4 in these units (2 max|k| scale aside)
    assert err["jet"] * 20 < err["quadric"] and err["jet"] < 0.005


def test_jet_degree_4_exact_on_a_quartic_graph():
    V, P, N, centre = _graph_patch(lambda x, y: -(x**2 + 3 * y**2) / 2 + x**3 - x * y**2 + 2 * x**4 - x * x * y * y + y**4)
    k1, k2, *_ = quadric.fit(V, P, N, rings=2, degree=4)
    assert abs(k1[centre] - 3) < 1e-8 and abs(k2[centre] - 1) < 1e-8


def test_degree_validated():
    P = as_polygons(SPHERE.faces, len(SPHERE.vertices))
    N = vertex_normals(SPHERE.vertices, P)
    for bad in (1, 5, True):
        with pytest.raises(ValueError, match="degree"):
            quadric.fit(SPHERE.vertices, P, N, degree=bad)


@pytest.mark.parametrize("flip", [False, True])
def test_jet_sphere_both_orientations(flip):
    e1, e2 = signed_errors(SPHERE, "jet", flip=flip)
    # degree 4 absorbs the sphere's quartic term: errors below 0.1% of 1/r (quadric: 2%)
    assert max(np.abs(e1).max(), np.abs(e2).max()) < 5e-4


def test_unrolled_kernels_are_the_generators_output():
    """The unrolled fits in quadric.py are exactly what tests/_unroll_quadric.py generates (so
    that they keep the operation order of the loops they replace)."""
    import _unroll_quadric

    assert _unroll_quadric.block_in_source() == _unroll_quadric.generate()


_EXPONENTS = [(2, 0), (1, 1), (0, 2), (1, 0), (0, 1), (3, 0), (2, 1), (1, 2), (0, 3), (4, 0), (3, 1), (2, 2), (1, 3), (0, 4)]


def _reference_fit(V, P, N, rings, degree):
    """A straightforward per-vertex fit with numpy: the ring, its Householder-frame coordinates,
    the first well-conditioned degree (full, then lower) by least squares on the design matrix
    (``np.linalg.lstsq``, not normal equations), the generalized eigenvalues of
    ``(II, I)`` by scipy. Returns k1, k2, the degree-reduced vertices and the vertices where a
    design matrix's condition number lies between 1e5 (accepted here) and 1e7 (rejected here
    and by `fit`'s pivot test, which sees its square): there the two may choose differently."""
    from scipy.linalg import eigh

    from curvtensor.estimators.kernels import tangent_bases
    from curvtensor.mesh.adjacency import rings as ring_of
    from curvtensor.mesh.adjacency import vertex_adjacency

    offsets, neighbours = vertex_adjacency(P, len(V), V)
    T1, T2 = tangent_bases(N)
    sizes = {2: [5, 3], 3: [9, 5, 3], 4: [14, 9, 5, 3]}[degree]
    k1, k2 = np.full(len(V), np.nan), np.full(len(V), np.nan)
    reduced = np.zeros(len(V), dtype=bool)
    unclear = np.zeros(len(V), dtype=bool)
    for i in range(len(V)):
        d = V[ring_of(offsets, neighbours, i, rings)] - V[i]
        x, y, z = d @ T1[i], d @ T2[i], d @ N[i]
        keep = (x != 0) | (y != 0)
        x, y, z = x[keep], y[keep], z[keep]
        if len(x) < 3:
            continue
        h = np.hypot(x, y).mean()
        for size in sizes:
            ex = _EXPONENTS[:5] if size == 5 else (_EXPONENTS[:3] if size == 3 else _EXPONENTS[:size])
            D = np.stack([(x / h) ** a * (y / h) ** b for a, b in ex], axis=1)
            if len(x) < size:
                continue
            cond = np.linalg.cond(D)
            unclear[i] |= 1e5 <= cond < 1e7
            if cond < 1e5:
                c = np.linalg.lstsq(D, z / h, rcond=None)[0]
                break
        else:
            continue
        reduced[i] = size != sizes[0]
        a, b, cc = c[0] / h, c[1] / h, c[2] / h
        dd, ee = (c[3], c[4]) if size >= 5 else (0.0, 0.0)
        first = np.array([[1 + dd * dd, dd * ee], [dd * ee, 1 + ee * ee]])
        second = -np.array([[2 * a, b], [b, 2 * cc]]) / np.sqrt(1 + dd * dd + ee * ee)
        k2[i], k1[i] = eigh(second, first, eigvals_only=True)
    return k1, k2, reduced, unclear


@pytest.mark.parametrize("degree", [2, 3, 4])
def test_fit_matches_a_straightforward_least_squares(degree):
    """On a jittered patch with its boundary (one-sided rings, lower degrees near the corners)
    `fit` agrees with the numpy reference to round-off, reduced flags included."""
    s = surfaces.saddle(13, sampling="random", seed=3)
    V, P = s.vertices, as_polygons(s.faces, len(s.vertices))
    N = vertex_normals(V, P)
    for rings in (1, 2, 3):
        k1, k2, _, _, reduced = quadric.fit(V, P, N, rings=rings, degree=degree)
        r1, r2, r_reduced, unclear = _reference_fit(V, P, N, rings, degree)
        assert unclear.sum() <= 2
        k1, k2, reduced, r1, r2, r_reduced = (a[~unclear] for a in (k1, k2, reduced, r1, r2, r_reduced))
        both = np.isfinite(r1)
        assert (np.isfinite(k1) == both).all() and both.sum() > 100
        scale = np.abs(r1[both]).max()
        assert np.abs(k1[both] - r1[both]).max() < 1e-8 * scale
        assert np.abs(k2[both] - r2[both]).max() < 1e-8 * scale
        assert (reduced == r_reduced).all()


def test_a_singular_jet_falls_back_to_the_quadric():
    """A vertex whose neighbours lie on three lines through it: every cubic and quartic fit is
    singular (x y (x - y) vanishes on them), the quadric is not: ``jet`` falls back to it, flags
    the vertex as reduced and recovers the paraboloid z = -(x^2 + 3 y^2) / 2 (k1 = 3, k2 = 1)."""
    t = np.array([-4, -3, -2, -1, 1, 2, 3, 4], float) * 0.05
    xy = np.concatenate([np.stack([t, 0 * t], 1), np.stack([0 * t, t], 1), np.stack([t, t], 1)])
    V = np.concatenate([[[0.0, 0.0, 0.0]], np.column_stack([xy, -(xy[:, 0] ** 2 + 3 * xy[:, 1] ** 2) / 2])])
    P = as_polygons([list(range(len(V)))], len(V))  # one polygon: every vertex a neighbour of the centre
    N = np.zeros_like(V)
    N[0] = [0, 0, 1]
    k1, k2, _, _, reduced = quadric.fit(V, P, N, rings=1, degree=4)
    assert reduced[0] and abs(k1[0] - 3) < 1e-9 and abs(k2[0] - 1) < 1e-9


def test_same_bits_whatever_the_number_of_threads():
    """``quadric`` and ``jet`` through `curvature` with 1 and with 2 numba threads (in
    subprocesses) return the same bytes, on a jittered mesh large enough to run in parallel
    (`topology.SERIAL_BELOW` vertices) in many chunks."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    script = (
        "import hashlib, warnings\n"
        "import numpy as np\n"
        "import curvtensor as ct\n"
        "from curvtensor import surfaces\n"
        "from curvtensor.mesh.topology import SERIAL_BELOW\n"
        "warnings.simplefilter('ignore')\n"
        "s = surfaces.torus(200, m=400)\n"
        "assert len(s.vertices) > SERIAL_BELOW\n"
        "V = s.vertices + np.random.default_rng(1).normal(scale=1e-4, size=s.vertices.shape)\n"
        "h = hashlib.sha256()\n"
        "for method in ('quadric', 'jet'):\n"
        "    c = ct.curvature(V, s.faces, method=method)\n"
        "    for v in c.as_dict().values(): h.update(np.ascontiguousarray(v).tobytes())\n"
        "print(h.hexdigest())\n"
    )
    src = str(Path(ct.__file__).resolve().parents[1])  # this checkout's package
    digests = []
    for threads in (1, 2):
        env = {**os.environ, "NUMBA_NUM_THREADS": str(threads), "PYTHONPATH": src}
        out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
        digests.append(out.stdout.strip())
    assert len(digests[0]) == 64 and digests[0] == digests[1]
