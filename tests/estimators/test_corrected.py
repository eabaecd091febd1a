"""corrected: interpolated corrected curvature measures over a ball (Lachaud et al. 2020).

Closed forms of the per-face measures first, then the estimator's invariances, then convergence
on marching-cubes surfaces of an ellipsoid (smooth field and binary mask), asserted as a falling
error, and the T1 template's surface (slow).
"""

import warnings

import numpy as np
import pytest
from _closed_forms import CYLINDER, SPHERE, TORUS, jittered_sphere, random_rotation

import curvtensor as ct
from curvtensor.estimators.corrected import (
    DEFAULT_RADIUS_EDGES,
    ball_sums,
    default_radius,
    face_measures,
)
from curvtensor.io.volume import isosurface
from curvtensor.mesh.polygons import as_polygons, undirected_edges
from curvtensor.surfaces import implicit_curvature

M = "corrected"


def _quiet(V, F, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ct.MeshWarning)
        return ct.curvature(V, F, method=M, **kw)


# --------------------------------------------------------------------------------------------
# per-face measures


def _sphere_triangles(r, n=200, size=0.3, seed=0):
    """Random small triangles with corners on the sphere of radius r, counter-clockwise from
    outside, and the exact normals x / r."""
    rng = np.random.default_rng(seed)
    centre = rng.normal(size=(n, 1, 3))
    x = centre + size * rng.normal(size=(n, 3, 3))
    x /= np.linalg.norm(x, axis=2, keepdims=True)
    out = np.einsum("ij,ij->i", np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), x.sum(1)) < 0
    x[out] = x[out][:, ::-1]
    return r * x.reshape(-1, 3), x.reshape(-1, 3), np.arange(3 * n).reshape(n, 3)


def test_face_measures_sphere_exact_normals():
    """Exact normals u = x / r on a sphere: mu1 = 2 mu0 / r and mu2 = mu0 / r^2 for any
    triangle, and mu0 = det(x0, x1, x2) / (2 r) (the paper's closed forms)."""
    r = 2.0
    X, U, T = _sphere_triangles(r)
    mu0, mu1, mu2, _ = face_measures(X, U, T)
    det = np.linalg.det(X.reshape(-1, 3, 3))
    np.testing.assert_allclose(mu0, det / (2 * r), rtol=1e-12)
    assert (mu0 > 0).all()
    np.testing.assert_allclose(mu1, 2 * mu0 / r, rtol=1e-12)
    np.testing.assert_allclose(mu2, mu0 / r**2, rtol=1e-11)
    # reversed orientation with reversed normals: mu0 and mu2 keep their sign, mu1 flips
    n0, n1, n2, _ = face_measures(X, -U, T[:, ::-1])
    np.testing.assert_allclose(n0, mu0, rtol=1e-12)
    np.testing.assert_allclose(n1, -mu1, rtol=1e-12)
    np.testing.assert_allclose(n2, mu2, rtol=1e-11)


def test_face_measures_cylinder_and_plane():
    """Cylinder of radius r with exact normals: H = mu1 / (2 mu0) = 1 / (2r) and mu2 = 0
    exactly; a flat triangle with its own normal: mu0 its area, every curvature measure 0."""
    r = 1.5
    rng = np.random.default_rng(2)
    th = rng.uniform(0, 0.5, size=(100, 3))
    z = rng.uniform(0, 0.5, size=(100, 3))
    X = np.stack([r * np.cos(th), r * np.sin(th), z], -1).reshape(-1, 3)
    U = np.stack([np.cos(th), np.sin(th), 0 * th], -1).reshape(-1, 3)
    T = np.arange(300).reshape(100, 3)
    mu0, mu1, mu2, _ = face_measures(X, U, T)
    np.testing.assert_allclose(mu1 / (2 * mu0), 1 / (2 * r), rtol=1e-10)
    np.testing.assert_allclose(mu2, 0.0, atol=1e-15)
    X = np.array([[0, 0, 0], [2.0, 0, 0], [0, 3.0, 0]])
    U = np.tile([0, 0, 1.0], (3, 1))
    mu0, mu1, mu2, muXY = face_measures(X, U, np.array([[0, 1, 2]]))
    assert mu0[0] == pytest.approx(3.0) and mu1[0] == 0 and mu2[0] == 0 and not muXY.any()


