"""batch: one output per input, summary CSV, per-file failures, reruns, processes and Dask."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import curvtensor as ct
from curvtensor.batch import COLUMNS, expand_inputs, run_batch, settings
from curvtensor.cli import main
from curvtensor.io import files as io
from curvtensor import surfaces


@pytest.fixture()
def scans(tmp_path):
    d = tmp_path / "scans"
    d.mkdir()
    for r in (1.0, 2.0, 4.0):
        s = surfaces.icosphere(level=2, radius=r)
        io.save(d / f"sphere_r{r:g}.ply", s.vertices, s.faces)
    (d / "broken.ply").write_text("ply\nthis is not a mesh\n")
    return d


def _summary(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_serial_batch_summary_and_failures(scans, tmp_path):
    out = tmp_path / "results"
    rows = run_batch(str(scans / "*.ply"), out)
    assert [r["status"] for r in rows] == ["failed", "ok", "ok", "ok"]  # sorted: broken first
    assert "broken.ply" in rows[0]["file"] and rows[0]["error"]
    table = _summary(out / "summary.csv")
    assert list(table[0]) == list(COLUMNS) and len(table) == 4
    for row in table[1:]:
        r = float(row["file"].split("_r")[1][:-4])
        # k1 >= k2, about 1/r (outward normals); on this coarse sphere k1 errs high, k2 low, by < 10%
        k1, k2 = float(row["k1_p50"]) * r, float(row["k2_p50"]) * r
        assert 1.0 <= k1 < 1.1 and 0.9 < k2 <= 1.0
        assert int(row["vertices"]) == 162 and int(row["faces"]) == 320 and int(row["invalid"]) == 0
        assert float(row["seconds"]) > 0
    assert sorted(p.name for p in out.glob("*.ply")) == ["sphere_r1.ply", "sphere_r2.ply", "sphere_r4.ply"]


def test_rerun_skips_finished_outputs(scans, tmp_path):
    out = tmp_path / "results"
    run_batch(str(scans / "sphere_*.ply"), out)
    before = (out / "sphere_r2.ply").stat().st_mtime_ns
    (out / "sphere_r4.ply").unlink()  # as if interrupted before this one
    rows = run_batch(str(scans / "sphere_*.ply"), out)
    assert [r["status"] for r in rows] == ["skipped", "skipped", "ok"]
    assert (out / "sphere_r2.ply").stat().st_mtime_ns == before
    table = _summary(out / "summary.csv")
    assert float(table[0]["k1_p50"]) > 0.9  # the skipped rows keep their numbers
    # without the old summary, the numbers are recomputed from the outputs
    (out / "summary.csv").unlink()
    rows = run_batch(str(scans / "sphere_*.ply"), out)
    assert all(r["status"] == "skipped" for r in rows)
    assert 1.0 <= rows[1]["k1_p50"] * 2 < 1.1 and rows[1]["vertices"] == 162


def test_rerun_with_other_settings_redoes_the_outputs(scans, tmp_path):
    out = tmp_path / "results"
    first = run_batch(str(scans / "sphere_*.ply"), out)
    assert {(r["method"], r["smooth"]) for r in first} == {("taubin", 0)}
    again = run_batch(str(scans / "sphere_*.ply"), out, smooth=2)
    assert [r["status"] for r in again] == ["ok"] * 3  # made without smoothing: redone
    assert {r["smooth"] for r in _summary(out / "summary.csv")} == {"2"}
    same = run_batch(str(scans / "sphere_*.ply"), out, smooth=2)
    assert [r["status"] for r in same] == ["skipped"] * 3
    other = run_batch(str(scans / "sphere_*.ply"), out, smooth=2, method="meyer")
    assert [r["status"] for r in other] == ["ok"] * 3 and {r["method"] for r in other} == {"meyer"}


def test_bad_arguments(scans, tmp_path):
    with pytest.raises(ValueError, match="no file matches"):
        run_batch(str(tmp_path / "nothing*.ply"), tmp_path / "o")
    with pytest.raises(ValueError, match="overwrite its input"):
        run_batch(str(scans / "sphere_r1.ply"), scans)
    other = tmp_path / "other"
    other.mkdir()
    (other / "sphere_r1.ply").write_bytes((scans / "sphere_r1.ply").read_bytes())
    with pytest.raises(ValueError, match="would both write"):
        run_batch([str(scans / "sphere_r1.ply"), str(other / "sphere_r1.ply")], tmp_path / "o")
    with pytest.raises(ValueError, match="ext"):
        run_batch(str(scans / "*.ply"), tmp_path / "o", ext=".obj")
    assert len(expand_inputs([str(scans / "*.ply"), str(scans / "sphere_r1.ply")])) == 4


def test_output_named_like_the_summary_is_refused(scans, tmp_path):
    # summary.ply --format csv would write OUT/summary.csv, which the summary table then overwrites
    (scans / "summary.ply").write_bytes((scans / "sphere_r1.ply").read_bytes())
    out = tmp_path / "o"
    with pytest.raises(ValueError, match=r"summary\.ply.*summary.*summary\.csv"):
        run_batch(str(scans / "summary.ply"), out, ext=".csv")
    assert not (out / "summary.csv").exists()
    # other formats, or no summary table, do not collide
    assert run_batch(str(scans / "summary.ply"), out, ext=".npz")[0]["status"] == "ok"
    assert run_batch(str(scans / "summary.ply"), tmp_path / "p", ext=".csv", summary=None)[0]["status"] == "ok"


def test_smoothing_and_npz_format(scans, tmp_path):
    rows = run_batch(str(scans / "sphere_r1.ply"), tmp_path / "o", smooth=3, ext=".npz")
    z = np.load(tmp_path / "o" / "sphere_r1.npz")
    assert rows[0]["status"] == "ok" and "k1" in z.files


@pytest.mark.slow
def test_local_processes(scans, tmp_path):
    serial = run_batch(str(scans / "*.ply"), tmp_path / "a")
    parallel = run_batch(str(scans / "*.ply"), tmp_path / "b", workers=2)
    assert [r["status"] for r in parallel] == [r["status"] for r in serial]
    for a, b in zip(serial[1:], parallel[1:]):
        assert a["k1_p50"] == b["k1_p50"]


def test_cli_batch(scans, tmp_path, capsys):
    out = tmp_path / "results"
    code = main(["batch", str(scans / "*.ply"), "--out", str(out), "--workers", "2"])
    assert code == 1  # one file failed
    captured = capsys.readouterr()
    assert "failed: " in captured.err and "broken.ply" in captured.err
    assert "3 done, 0 skipped" in captured.out and "1 failed" in captured.out
    assert main(["batch", str(scans / "sphere*.ply"), "--out", str(out)]) == 0
    assert "0 done, 3 skipped" in capsys.readouterr().out


def test_dask_local_cluster(scans, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        rows = run_batch(str(scans / "*.ply"), tmp_path / "d", scheduler=cluster.scheduler_address)
        assert [r["status"] for r in rows] == ["failed", "ok", "ok", "ok"]
        assert main(["batch", str(scans / "*.ply"), "--out", str(tmp_path / "e"), "--scheduler",
                     cluster.scheduler_address, "-q"]) == 1
    assert len(list((tmp_path / "e").glob("sphere*.ply"))) == 3


# -- records: a rerun redoes exactly the outputs made otherwise ---------------------------------


def _statuses(rows):
    return {Path(r["file"]).name: r["status"] for r in rows}


def test_rerun_redoes_exactly_the_outputs_whose_settings_differ(scans, tmp_path):
    """The issue's case: a subset with meyer, the rest with the default, then everything with
    the default: only the meyer output is redone, and the summary keeps every standing row."""
    out = tmp_path / "results"
    r1, r2, r4 = (str(scans / f"sphere_r{r}.ply") for r in (1, 2, 4))
    run_batch(r1, out, method="meyer")
    run_batch([r2, r4], out)
    table = {Path(r["file"]).name: r for r in _summary(out / "summary.csv")}
    assert {k: v["method"] for k, v in table.items()} == {
        "sphere_r1.ply": "meyer", "sphere_r2.ply": "taubin", "sphere_r4.ply": "taubin"}  # earlier rows kept
    rows = run_batch([r1, r2, r4], out)
    assert _statuses(rows) == {"sphere_r1.ply": "ok", "sphere_r2.ply": "skipped", "sphere_r4.ply": "skipped"}
    assert {r["method"] for r in _summary(out / "summary.csv")} == {"taubin"}
    # each setting on its own redoes only the outputs made otherwise
    for change in ({"method": "quadric", "options": {"rings": 2}}, {"method": "quadric", "options": {"rings": 1}},
                   {"method": "quadric", "options": {"rings": 1}, "normals": "angle"},
                   {"smooth": 2}, {"smooth": 2, "smoothing": {"lam": 0.5}}, {"smooth": 2, "smoothing": {"kpb": 0.05}}):
        assert [r["status"] for r in run_batch(r2, out, **change)] == ["ok"], change
        again = run_batch([r1, r2, r4], out, **change)
        assert _statuses(again) == {"sphere_r1.ply": "ok", "sphere_r2.ply": "skipped", "sphere_r4.ply": "ok"}, change
        assert {r["status"] for r in run_batch([r1, r2, r4], out, **change)} == {"skipped"}, change
    record = json.loads((out / "sphere_r2.ply.json").read_text())
    assert record["settings"]["smooth"]["iterations"] == 2 and record["settings"]["method"] == "taubin"
    assert set(record["settings"]["smooth"]) == {"iterations", "lam", "mu", "weights", "boundary"}
    assert record["curvtensor"] == ct.__version__ and record["input"]["path"] == str(Path(r2).resolve())
    assert record["input"]["size"] == os.path.getsize(r2)


def test_rerun_redoes_changed_inputs_tampered_outputs_and_other_versions(scans, tmp_path, monkeypatch):
    import curvtensor.batch as batch

    out = tmp_path / "results"
    files = str(scans / "sphere_*.ply")
    run_batch(files, out)
    r1, r2, r4 = (scans / f"sphere_r{r}.ply" for r in (1, 2, 4))
    os.utime(r1, ns=(10**18, 10**18))  # touched, same bytes: the SHA-256 matches
    size = r2.stat().st_size
    s = surfaces.icosphere(level=2, radius=2.5)
    io.save(r2, s.vertices, s.faces)  # other coordinates, same size
    assert r2.stat().st_size == size
    assert _statuses(run_batch(files, out)) == {"sphere_r1.ply": "skipped", "sphere_r2.ply": "ok", "sphere_r4.ply": "skipped"}
    (out / "sphere_r4.ply").write_bytes((out / "sphere_r1.ply").read_bytes())  # not the output its record describes
    (out / "sphere_r1.ply.json").unlink()  # no record
    assert _statuses(run_batch(files, out)) == {"sphere_r1.ply": "ok", "sphere_r2.ply": "skipped", "sphere_r4.ply": "ok"}
    (out / "sphere_r2.ply.json").write_text("{not json")
    assert _statuses(run_batch(files, out))["sphere_r2.ply"] == "ok"
    monkeypatch.setattr(batch, "_version", lambda: "999.0")
    assert {r["status"] for r in run_batch(files, out)} == {"ok"}


def test_options_written_out_with_their_defaults_are_the_same_setting(scans, tmp_path):
    """``rings=2`` is quadric's default: an output made without options is current for it, and
    the other way round; ``jet``'s default degree is its own (4), not quadric's."""
    from curvtensor.estimators.quadric import DEFAULT_RINGS

    out = tmp_path / "results"
    one = str(scans / "sphere_r2.ply")
    assert [r["status"] for r in run_batch(one, out, method="quadric")] == ["ok"]
    assert [r["status"] for r in run_batch(one, out, method="quadric", options={"rings": DEFAULT_RINGS})] == ["skipped"]
    assert [r["status"] for r in run_batch(one, out, method="quadric", options={"degree": 2, "rings": DEFAULT_RINGS})] == ["skipped"]
    assert [r["status"] for r in run_batch(one, out, method="quadric", options={"rings": DEFAULT_RINGS + 1})] == ["ok"]
    assert [r["status"] for r in run_batch(one, out, method="quadric", options={"rings": DEFAULT_RINGS + 1})] == ["skipped"]
    assert [r["status"] for r in run_batch(one, out, method="quadric")] == ["ok"]
    assert settings(method="jet")["options"] == {"degree": 4, "rings": DEFAULT_RINGS}
    assert settings(method="jet", options={"degree": 2}) != settings(method="jet")
    assert settings(method="corrected")["options"] == {"field": "ball", "mean": "mu1", "radius": None}
    assert settings(method="taubin")["options"] == {}


def test_settings_are_checked_before_any_file(scans, tmp_path):
    for bad, match in (({"method": ["taubin"]}, "method must be"), ({"method": "quadric", "options": {"bogus": 1}}, "bogus"),
                       ({"normals": "nope"}, "normals"), ({"smooth": 1, "smoothing": {"lam": 2.0}}, "lam"),
                       ({"method": "quadric", "options": {"rings": object()}}, "options must be"),
                       ({"options": {"rings": 2}}, "'taubin' has no option 'rings'")):
        with pytest.raises(ValueError, match=match):
            run_batch(str(scans / "*.ply"), tmp_path / "o", **bad)
    assert not (tmp_path / "o").exists()


def test_summary_survives_a_killed_run_and_written_as_files_finish(scans, tmp_path, monkeypatch):
    """After each file the summary on disk holds every finished row (here: files finish slowly
    next to the table's cost, so each one rewrites it)."""
    import curvtensor.batch as batch

    out = tmp_path / "results"
    seen = []
    real = batch.process_file

    def spy(path, output, **kw):
        seen.append(sum(1 for r in _summary(out / "summary.csv") if r["status"] != "skipped"))
        time.sleep(0.2)  # a file takes far longer than writing the table
        return real(path, output, **kw)

    monkeypatch.setattr(batch, "process_file", spy)
    run_batch(str(scans / "*.ply"), out)
    assert seen == [0, 1, 2, 3]


# -- the summary is read back robustly -----------------------------------------------------------

BAD_SUMMARIES = {
    "not utf-8": b"file,output,status\n\xff\xfe\xfd,x,ok\n",
    "200 kB field": b"file,output,status,error\nx,y,failed," + b'"' + b"E" * 200_000 + b'"\n',
    "ragged rows": b"file,output,status\na,b,c,d,e\n",
    "no file column": b"name,value\na,1\n",
    "unterminated quote": b'file,output,status\n"a,b,c\n',
}


@pytest.mark.parametrize("case", BAD_SUMMARIES)
def test_unreadable_summary_is_set_aside_with_a_warning(scans, tmp_path, case):
    from curvtensor.batch import BatchWarning

    out = tmp_path / "results"
    run_batch(str(scans / "sphere_*.ply"), out)
    (out / "summary.csv").write_bytes(BAD_SUMMARIES[case])
    with pytest.warns(BatchWarning, match="set aside as summary.csv.unreadable"):
        rows = run_batch(str(scans / "*.ply"), out)
    assert [r["status"] for r in rows] == ["failed", "skipped", "skipped", "skipped"]
    assert (out / "summary.csv.unreadable").read_bytes() == BAD_SUMMARIES[case]  # kept as it was
    table = _summary(out / "summary.csv")
    assert len(table) == 4 and all(r["k1_p50"] for r in table if r["status"] == "skipped")  # from the records
    (out / "summary.csv").write_bytes(BAD_SUMMARIES[case])
    with pytest.warns(BatchWarning, match="set aside as summary.csv.unreadable.2"):
        run_batch(str(scans / "*.ply"), out)


def test_cli_warns_on_one_line_of_an_unreadable_summary(scans, tmp_path, capsys):
    out = tmp_path / "results"
    assert main(["batch", str(scans / "sphere_r1.ply"), "--out", str(out), "-q"]) == 0
    (out / "summary.csv").write_bytes(BAD_SUMMARIES["not utf-8"])
    assert main(["batch", str(scans / "sphere_r1.ply"), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "0 done, 1 skipped" in captured.out
    (line,) = captured.err.splitlines()
    assert line.startswith("curvtensor batch: warning: ") and "utf-8" in line and "set aside" in line


# -- hostile text --------------------------------------------------------------------------------

HOSTILE_PLY = ("ply\nformat ascii 1.0\nelement \x1b[2J\x1b]0;pwned\x07\x07\x00\u202e\u2028".encode()
               + b"B" * 200_000 + b" 3\nend_header\n")


def test_hostile_header_is_sanitized_in_rows_summary_and_stderr(scans, tmp_path, capsys):
    (scans / "hostile.ply").write_bytes(HOSTILE_PLY)
    out = tmp_path / "results"
    assert main(["batch", str(scans / "*.ply"), "--out", str(out), "-q"]) == 1
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 2 and all(line.startswith("failed: ") for line in lines)  # broken.ply, hostile.ply
    hostile = next(line for line in lines if "hostile.ply" in line)
    assert "element \\x07\\x00\\u202e " in hostile and "characters cut" in hostile
    for raw in ("\x1b", "\x07", "\x00", "\u202e", "\u2028", "pwned"):
        assert raw not in err
    assert len(hostile) < 1200
    text = (out / "summary.csv").read_text(encoding="utf-8")
    for raw in ("\x1b", "\x07", "\x00", "\u202e", "\u2028"):
        assert raw not in text
    error = next(r for r in _summary(out / "summary.csv") if r["file"].endswith("hostile.ply"))["error"]
    assert len(error) <= 1000 and error.startswith("MeshError: ") and "hostile.ply: header line 3" in error
    # the rerun reads that summary back (no field over csv's limit) and retries only the failures
    assert main(["batch", str(scans / "*.ply"), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "0 done, 3 skipped" in captured.out and "warning" not in captured.err


def test_earlier_failures_stand_until_retried_or_gone(scans, tmp_path):
    out = tmp_path / "results"
    run_batch(str(scans / "*.ply"), out)
    run_batch(str(scans / "sphere_r1.ply"), out, method="meyer")
    table = {Path(r["file"]).name: r["status"] for r in _summary(out / "summary.csv")}
    assert table == {"broken.ply": "failed", "sphere_r1.ply": "ok", "sphere_r2.ply": "ok", "sphere_r4.ply": "ok"}
    (scans / "broken.ply").unlink()
    (out / "sphere_r4.ply").unlink()
    run_batch(str(scans / "sphere_r2.ply"), out)
    table = {Path(r["file"]).name: r["status"] for r in _summary(out / "summary.csv")}
    assert table == {"sphere_r1.ply": "ok", "sphere_r2.ply": "skipped"}  # gone input, gone output: rows gone


# -- long names ------------------------------------------------------------------------------------


def test_output_name_of_254_characters(scans, tmp_path):
    from curvtensor.batch import record_path

    stem = "s" * 250
    (scans / f"{stem}.ply").write_bytes((scans / "sphere_r1.ply").read_bytes())
    out = tmp_path / "results"
    rows = run_batch(str(scans / f"{stem}.ply"), out)
    assert rows[0]["status"] == "ok", rows[0]["error"]
    assert (out / f"{stem}.ply").is_file() and len(f"{stem}.ply") == 254
    record = record_path(out / f"{stem}.ply")
    assert record.is_file() and len(record.name) <= 255 and record.name.endswith(".json")
    assert run_batch(str(scans / f"{stem}.ply"), out)[0]["status"] == "skipped"
    assert sorted(p.name for p in out.iterdir()) == sorted([f"{stem}.ply", record.name, "summary.csv"])


# -- workers end with the batch --------------------------------------------------------------------


def _busy_scans(tmp_path, count):
    """``count`` spheres of 163,842 vertices in ``tmp_path/scans``: large enough that a parallel
    batch over them is still running when a test stops it or kills one of its workers, and that
    writing an output (the window in which its temporary exists) outlasts the tests' polling."""
    scans = tmp_path / "scans"
    scans.mkdir()
    s = surfaces.icosphere(level=7)
    for i in range(count):
        io.save(scans / f"s{i}.ply", s.vertices * (1 + i), s.faces)
    return scans


def _live_processes_of_session(sid):
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            fields = Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid and fields[0] != "Z":  # state, ppid, pgrp, session
            out.append(int(d))
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM", "Ctrl-C"])
def test_killed_parallel_batch_leaves_no_worker(tmp_path, how):
    """``--workers 2`` stopped while both workers are busy: within seconds no process of the
    batch is left, no temporary file either; a rerun redoes exactly what was not finished."""
    scans = _busy_scans(tmp_path, 16)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(Path(ct.__file__).parents[1]), os.environ.get("PYTHONPATH")]))}
    p = subprocess.Popen([sys.executable, "-m", "curvtensor", "batch", str(scans / "*.ply"), "--out", str(out),
                          "--workers", "2", "-q"], start_new_session=True, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline:  # both workers running, one output finished
            busy = out.is_dir() and sum(n.startswith(".") for n in os.listdir(out)) >= 1
            if busy and any(n.endswith(".ply.json") and n[0] != "." for n in os.listdir(out)) and len(_live_processes_of_session(p.pid)) >= 3:
                break
            assert p.poll() is None, p.communicate()
            time.sleep(0.02)
        else:
            pytest.fail("the batch did not get going")
        if how == "Ctrl-C":
            os.killpg(p.pid, signal.SIGINT)  # what the terminal does: the whole foreground group
        else:
            os.kill(p.pid, getattr(signal, how))
        code = p.wait(timeout=60)
        assert code == {"SIGKILL": -9, "SIGTERM": 143, "Ctrl-C": 130}[how], p.communicate()
        deadline = time.monotonic() + 20
        while _live_processes_of_session(p.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _live_processes_of_session(p.pid) == []  # every worker ended with its batch
    finally:
        for pid in _live_processes_of_session(p.pid):
            os.kill(pid, signal.SIGKILL)
    names = os.listdir(out)
    left = [n for n in names if n.startswith(".")]
    if how == "SIGKILL":  # nothing can catch it: only a summary being rewritten at that moment
        assert all(n.startswith(".summary.") for n in left), names
    else:
        assert not left, names  # no temporary left
    done = {n[:-len(".ply.json")] for n in names if n.endswith(".ply.json")}
    assert 1 <= len(done) < 16
    time.sleep(1.0)  # nothing is written after the end
    assert sorted(os.listdir(out)) == sorted(names)
    table = _summary(out / "summary.csv")  # a killed batch leaves its summary, a moment old
    assert {Path(r["file"]).stem for r in table} <= done and all(r["status"] == "ok" for r in table)
    rows = run_batch(str(scans / "*.ply"), out)
    assert not [n for n in os.listdir(out) if n.startswith(".")]  # the rerun removes what a kill left
    assert {Path(r["file"]).stem for r in rows if r["status"] == "skipped"} == done
    assert {Path(r["file"]).stem for r in rows if r["status"] == "ok"} == {f"s{i}" for i in range(16)} - done


def test_cli_batch_settings(scans, tmp_path, capsys):
    out = tmp_path / "results"
    one = str(scans / "sphere_r2.ply")
    assert main(["batch", one, "--out", str(out), "-q", "--method", "quadric", "--option", "rings=2",
                 "--normals", "angle", "--smooth", "1", "--lam", "0.5", "--weights", "cotangent"]) == 0
    made = json.loads((out / "sphere_r2.ply.json").read_text())["settings"]
    assert made["method"] == "quadric" and made["options"] == {"degree": 2, "rings": 2} and made["normals"] == "angle"
    assert made["smooth"]["iterations"] == 1 and made["smooth"]["lam"] == 0.5 and made["smooth"]["weights"] == "cotangent"
    row = _summary(out / "summary.csv")[0]
    assert (row["method"], row["options"], row["normals"], row["smooth"]) == ("quadric", '{"degree": 2, "rings": 2}', "angle", "1")
    for bad, said in ((["--option", "rings"], "NAME=VALUE"), (["--method", "quadric", "--option", "bogus=1"], "bogus"),
                      (["--smooth", "-1"], "smooth")):
        assert main(["batch", one, "--out", str(tmp_path / "other"), *bad]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and said in err, err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_worker_that_dies_fails_its_file_and_is_replaced(tmp_path):
    import threading

    scans = _busy_scans(tmp_path, 8)
    out = tmp_path / "out"
    killed = []

    def kill_one_busy_worker():
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and not killed:
            if out.is_dir() and any(n.startswith(".s") for n in os.listdir(out)):
                for d in os.listdir("/proc"):
                    try:
                        stat = Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()
                        cmd = Path(f"/proc/{d}/cmdline").read_bytes()
                    except (OSError, ValueError):
                        continue
                    if int(stat[1]) == os.getpid() and b"spawn_main" in cmd and b"resource_tracker" not in cmd:
                        os.kill(int(d), signal.SIGKILL)
                        killed.append(int(d))
                        return
            time.sleep(0.01)

    watcher = threading.Thread(target=kill_one_busy_worker)
    watcher.start()
    rows = run_batch(str(scans / "*.ply"), out, workers=2)
    watcher.join()
    assert killed
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and "worker died (exit code -9)" in failed[0]["error"]
    assert sum(r["status"] == "ok" for r in rows) == 7  # the rest done by the others and a replacement
    assert not [n for n in os.listdir(out) if n.startswith(".")]
    again = run_batch(str(scans / "*.ply"), out, workers=2)
    assert [r["status"] for r in again].count("ok") == 1  # only the one that failed


def test_a_rerun_removes_the_temporaries_a_killed_batch_left(tmp_path):
    """SIGKILL cannot be caught: a batch killed while rewriting its summary (or a worker while
    writing an output) leaves a hidden temporary; the next run over the same files removes it."""
    from curvtensor.io.atomic import temporary_name

    scans = tmp_path / "scans"
    scans.mkdir()
    s = surfaces.icosphere(level=1)
    io.save(scans / "a.ply", s.vertices, s.faces)
    out = tmp_path / "out"
    out.mkdir()
    stale = [out / temporary_name(out / name).replace("X" * 8, "deadbeef") for name in ("summary.csv", "a.ply", "a.ply.json")]
    foreign = out / ".notes.deadbeef.txt"  # not a temporary of a file this batch writes: kept
    for path in stale + [foreign]:
        path.write_text("partial")
    rows = run_batch(str(scans / "*.ply"), out)
    assert [r["status"] for r in rows] == ["ok"]
    assert not any(p.exists() for p in stale) and foreign.exists()
