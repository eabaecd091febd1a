"""The paper's estimator (Section 4): against an independent per-vertex implementation, closed
forms, and the invariances a curvature estimate must have."""

import numpy as np
import pytest

import curvtensor as ct
from curvtensor.estimators.taubin import principal
from curvtensor.mesh.polygons import as_polygons, as_vertices
from curvtensor.studies.accuracy import tensor_error
from curvtensor import surfaces


def reference_taubin(vertices, faces):
    """Section 4 read literally, one vertex at a time, with numpy's eigen-solver.

    Neighbour sets V^i and shared-face weights are built explicitly, the tangent minor is taken
    in a basis from an SVD and diagonalized by ``np.linalg.eigh`` — nothing shared with the
    library's kernels (face-by-face accumulation, Householder, Givens).
    """
    V = np.asarray(vertices, dtype=float)
    faces = [list(f) for f in faces]
    n = len(V)

    def vector_area(f):
        p = V[f]
        return 0.5 * sum(np.cross(p[a] - p[0], p[a + 1] - p[0]) for a in range(1, len(f) - 1))

    areas = [vector_area(f) for f in faces]
    normals = np.zeros((n, 3))
    weights = [dict() for _ in range(n)]
    for f, A in zip(faces, areas):
        for i in f:
            normals[i] += A
            for j in f:
                if j != i:
                    weights[i][j] = weights[i].get(j, 0.0) + np.linalg.norm(A)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    out = {k: np.full(n, np.nan) for k in ("k1", "k2")}
    out["tensor"] = np.full((n, 3, 3), np.nan)
    out["d1"] = np.full((n, 3), np.nan)
    out["d2"] = np.full((n, 3), np.nan)
    for i in range(n):
        N = normals[i]
        total = sum(weights[i].values())
        M = np.zeros((3, 3))
        for j, w in weights[i].items():
            d = V[j] - V[i]
            kappa = -2.0 * N @ d / (d @ d)  # library sign: the paper's kappa_ij negated
            t = d - (N @ d) * N
            T = t / np.linalg.norm(t)
            M += (w / total) * kappa * np.outer(T, T)
        basis = np.linalg.svd(N[None, :])[2][1:].T  # (3, 2): the tangent plane
        m, vecs = np.linalg.eigh(basis.T @ M @ basis)  # ascending
        out["tensor"][i] = M
        out["k1"][i] = 3 * m[1] - m[0]
        out["k2"][i] = 3 * m[0] - m[1]
        out["d1"][i] = basis @ vecs[:, 1]
        out["d2"][i] = basis @ vecs[:, 0]
    out["normals"] = normals
    return out


def quad_patch(n=7, h=lambda x, y: 0.3 * x * x - 0.2 * y * y + 0.1 * x * y):
    """A graph z = h(x, y) over [-1, 1]^2 as an n x n grid of quads (counter-clockwise from +z)."""
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    V = np.column_stack([x.ravel(), y.ravel(), h(x, y).ravel()])
    idx = np.arange(n * n).reshape(n, n)
    F = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], axis=-1).reshape(-1, 4)
    return V, F


def mixed_patch():
    """Quads, some split into triangles, and one pentagon: mixed polygons."""
    V, F = quad_patch(6)
    faces = []
    for q, face in enumerate(F.tolist()):
        if q % 3 == 0:
            faces += [face[:3], [face[0], face[2], face[3]]]
        else:
            faces.append(face)
    # a pentagon: quad 1 gets a fifth vertex in the middle of its boundary edge (d, a)
    a, b, c, d = F[1]
    V = np.vstack([V, 0.5 * (V[d] + V[a]) + [-0.01, 0, 0.01]])
    faces[faces.index(F[1].tolist())] = [a, b, c, d, len(V) - 1]
    return V, faces


def jittered_sphere(level=2, seed=1):
    s = surfaces.icosphere(level)
    rng = np.random.default_rng(seed)
    V = s.vertices + 0.02 * rng.standard_normal(s.vertices.shape)
    return V, s.faces