def test_anisotropic_trace_is_minus_mean_measure():
    """tr mu^{X,Y} = -mu1 for any triangle and any corner normals (an identity of the closed
    forms: the trace of -muXY/mu0 is 2H, which fixes the sign used for k1, k2)."""
    rng = np.random.default_rng(1)
    X = rng.normal(size=(40, 3))
    U = rng.normal(size=(40, 3))
    U /= np.linalg.norm(U, axis=1)[:, None]
    T = rng.integers(0, 40, size=(80, 3))
    _, mu1, _, muXY = face_measures(X, U, T)
    np.testing.assert_allclose(np.trace(muXY, axis1=1, axis2=2), -mu1, atol=1e-13)


def test_ball_sums_area_of_a_flat_disk():
    """The area measure summed over a ball on a fine flat grid is about pi r^2 (cut faces counted
    by the share of their sub-triangles inside: error well under one ring of faces)."""
    n = 61
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), 0 * x.ravel()], 1)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    T = np.concatenate([np.stack([a, a + n, a + n + 1], 1), np.stack([a, a + n + 1, a + 1], 1)])
    area = 0.5 * np.linalg.norm(np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]), axis=1)
    centre = n * n // 2
    for r in (0.2, 0.5):
        s = ball_sums(V, T, area[:, None], r)[centre, 0]
        assert abs(s - np.pi * r**2) < 0.01 * np.pi * r**2


# --------------------------------------------------------------------------------------------
# the estimator on closed forms


def test_sphere_exact_normals_mean_exact():
    """With the exact normals and field="vertex" the mean curvature mu1 / (2 mu0) is exact for
    any ball, on any triangulation; k1 - k2 (from the anisotropic measure) is small."""
    V, F, N = jittered_sphere(radius=2.0)
    c = _quiet(V, F, normals=N, field="vertex", radius=0.5)
    np.testing.assert_allclose(c.mean, 0.5, atol=1e-12)
    assert (c.k1 - c.k2).max() < 0.02
    c = _quiet(V, F[:, ::-1], normals=-N, field="vertex", radius=0.5)
    np.testing.assert_allclose(c.mean, -0.5, atol=1e-12)


@pytest.mark.parametrize("mean, tol", [("mu1", 0.002), ("anisotropic", 0.015)])
def test_sphere_defaults(mean, tol):
    """Icosphere of radius 2 (level 3), default options: within 0.1 % of 1/r with the mean from
    mu1 (measured 0.0017), within 3 % from the anisotropic measure's eigenvalues alone, which
    err low (measured -0.010 to -0.013)."""
    c = _quiet(SPHERE.vertices, SPHERE.faces, mean=mean)
    assert c.valid.all()
    assert np.abs(c.k1 - 0.5).max() < tol and np.abs(c.k2 - 0.5).max() < tol
    if mean == "anisotropic":
        assert c.k1.max() < 0.5
    assert (c.k1 >= c.k2).all()
    np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(c.d1, c.d2), c.normals, atol=1e-12)


