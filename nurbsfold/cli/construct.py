"""``nurbsfold construct``: method (b) on the user's own STEP face.

    nurbsfold construct INPUT.step (--apex X,Y,Z | --direction DX,DY,DZ [--length MM])
                        (--through P1 --through P2 | --through P1 --tangent TX,TY,TZ) [--face K] ...

The command parses its arguments, calls
:func:`nurbsfold.methods.constructive.sheet_step.construct_on_sheet` and writes the seven files
with :func:`nurbsfold.export.bundle.write_outputs`.  Every error is one line on stderr with exit
code 2 and leaves the output folder as it was.
"""

from __future__ import annotations

import time

from ..errors import InputError
from .common import Progress, add_outputs, number, numbers, output_name, summary
from .shop import add_shop_options, shop_options

_POINT = "U,V or X,Y,Z"
_length = number(float, lambda v: v > 0, "a positive length in mm")
CONSTRUCT = (
    "Method (b) on a sheet of your own: read a developable face from a STEP file, generate a cone "
    "(--apex) or a cylinder (--direction) across the crease found in closed form on every ruling, "
    "through two points (--through twice) or through a point with a tangent (--through, --tangent), "
    "and write NAME.step (solid), NAME-surface.step, NAME.dxf, NAME.svg, NAME.fold, NAME.png and "
    "NAME.json: the trimmed face and the generated panel, joined by the crease (a file of several "
    "faces: --face K picks the input, the others are left out). A crease point is U,V (the face's "
    "patch parameters: u along its curved direction, over the range `nurbsfold analyze` prints, v "
    "in [0, 1] along its rulings), FU,FV with --fractions (fractions of those ranges: 0.2,0.3 is a "
    "fifth of the way along U and three tenths of the way up the ruling) or X,Y,Z (a point on the "
    "surface, within 1e-4 of its size). A refused step names the face's U and V ranges and what "
    "would work: the apex heights (or cylinder directions) that keep the crease inside the face, "
    "with an apex (or direction) that builds, and where P2 may lie on its ruling. The tangent's "
    "component along the surface "
    "normal is dropped. The summary and the report give the construction's own residual, its "
    "isometry error: how far the crease misses the cone's (or cylinder's) condition in 3D against "
    "2D, relative to the face's size.")


def register(subparsers) -> None:
    """Add ``construct`` to an argparse sub-parsers object (what ``parser.add_subparsers()``
    returned)."""
    c = subparsers.add_parser("construct", help="generate a cone or cylinder across a constructive crease "
                              "on a STEP face (method b)", description=CONSTRUCT)
    c.add_argument("input", help="STEP file with the developable face(s) of the sheet")
    gen = c.add_mutually_exclusive_group(required=True)
    gen.add_argument("--apex", metavar="X,Y,Z", help="generate a cone with this apex (mm)")
    gen.add_argument("--direction", metavar="DX,DY,DZ", help="generate a cylinder with this ruling direction")
    c.add_argument("--length", type=_length, metavar="MM",
                   help="cylinder: length of its rulings in mm (default: the input's longest ruling)")
    c.add_argument("--through", action="append", required=True, metavar="P",
                   help=f"a point of the crease on the input, {_POINT} (twice: P1 and P2; once with --tangent)")
    c.add_argument("--fractions", action="store_true",
                   help="each --through is FU,FV: fractions in [0, 1] of the face's U range and of V along "
                        "the ruling there (0.5,0.5 is the middle of the face), instead of U,V or X,Y,Z")
    c.add_argument("--tangent", metavar="TX,TY,TZ", help="the crease's direction at P1 (input 2)")
    c.add_argument("--face", type=number(int, lambda v: v >= 1, "1 or more"), metavar="K",
                   help="the input face, counted from 1 (needed when the file has several)")
    c.add_argument("--choose", type=int, choices=[0, 1], default=None,
                   help="which of the two 2D solutions (default: the one whose pattern does not overlap the input)")
    add_outputs(c)
    add_shop_options(c)
    c.set_defaults(func=run)


def run(args) -> int:
    """``nurbsfold construct``: one constructive step on a STEP face, all outputs."""
    from ..export.bundle import output_steps, write_outputs
    from ..sheet.io import read_patches
    from ..methods.constructive.construction import Cone, Cylinder
    from ..methods.constructive.sheet_step import construct_on_sheet

    name = output_name(args)
    if args.apex is not None:
        if args.length is not None:
            raise InputError("--length applies to --direction (a cylinder) only")
        generator = Cone(numbers(args.apex, "--apex"))
    else:
        generator = Cylinder(numbers(args.direction, "--direction", names="DX,DY,DZ"), args.length)
    points = [numbers(p, f"--through #{i + 1}", (2,) if args.fractions else (2, 3),
                      "FU,FV (fractions, --fractions)" if args.fractions else _POINT)
              for i, p in enumerate(args.through)]
    if args.tangent is None:
        if len(points) != 2:
            raise InputError(f"--through given {len(points)} time(s): give two crease points, or one with --tangent")
        inputs = {"through": points}
    else:
        if len(points) != 1:
            raise InputError(f"--through given {len(points)} times with --tangent: give one crease point")
        inputs = {"tangent": (points[0], numbers(args.tangent, "--tangent", names="TX,TY,TZ"))}
    t0 = time.perf_counter()
    patches = read_patches(args.input)
    t_read = time.perf_counter() - t0
    step = construct_on_sheet(patches, generator, face=args.face, choose=args.choose, name=name,
                              fractions=args.fractions, **inputs)
    t_build = time.perf_counter() - t0 - t_read
    progress = Progress(output_steps(args.outputs), args.quiet)
    info = step.as_dict()
    report = write_outputs(
        step.model, args.output, name, thickness=args.thickness, offset=args.offset, neutral=args.neutral,
        method="b (constructive)",
        parameters={"input": str(args.input), "face": args.face, "choose": args.choose,
                    "apex": args.apex, "direction": args.direction, "length_mm": args.length,
                    "through": args.through, "fractions": args.fractions, "tangent": args.tangent},
        outputs=args.outputs, timings={"read": t_read, "construct": t_build}, progress=progress,
        extra_report={"construction": info}, shop=shop_options(args))
    progress.done()
    summary(report, args.output)
    crease = report["metrics"]["creases"][0]
    print(f"construction: a {info['generated_kind']} across the crease, isometry error "
          f"{info['isometry_error']:.1e} (of the face's size); crease {crease['length_3d']:.6g} mm folded, "
          f"{crease['length_2d']:.6g} mm flat, {crease['assignment']}")
    return 0
