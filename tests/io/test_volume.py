"""volume: readers, marching cubes in world coordinates, welding, outward orientation, the CLI."""

from __future__ import annotations

import numpy as np
import pytest

import curvtensor as ct
from curvtensor.cli import main
from curvtensor.io.files import load
from curvtensor.io.volume import isosurface, read_volume
from curvtensor.mesh.measure import enclosed_volume
from curvtensor.mesh.topology import check
from curvtensor.mesh.weld import weld


def _rotation(seed=3):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))  # a proper rotation


def _ball_volume(r, spacing, affine_linear, centre, shape):
    """A ball of radius r in world coordinates, sampled at the voxel centres of an affine grid."""
    A = np.eye(4)
    A[:3, :3] = affine_linear @ np.diag(spacing)
    A[:3, 3] = centre - A[:3, :3] @ ((np.array(shape) - 1) / 2)
    ijk = np.stack(np.meshgrid(*[np.arange(s) for s in shape], indexing="ij"), axis=-1)
    world = ijk @ A[:3, :3].T + A[:3, 3]
    return r - np.linalg.norm(world - centre, axis=-1), A


def _edge_counts(F):
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return counts


def _closed(F):
    return bool((_edge_counts(F) == 2).all())


@pytest.mark.parametrize("mirror", [False, True])
def test_ball_in_an_anisotropic_rotated_grid(mirror):
    r, centre = 6.0, np.array([10.0, -4.0, 2.5])
    spacing = np.array([0.4, 0.55, 0.7])
    L = _rotation() @ (np.diag([-1.0, 1, 1]) if mirror else np.eye(3))
    data, A = _ball_volume(r, spacing, L, centre, shape=(40, 32, 26))
    assert (np.linalg.det(A[:3, :3]) < 0) == mirror
    V, F = isosurface(data, 0.0, affine=A)
    # world coordinates: on the sphere to a small fraction of a voxel
    dist = np.linalg.norm(V - centre, axis=1)
    assert np.abs(dist - r).max() < 0.05 * spacing.min()
    assert _closed(F)
    topo = check(V, F)
    assert topo.is_consistent and topo.is_manifold and topo.is_closed
    # outward, also through a mirroring affine: positive enclosed volume, close to the ball's
    vol = enclosed_volume(V, F)
    assert 0.985 < vol / (4 / 3 * np.pi * r**3) < 1.0  # marching cubes cuts corners: errs low
    c = ct.curvature(V, F)
    # raw marching-cubes triangles are irregular: the median mean curvature is 1/r within 15%, low
    assert 0.85 < np.median(c.mean) * r < 1.0
    assert (c.mean > 0).mean() > 0.97


def test_smoothing_brings_the_ball_curvature_to_one_over_r():
    from curvtensor.smoothing import smooth

    data, A = _ball_volume(10.0, [1.0, 1.0, 1.0], np.eye(3), np.zeros(3), shape=(30, 30, 30))
    V, F = isosurface(data, 0.0, affine=A)
    c = ct.curvature(smooth(V, F, iterations=20), F)
    assert abs(np.median(c.mean) * 10.0 - 1.0) < 0.03


def test_inside_below_and_cavity_sign():
    data, A = _ball_volume(5.0, [0.5] * 3, np.eye(3), np.zeros(3), shape=(30, 30, 30))
    V1, F1 = isosurface(data, 0.0, affine=A)
    V2, F2 = isosurface(-data, 0.0, affine=A, inside="below")  # a signed distance, negative inside
    assert enclosed_volume(V1, F1) > 0 and enclosed_volume(V2, F2) > 0
    # the complement (inside = outside the ball): the surface of a cavity, curvature -1/r
    V3, F3 = isosurface(-data, 0.0, affine=A)
    assert enclosed_volume(V3, F3) < 0  # (topology.orient would make this positive: not used for it)
    assert np.median(ct.curvature(V3, F3).mean) < 0