def test_cylinder_and_torus():
    """The ball averages the curvature of a patch: on coarse meshes (the ball's radius, two edges,
    is a third of the radius of curvature here) the gap k1 - k2 shrinks: k1 errs low and k2
    high, by about 0.02 on the cylinder (radius 1) and 0.07-0.09 on the torus (tube radius 1)."""
    c = _quiet(CYLINDER.vertices, CYLINDER.faces)
    inner = ~ct.mesh.adjacency.boundary_vertices(CYLINDER.vertices, CYLINDER.faces)
    z = CYLINDER.vertices[:, 2]
    sel = inner & (np.abs(z - z.mean()) < 0.5 * np.ptp(z))  # away from the open ends
    e1, e2 = (c.k1 - CYLINDER.k1)[sel], (c.k2 - CYLINDER.k2)[sel]
    assert np.abs(e1).max() < 0.025 and np.abs(e2).max() < 0.025
    assert e1.max() < 0 < e2.min()
    assert np.median(np.abs(c.d1[sel, 2])) < 0.01  # d1 along the circles
    c = _quiet(TORUS.vertices, TORUS.faces)
    e1, e2 = c.k1 - TORUS.k1, c.k2 - TORUS.k2
    assert np.abs(e1).mean() < 0.08 and np.abs(e2).mean() < 0.1
    assert e1.mean() < 0 < e2.mean()


def test_plane_zero():
    n = 15
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), 0 * x.ravel()], 1)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    Q = np.stack([a, a + n, a + n + 1, a + 1], 1)
    for F in (Q, np.concatenate([Q[:, [0, 1, 2]], Q[:, [0, 2, 3]]])):
        c = _quiet(V, F)
        assert c.valid.all() and np.abs(c.k1).max() < 1e-12 and np.abs(c.k2).max() < 1e-12


def test_quads_match_their_centroid_fan():
    """A quad mesh runs as the fan of triangles around each quad's centroid: the same result as
    that triangle mesh built explicitly (centroids appended as vertices with the mean normal)."""
    n = 13
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), 0.3 * (x**2 - y**2).ravel()], 1)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    Q = np.stack([a, a + n, a + n + 1, a + 1], 1)
    N = _quiet(V, Q).normals
    N = np.nan_to_num(N)
    cq = _quiet(V, Q, normals=N, field="vertex", radius=0.4)
    C = V[Q].mean(1)
    CN = N[Q].sum(1)
    CN /= np.linalg.norm(CN, axis=1)[:, None]
    c = len(V) + np.arange(len(Q))
    T = np.concatenate([np.stack([Q[:, s], Q[:, (s + 1) % 4], c], 1) for s in range(4)])
    ctri = _quiet(np.concatenate([V, C]), T, normals=np.concatenate([N, CN]), field="vertex", radius=0.4)
    np.testing.assert_allclose(cq.k1, ctri.k1[: len(V)], atol=1e-12)
    np.testing.assert_allclose(cq.k2, ctri.k2[: len(V)], atol=1e-12)
    centre = n * n // 2
    assert abs(cq.k1[centre] - 0.6) < 0.05 and abs(cq.k2[centre] + 0.6) < 0.05


def test_mixed_polygons_match_their_centroid_fan():
    """Triangles stay as they are and a pentagon and quads are fanned around their centroids:
    the same result as the explicit triangle mesh."""
    n = 9
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), 0.4 * (x**2 + 0.5 * y**2).ravel()], 1)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    Q = np.stack([a, a + n, a + n + 1, a + 1], 1)
    split = (i.ravel() + j.ravel()) % 2 == 0  # every other quad as two triangles
    faces = [list(q) for q in Q[~split]]
    faces += [list(q[[0, 1, 2]]) for q in Q[split]] + [list(q[[0, 2, 3]]) for q in Q[split]]
    N = np.nan_to_num(_quiet(V, Q).normals)
    c_mixed = _quiet(V, faces, normals=N, field="vertex", radius=0.5)
    quads = Q[~split]
    C = V[quads].mean(1)
    CN = N[quads].sum(1)
    CN /= np.linalg.norm(CN, axis=1)[:, None]
    c = len(V) + np.arange(len(quads))
    T = np.concatenate([np.stack([quads[:, s], quads[:, (s + 1) % 4], c], 1) for s in range(4)]
                       + [Q[split][:, [0, 1, 2]], Q[split][:, [0, 2, 3]]])
    c_tri = _quiet(np.concatenate([V, C]), T, normals=np.concatenate([N, CN]), field="vertex", radius=0.5)
    np.testing.assert_allclose(c_mixed.k1, c_tri.k1[: len(V)], atol=1e-12)
    np.testing.assert_allclose(c_mixed.k2, c_tri.k2[: len(V)], atol=1e-12)


