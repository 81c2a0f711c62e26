"""``nurbsfold tripod``: build the curved-folded tripod by method (a), (b) or (c) and write its outputs."""

from __future__ import annotations

import argparse
import sys
import time

from ..errors import InputError
from .common import Progress, SolveProgress, count, distance, overrides, summary, thickness
from .shop import add_shop_options, shop_options

def _run_a(args) -> int:
    from ..designs.tripod import TripodParameters
    from ..designs.tripod_isometry import (DEFAULT_GUESS, DEFAULT_RESOLUTION, build_isometry_tripod,
                                           solve_report)
    from ..export.bundle import STEPS, write_outputs
    from ..methods.isometry.strip_fit import fit_strips

    if args.fuse:
        raise InputError("--fuse applies to --method b and c (method a writes one prism per mesh face)")
    args.resolution = args.resolution or DEFAULT_RESOLUTION
    args.guess = DEFAULT_GUESS if args.guess is None else args.guess
    variant = args.variant or "straight"
    params = TripodParameters.with_overrides(overrides(args.set, TripodParameters))
    tri = build_isometry_tripod(variant, params, resolution=args.resolution, guess=args.guess,
                                method=args.solver, progress=SolveProgress(args.quiet))
    if not args.quiet and sys.stderr.isatty():
        sys.stderr.write("\n")
    t0 = time.perf_counter()
    fit = fit_strips(tri.mesh_model)
    name = f"tripod-a-{variant}"
    progress = Progress(STEPS, args.quiet)
    report = write_outputs(
        tri.mesh_model, args.output, name, thickness=args.thickness, method="a (isometry enforcement)",
        parameters={"variant": variant, **params.as_dict(), "resolution": args.resolution,
                    "guess_mm": args.guess, "solver": args.solver},
        timings={"build": tri.build_time, "nurbs fit": time.perf_counter() - t0}, progress=progress,
        extra_report={"solve": solve_report(tri), "nurbs_fit": fit.as_dict()}, shop=shop_options(args))
    progress.done()
    m = report["metrics"]
    print(f"{name}: {m['vertices']} vertices, {m['faces']} faces; isometry {m['isometry']:.1e}, "
          f"quads planar {m['planarity']:.1e}, equalize {tri.equalize.iterations} iterations "
          f"({args.solver}); NURBS fit: developability defect {fit.defect:.1e}, facets off the fit "
          f"{fit.facet_distance:.1e}")
    print(f"wrote {len(report['files'])} files to {args.output}: {', '.join(report['files'])}")
    return 0


def register(subparsers) -> None:
    """Add ``tripod`` to an argparse sub-parsers object (what ``parser.add_subparsers()``
    returned)."""
    tripod = subparsers.add_parser(
        "tripod", help="build the curved-folded tripod and write all its outputs",
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog=_tripod_epilog(),
        description="Build the curved-folded tripod (three curved creases around a triangular "
                    "top) and write tripod-METHOD-VARIANT.step, -surface.step, .dxf, .svg, .fold, "
                    ".png and .json into the output folder.")
    tripod.add_argument("--method", choices=["a", "b", "c"], default="b",
                        help="design method: a = isometry enforcement on a guessed ruling mesh, "
                             "b = constructive crease per ruling (default), c = mirror reflection")
    tripod.add_argument("--variant", choices=["basic", "plane", "straight"], default=None,
                        help="basic; plane: boundary on the ground; straight: the sheet is a "
                             "triangle (default for b; c allows basic only, its default)")
    tripod.add_argument("--set", action="append", metavar="NAME=VALUE",
                        help="change a parameter (repeatable); see the list below")
    tripod.add_argument("--thickness", type=thickness, default=1.0, metavar="T",
                        help="sheet thickness of the STEP solid in mm (default 1.0)")
    tripod.add_argument("--fuse", action="store_true",
                        help="fuse the panel solids into one solid (slow: minutes)")
    tripod.add_argument("-o", "--output", default="out", metavar="DIR",
                        help="output folder (default: out)")
    tripod.add_argument("--resolution", type=count, default=None, metavar="N",
                        help="method a: strips per curved panel (default 16)")
    tripod.add_argument("--solver", choices=["newton", "relax"], default="newton",
                        help="method a: newton (sparse Levenberg-Marquardt, default) or relax "
                             "(Kangaroo-style dynamic relaxation)")
    tripod.add_argument("--guess", type=distance, default=None, metavar="MM",
                        help="method a: how far the guessed creases are off, in mm (default 2)")
    tripod.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    add_shop_options(tripod)
    tripod.set_defaults(func=run)


def run(args) -> int:
    from ..export.bundle import STEPS, write_outputs

    if args.method == "a":
        return _run_a(args)
    if args.resolution is not None or args.solver != "newton" or args.guess is not None:
        raise InputError("--resolution, --solver and --guess apply to --method a only")
    shop = shop_options(args)
    if args.method == "b":
        from ..designs.tripod import TripodParameters, build_tripod

        variant = args.variant or "straight"
        params = TripodParameters.with_overrides(overrides(args.set, TripodParameters))
        tripod = build_tripod(variant, params)
        solved = {"solved_radii_mm": tripod.radii.tolist(), "solved_tilts_deg": tripod.tilts.tolist(),
                  "closure_residual": tripod.closure}
        method = "b (constructive)"
    else:
        from ..designs.tripod_mirror import MirrorTripodParameters, build_mirror_tripod

        variant = args.variant or "basic"
        params = MirrorTripodParameters.with_overrides(overrides(args.set, MirrorTripodParameters))
        tripod = build_mirror_tripod(variant, params)
        solved, method = {}, "c (mirror reflection)"
    name = f"tripod-{args.method}-{variant}"
    progress = Progress(STEPS, args.quiet)
    parameters = {"variant": variant, **params.as_dict(), **solved}
    report = write_outputs(tripod.model, args.output, name, thickness=args.thickness, fuse=args.fuse,
                           method=method, parameters=parameters,
                           timings={"build": tripod.build_time}, progress=progress, shop=shop)
    progress.done()
    summary(report, args.output)
    return 0


def _tripod_epilog() -> str:
    from ..designs.tripod import TripodParameters
    from ..designs.tripod_mirror import MirrorTripodParameters

    lines = []
    for title, cls in (("method b", TripodParameters), ("method c", MirrorTripodParameters)):
        defaults = cls()
        lines.append(f"parameters of {title} (--set NAME=VALUE):")
        for name, unit in cls.UNITS.items():
            lines.append(f"  {name:12s} {getattr(defaults, name):>8g} {unit:4s} {cls.HELP[name]}")
    return "\n".join(lines)