MESHES = {
    "closed icosphere": lambda: (surfaces.icosphere(2).vertices, surfaces.icosphere(2).faces),
    "closed torus": lambda: (surfaces.torus(12).vertices, surfaces.torus(12).faces),
    "open saddle": lambda: (surfaces.saddle(9).vertices, surfaces.saddle(9).faces),
    "quads": quad_patch,
    "mixed polygons": mixed_patch,
    "irregular": jittered_sphere,
}


def same_line(a, b):
    """|cos| of the angle between row vectors: 1 when they span the same line."""
    return np.abs(np.einsum("ij,ij->i", a, b))


@pytest.mark.parametrize("name", MESHES)
def test_agrees_with_reference_to_roundoff(name):
    V, F = MESHES[name]()
    c = ct.curvature(V, F)
    ref = reference_taubin(V, F)
    scale = np.abs(ref["k1"]).max() + np.abs(ref["k2"]).max()
    assert c.valid.all()
    np.testing.assert_allclose(c.normals, ref["normals"], atol=1e-12)
    np.testing.assert_allclose(c.tensor, ref["tensor"], atol=1e-12 * scale)
    np.testing.assert_allclose(c.k1, ref["k1"], atol=1e-11 * scale)
    np.testing.assert_allclose(c.k2, ref["k2"], atol=1e-11 * scale)
    # directions: compare only where the eigenvalues are well separated
    separated = (ref["k1"] - ref["k2"]) > 1e-6 * scale
    assert separated.sum() > len(V) // 2
    assert same_line(c.d1, ref["d1"])[separated].min() > 1 - 1e-9
    assert same_line(c.d2, ref["d2"])[separated].min() > 1 - 1e-9


@pytest.mark.parametrize("radius", [0.01, 0.5, 1.0, 3.0, 250.0])
def test_sphere_curvature_is_inverse_radius(radius):
    s = surfaces.icosphere(3, radius=radius)
    c = ct.curvature(s.vertices, s.faces)
    # Vertices on the sphere and near-radial normals: every kappa_ij is 1/r, so the trace of
    # M~ and the mean curvature are exact but for the normal's error, which can only lower them
    # (a tilted normal shortens N.(v_j - v_i) to second order)...
    assert np.all(c.mean * radius <= 1.0 + 1e-9) and np.all(c.mean * radius > 0.99)
    # ...while k1 and k2 spread around 1/r because the neighbour directions are not evenly
    # spread (the 3/8-1/8 relation of equations (3)-(4) assumes they are).
    assert np.all(c.k1 * radius >= 0.99) and np.all(c.k2 * radius <= 1.0 + 1e-9)
    assert np.abs(c.k1 * radius - 1).max() < 0.25
    assert (c.k2 > 0).all()


def test_icosahedron_is_exact():
    s = surfaces.icosphere(0)
    c = ct.curvature(s.vertices, s.faces)
    np.testing.assert_allclose(c.k1, 1.0, atol=1e-14)
    np.testing.assert_allclose(c.k2, 1.0, atol=1e-14)
    # M~ of a unit sphere with outward normals: (I - N N^t) / 2
    expected = 0.5 * (np.eye(3) - np.einsum("ni,nj->nij", c.normals, c.normals))
    np.testing.assert_allclose(c.tensor, expected, atol=1e-14)


def test_flipped_orientation_flips_signs():
    s = surfaces.icosphere(2, radius=2.0)
    out = ct.curvature(s.vertices, s.faces)
    inward = ct.curvature(s.vertices, s.faces[:, ::-1])
    np.testing.assert_allclose(inward.normals, -out.normals, atol=1e-15)
    np.testing.assert_allclose(inward.k1, -out.k2, atol=1e-13)
    np.testing.assert_allclose(inward.k2, -out.k1, atol=1e-13)
    np.testing.assert_allclose(inward.tensor, -out.tensor, atol=1e-13)
    np.testing.assert_allclose(inward.mean, -out.mean, atol=1e-13)
    np.testing.assert_allclose(inward.gaussian, out.gaussian, atol=1e-12)
    assert (out.k2 > 0).all() and (inward.k1 < 0).all()


