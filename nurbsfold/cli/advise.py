"""``nurbsfold advise [FILE | --tripod METHOD-VARIANT | --example NAME] [--json]``: which design
methods (a), (b), (c) can make a model, and why not the others."""

from __future__ import annotations

import json

from ..errors import InputError

def register(subparsers) -> None:
    """Add ``advise`` to an argparse sub-parsers object (what ``parser.add_subparsers()``
    returned)."""
    from ..advice import GALLERY

    advise = subparsers.add_parser(
        "advise", help="say which design methods (a), (b), (c) can make a model, and why not the others",
        description="The method advisor: for every crease and for the whole model, "
                    "which of (a) isometry enforcement, (b) constructive and (c) mirror reflection apply, "
                    "why not the others, and what design change would make them apply.")
    advise.add_argument("file", nargs="?", metavar="FILE",
                        help="a STEP, OBJ or FOLD file (needs nurbsfold.analysis, the 'analyze' part)")
    advise.add_argument("--tripod", metavar="METHOD-VARIANT",
                        help="the tripod by method a, b or c in variant basic, plane or straight (e.g. b-straight)")
    advise.add_argument("--example", choices=GALLERY, metavar="NAME",
                        help=f"a gallery model of examples/: {', '.join(GALLERY)}")
    advise.add_argument("--json", action="store_true", help="print the verdicts as JSON")
    advise.set_defaults(func=run)


def run(args) -> int:
    """``nurbsfold advise``: print the advisor's verdicts."""
    from ..advice.advisor import advise
    from ..advice.from_analysis import describe_file
    from ..advice.compare import gallery_model, tripod_model

    given = [x for x in (args.file, args.tripod, args.example) if x]
    if len(given) != 1:
        raise InputError("advise: give exactly one of FILE, --tripod METHOD-VARIANT or --example NAME")
    if args.file:
        advice = advise(describe_file(args.file))
    elif args.tripod:
        advice = advise(tripod_model(args.tripod))
    else:
        advice = advise(gallery_model(args.example))
    if args.json:
        print(json.dumps(advice.as_dict(), indent=2, default=float))
    else:
        print(advice.text())
    return 0
