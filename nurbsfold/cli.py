"""The ``nurbsfold`` command line.

Every error nurbsfold raises on purpose becomes one line on stderr and exit code 2; no output
file is left half-written (see :func:`nurbsfold.export.bundle.write_outputs`).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import time
from pathlib import Path

from .errors import InputError, NurbsfoldError


class _Progress:
    """A one-line progress display on stderr: ``[k/n] step (elapsed)``."""

    def __init__(self, total: int, quiet: bool = False):
        self.total, self.count, self.quiet = total, 0, quiet
        self.start = time.perf_counter()
        self.tty = sys.stderr.isatty()

    def __call__(self, label: str):
        self.count += 1
        if self.quiet:
            return
        line = f"[{self.count}/{self.total}] {label} ({time.perf_counter() - self.start:.1f} s)"
        if self.tty:
            sys.stderr.write("\r\033[K" + line)
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def done(self):
        if not self.quiet and self.tty:
            sys.stderr.write("\n")


def _plane(text: str, index: int):
    parts = text.replace(" ", "").split(",")
    try:
        values = [float(x) for x in parts]
    except ValueError:
        values = []
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise InputError(f"--plane #{index + 1} {text!r}: expected six numbers OX,OY,OZ,NX,NY,NZ")
    if not any(values[3:]):
        raise InputError(f"--plane #{index + 1} {text!r}: the normal NX,NY,NZ is zero")
    return values[:3], values[3:]


def _number(kind, accept, rule: str):
    """An argparse type: ``kind(text)`` that ``accept`` takes, else the ``rule`` it breaks."""
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {'a whole number' if kind is int else 'a number'}: {text!r}") from None
        if not (math.isfinite(value) and accept(value)):
            raise argparse.ArgumentTypeError(f"must be {rule}, got {text!r}")
        return value
    return parse


_thickness = _number(float, lambda v: v > 0, "a positive number of mm")
_count = _number(int, lambda v: v >= 2, "2 or more")
_distance = _number(float, lambda v: v >= 0, "a distance >= 0 mm")


def cmd_mirror(args) -> int:
    from .cli_shop import shop_options
    from .export.bundle import write_outputs
    from .io import read_sheet
    from .methods.mirror import mirror_fold

    planes = [_plane(p, i) for i, p in enumerate(args.plane)]
    shop = shop_options(args)
    t0 = time.perf_counter()
    sheet = read_sheet(args.input)
    t_read = time.perf_counter() - t0
    model = mirror_fold(sheet, planes, name=Path(args.input).stem)
    t_fold = time.perf_counter() - t0 - t_read
    progress = _Progress(9, args.quiet)
    report = write_outputs(
        model, args.output, Path(args.input).stem, thickness=args.thickness, fuse=args.fuse,
        method="c (mirror)",
        parameters={"input": str(args.input), "planes": [list(o) + list(n) for o, n in planes]},
        timings={"read": t_read, "fold": t_fold}, progress=progress, shop=shop)
    progress.done()
    _summary(report, args.output)
    return 0


def _overrides(pairs, parameters_class) -> dict:
    out = {}
    for text in pairs or []:
        name, sep, value = text.partition("=")
        if not sep:
            raise InputError(f"--set {text!r}: expected NAME=VALUE")
        try:
            number = float(value)
        except ValueError:
            raise InputError(f"--set {text!r}: {value!r} is not a number") from None
        out[name.strip()] = number
    parameters_class.with_overrides(out)   # validates names and values
    return out


class _SolveProgress:
    """Solver iterations on one line of stderr: ``equalize: iteration k, residual r``."""

    def __init__(self, quiet: bool):
        self.quiet, self.tty = quiet, sys.stderr.isatty()

    def __call__(self, step: str, iteration: int, residual: float):
        if self.quiet:
            return
        line = f"{step}: iteration {iteration}, largest residual {residual:.2e}"
        sys.stderr.write(("\r\033[K" + line) if self.tty else line + "\n")
        sys.stderr.flush()


def cmd_tripod_a(args) -> int:
    from .designs.tripod import TripodParameters
    from .designs.tripod_isometry import DEFAULT_GUESS, DEFAULT_RESOLUTION, build_isometry_tripod, solve_report
    from .export.mesh_outputs import MESH_STEPS, write_mesh_outputs
    from .methods.strip_fit import fit_strips

    from .cli_shop import refuse_shop_options

    if args.fuse:
        raise InputError("--fuse applies to --method b and c (method a writes one prism per mesh face)")
    refuse_shop_options(args, "--method b and c (method a writes its mesh's edges)")
    args.resolution = args.resolution or DEFAULT_RESOLUTION
    args.guess = DEFAULT_GUESS if args.guess is None else args.guess
    variant = args.variant or "straight"
    params = TripodParameters.with_overrides(_overrides(args.set, TripodParameters))
    tri = build_isometry_tripod(variant, params, resolution=args.resolution, guess=args.guess,
                                method=args.solver, progress=_SolveProgress(args.quiet))
    if not args.quiet and sys.stderr.isatty():
        sys.stderr.write("\n")
    t0 = time.perf_counter()
    fit = fit_strips(tri.mesh_model)
    name = f"tripod-a-{variant}"
    progress = _Progress(MESH_STEPS, args.quiet)
    report = write_mesh_outputs(
        tri.mesh_model, args.output, name, thickness=args.thickness, method="a (isometry enforcement)",
        parameters={"variant": variant, **params.as_dict(), "resolution": args.resolution,
                    "guess_mm": args.guess, "solver": args.solver},
        timings={"build": tri.build_time, "nurbs fit": time.perf_counter() - t0}, progress=progress,
        extra_report={"solve": solve_report(tri), "nurbs_fit": fit.as_dict()})
    progress.done()
    m = report["metrics"]
    print(f"{name}: {m['vertices']} vertices, {m['faces']} faces; isometry {m['isometry']:.1e}, "
          f"quads planar {m['planarity']:.1e}, equalize {tri.equalize.iterations} iterations "
          f"({args.solver}); NURBS fit: developability defect {fit.defect:.1e}, facets off the fit "
          f"{fit.facet_distance:.1e}")
    print(f"wrote {len(report['files'])} files to {args.output}: {', '.join(report['files'])}")
    return 0


def cmd_tripod(args) -> int:
    from .cli_shop import shop_options
    from .export.bundle import write_outputs

    if args.method == "a":
        return cmd_tripod_a(args)
    if args.resolution is not None or args.solver != "newton" or args.guess is not None:
        raise InputError("--resolution, --solver and --guess apply to --method a only")
    shop = shop_options(args)
    if args.method == "b":
        from .designs.tripod import TripodParameters, build_tripod

        variant = args.variant or "straight"
        params = TripodParameters.with_overrides(_overrides(args.set, TripodParameters))
        tripod = build_tripod(variant, params)
        solved = {"solved_radii_mm": tripod.radii.tolist(), "solved_tilts_deg": tripod.tilts.tolist(),
                  "closure_residual": tripod.closure}
        method = "b (constructive)"
    else:
        from .designs.tripod_mirror import MirrorTripodParameters, build_mirror_tripod

        variant = args.variant or "basic"
        params = MirrorTripodParameters.with_overrides(_overrides(args.set, MirrorTripodParameters))
        tripod = build_mirror_tripod(variant, params)
        solved, method = {}, "c (mirror reflection)"
    name = f"tripod-{args.method}-{variant}"
    progress = _Progress(9, args.quiet)
    parameters = {"variant": variant, **params.as_dict(), **solved}
    report = write_outputs(tripod.model, args.output, name, thickness=args.thickness, fuse=args.fuse,
                           method=method, parameters=parameters,
                           timings={"build": tripod.build_time}, progress=progress,
                           shop=shop)
    progress.done()
    _summary(report, args.output)
    return 0


def _tripod_epilog() -> str:
    from .designs.tripod import TripodParameters
    from .designs.tripod_mirror import MirrorTripodParameters

    lines = []
    for title, cls in (("method b", TripodParameters), ("method c", MirrorTripodParameters)):
        defaults = cls()
        lines.append(f"parameters of {title} (--set NAME=VALUE):")
        for name, unit in cls.UNITS.items():
            lines.append(f"  {name:12s} {getattr(defaults, name):>8g} {unit:4s} {cls.HELP[name]}")
    return "\n".join(lines)


def _summary(report: dict, out_dir) -> None:
    m = report["metrics"]
    print(f"{report['name']}: {report['model']['panels']} panels, {report['model']['creases']} creases; "
          f"isometry {m['isometry']:.1e}, developability {m['developability']:.1e}, "
          f"G1 {m['g1']:.1e} rad; solid {report['solid']['construction']}, "
          f"{report['solid']['volume_mm3']:.6g} mm3")
    print(f"wrote {len(report['files'])} files to {out_dir}: {', '.join(report['files'])}")


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line and exit code 2, like every other error; a value
    that starts with a minus and a digit (``--plane -5,0,0,1,0,0``) is a value, not an option."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        # argparse's own test takes only single numbers (-5, -.5) for values
        self._negative_number_matcher = re.compile(r"^-\.?\d[\d.,eE+-]*$")

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="nurbsfold", description="Exact curved-crease folding on B-rep NURBS.")
    from . import __version__

    from . import cli_shop

    parser.add_argument("--version", action="version", version=f"nurbsfold {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    mirror = sub.add_parser(
        "mirror", help="fold developable faces from a STEP file by mirror planes (method c)",
        description="Read developable faces (degree 1 in one direction) from a STEP file, reflect "
                    "the sheet in each plane in turn (the side the normal points to is reflected), "
                    "and write NAME.step (solid), NAME-surface.step, NAME.dxf, NAME.svg, NAME.fold, "
                    "NAME.png and NAME.json into the output folder.")
    mirror.add_argument("input", help="STEP file with the developable faces of the sheet")
    mirror.add_argument("--plane", action="append", required=True, metavar="OX,OY,OZ,NX,NY,NZ",
                        help="mirror plane: a point and a normal in mm (repeat for several folds)")
    mirror.add_argument("--thickness", type=_thickness, default=1.0, metavar="T",
                        help="sheet thickness of the STEP solid in mm (default 1.0)")
    mirror.add_argument("-o", "--output", default="out", metavar="DIR",
                        help="output folder (default: out)")
    mirror.add_argument("--fuse", action="store_true",
                        help="fuse the panel solids into one solid (slow: minutes for many panels)")
    mirror.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    cli_shop.add_shop_options(mirror)
    mirror.set_defaults(func=cmd_mirror)
    tripod = sub.add_parser(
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
    tripod.add_argument("--thickness", type=_thickness, default=1.0, metavar="T",
                        help="sheet thickness of the STEP solid in mm (default 1.0)")
    tripod.add_argument("--fuse", action="store_true",
                        help="fuse the panel solids into one solid (slow: minutes)")
    tripod.add_argument("-o", "--output", default="out", metavar="DIR",
                        help="output folder (default: out)")
    tripod.add_argument("--resolution", type=_count, default=None, metavar="N",
                        help="method a: strips per curved panel (default 16)")
    tripod.add_argument("--solver", choices=["newton", "relax"], default="newton",
                        help="method a: newton (sparse Levenberg-Marquardt, default) or relax "
                             "(Kangaroo-style dynamic relaxation)")
    tripod.add_argument("--guess", type=_distance, default=None, metavar="MM",
                        help="method a: how far the guessed creases are off, in mm (default 2)")
    tripod.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    cli_shop.add_shop_options(tripod)
    tripod.set_defaults(func=cmd_tripod)
    from . import cli_analysis, cli_compare, cli_methods

    cli_methods.register(sub)
    cli_analysis.register(sub)
    cli_compare.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except NurbsfoldError as exc:
        print(f"nurbsfold: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("nurbsfold: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:            # the reader went away (``nurbsfold analyze F | head``)
        sys.stderr = open(os.devnull, "w")
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