def test_rigid_motion_renumbering_and_orientation():
    V, F = TORUS.vertices, TORUS.faces
    c0 = _quiet(V, F)
    R = random_rotation(5)
    rng = np.random.default_rng(3)
    perm = rng.permutation(len(V))
    inv = np.argsort(perm)
    V1 = (V @ R.T + np.array([3.0, -1.0, 2.0]))[perm]
    F1 = inv[F][rng.permutation(len(F))]
    F1 = np.roll(F1, 1, axis=1)  # the same faces, starting at another corner
    c1 = _quiet(V1, F1)
    np.testing.assert_allclose(c1.k1[inv], c0.k1, atol=1e-9)
    np.testing.assert_allclose(c1.k2[inv], c0.k2, atol=1e-9)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", c1.d1[inv], c0.d1 @ R.T)), 1.0, atol=1e-6)
    # reversed faces: k1, k2 -> -k2, -k1
    c2 = _quiet(V, F[:, ::-1])
    np.testing.assert_allclose(c2.k1, -c0.k2, atol=1e-9)
    np.testing.assert_allclose(c2.k2, -c0.k1, atol=1e-9)


def test_scaling_k_times_s():
    """k s is invariant under scaling by s, with the default radius (a multiple of the median edge
    length) and with a radius given in length units scaled along."""
    V, F = TORUS.vertices, TORUS.faces
    c0 = _quiet(V, F)
    c1 = _quiet(3.0 * V, F)
    np.testing.assert_allclose(3.0 * c1.k1, c0.k1, atol=1e-9)
    np.testing.assert_allclose(3.0 * c1.k2, c0.k2, atol=1e-9)
    r = default_radius(V, as_polygons(F, len(V)))
    assert r == DEFAULT_RADIUS_EDGES * np.median(np.linalg.norm(np.ptp(V[undirected_edges(as_polygons(F, len(V)))], axis=1), axis=1))
    c2 = _quiet(3.0 * V, F, radius=3.0 * r)
    np.testing.assert_allclose(3.0 * c2.k1, c0.k1, atol=1e-9)


def test_small_closed_piece_has_no_normal():
    """A closed piece of surface inside the ball: its vector areas sum to zero, so the ball's
    normal is undefined: NaN, valid False, reason NO_NORMAL (the other piece is unaffected)."""
    big = ct.surfaces.icosphere(2, 1.0)
    tiny = ct.surfaces.icosphere(0, 0.01)
    V = np.concatenate([big.vertices, tiny.vertices + 3.0])
    F = np.concatenate([big.faces, tiny.faces + len(big.vertices)])
    c = _quiet(V, F, radius=0.3)
    small = np.arange(len(V)) >= len(big.vertices)
    assert c.valid[~small].all() and not c.valid[small].any()
    assert (c.reason[small] == ct.Reason.NO_NORMAL).all()
    assert np.isnan(c.k1[small]).all()


@pytest.mark.parametrize(
    "options, match",
    [
        ({"radius": 0.0}, "radius"),
        ({"radius": -1.0}, "radius"),
        ({"radius": float("nan")}, "radius"),
        ({"radius": "1"}, "radius"),
        ({"field": "gradient"}, "field"),
        ({"mean": "trace"}, "mean"),
    ],
)
def test_bad_options(options, match):
    with pytest.raises(ValueError, match=match):
        _quiet(SPHERE.vertices, SPHERE.faces, **options)


# --------------------------------------------------------------------------------------------
# convergence on marching-cubes surfaces


AXES = np.array([1.0, 0.7, 0.5])


