"""``nurbsfold compare -o DIR [--quick]``: build the tripod by the three methods and write the
comparison report (:func:`nurbsfold.advice.compare.compare`)."""

from __future__ import annotations

import sys
import time


def register(subparsers) -> None:
    """Add ``compare`` to an argparse sub-parsers object (what ``parser.add_subparsers()``
    returned)."""
    compare = subparsers.add_parser(
        "compare", help="build the tripod by (a), (b), (c) and write the comparison report",
        description="Build the tripod by the three methods in every variant each allows and write "
                    "DIR/comparison.md (table, ordering, refused variants, advisor's verdicts), "
                    "DIR/comparison.json and four PNG figures.")
    compare.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    compare.add_argument("--quick", action="store_true",
                         help="reduced resolutions (seconds instead of a minute or two)")
    compare.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    compare.set_defaults(func=run)


def run(args) -> int:
    """``nurbsfold compare``: build, measure and write the report."""
    from ..advice.compare import compare, ordering_text

    start = time.perf_counter()

    def progress(label: str) -> None:
        if not args.quiet:
            sys.stderr.write(f"[{time.perf_counter() - start:5.1f} s] {label}\n")
            sys.stderr.flush()

    result = compare(args.output, quick=args.quick, progress=progress)
    o = result.ordering
    print(f"smooth-surface accuracy: {ordering_text(o)}")
    print(f"wrote {len(result.files)} files to {args.output} in {result.seconds:.0f} s: {', '.join(result.files)}")
    return 0