def _cylinder_grid_closed_form(r, alpha, h):
    """The paper's estimate, worked out by hand, at an interior vertex of `surfaces.cylinder`'s
    grid (radius r, angular step alpha, axial step h, main diagonals).

    The vertex (r, 0, 0) has six neighbours: (+-alpha, 0), (0, +-h) and (+-alpha, +-h) with equal
    signs. Its six triangles are halves of planar c x h rectangles (c = 2 r sin(alpha/2)), all of
    area c h / 2, and each edge borders two of them: every w_ij = 1/6. Three face normals lean by
    +alpha/2, three by -alpha/2: N = (1, 0, 0). With kappa_ij = 2 N.(v_i - v_j) / |v_j - v_i|^2
    (library sign) and T_ij the unit tangent projection of v_j - v_i, in the tangent basis (y, z):
    the (+-alpha, 0) pair gives kappa = 1/r along y, the (0, +-h) pair kappa = 0, and the
    diagonal pair kappa_d = 2 r (1 - cos alpha) / (2 r^2 (1 - cos alpha) + h^2) along
    t = (r sin alpha, h) / |.|. So M = (1/3) (e_y e_y^t / r + kappa_d t t^t), and equation (5)
    gives k1 = 3 m1 - m2, k2 = 3 m2 - m1 from its eigenvalues m1 >= m2.

    Returns k1, k2 and d2 (a unit vector in the (y, z) plane, sign arbitrary).
    """
    kd = 2 * r * (1 - np.cos(alpha)) / (2 * r * r * (1 - np.cos(alpha)) + h * h)
    t = np.array([r * np.sin(alpha), h]) / np.hypot(r * np.sin(alpha), h)
    M = (np.diag([1 / r, 0.0]) + kd * np.outer(t, t)) / 3
    (m2, m1), vec = np.linalg.eigh(M)
    return 3 * m1 - m2, 3 * m2 - m1, np.array([0.0, *vec[:, 0]])


def test_cylinder_matches_the_hand_derived_estimate_and_orders_k1_above_k2():
    s = surfaces.cylinder(48, 24, radius=2.0, height=4.0)
    c = ct.curvature(s.vertices, s.faces)
    interior = np.abs(s.vertices[:, 2] - s.vertices[:, 2].mean()) < 1.0
    assert (c.k1 >= c.k2).all()
    # Outward normals: exact k1 = +1/r = 0.5 around, k2 = 0 along the axis. On this grid of long
    # thin triangles the neighbour directions are far from evenly spread, and the paper's
    # closed-form 3/8-1/8 relation overestimates k1 (0.7555) and pushes k2 below zero (-0.1909):
    # the estimator must give exactly that, at every interior vertex (they all see the same ring).
    k1, k2, d2 = _cylinder_grid_closed_form(2.0, 2 * np.pi / 48, 4.0 / 23)
    assert k1 == pytest.approx(0.75545, abs=1e-5) and k2 == pytest.approx(-0.19095, abs=1e-5)
    np.testing.assert_allclose(c.k1[interior], k1, rtol=1e-12)
    np.testing.assert_allclose(c.k2[interior], k2, rtol=1e-12)
    np.testing.assert_allclose(c.normals[interior], s.normals[interior], atol=1e-12)
    # d2 in the local frame (radial, around, axis) of each vertex: tilted off the axis by the
    # triangles' diagonals (13.4 degrees on this grid)
    t = np.arctan2(s.vertices[interior, 1], s.vertices[interior, 0])
    around = np.stack([-np.sin(t), np.cos(t), 0 * t], 1)
    local = np.stack([np.einsum("ij,ij->i", c.d2[interior], around), c.d2[interior, 2]], 1)
    np.testing.assert_allclose(np.abs(local @ d2[1:]), 1.0, atol=1e-12)
    assert np.degrees(np.arccos(abs(d2[2]))) == pytest.approx(13.4, abs=0.05)
    # the tensor's direction, which the paper's error measures, stays close
    assert tensor_error(s.tensor, c.tensor)[interior].max() < 0.06