def test_two_pieces_are_each_oriented():
    data1, A = _ball_volume(4.0, [0.5] * 3, np.eye(3), np.array([-3.5, 0, 0]), shape=(40, 24, 24))
    data2, _ = _ball_volume(2.5, [0.5] * 3, np.eye(3), np.array([4.0, 0, 0]), shape=(40, 24, 24))
    V, F = isosurface(np.maximum(data1, data2), 0.0, affine=A)
    right = V[F[:, 0], 0] > 0
    assert enclosed_volume(V, F[right]) > 0 and enclosed_volume(V, F[~right]) > 0


def test_weld_merges_and_drops():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [5, 5, 5], [2, 0, 0]], float)
    F = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 5]])  # face 1 repeats after welding; face 3 has no area
    V2, F2 = weld(V, F)
    assert len(V2) == 3 and F2.tolist() == [[0, 1, 2], [0, 2, 1]]


def test_bad_input_names_the_argument():
    good = np.random.default_rng(0).random((5, 5, 5))
    with pytest.raises(ValueError, match="volume must be a 3-D"):
        isosurface(np.zeros((4, 4)), 0.5)
    with pytest.raises(ValueError, match="level"):
        isosurface(good, 2.0)
    with pytest.raises(ValueError, match="affine, spacing"):
        isosurface(good, 0.5, affine=np.eye(4), spacing=(1, 1, 1))
    with pytest.raises(ValueError, match="spacing"):
        isosurface(good, 0.5, spacing=(1, -1, 1))
    with pytest.raises(ValueError, match="affine is singular"):
        isosurface(good, 0.5, affine=np.zeros((4, 4)))
    with pytest.raises(ValueError, match="inside"):
        isosurface(good, 0.5, inside="out")
    bad = good.copy()
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        isosurface(bad, 0.5)


# -- readers -----------------------------------------------------------------------------------


def test_read_npy_and_npz(tmp_path):
    data = np.random.default_rng(1).random((4, 5, 6))
    np.save(tmp_path / "v.npy", data)
    d, A = read_volume(tmp_path / "v.npy")
    np.testing.assert_array_equal(d, data)
    np.testing.assert_array_equal(A, np.eye(4))
    np.savez(tmp_path / "v.npz", data=data, spacing=[1, 2, 3])
    d, A = read_volume(tmp_path / "v.npz")
    np.testing.assert_array_equal(np.diag(A), [1, 2, 3, 1])
    np.save(tmp_path / "flat.npy", data[0])
    with pytest.raises(ValueError, match="3-D"):
        read_volume(tmp_path / "flat.npy")
    with pytest.raises(FileNotFoundError):
        read_volume(tmp_path / "missing.nii")
    (tmp_path / "x.mha").write_text("")
    with pytest.raises(ValueError, match="unknown volume format"):
        read_volume(tmp_path / "x.mha")


def test_read_nifti_keeps_the_affine(tmp_path):
    nib = pytest.importorskip("nibabel")
    data, A = _ball_volume(3.0, [0.6, 0.8, 1.1], _rotation(5), np.array([1.0, 2, 3]), shape=(20, 16, 14))
    nib.Nifti1Image(data.astype(np.float32), A).to_filename(tmp_path / "ball.nii.gz")
    d, A2 = read_volume(tmp_path / "ball.nii.gz")
    np.testing.assert_allclose(A2, A, atol=1e-5)  # NIfTI stores the affine in float32
    np.testing.assert_allclose(d, data, atol=1e-6)
    d4 = data[..., None]
    nib.Nifti1Image(d4.astype(np.float32), A).to_filename(tmp_path / "ball4.nii")
    assert read_volume(tmp_path / "ball4.nii")[0].shape == data.shape


