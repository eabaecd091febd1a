"""Taubin λ|μ smoothing: a per-vertex reference loop, the transfer function, volume, bad parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _smoothing_meshes import grid_patch, icosphere, torus_grid

from curvtensor.errors import MeshError
from curvtensor.mesh.adjacency import boundary_vertices
from curvtensor.mesh.measure import enclosed_volume, mean_edge_length
from curvtensor.smoothing import (
    BOUNDARY,
    WEIGHTS,
    laplacian_operator,
    smooth,
    taubin_parameters,
    transfer,
)

# ---------------------------------------------------------------------------------------------
# an independent, plain per-vertex re-implementation


def _angle_cot(o, a, b):
    u = [a[t] - o[t] for t in range(3)]
    w = [b[t] - o[t] for t in range(3)]
    dot = sum(u[t] * w[t] for t in range(3))
    cx = u[1] * w[2] - u[2] * w[1]
    cy = u[2] * w[0] - u[0] * w[2]
    cz = u[0] * w[1] - u[1] * w[0]
    return dot / math.sqrt(cx * cx + cy * cy + cz * cz)


def reference_smooth(vertices, faces, iterations, lam, mu, weights, boundary):
    v = [list(map(float, p)) for p in vertices]
    n = len(v)
    faces = [[int(i) for i in face] for face in faces]
    opposite = {}  # undirected edge -> list of opposite corners (None for polygons)
    for face in faces:
        k = len(face)
        for s in range(k):
            a, b = face[s], face[(s + 1) % k]
            if a != b:
                opposite.setdefault((min(a, b), max(a, b)), []).append(face[(s + 2) % k] if k == 3 else None)
    on_boundary = [False] * n
    for (a, b), opp in opposite.items():
        if len(opp) == 1:
            on_boundary[a] = on_boundary[b] = True

    def dist(i, j):
        return math.sqrt(sum((v[i][t] - v[j][t]) ** 2 for t in range(3)))

    table = []  # per vertex: list of (j, normalized w_ij)
    for i in range(n):
        row = []
        for (a, b), opp in opposite.items():
            if i not in (a, b):
                continue
            j = b if i == a else a
            if on_boundary[i] and boundary == "fixed":
                continue
            if on_boundary[i] and boundary == "curve":
                if len(opp) != 1:
                    continue
                w = 1.0 if weights == "uniform" else 1.0 / dist(i, j)
            elif weights == "uniform":
                w = 1.0
            elif weights == "fujiwara":
                w = 1.0 / dist(i, j)
            else:
                w = max(sum(_angle_cot(v[o], v[i], v[j]) for o in opp), 0.0)
            row.append([j, w])
        total = sum(w for _, w in row)
        if row and total == 0:
            for r in row:
                r[1] = 1.0
            total = len(row)
        table.append([(j, w / total) for j, w in row])

    for _ in range(iterations):
        for f in (lam, mu):
            if f == 0:
                continue
            new = []
            for i in range(n):
                d = [0.0, 0.0, 0.0]
                for j, w in table[i]:
                    for t in range(3):
                        d[t] += w * (v[j][t] - v[i][t])
                new.append([v[i][t] + f * d[t] for t in range(3)])
            v = new
    return np.array(v)


def _noisy_sphere(level=2, sigma=0.3, seed=0):
    v, f = icosphere(level)
    rng = np.random.default_rng(seed)
    return v + rng.normal(scale=sigma * mean_edge_length(v, f), size=v.shape), f


MESHES = {
    "closed-sphere": lambda: _noisy_sphere(1),
    "open-patch": lambda: grid_patch(6, seed=1),
    "mixed-polygons": lambda: grid_patch(6, seed=2, mixed=True),
}


@pytest.mark.parametrize("boundary", BOUNDARY)
@pytest.mark.parametrize("weights", WEIGHTS)
@pytest.mark.parametrize("mesh", list(MESHES))
def test_agrees_with_per_vertex_reference_loop(mesh, weights, boundary):
    v, f = MESHES[mesh]()
    if mesh == "mixed-polygons" and weights == "cotangent":
        pytest.skip("cotangent weights are for triangles (tested to raise below)")
    # the plain filter (the level-1 sphere has no frequency in the pass band: held by default)
    ours = smooth(v, f, iterations=3, weights=weights, boundary=boundary, hold_collapsing=False)
    lam, mu = taubin_parameters()
    ref = reference_smooth(v, f, 3, lam, mu, weights, boundary)
    # the same sums in a different order: agreement to round-off (~1e-16 relative), asserted at 1e-12
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-12)
    # and it did something
    assert np.abs(ours - np.asarray(v)).max() > 1e-3


@pytest.mark.parametrize("weights", WEIGHTS)
def test_laplacian_agrees_with_reference_loop(weights):
    v, f = grid_patch(5, seed=3)
    ours = smooth(v, f, iterations=4, lam=0.5, mu=0, weights=weights)
    ref = reference_smooth(v, f, 4, 0.5, 0.0, weights, "curve")
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-12)


def test_input_untouched_and_new_array():
    v, f = _noisy_sphere(1)
    v0 = v.copy()
    out = smooth(v, f, iterations=2)
    assert out is not v and not np.shares_memory(out, v)
    np.testing.assert_array_equal(v, v0)
    assert out.dtype == np.float64 and out.shape == v.shape


def test_zero_iterations_is_a_copy():
    v, f = _noisy_sphere(1)
    out = smooth(v, f, iterations=0)
    np.testing.assert_array_equal(out, v)
    assert out is not v


def test_default_mu_from_kpb():
    lam, mu = taubin_parameters()
    assert lam == 0.6307
    assert mu == pytest.approx(-0.6732, abs=1e-4)
    assert 1 / lam + 1 / mu == pytest.approx(0.1, rel=1e-12)
    assert transfer(0.1, lam, mu) == pytest.approx(1.0, abs=1e-12)


def test_fixed_boundary_does_not_move_and_curve_boundary_stays_on_boundary_edges():
    v, f = grid_patch(7, seed=4)
    on = boundary_vertices(v, f)
    assert on.sum() == 4 * 6  # the perimeter of a 7 x 7 grid
    fixed = smooth(v, f, iterations=5, boundary="fixed")
    np.testing.assert_array_equal(fixed[on], v[on])
    assert np.abs(fixed[~on] - v[~on]).max() > 1e-3
    # "free" lets the boundary sink towards the interior (inward in x, y); "curve" does not
    curve = smooth(v, f, iterations=5, boundary="curve")
    free = smooth(v, f, iterations=5, boundary="free")
    centre = v[:, :2].mean(axis=0)
    spread = lambda p: np.linalg.norm(p[on, :2] - centre, axis=1).mean()  # noqa: E731
    assert spread(free) < spread(curve) < spread(v) * 1.01
    # the claim itself (it was not asserted): under "curve", one Laplacian step moves each
    # boundary vertex by a non-negative combination of its boundary-edge neighbours' offsets only
    # (the corner: within the plane of its two boundary neighbours), for every weighting
    from curvtensor.mesh.polygons import as_polygons, undirected_edges

    edges, counts = undirected_edges(as_polygons(f, len(v)), return_counts=True)
    rim = edges[counts == 1]
    for weights in WEIGHTS:
        step = smooth(v, f, iterations=1, lam=0.5, mu=0, weights=weights, boundary="curve") - v
        for i in np.flatnonzero(on):
            nbrs = np.concatenate([rim[rim[:, 0] == i, 1], rim[rim[:, 1] == i, 0]])
            assert len(nbrs) == 2
            offsets = (v[nbrs] - v[i]).T  # (3, 2)
            c, *_ = np.linalg.lstsq(offsets, step[i], rcond=None)
            np.testing.assert_allclose(offsets @ c, step[i], rtol=0, atol=1e-13)
            assert np.all(c >= 0) and c.sum() == pytest.approx(0.5)  # lam times weights summing to 1


DEGENERATE_V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.1], [0.0, 1.0, -0.1], [1.0, 1.0, 0.2]])
DEGENERATE_F = [[0, 1, 2], [1, 3, 2], [0, 1, 1], [2, 0, 0]]


def test_faces_repeating_a_vertex_are_ignored_for_the_boundary():
    # [0, 1, 1] and [2, 0, 0] used to add uses to the sides 0-1 and 0-2, which then no longer
    # counted as boundary edges: vertex 0 was taken for an interior vertex

    on = boundary_vertices(DEGENERATE_V, DEGENERATE_F)
    np.testing.assert_array_equal(on, [True, True, True, True])  # two triangles: all on the rim
    np.testing.assert_array_equal(on, boundary_vertices(4, DEGENERATE_F))
    np.testing.assert_array_equal(on, boundary_vertices(DEGENERATE_V, DEGENERATE_F[:2]))


@pytest.mark.parametrize("weights", WEIGHTS)
@pytest.mark.parametrize("boundary", BOUNDARY)
def test_faces_repeating_a_vertex_do_not_change_the_operator(weights, boundary):
    clean = laplacian_operator(DEGENERATE_V, DEGENERATE_F[:2], weights=weights, boundary=boundary)
    dirty = laplacian_operator(DEGENERATE_V, DEGENERATE_F, weights=weights, boundary=boundary)
    np.testing.assert_allclose(dirty.toarray(), clean.toarray(), rtol=0, atol=1e-15)
    # a face [0, 3, 3] would join the opposite corners 0 and 3, which share no edge
    joined = laplacian_operator(DEGENERATE_V, DEGENERATE_F[:2] + [[0, 3, 3]], weights=weights, boundary=boundary)
    np.testing.assert_allclose(joined.toarray(), clean.toarray(), rtol=0, atol=1e-15)
    assert joined[0, 3] == 0 and joined[3, 0] == 0


def test_unreferenced_vertex_does_not_move():
    v, f = _noisy_sphere(1)
    v = np.vstack([v, [[5.0, 5.0, 5.0]]])
    out = smooth(v, f, iterations=3, weights="fujiwara")
    np.testing.assert_array_equal(out[-1], [5.0, 5.0, 5.0])


def test_translation_and_scale_equivariance():
    v, f = _noisy_sphere(2)
    out = smooth(v, f, iterations=4, weights="cotangent")
    shift = np.array([10.0, -3.0, 2.0])
    np.testing.assert_allclose(smooth(v * 3 + shift, f, iterations=4, weights="cotangent"), out * 3 + shift, atol=1e-11)


# ---------------------------------------------------------------------------------------------
# the transfer function f(k) = (1 - λk)(1 - μk) on eigenvectors of the uniform Laplacian


def _uniform_spectrum(v, f):
    """Eigenpairs of K = I - W (uniform weights) of a closed mesh, by the symmetric form."""
    op = laplacian_operator(v, f, weights="uniform")
    A = op.copy()
    A.setdiag(0)
    A.eliminate_zeros()
    A.data[:] = 1.0
    deg = np.asarray(A.sum(axis=1)).ravel()
    d = 1 / np.sqrt(deg)
    S = np.eye(len(v)) - (d[:, None] * A.toarray() * d[None, :])
    k, U = np.linalg.eigh(S)
    X = d[:, None] * U  # right eigenvectors of K = D^-1 (D - A)
    return k, X


@pytest.mark.parametrize("kpb", [0.1, 0.05])
def test_transfer_function_on_laplacian_eigenvectors(kpb):
    v, f = icosphere(2)  # closed, 162 vertices
    k, X = _uniform_spectrum(v, f)
    assert abs(k[0]) < 1e-12 and 0 < k[1] < kpb and k[-1] < 2
    lam, mu = taubin_parameters(kpb=kpb)
    n_iter = 5
    for idx in (1, 2, 3, 10, len(k) // 2, len(k) - 1):
        x = X[:, idx]
        signal = np.stack([x, 2 * x, -x], axis=1)  # uniform weights do not depend on positions
        # the linear filter (an eigenvector as positions is no surface: its faces fold, which the
        # default hold_collapsing=True would stop)
        out = smooth(signal, f, iterations=n_iter, kpb=kpb, hold_collapsing=False)
        gain = out[:, 0] @ x / (x @ x)
        np.testing.assert_allclose(out, transfer(k[idx], lam, mu) ** n_iter * signal, rtol=0, atol=1e-12)
        assert gain == pytest.approx(transfer(k[idx], lam, mu) ** n_iter, rel=1e-10)
    # the lowest frequencies pass (slightly amplified, never by more than f(k_PB/2) per iteration)
    low = transfer(k[1:4], lam, mu)
    assert np.all(low >= 1) and np.all(low <= transfer(kpb / 2, lam, mu))
    # above the pass band everything is damped; the top of the spectrum strongly
    high = transfer(k[k > kpb], lam, mu)
    assert np.all(np.abs(high) < 1)
    assert abs(transfer(k[-1], lam, mu)) ** n_iter < 0.1


def test_laplacian_transfer_damps_everything():
    v, f = icosphere(2)
    k, X = _uniform_spectrum(v, f)
    x = X[:, 1]
    out = smooth(np.stack([x, x, x], 1), f, iterations=5, lam=0.6307, mu=0)
    assert out[:, 0] @ x / (x @ x) == pytest.approx((1 - 0.6307 * k[1]) ** 5, rel=1e-10)
    assert (1 - 0.6307 * k[1]) ** 5 < 1


# ---------------------------------------------------------------------------------------------
# volume: λ|μ keeps it, Laplacian shrinks it, and the slow upward drift


def test_noisy_sphere_volume_kept_within_one_percent_while_laplacian_shrinks():
    v, f = _noisy_sphere(level=4, sigma=0.5, seed=7)  # 2562 vertices
    v0 = enclosed_volume(v, f)
    taubin = enclosed_volume(smooth(v, f, iterations=20), f) / v0 - 1
    laplace = enclosed_volume(smooth(v, f, iterations=20, mu=0), f) / v0 - 1
    assert abs(taubin) < 0.01  # measured +0.7 %
    assert taubin > 0  # the direction: the pass band slightly amplifies the sphere's own frequency
    assert laplace < -0.05  # measured -10 %: Laplacian smoothing shrinks


def test_upward_volume_drift_matches_transfer_function():
    """On a clean sphere the coordinates are (nearly) the eigenvectors of the lowest non-zero
    frequency k1 ~ h²/2, so N iterations scale the volume by about f(k1)^(3N) > 1."""
    v, f = icosphere(3)  # 642 vertices
    k, _ = _uniform_spectrum(v, f)
    k1 = k[1:4].mean()
    lam, mu = taubin_parameters()
    v0 = enclosed_volume(v, f)
    for n_iter in (10, 50):
        measured = enclosed_volume(smooth(v, f, iterations=n_iter), f) / v0
        predicted = transfer(k1, lam, mu) ** (3 * n_iter)
        assert measured > 1  # drifts up, never down
        assert measured - 1 == pytest.approx(predicted - 1, rel=0.05)


# ---------------------------------------------------------------------------------------------
# bad parameters: ValueError naming the argument


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(iterations=-1), "iterations"),
        (dict(iterations=2.5), "iterations"),
        (dict(iterations=True), "iterations"),
        (dict(iterations="3"), "iterations"),
        (dict(lam=0.0), "lam must be > 0"),
        (dict(lam=-0.5), "lam must be > 0"),
        (dict(lam=float("nan")), "lam must be finite"),
        (dict(lam="0.5"), "lam must be a real number"),
        (dict(lam=1.5, mu=0), "unstable"),
        (dict(lam=0.9, mu=-1.2), "unstable"),
        (dict(mu=0.3), "mu must be negative"),
        (dict(mu=-0.5), "mu < -lam"),  # -mu < lam: still shrinks
        (dict(mu=-0.6307), "mu < -lam"),  # k_PB = 0: trimesh's default lamb = nu = 0.5 is this case
        (dict(mu=float("inf")), "mu must be finite"),
        (dict(lam=0.3, mu=-0.45), "must be below 1"),  # k_PB = 1/0.3 - 1/0.45 = 1.11
        (dict(kpb=0.0), "kpb must satisfy"),
        (dict(kpb=1.0), "kpb must satisfy"),
        (dict(kpb=-0.1), "kpb must satisfy"),
        (dict(kpb=float("nan")), "kpb must be finite"),
        (dict(weights="cotan"), "weights must be one of"),
        (dict(weights=None), "weights must be one of"),
        (dict(boundary="clamp"), "boundary must be one of"),
    ],
)
def test_bad_parameters_raise(kwargs, match):
    v, f = _noisy_sphere(1)
    with pytest.raises(ValueError, match=match):
        smooth(v, f, **kwargs)


def test_kpb_above_one_over_lam():
    v, f = _noisy_sphere(1)
    with pytest.raises(ValueError, match="kpb must be below 1/lam"):
        smooth(v, f, lam=1.2, kpb=0.9)  # 1/lam = 0.83: mu would be positive


def test_cotangent_on_polygons_raises():
    v, f = grid_patch(5, mixed=True)
    with pytest.raises(ValueError, match="cotangent.*triangle"):
        smooth(v, f, weights="cotangent")
    vq, fq = torus_grid(6, 8, quads=True)
    with pytest.raises(ValueError, match="cotangent.*triangle"):
        smooth(vq, fq, weights="cotangent")
    smooth(vq, fq, weights="fujiwara")  # fine for quads


def test_fujiwara_zero_length_edge_raises():
    v, f = _noisy_sphere(1)
    a, b = f[0, 0], f[0, 1]  # an edge
    v[b] = v[a]
    with pytest.raises(ValueError, match="fujiwara.*length 0"):
        smooth(v, f, weights="fujiwara")
    smooth(v, f, weights="uniform")  # uniform weights do not care


def test_bad_mesh_raises_mesh_error():
    v, f = _noisy_sphere(1)
    with pytest.raises(MeshError, match="vertices"):
        smooth(v[:, :2], f)
    with pytest.raises(MeshError, match="refers to vertex"):
        smooth(v, np.array([[0, 1, len(v)]]))


# -- pieces the filter would shrink to a point ----------------------------------------------------


def _octahedron(centre, size):
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]]) * size + centre
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return v, f


def test_single_voxel_piece_is_held_not_collapsed():
    """Marching cubes around an isolated voxel gives an octahedron. Its frequencies (uniform
    weights) are 0, 1 (x3), 1.5 (x2): none below k_PB = 0.1, so every mode is damped,
    f(1) = 0.618 per iteration: 20 iterations leave 6.6e-5 of its size and its curvature grows
    15000-fold. By default such a piece does not move; the rest of the mesh is smoothed exactly as
    if it were alone."""
    from curvtensor.smoothing import collapsing_pieces

    s = icosphere(3, radius=5.0)
    rng = np.random.default_rng(0)
    big = s[0] + 0.05 * rng.normal(size=s[0].shape)
    small, fs = _octahedron(np.array([20.0, 0, 0]), 0.5)
    v = np.concatenate([big, small])
    f = np.concatenate([s[1], fs + len(big)])
    plain = smooth(v, f, iterations=20, hold_collapsing=False)
    size = np.linalg.norm(plain[len(big):] - plain[len(big):].mean(0), axis=1).max() / 0.5
    assert size < 1e-4  # the plain filter collapses it
    held = smooth(v, f, iterations=20)
    np.testing.assert_array_equal(held[len(big):], small)
    np.testing.assert_allclose(held[: len(big)], smooth(big, s[1], iterations=20), atol=1e-12)
    lam, mu = taubin_parameters()
    op = laplacian_operator(v, f)
    flags = collapsing_pieces(op, 1 / lam + 1 / mu)
    assert flags[len(big):].all() and not flags[: len(big)].any()


def test_held_pieces_follow_the_pass_band():
    """Laplacian smoothing (mu=0) has no pass band, so nothing is held: the octahedron moves;
    with λ|μ (k_PB = 0.1 below its lowest non-zero frequency, 1) it does not."""
    v, f = _octahedron(np.zeros(3), 1.0)
    moved = smooth(v, f, iterations=1, lam=0.5, mu=0)
    assert np.abs(moved - v).max() > 0.1
    np.testing.assert_array_equal(smooth(v, f, iterations=5), v)


def _tube(m, rings, dz):
    """An open triangulated tube of radius 1 along z: ``rings`` rings of ``m`` vertices, every
    other ring turned by half a step, ``dz`` apart."""
    t = 2 * np.pi / m
    V = np.array([[np.cos((j + (i % 2) / 2) * t), np.sin((j + (i % 2) / 2) * t), i * dz]
                  for i in range(rings) for j in range(m)])  # fmt: skip
    F = []
    for i in range(rings - 1):
        for j in range(m):
            a, b, c, d = i * m + j, i * m + (j + 1) % m, (i + 1) * m + j, (i + 1) * m + (j + 1) % m
            F += [[a, b, c], [b, d, c]] if i % 2 == 0 else [[a, b, d], [a, d, c]]
    return V, np.array(F)


def test_a_tube_narrower_than_the_pass_band_is_held_not_shrunk_onto_its_axis():
    """A tube of 4 vertices around (a one-voxel strand of marching cubes): its radial mode has
    k ~ 0.53 > k_PB, so the plain filter shrinks it onto its axis (radius 0.13 after 20
    iterations, 0.018 after 40); the held filter stops each vertex when its mean edge length
    falls below HOLD_RING of its value after the first iteration (radius 0.55, then no more)."""
    V, F = _tube(4, 40, 0.3)
    middle = slice(15 * 4, 25 * 4)

    def radius(W):
        return np.linalg.norm(W[middle, :2] - W[middle, :2].mean(axis=0), axis=1).mean()

    assert radius(smooth(V, F, 20, boundary="fixed", hold_collapsing=False)) < 0.15
    assert radius(smooth(V, F, 40, boundary="fixed", hold_collapsing=False)) < 0.02
    held20, held40 = smooth(V, F, 20, boundary="fixed"), smooth(V, F, 40, boundary="fixed")
    assert radius(held20) > 0.5
    np.testing.assert_array_equal(held40[middle], held20[middle])  # held: they move no more


def test_noise_of_half_an_edge_is_smoothed_by_the_plain_filter():
    """The rule that holds shrinking rings does not act on noise (its reference is the mesh
    after the first iteration, when most of the noise is gone): bit for bit the linear filter."""
    v, f = _noisy_sphere(level=4, sigma=0.5, seed=7)
    np.testing.assert_array_equal(smooth(v, f, iterations=20), smooth(v, f, iterations=20, hold_collapsing=False))


@pytest.mark.slow
@pytest.mark.parametrize("resolution", [1, 2])
def test_t1_template_not_made_worse_by_20_iterations(resolution):
    """Issue 13: on the iso-surface (level 0.5) of nilearn's MNI152 T1 template, 20 λ|μ
    iterations with the defaults do not raise the 99th percentile of taubin's max(|k1|, |k2|).
    Measured (before -> after 20 iterations): 1 mm 7.06 -> 6.45/mm, 2 mm 9.92 -> 9.06/mm. The
    plain filter: 9.28 and 8.3e4, its single-voxel pieces collapsed to points; holding only
    those pieces left the 2 mm template at 10.4 (its one-voxel tubes and sheets shrinking onto
    their axes; docs/smoothing.md)."""
    import warnings

    import curvtensor as ct
    from curvtensor.io.volume import isosurface

    datasets = pytest.importorskip("nilearn.datasets")
    try:
        img = datasets.load_mni152_template(resolution=resolution)
    except Exception as exc:  # nilearn without its packaged data
        pytest.skip(f"nilearn's MNI152 template is not available: {exc}")
    V, F = isosurface(np.asarray(img.get_fdata(), float), 0.5, affine=img.affine)

    def p99(W):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ct.MeshWarning)
            c = ct.curvature(W, F, method="taubin")
        return np.percentile(np.maximum(np.abs(c.k1), np.abs(c.k2)), 99)

    before = p99(V)
    assert p99(smooth(V, F, iterations=20)) <= before
    assert p99(smooth(V, F, iterations=20, hold_collapsing=False)) > before
