"""The compute command: files in, files out, one line and status 2 on bad input."""

import subprocess
import sys

import numpy as np
import pytest

from curvtensor.cli import main
from curvtensor.io.files import save
from curvtensor import surfaces


def write_sphere(path):
    s = surfaces.icosphere(2, radius=2.0)
    save(path, s.vertices, s.faces)
    return s


def test_compute_ply(tmp_path, capsys):
    write_sphere(tmp_path / "in.obj")
    assert main(["compute", str(tmp_path / "in.obj"), "-o", str(tmp_path / "out.ply")]) == 0
    out = capsys.readouterr().out
    assert "vertices 162, faces 320" in out and "invalid vertices 0" in out
    plyfile = pytest.importorskip("plyfile")  # an independent reader
    m = plyfile.PlyData.read(str(tmp_path / "out.ply"))
    assert np.abs(m["vertex"]["mean"] - 0.5).max() < 0.01


def test_bad_input_is_one_line_and_status_2(tmp_path, capsys):
    (tmp_path / "bad.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    assert main(["compute", str(tmp_path / "bad.off"), "-o", str(tmp_path / "o.ply")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "face 0 refers to vertex 7, but there are 3 vertices" in err
    assert not (tmp_path / "o.ply").exists()


def test_output_equal_to_input_is_refused(tmp_path, capsys):
    write_sphere(tmp_path / "m.ply")
    before = (tmp_path / "m.ply").read_bytes()
    assert main(["compute", str(tmp_path / "m.ply"), "-o", str(tmp_path / "m.ply")]) == 2
    assert "overwrite the input" in capsys.readouterr().err
    assert (tmp_path / "m.ply").read_bytes() == before


def test_entry_point_help_and_missing_file(tmp_path):
    run = [sys.executable, "-m", "curvtensor"]
    assert subprocess.run([*run, "compute", "--help"], capture_output=True).returncode == 0
    p = subprocess.run([*run, "compute", str(tmp_path / "none.ply"), "-o", str(tmp_path / "o.ply")], capture_output=True, text=True)
    assert p.returncode == 2 and "No such file" in p.stderr and "Traceback" not in p.stderr


def test_entry_point_ends_after_the_exit_handlers(tmp_path):
    # the program ends with os._exit once done: its output is flushed (also into a pipe), its file
    # complete, an exit handler registered by the command still runs, and the status is main's
    write_sphere(tmp_path / "m.ply")
    code = ("import atexit, sys; from curvtensor import cli; atexit.register(lambda: print('handler ran'));"
            f"sys.argv = ['curvtensor', 'compute', {str(tmp_path / 'm.ply')!r}, '-o', {str(tmp_path / 'o.npz')!r}];"
            "cli.entry()")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith(f"{tmp_path / 'm.ply'} -> ") and "invalid vertices 0" in p.stdout
    assert p.stdout.rstrip().endswith("handler ran")
    assert np.load(tmp_path / "o.npz")["k1"].shape == (len(np.load(tmp_path / "o.npz")["vertices"]),)
    p = subprocess.run([sys.executable, "-c", code.replace("'compute'", "'render'")], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr


def test_argument_errors_are_one_line(capsys):
    def status(argv):
        try:
            return main(argv)
        except SystemExit as stop:  # argparse exits
            return stop.code

    for argv in (["compute", "x.ply"], ["compute", "x.ply", "-o", "y.ply", "--normals", "bogus"], ["nonsense"], []):
        assert status(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "error:" in err, (argv, err)


def test_missing_optional_package_is_one_line(tmp_path, capsys, monkeypatch):
    import sys

    import nibabel as nib

    s = surfaces.icosphere(1)
    img = nib.gifti.GiftiImage(darrays=[
        nib.gifti.GiftiDataArray(s.vertices.astype(np.float32), intent="NIFTI_INTENT_POINTSET"),
        nib.gifti.GiftiDataArray(s.faces.astype(np.int32), intent="NIFTI_INTENT_TRIANGLE")])
    nib.save(img, tmp_path / "in.surf.gii")
    monkeypatch.setitem(sys.modules, "nibabel", None)  # import nibabel now raises ModuleNotFoundError
    assert main(["compute", str(tmp_path / "in.surf.gii"), "-o", str(tmp_path / "o.ply")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "needs the package 'nibabel'" in err

def test_compute_writes_what_neuroimaging_tools_read(tmp_path, capsys):
    nib = pytest.importorskip("nibabel")
    import curvtensor as ct

    s = write_sphere(tmp_path / "in.ply")
    for out, extra in (("k.shape.gii", []), ("k.func.gii", []), ("lh.k1.curv", ["--field", "k1"]), ("lh.curv", [])):
        assert main(["compute", str(tmp_path / "in.ply"), "-o", str(tmp_path / out), "-q", *extra]) == 0, out
    c = ct.curvature(s.vertices, s.faces)
    np.testing.assert_allclose(nib.freesurfer.read_morph_data(tmp_path / "lh.k1.curv"), c.k1, rtol=1e-6)
    np.testing.assert_allclose(nib.freesurfer.read_morph_data(tmp_path / "lh.curv"), c.mean, rtol=1e-6)
    back = ct.load_result(tmp_path / "k.shape.gii")
    np.testing.assert_allclose(back.k2, c.k2, rtol=1e-6)
    assert main(["compute", str(tmp_path / "in.ply"), "-o", str(tmp_path / "k.gii")]) == 2
    assert "'.shape.gii' or '.func.gii'" in capsys.readouterr().err