def _ellipsoid_isosurface(n, kind):
    """The ellipsoid (1, 0.7, 0.5) through marching cubes on n^3 nodes over [-1.2, 1.2]^3: level 0
    of the smooth field or level 0.5 of the 0/1 mask. Returns (V, F, voxel)."""
    t = np.linspace(-1.2, 1.2, n)
    h = t[1] - t[0]
    x, y, z = np.meshgrid(t, t, t, indexing="ij")
    g = (x / AXES[0]) ** 2 + (y / AXES[1]) ** 2 + (z / AXES[2]) ** 2 - 1.0
    A = np.diag([h, h, h, 1.0])
    A[:3, 3] = -1.2
    V, F = isosurface(-g, 0.0, affine=A) if kind == "smooth" else isosurface((g < 0).astype(float), 0.5, affine=A)
    return V, F, h


def _ellipsoid_truth(V):
    """Exact mean and Gaussian curvature at the closest point of the ellipsoid: x_i = a_i^2 p_i /
    (a_i^2 + t), t found by bisection (the root above -min a_i^2)."""
    a2 = AXES**2
    lo = np.full(len(V), -a2.min() * (1 - 1e-12))
    hi = np.full(len(V), 10.0)
    for _ in range(200):
        t = 0.5 * (lo + hi)
        f = (a2 * V**2 / (a2 + t[:, None]) ** 2).sum(1) - 1.0
        lo, hi = np.where(f > 0, t, lo), np.where(f > 0, hi, t)
    Q = a2 * V / (a2 + 0.5 * (lo + hi)[:, None])
    _, K = implicit_curvature(2 * Q / a2, np.broadcast_to(np.diag(2 / a2), (len(Q), 3, 3)))
    w = np.sort(np.linalg.eigvalsh(K), axis=1)  # 0 along the normal, then k2 <= k1 (all > 0)
    return 0.5 * (w[:, 1] + w[:, 2]), w[:, 1] * w[:, 2]


def _errors(c, V):
    H, K = _ellipsoid_truth(V)
    rel = lambda est, ex: float(np.sqrt(np.mean((est - ex) ** 2) / np.mean(ex**2)))
    return rel(0.5 * (c.k1 + c.k2), H), rel(c.k1 * c.k2, K)


# (kind, radius in voxels): the best multiple per kind (docs/methods.md)
CASES = [("smooth", 2.0), ("mask", 6.0)]


@pytest.mark.parametrize("kind, voxels", CASES)
def test_ellipsoid_isosurface_error_falls(kind, voxels):
    """Relative RMS errors of H and K from k1, k2 fall from 40 to 80 grid nodes, on the smooth
    field and on the binary mask (where fixed-ring methods get worse), at a radius fixed in voxels.
    Measured: smooth 0.037/0.070 -> 0.010/0.019; mask 0.173/0.317 -> 0.066/0.122."""
    errs = []
    for n in (40, 80):
        V, F, h = _ellipsoid_isosurface(n, kind)
        c = _quiet(V, F, radius=voxels * h)
        assert c.valid.all()
        errs.append(_errors(c, V))
    (h40, k40), (h80, k80) = errs
    assert h80 < 0.6 * h40 and k80 < 0.6 * k40
    assert h80 < {"smooth": 0.015, "mask": 0.08}[kind] and k80 < {"smooth": 0.03, "mask": 0.15}[kind]


@pytest.mark.slow
@pytest.mark.parametrize("kind, voxels", CASES)
def test_ellipsoid_isosurface_error_falls_to_160(kind, voxels):
    """The issue's targets at 160 nodes: smooth at most 0.7x libigl's 0.011 / 0.022, the mask
    H <= 0.06 and K <= 0.12. Measured: smooth 0.0036/0.0061, mask 0.033/0.066."""
    errs = []
    for n in (80, 160):
        V, F, h = _ellipsoid_isosurface(n, kind)
        errs.append(_errors(_quiet(V, F, radius=voxels * h), V))
    (h80, k80), (h160, k160) = errs
    assert h160 < h80 and k160 < k80
    if kind == "smooth":
        assert h160 <= 0.7 * 0.011 and k160 <= 0.7 * 0.022
    else:
        assert h160 <= 0.06 and k160 <= 0.12


