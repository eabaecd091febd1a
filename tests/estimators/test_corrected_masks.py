"""Issue 13 on binary masks of other shapes than the ellipsoid: `corrected` at least 2x better than
libigl (H and K, relative RMS) on the paper's implicit surface, in the range where that holds
(docs/methods.md: from 81 nodes on; at 51 nodes the surface's features are 1.8 voxels across and
no radius reaches it)."""

import warnings

import numpy as np
import pytest

import curvtensor as ct
from curvtensor import surfaces as S


def _errors(k1, k2, s):
    rel = lambda est, ex: float(np.sqrt(np.mean((est - ex) ** 2) / np.mean(ex**2)))
    return rel(0.5 * (k1 + k2), 0.5 * (s.k1 + s.k2)), rel(k1 * k2, s.k1 * s.k2)


@pytest.mark.slow
@pytest.mark.parametrize("nodes, voxels", [(81, 2.5), (101, 3.0)])
def test_paper_surface_mask_twice_better_than_libigl(nodes, voxels):
    """Measured (H / K): 81 nodes corrected 0.200 / 0.349, libigl 0.509 / 0.709 (2.54x / 2.03x);
    101 nodes 0.227 / 0.329 against 0.718 / 0.912 (3.17x / 2.78x)."""
    pytest.importorskip("igl")
    from curvtensor.studies import peers

    s = S.implicit("A", nodes, mask=True)
    h = 6.0 / (nodes - 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ct.MeshWarning)
        c = ct.curvature(s.vertices, s.faces, method="corrected", radius=voxels * h)
    assert c.valid.all()
    ours = _errors(c.k1, c.k2, s)
    e = peers.estimate("libigl", s.vertices, s.faces)
    theirs = _errors(e["k1"], e["k2"], s)
    assert ours[0] <= theirs[0] / 2 and ours[1] <= theirs[1] / 2