@pytest.mark.parametrize("ext", [".vti", ".vtk"])
def test_read_vtk_image_data(tmp_path, ext):
    pv = pytest.importorskip("pyvista")
    shape, spacing, origin = (12, 10, 8), (0.5, 0.7, 0.9), (1.0, -2.0, 3.0)
    img = pv.ImageData(dimensions=shape, spacing=spacing, origin=origin)
    values = np.random.default_rng(2).random(shape)
    img.point_data["density"] = values.ravel(order="F")
    img.save(tmp_path / f"img{ext}")
    d, A = read_volume(tmp_path / f"img{ext}")
    np.testing.assert_allclose(d, values)
    np.testing.assert_allclose(A[:3, :3], np.diag(spacing))
    np.testing.assert_allclose(A[:3, 3], origin)
    # index (i, j, k) maps to the point VTK puts there
    i, j, k = 3, 7, 5
    np.testing.assert_allclose((A @ [i, j, k, 1])[:3], img.points[i + shape[0] * (j + shape[1] * k)])
    with pytest.raises(ValueError, match="no array"):
        read_volume(tmp_path / f"img{ext}", array="nope")


# -- the command -------------------------------------------------------------------------------


def test_cli_isosurface_npz_with_smoothing_and_curvature(tmp_path, capsys):
    data, A = _ball_volume(5.0, [0.5, 0.5, 0.5], np.eye(3), np.zeros(3), shape=(26, 26, 26))
    np.savez(tmp_path / "ball.npz", data=data, affine=A)
    out, curv = tmp_path / "ball.ply", tmp_path / "ball_k.ply"
    code = main(["isosurface", str(tmp_path / "ball.npz"), "--level", "0", "-o", str(out), "--smooth", "10",
                 "--curvature", str(curv)])
    assert code == 0
    V, F = load(out)
    assert enclosed_volume(V, F) > 0 and _closed(F)
    import curvtensor as ct

    assert abs(np.median(ct.load_result(curv).mean) * 5.0 - 1.0) < 0.05
    assert "curvature ->" in capsys.readouterr().out


def test_cli_isosurface_curvature_is_corrected_with_a_radius_in_voxels(tmp_path, capsys):
    """--curvature defaults to the corrected measures over a ball of 3 voxels (6 for a volume of
    two values, a mask). On the mask of a ball of radius 5 (0.5 voxels) the median mean
    curvature is 1/r within 2 % and the spread (p95 - p5) a fraction of taubin's."""
    data, A = _ball_volume(5.0, [0.5, 0.5, 0.5], np.eye(3), np.zeros(3), shape=(26, 26, 26))
    spreads = {}
    for name, volume, level in (("smooth", data, 0.0), ("mask", (data > 0).astype(float), 0.5)):
        np.savez(tmp_path / f"{name}.npz", data=volume, affine=A)
        for method in ("corrected", "taubin"):
            curv = tmp_path / f"{name}_{method}.npz"
            extra = [] if method == "corrected" else ["--method", method]
            assert main(["isosurface", str(tmp_path / f"{name}.npz"), "--level", str(level), "-o",
                         str(tmp_path / f"{name}.ply"), "--curvature", str(curv), *extra]) == 0
            assert f"method {method}" in capsys.readouterr().out
            with np.load(curv) as z:
                mean = z["mean"][z["valid"]]
            if method == "corrected":
                assert abs(np.median(mean) * 5.0 - 1.0) < 0.02
            spreads[name, method] = np.subtract(*np.percentile(mean, [95, 5]))
    assert spreads["mask", "corrected"] < spreads["mask", "taubin"] / 5
    assert spreads["smooth", "corrected"] < spreads["smooth", "taubin"]
    # the radius: 6 voxels of 0.5 for the mask, in world units
    from curvtensor.cli.isosurface import RADIUS_VOXELS, RADIUS_VOXELS_MASK

    assert (RADIUS_VOXELS, RADIUS_VOXELS_MASK) == (3.0, 6.0)
    assert main(["isosurface", str(tmp_path / "mask.npz"), "--level", "0.5", "-o", str(tmp_path / "m.ply"),
                 "--curvature", str(tmp_path / "k.npz"), "--method", "taubin", "--radius", "3"]) == 2
    assert "--radius" in capsys.readouterr().err


