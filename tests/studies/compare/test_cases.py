"""`curvtensor.studies.compare.cases`: what is compared — every method of ours registered, every
case of a known kind, each mesh named once."""

import pytest

from curvtensor.estimators import METHODS
from curvtensor.mesh.normals import NORMAL_WEIGHTS
from curvtensor.studies import compare


def test_our_methods_are_registered_with_known_normals():
    for key, (method, options, normals) in compare.OURS.items():
        assert method in METHODS, key
        assert normals in NORMAL_WEIGHTS and isinstance(options, dict)
    assert set(METHODS) <= {method for method, _, _ in compare.OURS.values()}  # every method compared


@pytest.mark.parametrize("quick", [True, False])
def test_cases_have_known_kinds_and_distinct_families(quick):
    cases = compare.clean_cases(quick)
    assert len(cases) == (5 if quick else 34)  # the 29 clean meshes of docs/methods.md and five binary masks
    for case in cases:
        assert case.kind in compare.KINDS and case.kind not in ("noisy", "smoothed")
    labels = [c.label for c in cases if c.label is not None]
    assert len(labels) == len(set(labels))


def test_quick_meshes_are_named_once_and_the_noisy_ones_follow_the_clean():
    entries = [entry for entry, _, _ in compare.meshes(True)]
    names = [e["name"] for e in entries]
    assert len(names) == len(set(names))
    kinds = [e["kind"] for e in entries]
    assert kinds[-2:] == ["noisy", "smoothed"] and "noisy" not in kinds[:-2]
    assert entries[-1]["noise"] == 0.25 and entries[-1]["smoothed"] is True
