"""``nurbsfold tripod``: build the curved-folded tripod by method (a), (b) or (c) and write its outputs."""

from __future__ import annotations

import argparse

from .common import (Progress, SolveProgress, add_jobs, add_offset, add_output_kinds, add_solver_options, count, distance,
                     overrides, summary, thickness, unconverged)
from .shop import add_shop_options, shop_options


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
                             "triangle (default for b; c allows basic, its default, and plane)")
    tripod.add_argument("--set", action="append", metavar="NAME=VALUE",
                        help="change a parameter (repeatable); see the list below")
    tripod.add_argument("--thickness", type=thickness, default=1.0, metavar="T",
                        help="sheet thickness of the STEP solid in mm (default 1.0)")
    add_offset(tripod)
    tripod.add_argument("--fuse", action="store_true",
                        help="fuse the panel solids into one solid (slow: minutes)")
    tripod.add_argument("-o", "--output", default="out", metavar="DIR",
                        help="output folder (default: out)")
    tripod.add_argument("--resolution", type=count, default=None, metavar="N",
                        help="method a: strips per curved panel (default 16)")
    add_solver_options(tripod, "1e-12")
    tripod.add_argument("--guess", type=distance, default=None, metavar="MM",
                        help="method a: how far the guessed creases are off, in mm (default 2)")
    add_output_kinds(tripod)
    add_jobs(tripod)
    add_shop_options(tripod)
    tripod.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    tripod.set_defaults(func=run)


def _variant(args):
    from ..export.variant import Variant, parameters_class

    variant = Variant(method=args.method, variant=args.variant, thickness=args.thickness, offset=args.offset,
                      neutral=args.neutral,
                      fuse=args.fuse,
                      resolution=args.resolution, guess=args.guess, solver=args.solver, tol=args.tol,
                      max_iter=args.max_iter)
    variant.check()
    variant.overrides = overrides(args.set, parameters_class(args.method))
    return variant


def run(args) -> int:
    from ..export.kinds import output_steps
    from ..export.variant import build_variant

    variant = _variant(args)
    progress = Progress(output_steps(args.outputs), args.quiet)
    solve_progress = SolveProgress(args.quiet, args.tol or (1e-10 if args.solver == "relax" else 1e-12)) if variant.method == "a" else None
    if solve_progress:
        progress.before = solve_progress.finish    # keep the solver's last line on a terminal
    built = build_variant(variant, args.output, outputs=args.outputs, progress=progress,
                          solve_progress=solve_progress, shop=shop_options(args), jobs=args.jobs)
    progress.done()
    if variant.method != "a":
        summary(built.report, args.output)
        return 0
    m, tri, fit = built.report["metrics"], built.design, built.fit
    print(f"{variant.name}: {m['vertices']} vertices, {m['faces']} faces; isometry {m['isometry']:.1e}, "
          f"quads planar {m['planarity']:.1e}, equalize {tri.equalize.iterations} iterations "
          f"({variant.solver}{unconverged(tri.equalize)}); NURBS fit: developability defect {fit.defect:.1e}, facets off the fit "
          f"{fit.facet_distance:.1e}")
    print(f"wrote {len(built.report['files'])} files to {args.output}: {', '.join(built.report['files'])}")
    return 0


def _tripod_epilog() -> str:
    from ..designs.tripod_parameters import MirrorTripodParameters, TripodParameters

    lines = []
    for title, cls in (("method b", TripodParameters), ("method c", MirrorTripodParameters)):
        defaults = cls()
        lines.append(f"parameters of {title} (--set NAME=VALUE):")
        for name, unit in cls.UNITS.items():
            lines.append(f"  {name:12s} {getattr(defaults, name):>8g} {unit:4s} {cls.HELP[name]}")
        for variant, changed in cls.VARIANT_DEFAULTS.items():
            given = ", ".join(f"{k}={v:g}" for k, v in changed.items())
            lines.append(f"  (--variant {variant}: its own defaults {given})")
    return "\n".join(lines)