def test_cli_isosurface_errors(tmp_path, capsys):
    np.save(tmp_path / "v.npy", np.random.default_rng(0).random((5, 5, 5)))
    assert main(["isosurface", str(tmp_path / "v.npy"), "--level", "7", "-o", str(tmp_path / "m.ply")]) == 2
    assert "level" in capsys.readouterr().err
    assert main(["isosurface", str(tmp_path / "v.npy"), "-o", str(tmp_path / "m.txt")]) == 2


# -- a real volume: the MNI152 brain mask bundled with nilearn ----------------------------------


@pytest.fixture(scope="module")
def mni_mask(tmp_path_factory):
    pytest.importorskip("nibabel")
    datasets = pytest.importorskip("nilearn.datasets")
    img = datasets.load_mni152_brain_mask()  # a file inside the nilearn package: no download
    path = tmp_path_factory.mktemp("mni") / "mni152_mask.nii.gz"
    img.to_filename(path)
    return path, float(np.asarray(img.dataobj).sum()), np.asarray(img.affine)


def test_mni152_brain_mask(mni_mask, tmp_path):
    path, n_voxels, A = mni_mask
    data, A2 = read_volume(path)
    np.testing.assert_allclose(A2, A)
    V, F = isosurface(data, 0.5, affine=A2, step_size=2)
    assert not _closed(F)  # the mask touches the volume's lowest slice (the brain stem is cut)
    V, F = isosurface(data, 0.5, affine=A2, step_size=2, close=True)
    assert _closed(F)
    # outward and the brain's size: the enclosed volume is the voxel count (1 mm^3 voxels) within 1%
    vol = enclosed_volume(V, F) / abs(np.linalg.det(A[:3, :3]))
    assert abs(vol / n_voxels - 1) < 0.01
    # in world (MNI, mm) coordinates: the brain spans about 145 x 180 x 155 mm around the origin
    extent = V.max(axis=0) - V.min(axis=0)
    assert np.all((extent > 120) & (extent < 200))


def test_mni152_t1_template_is_folded_where_the_mask_is_not(mni_mask, tmp_path):
    """The T1 template (bundled with nilearn) at half its intensity range: a closed, clean
    surface near the grey/white-matter boundary, all of whose vertices get an estimate, folded
    like a cortex — measured: 1.74 times the mask envelope's area, and the 90th percentile of the
    curvedness 7.5 times the envelope's (0.98 against 0.13 per mm after 20 λ|μ iterations)."""
    import warnings

    datasets = pytest.importorskip("nilearn.datasets")
    from curvtensor.mesh.measure import surface_area

    t1 = tmp_path / "mni152_t1.nii.gz"
    datasets.load_mni152_template(resolution=2).to_filename(t1)
    surfaces = []
    for path, kwargs in ((t1, {}), (mni_mask[0], {"step_size": 2, "close": True})):
        data, A = read_volume(path)
        V, F = isosurface(data, 0.5, affine=A, **kwargs)
        assert _closed(F)
        with warnings.catch_warnings():
            warnings.simplefilter("error", ct.MeshWarning)  # marching cubes output, cleaned: no defect left
            c = ct.curvature(ct.smooth(V, F, iterations=20), F)
        assert c.valid.all()
        surfaces.append((surface_area(V, F), np.percentile(c.curvedness, 90)))
    (area_t1, bend_t1), (area_mask, bend_mask) = surfaces
    assert area_t1 > 1.5 * area_mask
    assert bend_t1 > 4 * bend_mask


