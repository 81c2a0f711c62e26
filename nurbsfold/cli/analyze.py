"""``nurbsfold analyze FILE``: the patch and crease analysis on the command line.

:func:`register` adds the sub-command to the main parser (:func:`nurbsfold.cli.build_parser`), which
runs :func:`run` with its error handling: every :class:`~nurbsfold.errors.NurbsfoldError` is one
line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..errors import InputError

DESCRIPTION = (
    "Analyse a folded sheet: a STEP file of faces, an OBJ mesh or a FOLD file (its folded form). "
    "Splits the surface into patches by kind (plane, cylinder, cone, tangent developable, general "
    "developable, non-developable) with their rulings and Gaussian curvature, locates warped regions, "
    "and characterises every crease (curvature, torsion, inflections, lines/arcs/conics, planarity, "
    "fold angle, Fuchs-Tabachnikov check). Prints the report; --json and --png (or -o DIR, both) "
    "write it as JSON and as a picture.")


def _degrees(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (math.isfinite(value) and 0 < value < 180):
        raise argparse.ArgumentTypeError(f"must be an angle in (0, 180) degrees, got {text!r}")
    return value


def register(subparsers) -> argparse.ArgumentParser:
    """Add ``analyze`` to ``subparsers`` (the object ``ArgumentParser.add_subparsers`` returns)."""
    p = subparsers.add_parser("analyze", help="analyse the patches and creases of a STEP, OBJ or FOLD file",
                              description=DESCRIPTION)
    p.add_argument("file", help="STEP (.step/.stp), OBJ (.obj) or FOLD (.fold) file")
    p.add_argument("--json", metavar="PATH", help="write the report as JSON to PATH")
    p.add_argument("--png", metavar="PATH", help="write the picture (patch kinds, rulings, creases) to PATH")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="write NAME-analysis.json and NAME-analysis.png into DIR (created if missing)")
    p.add_argument("--crease-angle", type=_degrees, metavar="DEG",
                   help="edges folding more than DEG degrees are creases (default: 0.057 for STEP, "
                        "20 for meshes; FOLD M/V assignments are used when present)")
    p.add_argument("-q", "--quiet", action="store_true", help="print only the one-line verdict (not the report)")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    """Run ``nurbsfold analyze`` on parsed arguments; returns the exit code."""
    from ..analysis import analyze
    from ..atomic import atomic_bundle

    changes = {} if args.crease_angle is None else {"crease_angle": math.radians(args.crease_angle)}
    for flag, value in (("--json", args.json), ("--png", args.png)):
        if value is not None and Path(value).is_dir():
            raise InputError(f"{flag} {value}: is a folder; give a file path (or use -o DIR)")
    result = analyze(args.file, **changes)
    if args.quiet:
        print(f"{result.name}: {result.verdict['summary']}")
    else:
        sys.stdout.write(result.text())
    written = []
    if args.json:
        written.append(result.write_json(args.json))
    if args.png:
        written.append(result.write_png(args.png))
    if args.output:
        stem = Path(args.file).stem
        with atomic_bundle(args.output) as staging:
            result.write_json(staging / f"{stem}-analysis.json")
            result.write_png(staging / f"{stem}-analysis.png")
        written += [Path(args.output) / f"{stem}-analysis.json", Path(args.output) / f"{stem}-analysis.png"]
    if written and not args.quiet:
        print("wrote " + ", ".join(str(w) for w in written))
    return 0