def test_saddle_signs():
    """z = x^2 - y^2 with the normal towards +z: at the origin the surface bends towards the
    normal along x (k = -2) and away from it along y (k = +2).

    On a square grid of quads the centre has 4 axis neighbours (each in 2 faces, kappa = -+2)
    and 4 diagonal ones (each in 1 face, kappa = 0), so M~ = diag(-2/3, 2/3) in (x, y) and
    equation (5) gives k = -+8/3: the paper's relation (3)-(4) assumes evenly spread directions.
    The directions and the signs are exact.
    """
    V, F = quad_patch(21, h=lambda x, y: x * x - y * y)
    V[:, :2] *= 0.05  # a small patch: the curvature at the centre is nearly the limit
    V[:, 2] = V[:, 0] ** 2 - V[:, 1] ** 2
    c = ct.curvature(V, F)
    centre = int(np.argmin(np.linalg.norm(V[:, :2], axis=1)))
    assert c.normals[centre] @ [0, 0, 1] > 1 - 1e-12
    assert c.k1[centre] == pytest.approx(8 / 3, rel=1e-4)
    assert c.k2[centre] == pytest.approx(-8 / 3, rel=1e-4)
    assert abs(c.d1[centre] @ [0, 1, 0]) > 1 - 1e-12  # bends away from +z along y
    assert abs(c.d2[centre] @ [1, 0, 0]) > 1 - 1e-12
    m1, m2 = c.d1[centre] @ c.tensor[centre] @ c.d1[centre], c.d2[centre] @ c.tensor[centre] @ c.d2[centre]
    assert m1 == pytest.approx(2 / 3, rel=1e-4) and m2 == pytest.approx(-2 / 3, rel=1e-4)


def test_plane_has_zero_curvature():
    V, F = quad_patch(6, h=lambda x, y: 0.0 * x)
    R = _rotation(0.3, 1.1, -0.4)
    c = ct.curvature(V @ R.T + [1, 2, 3], F)
    assert np.abs(c.k1).max() < 1e-12 and np.abs(c.k2).max() < 1e-12
    np.testing.assert_allclose(np.abs(c.normals @ R[:, 2]), 1.0, atol=1e-12)


def _rotation(a, b, c):
    def rx(t):
        return np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])

    def rz(t):
        return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])

    return rz(a) @ rx(b) @ rz(c)


def test_invariant_under_rigid_motion_and_renumbering():
    V, F = jittered_sphere(2, seed=3)
    c = ct.curvature(V, F)
    R = _rotation(0.7, -1.3, 2.1)
    moved = ct.curvature(V @ R.T + [10.0, -4.0, 3.0], F)
    np.testing.assert_allclose(moved.k1, c.k1, atol=1e-9)
    np.testing.assert_allclose(moved.k2, c.k2, atol=1e-9)
    np.testing.assert_allclose(moved.normals, c.normals @ R.T, atol=1e-10)
    assert same_line(moved.d1, c.d1 @ R.T).min() > 1 - 1e-8
    np.testing.assert_allclose(moved.tensor, R @ c.tensor @ R.T, atol=1e-9)
    perm = np.random.default_rng(0).permutation(len(V))
    inverse = np.argsort(perm)
    renumbered = ct.curvature(V[perm], inverse[F][np.random.default_rng(1).permutation(len(F))])
    np.testing.assert_allclose(renumbered.k1, c.k1[perm], atol=1e-12)
    np.testing.assert_allclose(renumbered.k2, c.k2[perm], atol=1e-12)


@pytest.mark.parametrize("s", [1e-3, 0.5, 7.0, 1e4])
def test_scaling_by_s_divides_curvature_by_s(s):
    V, F = jittered_sphere(2, seed=4)
    c = ct.curvature(V, F)
    scaled = ct.curvature(V * s, F)
    np.testing.assert_allclose(scaled.k1 * s, c.k1, rtol=1e-10)
    np.testing.assert_allclose(scaled.k2 * s, c.k2, rtol=1e-10)
    np.testing.assert_allclose(scaled.gaussian * s * s, c.gaussian, rtol=1e-9)


def test_frames_are_orthonormal_and_right_handed():
    c = ct.curvature(*jittered_sphere(2, seed=5))
    for a, b in [(c.d1, c.d1), (c.d2, c.d2), (c.normals, c.normals)]:
        np.testing.assert_allclose(np.einsum("ij,ij->i", a, b), 1.0, atol=1e-12)
    for a, b in [(c.d1, c.d2), (c.d1, c.normals), (c.d2, c.normals)]:
        assert np.abs(np.einsum("ij,ij->i", a, b)).max() < 1e-12
    np.testing.assert_allclose(np.cross(c.d1, c.d2), c.normals, atol=1e-12)