def test_mni152_t1_cli_curvature_defaults(tmp_path):
    """Issue 13's target: ``isosurface T1 --level 0.5 --curvature OUT`` with its defaults (the
    corrected measures over 3 voxels, here 6 mm on the 2 mm template, 65k vertices) leaves at most
    0.05 % of the estimated vertices above 5/mm and a 99th percentile of max(|k1|, |k2|) of at most
    1/mm. Measured: 0.000 %, p99 0.26/mm (taubin: 2.0 %, 9.9/mm). 5.7 % of the vertices get no
    estimate: 3682 on closed pieces smaller than the ball (Reason.NO_NORMAL), 32 whose ball has no
    positive area measure (Reason.UNDEFINED)."""
    datasets = pytest.importorskip("nilearn.datasets")
    t1 = tmp_path / "mni152_t1.nii.gz"
    datasets.load_mni152_template(resolution=2).to_filename(t1)
    curv = tmp_path / "t1_k.npz"
    assert main(["isosurface", str(t1), "--level", "0.5", "-o", str(tmp_path / "t1.ply"), "--curvature", str(curv),
                 "-q"]) == 0
    with np.load(curv) as z:
        ok = z["valid"]
        m = np.maximum(np.abs(z["k1"]), np.abs(z["k2"]))[ok]
        why = z["reason"][~ok]
    assert np.isin(why, [ct.Reason.NO_NORMAL, ct.Reason.UNDEFINED]).all() and (why == ct.Reason.NO_NORMAL).mean() > 0.95
    assert ok.mean() > 0.9
    assert np.mean(m > 5) <= 0.0005
    assert np.percentile(m, 99) <= 1.0


@pytest.mark.slow
def test_mni152_cli_smoothed_curvature_is_mostly_convex(mni_mask, tmp_path):
    path, _, _ = mni_mask
    curv = tmp_path / "brain_k.npz"
    assert main(["isosurface", str(path), "--level", "0.5", "--step", "2", "--close", "-o", str(tmp_path / "brain.ply"),
                 "--smooth", "20", "--curvature", str(curv), "-q"]) == 0
    z = np.load(curv)
    assert z["valid"].all()
    assert np.median(z["mean"]) > 0  # the brain's envelope bends away from its outward normal


def test_cli_isosurface_warnings_go_to_stderr_even_when_quiet(tmp_path, capsys, monkeypatch):
    import warnings

    from curvtensor import estimators as api

    data, A = _ball_volume(5.0, [0.5, 0.5, 0.5], np.eye(3), np.zeros(3), shape=(26, 26, 26))
    np.savez(tmp_path / "ball.npz", data=data, affine=A)
    real = api.curvature

    def warning_curvature(*args, **kwargs):
        warnings.warn("3 degenerate faces")
        return real(*args, **kwargs)

    monkeypatch.setattr(api, "curvature", warning_curvature)
    src = str(tmp_path / "ball.npz")
    assert main(["isosurface", src, "--level", "0", "-o", str(tmp_path / "b.ply"),
                 "--curvature", str(tmp_path / "k.ply"), "-q"]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip() == f"curvtensor isosurface: warning: {src}: 3 degenerate faces"


def test_cli_isosurface_takes_the_smoothing_options(tmp_path):
    from curvtensor.smoothing import smooth

    data, A = _ball_volume(5.0, [0.5, 0.5, 0.5], np.eye(3), np.zeros(3), shape=(26, 26, 26))
    np.savez(tmp_path / "ball.npz", data=data, affine=A)
    out = tmp_path / "b.npz"
    assert main(["isosurface", str(tmp_path / "ball.npz"), "--level", "0", "-o", str(out), "--smooth", "4",
                 "--kpb", "0.05", "--weights", "uniform", "--boundary", "fixed", "-q"]) == 0
    V0, F0 = isosurface(data, 0.0, affine=A)
    expected = smooth(V0, F0, iterations=4, kpb=0.05, weights="uniform", boundary="fixed")
    with np.load(out) as z:
        assert np.allclose(z["vertices"], expected, atol=1e-12)
    assert main(["isosurface", str(tmp_path / "ball.npz"), "--level", "0", "-o", str(out), "--smooth", "2",
                 "--lam", "0.5", "--mu", "-0.3"]) == 2  # mu < -lam is required: refused, one line


def test_cli_isosurface_refuses_array_for_non_vtk(tmp_path, capsys):
    np.save(tmp_path / "v.npy", np.random.default_rng(0).random((5, 5, 5)))
    assert main(["isosurface", str(tmp_path / "v.npy"), "--array", "density", "-o", str(tmp_path / "m.ply")]) == 2
    err = capsys.readouterr().err
    assert "--array" in err and "v.npy" in err and "Traceback" not in err
    assert not (tmp_path / "m.ply").exists()


def test_weld_pitch_is_tol_times_the_largest_extent():
    # a unit cube: largest extent 1, diagonal sqrt(3); tol = 0.01, so the pitch is 0.01
    tol = 0.01
    corners = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [4, 2, 1], [5, 1, 2], [6, 1, 3]])
    for a, b, merged in ((0.5003, 0.5033, True), (0.5023, 0.5093, False)):
        # 0.5023 and 0.5093 share a cell of a grid of pitch tol * diagonal, not of tol * extent
        V = np.vstack([corners, [[a, 0.5, 0.5], [b, 0.5, 0.5]]])
        V2, _ = weld(V, F, tol=tol)
        assert len(V2) == (6 if merged else 7), (a, b)


