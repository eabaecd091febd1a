"""``curvtensor compute IN -o OUT``: curvature of a mesh file, written with the mesh."""

from __future__ import annotations

import sys
import time

from ..errors import printable
from ..io.files import MESH_FORMATS, OUTPUT_FORMATS
from .smooth import add_arguments as add_smoothing_arguments


def register(sub) -> None:
    p = sub.add_parser(
        "compute",
        help="estimate curvature of a mesh file",
        description=(
            "Estimate the normal, principal curvatures and principal directions at every vertex of IN "
            f"({', '.join(MESH_FORMATS)}) and write them to OUT: .ply (binary, per-vertex properties "
            "nx ny nz k1 k2 d1x d1y d1z d2x d2y d2z mean gaussian shape_index curvedness valid reason), "
            ".vtk/.vtu (point data), .npz (all arrays), .csv, .shape.gii/.func.gii (GIfTI, one data array "
            "per field) or .curv (FreeSurfer, the one field --field). Sign: positive where the surface bends "
            "away from its normal (outward normals: a sphere of radius r has k1 = k2 = 1/r); k1 >= k2."
        ),
    )
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help=f"output file ({', '.join(OUTPUT_FORMATS[:5])})")
    p.add_argument("--method", default="taubin", help="estimator (default: taubin, the paper's)")
    p.add_argument(
        "--field", default="mean", choices=("k1", "k2", "mean", "gaussian", "shape_index", "curvedness"),
        help="the field written to a .curv output (default: mean)",
    )
    p.add_argument(
        "--normals", default="area", choices=("area", "angle", "max"), help="vertex normal weights (default: area)"
    )
    p.add_argument("--strict", action="store_true", help="fail on mesh defects instead of warning")
    p.add_argument(
        "--orient", action="store_true", help="re-orient faces consistently first (closed parts outward)"
    )
    add_smoothing_arguments(p)
    p.add_argument(
        "--max-memory", metavar="SIZE", default=None,
        help="stream a binary PLY in blocks, holding at most SIZE of mesh data (e.g. 256MB, 4GB); output .ply",
    )
    p.add_argument(
        "--scheduler", metavar="ADDRESS", default=None,
        help="stream on a Dask distributed scheduler (e.g. tcp://host:8786), SIZE per task (default 1GB); workers must see the same paths",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=run)


def run(args) -> int:
    import warnings

    from .. import estimators as api
    from ..io import files as io
    from . import _common
    from .smooth import from_args as smoothed

    out = _common.output_path(args.output, args.input, suffixes=(".ply", ".vtk", ".vtu", ".npz", ".csv", ".gii", ".curv"))
    if args.max_memory is not None or args.scheduler is not None:
        return _streamed(args, out)
    # the reader checks the faces; `curvature` (and smoothing) check the rest, their errors
    # prefixed with the file's name: the mesh is validated once, not once more beforehand
    vertices, faces = io.load(args.input)
    with warnings.catch_warnings(record=True) as caught, _common.in_file(args.input):
        warnings.simplefilter("always")
        vertices = smoothed(args, vertices, faces)  # --smooth N: lambda|mu first (Section 5); rows unchanged
        start = time.perf_counter()
        result = api.curvature(
            vertices, faces, method=args.method, normals=args.normals, strict=args.strict, orient=args.orient
        )
        seconds = time.perf_counter() - start
    io.save(out, vertices, faces, result, field=args.field)
    for w in caught:  # defects computed around: on stderr, even with --quiet
        print(f"curvtensor compute: warning: {printable(f'{args.input}: {w.message}', limit=2000)}", file=sys.stderr)
    if not args.quiet:
        print(f"{args.input} -> {out}")
        print(_common.summary(vertices, faces, result, seconds))
    return 0


def _streamed(args, out) -> int:
    """``--max-memory`` / ``--scheduler``: `curvtensor.stream.compute`, block by block."""
    import warnings

    from .. import stream
    from . import UsageError

    if args.smooth or args.orient:
        raise UsageError("--smooth and --orient need the whole mesh; they do not stream with --max-memory/--scheduler")
    if out.suffix.lower() != ".ply":
        raise UsageError(f"{args.output}: streamed output is binary PLY; use a .ply path")
    if args.scheduler is not None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise UsageError("--scheduler needs dask.distributed: pip install 'curvtensor[batch]'") from None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = stream.compute(args.input, out, max_memory=args.max_memory or "1GB", method=args.method,
                           normals=args.normals, strict=args.strict, scheduler=args.scheduler)
    for w in caught:
        print(f"curvtensor compute: warning: {args.input}: {w.message}", file=sys.stderr)
    if not args.quiet:
        print(f"{args.input} -> {out}")
        print(f"vertices {s['vertices']}, faces {s['faces']}, method {args.method}, {s['seconds']:.3f} s, "
              f"{s['blocks']} blocks of {s['block_vertices']} vertices (halo {s['halo_ratio']:.3f} per vertex)")
        print(f"  k1 min {s['k1_min']:+.4g} max {s['k1_max']:+.4g}; k2 min {s['k2_min']:+.4g} max {s['k2_max']:+.4g}")
        print(f"  invalid vertices {s['invalid']}" + (" (values NaN; see the 'reason' field)" if s["invalid"] else ""))
    return 0
