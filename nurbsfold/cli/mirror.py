"""``nurbsfold mirror``: fold the developable faces of a STEP file by mirror planes (method (c))."""

from __future__ import annotations

import time
from pathlib import Path

from .common import Progress, add_offset, add_output_kinds, plane, summary, thickness
from .shop import add_shop_options, shop_options

def register(subparsers) -> None:
    """Add ``mirror`` to an argparse sub-parsers object (what ``parser.add_subparsers()``
    returned)."""
    mirror = subparsers.add_parser(
        "mirror", help="fold developable faces from a STEP file by mirror planes (method c)",
        description="Read developable faces (degree 1 in one direction) from a STEP file, reflect "
                    "the sheet in each plane in turn (the side the normal points to is reflected), "
                    "and write NAME.step (solid), NAME-surface.step, NAME.dxf, NAME.svg, NAME.fold, "
                    "NAME.png and NAME.json into the output folder (or the kinds --outputs names).")
    mirror.add_argument("input", help="STEP file with the developable faces of the sheet")
    mirror.add_argument("--plane", action="append", required=True, metavar="OX,OY,OZ,NX,NY,NZ",
                        help="mirror plane: a point and a normal in mm (repeat for several folds)")
    mirror.add_argument("--thickness", type=thickness, default=1.0, metavar="T",
                        help="sheet thickness of the STEP solid in mm (default 1.0)")
    add_offset(mirror)
    mirror.add_argument("-o", "--output", default="out", metavar="DIR",
                        help="output folder (default: out)")
    mirror.add_argument("--fuse", action="store_true",
                        help="fuse the panel solids into one solid (slow: minutes for many panels)")
    mirror.add_argument("--flat-folds", choices=("refuse", "keep"), default="refuse",
                        help="a crease whose fold angle reaches 180 deg or changes sign along it: "
                             "refuse it (default) or keep it and report it in the metrics")
    add_output_kinds(mirror)
    mirror.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    add_shop_options(mirror)
    mirror.set_defaults(func=run)


def run(args) -> int:
    from ..export.bundle import output_steps, write_outputs
    from ..sheet.io import read_sheet
    from ..methods.mirror.reflection import mirror_fold

    planes = [plane(p, i) for i, p in enumerate(args.plane)]
    shop = shop_options(args)
    t0 = time.perf_counter()
    sheet = read_sheet(args.input)
    t_read = time.perf_counter() - t0
    model = mirror_fold(sheet, planes, name=Path(args.input).stem, flat_folds=args.flat_folds)
    t_fold = time.perf_counter() - t0 - t_read
    progress = Progress(output_steps(args.outputs), args.quiet)
    report = write_outputs(
        model, args.output, Path(args.input).stem, thickness=args.thickness, offset=args.offset,
        neutral=args.neutral,
        fuse=args.fuse,
        method="c (mirror)",
        parameters={"input": str(args.input), "planes": [list(o) + list(n) for o, n in planes]},
        outputs=args.outputs, timings={"read": t_read, "fold": t_fold}, progress=progress, shop=shop)
    progress.done()
    summary(report, args.output)
    return 0