# ---------------------------------------------------------------------------------------------
# normals from the volume's smoothed gradient


@pytest.mark.parametrize("mirror", [False, True])
def test_gradient_normals_of_a_ball_point_out_through_an_anisotropic_rotated_affine(mirror):
    """A signed distance to a sphere: the gradient is radial, so the normals are (x - c) / |x - c|
    in world coordinates, through anisotropic voxels, a rotation and a mirror (A^-T maps the
    index-space gradient; the wrong map, A, is off by tens of degrees here). Measured: at most
    1.7 degrees (raw, sigma 0) and 3.5 degrees (sigma 1: smoothing a ball 3-5 voxels in radius)."""
    L = _rotation(5) @ (np.diag([-1.0, 1, 1]) if mirror else np.eye(3))
    centre = np.array([1.0, 2, 3])
    data, A = _ball_volume(3.0, [0.6, 0.8, 1.1], L, centre, shape=(20, 16, 14))
    V, F, N = isosurface(data, 0.0, affine=A, normals=True, sigma=0.0)
    exact = (V - centre) / np.linalg.norm(V - centre, axis=1)[:, None]
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-12)
    assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", N, exact), -1, 1))).max() < 2.5
    V1, F1, N1 = isosurface(data, 0.0, affine=A, normals=True)  # sigma 1 voxel
    np.testing.assert_array_equal(V1, V)
    assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", N1, exact), -1, 1))).max() < 5.0
    # the same field through the function, and with the inside below the level
    from curvtensor.io.volume import gradient_normals

    np.testing.assert_allclose(gradient_normals(data, V, affine=A), N1, atol=1e-12)
    np.testing.assert_allclose(gradient_normals(-data, V, affine=A, inside="below"), N1, atol=1e-12)


def test_gradient_normals_of_a_mask_need_the_smoothing():
    """On the 0/1 mask of a ball (radius 8 voxels) the raw gradient knows only the voxel faces;
    smoothed by a Gaussian of 1-2 voxels it is close to radial. Measured: mean angle to the exact
    normal 15.9 (raw), 3.1 (sigma 1) and 0.52 degrees (sigma 2)."""
    data, A = _ball_volume(8.0, [1.0, 1.0, 1.0], np.eye(3), np.zeros(3), shape=(24, 24, 24))
    mask = (data > 0).astype(float)
    angles = []
    for sigma in (0.0, 1.0, 2.0):
        V, F, N = isosurface(mask, 0.5, affine=A, normals=True, sigma=sigma)
        exact = V / np.linalg.norm(V, axis=1)[:, None]
        angles.append(np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", N, exact), -1, 1))).mean())
    assert angles[1] < angles[0] / 4 and angles[2] < angles[1] / 4


def test_gradient_normals_refuse_a_bad_sigma():
    data, A = _ball_volume(3.0, [1.0, 1.0, 1.0], np.eye(3), np.zeros(3), shape=(10, 10, 10))
    for bad in (-1.0, float("nan"), "one"):
        with pytest.raises(ValueError, match="sigma"):
            isosurface(data, 0.0, affine=A, normals=True, sigma=bad)
