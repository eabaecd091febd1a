"""`curvtensor.studies.compare.report` and the command line: the files written (atomically), and
the options."""

import json

import numpy as np

import pytest

from curvtensor.cli import main
from curvtensor.studies import compare


def test_files_written(quick):
    out, _ = quick
    for name in ("compare.json", "compare.md", "convergence.png", "noise.png"):
        assert (out / name).stat().st_size > 0
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temp files left


def test_no_peers_flag(tmp_path):
    assert main(["compare", "--out", str(tmp_path), "--quick", "--quiet", "--no-peers"]) == 0
    result = json.loads((tmp_path / "compare.json").read_text())
    assert result["peers"] == []
    assert all(not r.get("peer") for m in result["meshes"] for r in m["results"].values())


def test_out_must_be_a_directory(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["compare", "--out", str(f), "--quick", "--quiet"]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_convergence_orders_fit_the_slope():
    """error = c h^p on a family gives order p; a method missing on a mesh is fitted on the rest;
    the quick run's sphere and torus families get a table in the report."""
    mesh = lambda h, e: {"family": "f", "kind": "mask", "edge": h, "results": e}
    result = {
        "ours": ["a", "b"],
        "peers": ["c"],
        "meshes": [
            mesh(0.1, {"a": {"principal": 0.1**2}, "b": {"principal": 3 * 0.1**-1}, "c": {}}),
            mesh(0.05, {"a": {"principal": 0.05**2}, "b": {"principal": 3 * 0.05**-1}, "c": {"principal": 0.5}}),
            mesh(0.025, {"a": {"principal": 0.025**2}, "b": {"principal": 3 * 0.025**-1}, "c": {}}),
            {"family": "g", "kind": "regular", "edge": 0.1, "results": {}},  # one mesh: no series
        ],
    }
    orders = compare.convergence_orders(result)
    assert list(orders) == ["f"]
    assert orders["f"]["edges"] == [0.025, 0.05, 0.1]
    m = orders["f"]["methods"]
    assert m["a"]["order"] == pytest.approx(2.0) and m["b"]["order"] == pytest.approx(-1.0)
    assert m["c"]["order"] is None and m["c"]["errors"] == [None, 0.5, None]


def test_report_has_the_convergence_table(quick):
    out, result = quick
    text = (out / "compare.md").read_text()
    assert "## Convergence" in text
    for family in compare.convergence_orders(result):
        assert f"**{family}**" in text


def test_t1_proxy_against_spheres():
    """The T1 proxies on exact values: a sphere of radius 0.5 mm (|k| = 2/mm) has no vertex above
    5/mm and p99 2; one of radius 0.1 mm (10/mm) has all of them; NaN rows are left out."""
    k = np.full(100, 2.0)
    assert compare.t1_proxy(k, k) == {"above": 0.0, "p99": 2.0, "valid": 1.0}
    k = np.concatenate([np.full(30, -10.0), np.full(70, 2.0), [np.nan]])
    r = compare.t1_proxy(k, 0.5 * k)
    assert r["above"] == pytest.approx(0.3) and r["valid"] == pytest.approx(100 / 101)
    assert r["p99"] == pytest.approx(10.0)
    assert compare.t1_proxy([np.nan], [np.nan]) == {"above": None, "p99": None, "valid": 0.0}


def test_report_has_the_t1_table(quick):
    """The quick run says the T1 case was not run; a result with it gets its table, ranked by p99."""
    out, result = quick
    assert result["t1"] == [] and result["t1_missing"] == "not in the quick run"
    assert "Not run: not in the quick run." in (out / "compare.md").read_text()
    t1 = {"name": "MNI152 T1 2 mm, level 0.5", "n_vertices": 3, "results": {
        "taubin": {"above": 0.02, "p99": 9.9, "valid": 1.0, "time_s": 0.1},
        "corrected": {"above": 0.0003, "p99": 0.5, "valid": 0.95, "time_s": 2.0},
        "libigl": {"error": "RuntimeError: x", "peer": True},
    }}  # fmt: skip
    text = compare.report_markdown({**result, "t1": [t1], "t1_missing": None})
    section = text.split("## The MNI152 T1 template")[1]
    assert section.index("| corrected | 0.030 % | 0.5 | 95.0 % | 2000 |") < section.index("| taubin | 2.000 % | 9.9 |")
    assert "| libigl (peer) | failed: RuntimeError: x" in section


@pytest.mark.slow
def test_t1_case_on_the_template():
    """The T1 case on nilearn's 2 mm template (skipped without its data), ours only: taubin's
    proxies are those of docs/smoothing.md (2.0 % above 5/mm, p99 9.9/mm), and corrected at the
    default radius is far below them."""
    meshes, missing = compare.t1_meshes()
    if not meshes:
        pytest.skip(missing)
    (entry, V, F), = meshes[:1]
    [scored] = compare.run_t1([(entry, V, F)])
    taubin, corrected = scored["results"]["taubin"], scored["results"]["corrected"]
    assert taubin["above"] == pytest.approx(0.0203, abs=0.001) and taubin["p99"] == pytest.approx(9.92, abs=0.05)
    assert corrected["p99"] < taubin["p99"] / 2 and corrected["above"] < taubin["above"] / 2


def test_no_t1_flag(tmp_path):
    assert main(["compare", "--out", str(tmp_path), "--quick", "--quiet", "--no-peers", "--no-t1"]) == 0
    result = json.loads((tmp_path / "compare.json").read_text())
    assert result["t1"] == [] and result["t1_missing"] == "not asked for"