def test_mask_falls_where_quadric_rises():
    """On the binary mask the fixed-ring quadric fit gets worse with resolution; corrected at a
    radius in voxels gets better (40 -> 80 nodes)."""
    q, c = [], []
    for n in (40, 80):
        V, F, h = _ellipsoid_isosurface(n, "mask")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ct.MeshWarning)
            q.append(_errors(ct.curvature(V, F, method="quadric", rings=3), V)[0])
        c.append(_errors(_quiet(V, F, radius=6 * h), V)[0])
    assert q[1] > q[0] and c[1] < c[0] and c[1] < q[1] / 10


@pytest.mark.slow
def test_t1_template_isosurface():
    """nilearn's MNI152 T1 template (1 mm), level 0.5, the radius of `isosurface --curvature`
    (3 voxels): at most 0.05 % of the vertices above 5/mm, p99 of max(|k1|, |k2|) at most 1/mm.
    Measured: 0.003 %, p99 0.58/mm (taubin: 1.43 %, 7.1/mm)."""
    nilearn = pytest.importorskip("nilearn.datasets")
    img = nilearn.load_mni152_template()
    V, F = isosurface(np.asarray(img.get_fdata(), float), 0.5, affine=img.affine)
    c = _quiet(V, F, radius=3.0)
    m = np.maximum(np.abs(c.k1), np.abs(c.k2))[c.valid]
    assert np.mean(m > 5) <= 0.0005
    assert np.percentile(m, 99) <= 1.0
    # the invalid vertices are those of closed pieces smaller than the ball
    assert (c.reason[~c.valid] == ct.Reason.NO_NORMAL).mean() > 0.9


# --------------------------------------------------------------------------------------------
# the compiled passes against a straightforward implementation


def _reference(V, F, N, radius, field, mean):
    """The estimator written plainly: numpy measures per face, a Python walk per vertex with
    the 16-centroid share test, numpy for the rest. Triangles only."""
    T = np.asarray(F, dtype=np.int64)
    n = len(V)
    faces_of = [[] for _ in range(n)]
    for f, t in enumerate(T):
        for c in t:
            faces_of[c].append(f)
    samples = []
    for i in range(4):
        for j in range(4 - i):
            for down in range(2):
                if not (down == 1 and i + j == 3):
                    samples.append(((i + (1.0 + down) / 3.0) / 4, (j + (1.0 + down) / 3.0) / 4))

    def share(f, x):
        a, b, q = V[T[f]] - x
        if max(a @ a, b @ b, q @ q) <= radius**2:
            return 1.0
        p = [s * a + t * b + (1 - s - t) * q for s, t in samples]
        return sum(v @ v <= radius**2 for v in p) / 16

    def ball(v, values):
        out, seen, todo, seen_f = np.zeros(values.shape[1]), {v}, [v], set()
        while todo:
            w = todo.pop(0)
            for f in faces_of[w]:
                if f in seen_f:
                    continue
                seen_f.add(f)
                out += share(f, V[v]) * values[f]
                for u in T[f]:
                    if u not in seen:
                        seen.add(u)
                        if (V[u] - V[v]) @ (V[u] - V[v]) <= radius**2:
                            todo.append(u)
        return out

    def measures(U):
        x0, x1, x2 = (V[T[:, c]] for c in range(3))
        u0, u1, u2 = (U[T[:, c]] for c in range(3))
        ubar = (u0 + u1 + u2) / 3.0
        e1, e2 = x1 - x0, x2 - x0
        mu0 = 0.5 * np.einsum("ij,ij->i", ubar, np.cross(e1, e2))
        w = np.cross(u2 - u1, x0) + np.cross(u0 - u2, x1) + np.cross(u1 - u0, x2)
        mu1 = 0.5 * np.einsum("ij,ij->i", ubar, w)
        muXY = 0.5 * (np.cross(e1, ubar)[:, :, None] * (u2 - u0)[:, None, :] - np.cross(e2, ubar)[:, :, None] * (u1 - u0)[:, None, :])
        return np.column_stack([mu0, mu1, muXY.reshape(-1, 9)])

    U = N
    if field == "ball":
        va = 0.5 * np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
        s = np.array([ball(v, va) for v in range(n)])
        U = s / np.linalg.norm(s, axis=1)[:, None]
    S = np.array([ball(v, measures(U)) for v in range(n)])
    A = -S[:, 2:].reshape(-1, 3, 3) / S[:, 0, None, None]
    A = 0.5 * (A + np.swapaxes(A, 1, 2))
    # restricted to the tangent plane: any orthonormal basis of it
    t1 = np.cross(U, np.where(np.abs(U[:, :1]) < 0.6, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]]))
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    B = np.stack([t1, np.cross(U, t1)], axis=2)  # (n, 3, 2)
    w, vec = np.linalg.eigh(np.swapaxes(B, 1, 2) @ A @ B)
    k1, k2 = w[:, 1], w[:, 0]
    if mean == "mu1":
        H = S[:, 1] / (2 * S[:, 0])
        k1, k2 = H + 0.5 * (k1 - k2), H - 0.5 * (k1 - k2)
    return U, k1, k2, np.einsum("nij,nj->ni", B, vec[:, :, 1])