def test_tensor_is_symmetric_with_the_normal_as_null_vector_and_equation_5():
    c = ct.curvature(*jittered_sphere(2, seed=6))
    np.testing.assert_array_equal(c.tensor, np.transpose(c.tensor, (0, 2, 1)))
    assert np.abs(np.einsum("nij,nj->ni", c.tensor, c.normals)).max() < 1e-12
    m1 = np.einsum("ni,nij,nj->n", c.d1, c.tensor, c.d1)
    m2 = np.einsum("ni,nij,nj->n", c.d2, c.tensor, c.d2)
    np.testing.assert_allclose(c.k1, 3 * m1 - m2, atol=1e-12)
    np.testing.assert_allclose(c.k2, 3 * m2 - m1, atol=1e-12)
    assert np.abs(np.einsum("ni,nij,nj->n", c.d1, c.tensor, c.d2)).max() < 1e-12


@pytest.mark.parametrize("normal", [[1, 0, 0], [-1, 0, 0], [0, 0, 1], [-1, 1e-9, 0], [0.6, -0.8, 0]])
def test_householder_both_signs_and_near_axis_normals(normal):
    """The sign rule of W = (E1 +- N)/|E1 +- N| keeps the reflection well defined for normals
    along +E1 and -E1 alike."""
    N = np.array(normal, float)
    N /= np.linalg.norm(N)
    A = np.linalg.svd(N[None, :])[2][1:]  # tangent basis (2, 3)
    M = A.T @ np.diag([0.7, -0.2]) @ A
    k1, k2, d1, d2 = principal(M[None].copy(), N[None].copy())
    assert k1[0] == pytest.approx(3 * 0.7 + 0.2) and k2[0] == pytest.approx(-0.6 - 0.7)
    assert abs(d1[0] @ A[0]) == pytest.approx(1.0)
    assert abs(d1[0] @ N) < 1e-12 and abs(d2[0] @ N) < 1e-12


def test_own_normals_are_used_and_normalized():
    s = surfaces.icosphere(2)
    exact = ct.curvature(s.vertices, s.faces, normals=3.0 * s.normals)
    np.testing.assert_allclose(exact.normals, s.normals, atol=1e-15)
    # exact radial normals: every kappa_ij is exactly 1 on the unit sphere
    np.testing.assert_allclose(exact.mean, 1.0, atol=1e-12)
    flipped = ct.curvature(s.vertices, s.faces, normals=-s.normals)
    np.testing.assert_allclose(flipped.mean, -1.0, atol=1e-12)


def test_own_normals_with_zero_rows_mark_vertices_invalid():
    s = surfaces.icosphere(1)
    N = s.normals.copy()
    N[[3, 7]] = 0.0
    with pytest.warns(ct.MeshWarning, match="2 no normal"):
        c = ct.curvature(s.vertices, s.faces, normals=N)
    assert (~c.valid).sum() == 2 and not c.valid[3] and not c.valid[7]
    assert c.reason[3] == ct.Reason.NO_NORMAL
    assert np.isnan(c.k1[3]) and np.isnan(c.tensor[7]).all() and np.isfinite(c.k1[c.valid]).all()


def test_wrong_normals_shape_is_an_error():
    s = surfaces.icosphere(1)
    with pytest.raises(ct.MeshError, match="normals must have the shape"):
        ct.curvature(s.vertices, s.faces, normals=s.normals[:-1])
    with pytest.raises(ValueError, match="normals must be one of"):
        ct.curvature(s.vertices, s.faces, normals="bogus")


def test_unknown_method_is_an_error():
    s = surfaces.icosphere(0)
    with pytest.raises(ValueError, match="method must be one of"):
        ct.curvature(s.vertices, s.faces, method="nope")


