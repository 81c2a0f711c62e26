"""The ``advise`` and ``compare`` commands (issue 6), for the ``nurbsfold`` command line.

:func:`register` adds them to the ``nurbsfold`` sub-command parser::

    nurbsfold advise [FILE | --tripod METHOD-VARIANT | --example NAME] [--json]
    nurbsfold compare -o DIR [--quick]

``advise FILE`` reads the file through ``nurbsfold.analysis.describe_file`` when that part of
issue 6 is installed; without it the command refuses a file in one line.  :func:`main` runs the
two commands on their own (the same errors: one line on stderr, exit code 2).
"""

from __future__ import annotations

import json
import sys
import time

from .errors import InputError


def register(subparsers) -> None:
    """Add ``advise`` and ``compare`` to an argparse sub-parsers object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        What ``parser.add_subparsers()`` returned.
    """
    from .compare import GALLERY

    advise = subparsers.add_parser(
        "advise", help="say which design methods (a), (b), (c) can make a model, and why not the others",
        description="The method advisor (seed section 5): for every crease and for the whole model, "
                    "which of (a) isometry enforcement, (b) constructive and (c) mirror reflection apply, "
                    "why not the others, and what design change would make them apply.")
    advise.add_argument("file", nargs="?", metavar="FILE",
                        help="a STEP, OBJ or FOLD file (needs nurbsfold.analysis, the 'analyze' part)")
    advise.add_argument("--tripod", metavar="METHOD-VARIANT",
                        help="the tripod by method a, b or c in variant basic, plane or straight (e.g. b-straight)")
    advise.add_argument("--example", choices=GALLERY, metavar="NAME",
                        help=f"a gallery model of examples/: {', '.join(GALLERY)}")
    advise.add_argument("--json", action="store_true", help="print the verdicts as JSON")
    advise.set_defaults(func=cmd_advise)
    compare = subparsers.add_parser(
        "compare", help="build the tripod by (a), (b), (c) and write the comparison report",
        description="Build the tripod by the three methods in every variant each allows and write "
                    "DIR/comparison.md (table, ordering, refused variants, advisor's verdicts), "
                    "DIR/comparison.json and four PNG figures.")
    compare.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    compare.add_argument("--quick", action="store_true",
                         help="reduced resolutions (seconds instead of a minute or two)")
    compare.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    compare.set_defaults(func=cmd_compare)


def cmd_advise(args) -> int:
    """``nurbsfold advise``: print the advisor's verdicts."""
    from .advisor import advise, describe_file
    from .compare import gallery_model, tripod_model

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


def cmd_compare(args) -> int:
    """``nurbsfold compare``: build, measure and write the report."""
    from .compare import compare

    start = time.perf_counter()

    def progress(label: str) -> None:
        if not args.quiet:
            sys.stderr.write(f"[{time.perf_counter() - start:5.1f} s] {label}\n")
            sys.stderr.flush()

    result = compare(args.output, quick=args.quick, progress=progress)
    o = result.ordering
    print(f"smooth-surface accuracy: (c) {o['c_max']:.1e} < (b) {o['b_min']:.1e}..{o['b_max']:.1e} < "
          f"(a) {o['a_min']:.1e}: ordering {'holds' if o['holds'] else 'does NOT hold'}")
    print(f"wrote {len(result.files)} files to {args.output} in {result.seconds:.0f} s: {', '.join(result.files)}")
    return 0


def main(argv=None) -> int:
    """Run ``advise`` or ``compare`` alone (the ``nurbsfold`` parser wires them in through
    :func:`register`)."""
    from .cli import main as cli_main

    return cli_main(argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