@pytest.mark.parametrize("field", ["ball", "vertex"])
@pytest.mark.parametrize("mean", ["mu1", "anisotropic"])
def test_matches_a_straightforward_implementation(field, mean):
    """A jittered icosphere (its edge lengths and valences uneven), at the default radius and at
    twice it: normals, k1, k2 and d1 (up to sign) as the plain implementation gives them."""
    s = ct.surfaces.icosphere(level=2, radius=1.5)
    rng = np.random.default_rng(4)
    V = s.vertices + 0.02 * rng.normal(size=s.vertices.shape)
    F = s.faces
    N = np.nan_to_num(_quiet(V, F).normals)  # area-weighted vertex normals
    P = as_polygons(F, len(V))
    for radius in (default_radius(V, P), 2 * default_radius(V, P)):
        c = _quiet(V, F, normals=N, radius=radius, field=field, mean=mean)
        U, k1, k2, d1 = _reference(V, F, N, radius, field, mean)
        assert c.valid.all()
        np.testing.assert_allclose(c.normals, U, atol=1e-12)
        np.testing.assert_allclose(c.k1, k1, atol=1e-11)
        np.testing.assert_allclose(c.k2, k2, atol=1e-11)
        np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", c.d1, d1)), 1.0, atol=1e-8)


def test_kept_balls_and_thread_count_change_nothing(monkeypatch):
    """The second pass sums the balls kept from the first or walks them again (when they do not
    fit in the buffer), on one thread or two: the same bits."""
    import numba

    from curvtensor.estimators import corrected
    from curvtensor.mesh import topology

    monkeypatch.setattr(topology, "SERIAL_BELOW", 0)  # small meshes would run on one thread
    V, F = ct.surfaces.torus(40).vertices, ct.surfaces.torus(40).faces
    runs = []
    for kept, threads in ((corrected.KEPT_PER_VERTEX, 2), (0, 2), (5, 2), (corrected.KEPT_PER_VERTEX, 1), (5, 1)):
        monkeypatch.setattr(corrected, "KEPT_PER_VERTEX", kept)
        before = numba.get_num_threads()
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        try:
            runs.append(_quiet(V, F, radius=3 * default_radius(V, as_polygons(F, len(V)))))
        finally:
            numba.set_num_threads(before)
    for c in runs[1:]:
        for name in ("k1", "k2", "d1", "normals"):
            np.testing.assert_array_equal(getattr(c, name), getattr(runs[0], name))