def test_quad_diagonals_are_neighbours():
    """In a polygon every vertex neighbours every other: a quad's diagonal counts (the paper's
    'trivial extension'), so splitting quads into triangles changes the estimate."""
    V, F = quad_patch(5)
    quads = ct.curvature(V, F)
    ref = reference_taubin(V, F)
    np.testing.assert_allclose(quads.k1, ref["k1"], atol=1e-12)
    tris = ct.curvature(V, np.concatenate([F[:, :3], F[:, [0, 2, 3]]]))
    assert np.abs(quads.k1 - tris.k1).max() > 1e-3


def test_input_arrays_are_untouched_and_outputs_frozen():
    s = surfaces.icosphere(1)
    V, F = s.vertices.astype(np.float32), s.faces.astype(np.int32)
    V0, F0 = V.copy(), F.copy()
    c = ct.curvature(V, F)
    np.testing.assert_array_equal(V, V0)
    np.testing.assert_array_equal(F, F0)
    assert c.k1.dtype == np.float64 and c.valid.dtype == bool
    with pytest.raises(ValueError):
        c.k1[0] = 1.0


def test_linear_validation_path_helpers():
    s = surfaces.icosphere(0)
    V = as_vertices(s.vertices)
    P = as_polygons(s.faces, len(V))
    assert P.size == 3 and P.n_faces == 20 and V.flags.c_contiguous


def test_taubin_takes_no_options():
    s = surfaces.icosphere(0)
    with pytest.raises(ValueError, match="method 'taubin' has no option 'rings'; it takes none"):
        ct.curvature(s.vertices, s.faces, rings=2)
    assert ct.curvature(s.vertices, s.faces).flags == {}


def _damaged_torus():
    """Triangles with every defect the estimators compute around: flipped faces, a repeated
    face, a face repeating a vertex, coincident vertices (zero-area faces), an unreferenced vertex."""
    s = surfaces.torus(16)
    V, F = s.vertices.copy(), s.faces.copy()
    F[::13] = F[::13, ::-1]
    V[5] = V[6]
    return np.vstack([V, [[5.0, 5.0, 5.0]]]), np.vstack([F, F[:2], [[0, 0, 1]]])


@pytest.mark.parametrize("name", ["closed torus", "open saddle", "quads", "irregular", "damaged"])
@pytest.mark.parametrize("given", [False, True])
def test_gathered_pass_is_the_face_loop_to_the_last_bit(name, given):
    """`estimate_indexed` (one parallel pass over the vertices through the corner index) gives
    the face loops' values (`estimate`, `vertex_normals`) bit for bit, NaN where they are NaN."""
    from curvtensor.estimators import taubin
    from curvtensor.mesh.normals import vertex_normals
    from curvtensor.mesh.topology import check_indexed

    V, F = _damaged_torus() if name == "damaged" else MESHES[name]()
    V, P = as_vertices(V), as_polygons(F, len(V))
    N = vertex_normals(V, P, weighting="angle" if given else "area")
    expected = taubin.estimate(V, P, N)
    _, corners = check_indexed(V, P, len(V))
    N_out, got = taubin.estimate_indexed(V, P, corners, N.copy() if given else None)
    assert N_out.tobytes() == N.tobytes()
    for key in ("k1", "k2", "d1", "d2"):
        assert got[key].tobytes() == expected[key].tobytes(), key
    assert np.isnan(got["k1"]).any() == (name == "damaged")


def test_same_bits_whatever_the_number_of_threads():
    """`curvature` run with 1 and with 2 numba threads (in subprocesses) returns the same bytes,
    on a mesh large enough to run in parallel (`topology.SERIAL_BELOW` vertices) in many chunks."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    script = (
        "import hashlib, sys, warnings\n"
        "import numpy as np\n"
        "import curvtensor as ct\n"
        "from curvtensor import surfaces\n"
        "warnings.simplefilter('ignore')\n"
        "from curvtensor.mesh.topology import SERIAL_BELOW\n"
        "s = surfaces.torus(200, m=400)\n"
        "assert len(s.vertices) > SERIAL_BELOW\n"
        "F = s.faces.copy(); F[::101] = F[::101, ::-1]\n"
        "h = hashlib.sha256()\n"
        "for normals in ('area', 'max'):\n"
        "    c = ct.curvature(s.vertices, F, normals=normals)\n"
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
