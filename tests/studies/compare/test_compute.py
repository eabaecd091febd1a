"""`curvtensor.studies.compare.compute`: every method scored on every mesh of the quick run."""

import pytest

from curvtensor.studies import compare


def test_every_method_on_every_mesh(quick):
    _, result = quick
    assert set(result["ours"]) == set(compare.OURS)
    for m in result["meshes"]:
        for key in result["ours"] + result["peers"]:
            r = m["results"][key]
            assert "error" in r or "principal" in r
        assert m["results"]["meyer"].get("eps_mean") is None  # no directions, no eps
        assert m["results"]["taubin"]["eps_mean"] is not None
        # every one of our methods gives a finite error on these clean, small meshes, except the
        # 6-edge ball on the 9x9 torus: a ball 6 edges wide holds closed loops of its tube, whose
        # vector areas cancel, so there is no ball normal (Reason.NO_NORMAL, by design)
        for key in result["ours"]:
            if key == "corrected(radius=6 edges)" and m["name"] == "torus 9x9":
                continue
            assert m["results"][key]["principal"] is not None, (m["name"], key)


def test_mean_edge_counts_each_edge_once(quick):
    # compare used its own mean over the faces' sides, counting interior edges twice: on an
    # open mesh that is not the mean edge length of the noise study and curvtensor.mesh.measure
    import numpy as np

    from curvtensor import surfaces as S
    from curvtensor.mesh.measure import mean_edge_length

    _, result = quick
    (m,) = [m for m in result["meshes"] if m["name"] == "saddle random n=11"]
    s = S.saddle(11, sampling="random")
    assert m["edge"] == pytest.approx(mean_edge_length(s.vertices, s.faces), rel=1e-12)
    sides = np.concatenate([s.faces[:, [0, 1]], s.faces[:, [1, 2]], s.faces[:, [2, 0]]])
    twice = np.linalg.norm(s.vertices[sides[:, 0]] - s.vertices[sides[:, 1]], axis=1).mean()
    assert abs(m["edge"] - twice) > 1e-6 * twice


def test_taubin_lsq_beats_taubin_on_the_torus(quick):
    _, result = quick
    torus = next(m for m in result["meshes"] if m["name"] == "torus 18x18")
    assert torus["results"]["taubin-lsq"]["eps_mean"] * 10 < torus["results"]["taubin"]["eps_mean"]
