"""``curvtensor compare --out DIR``: every estimator (and the installed peers) on the same meshes.

Writes ``DIR/compare.json``, ``DIR/compare.md``, ``DIR/convergence.png`` and ``DIR/noise.png``
(see `curvtensor.studies.compare`). ``--quick`` runs a handful of small meshes (for tests);
``--no-peers`` leaves the other libraries out even when they are installed; ``--no-t1`` the
MNI152 T1 case (nilearn's template) of the full run.
"""

from __future__ import annotations

import sys

from . import UsageError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "compare",
        help="compare every curvature estimator (and installed peers) on analytic meshes",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--quick", action="store_true", help="a few small meshes, one noise level (seconds)")
    p.add_argument("--no-peers", action="store_true", help="leave out libigl, PyMeshLab, VTK and trimesh")
    p.add_argument("--no-t1", action="store_true", help="leave out the MNI152 T1 case (nilearn) of the full run")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=main)


def main(args) -> int:
    from pathlib import Path

    from ..studies import compare

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a directory")
    progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    result = compare.run(quick=args.quick, with_peers=not args.no_peers, t1=False if args.no_t1 else None, progress=progress)
    for path in compare.write(result, out):
        print(path)
    return 0