def test_default_radius_weights_each_vertex_alike():
    """On a fan of valence d the plain median edge would be half a spoke; each vertex weighing
    alike, it is a rim edge. Where all valences are equal it is the plain median over the edges."""
    d = 1000
    t = 2 * np.pi * np.arange(d) / d
    V = np.concatenate([[[0.0, 0.0, 0.5]], np.column_stack([np.cos(t), np.sin(t), np.zeros(d)])])
    rim = np.arange(1, d + 1)
    F = np.column_stack([np.zeros(d, dtype=np.int64), rim, np.roll(rim, -1)])
    rim_edge = 2 * np.sin(np.pi / d)
    np.testing.assert_allclose(default_radius(V, as_polygons(F, len(V))), DEFAULT_RADIUS_EDGES * rim_edge, rtol=1e-12)
    for s in (ct.surfaces.torus(30, m=17), ct.surfaces.torus(12, m=40)):  # every vertex of valence 6
        P = as_polygons(s.faces, len(s.vertices))
        E = undirected_edges(P)
        L = np.linalg.norm(s.vertices[E[:, 1]] - s.vertices[E[:, 0]], axis=1)
        assert (np.bincount(E.ravel()) == 6).all()
        assert default_radius(s.vertices, P) == DEFAULT_RADIUS_EDGES * np.median(L)


def test_a_ball_holding_no_centroid_takes_the_barycentric_cell():
    """On a fan of long thin faces the default ball (two rim edges) holds no centroid of the
    subdivision of any face, at the apex and on the rim: those vertices take a third of each of
    their faces, H = sum mu1 / (2 sum mu0) over their faces (with the normals given)."""
    d = 400
    t = 2 * np.pi * np.arange(d) / d
    V = np.concatenate([[[0.0, 0.0, 0.5]], np.column_stack([np.cos(t), 0.8 * np.sin(t), np.zeros(d)])])
    rim = np.arange(1, d + 1)
    F = np.column_stack([np.zeros(d, dtype=np.int64), rim, np.roll(rim, -1)])
    N = np.nan_to_num(_quiet(V, F).normals)
    c = _quiet(V, F, normals=N, field="vertex", mean="mu1")
    assert c.valid.all()
    mu0, mu1, _, _ = face_measures(V, N, F)
    for v in (0, 1, 17, d):
        star = (F == v).any(axis=1)
        np.testing.assert_allclose(0.5 * (c.k1[v] + c.k2[v]), mu1[star].sum() / (2 * mu0[star].sum()), rtol=1e-12)
    assert _quiet(V, F).valid.all()  # field="ball": the normal of the cell


def test_default_radius_is_the_vertex_weighted_median_edge():
    """Against the rule written with numpy (edges, weights 1 / deg a + 1 / deg b, a sort and a
    cumulated sum), on meshes of uneven valence: an icosphere (valences 5 and 6), a
    marching-cubes surface, a quad grid with a boundary."""
    V, F, _ = _ellipsoid_isosurface(30, "smooth")
    ico = ct.surfaces.icosphere(level=3)
    n = 9
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1.3, n), indexing="ij")
    G = np.stack([x.ravel(), y.ravel(), 0.2 * (x**2).ravel()], 1)
    a = (np.arange(n - 1)[:, None] * n + np.arange(n - 1)).ravel()
    Q = [list(q) for q in np.stack([a, a + n, a + n + 1, a + 1], 1)[1:]] + [[0, n, n + 1, 1]]
    for V_, F_ in ((V, F), (ico.vertices, ico.faces), (G, Q)):
        P = as_polygons(F_, len(V_))
        E = undirected_edges(P)
        L = np.linalg.norm(V_[E[:, 1]] - V_[E[:, 0]], axis=1)
        deg = np.bincount(E.ravel(), minlength=len(V_)).astype(float)
        w = 1 / deg[E[:, 0]] + 1 / deg[E[:, 1]]
        order = np.argsort(L, kind="stable")
        cum = np.cumsum(w[order])
        k = int(np.searchsorted(cum, 0.5 * cum[-1] * (1 - 1e-9)))
        median = L[order[k]]
        if abs(cum[k] - 0.5 * cum[-1]) <= 1e-9 * cum[-1]:
            median = 0.5 * (median + L[order[k + 1]])
        assert default_radius(V_, P) == DEFAULT_RADIUS_EDGES * median
