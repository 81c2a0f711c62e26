"""The ``nurbsfold`` command line: one module per command (``register`` adds its parser, ``run``
runs it), the helpers they share in :mod:`nurbsfold.cli.common`.

Every error nurbsfold raises on purpose becomes one line on stderr and exit code 2; no output
file is left half-written (see :func:`nurbsfold.export.bundle.write_outputs`).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import warnings

from ..collector import paused
from ..errors import NurbsfoldError, SolveWarning
from . import advise, analyze, batch, compare, construct, isometry, mirror, tripod
from .common import Parser

#: The commands in the order of ``nurbsfold --help``: each module has ``register(subparsers)``
#: and ``run(args)``.
COMMANDS = (mirror, tripod, construct, isometry, analyze, advise, compare, batch)
#: Commands that run for as long as their table or their cluster does (the others build, read or
#: write one model and end).
LONG_RUNNING = ("batch",)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="nurbsfold", description="Exact curved-crease folding on B-rep NURBS.")
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"nurbsfold {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv=None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit code.

    A command of one model runs with Python's cyclic garbage collector paused
    (:func:`nurbsfold.collector.paused`); :data:`LONG_RUNNING` commands keep it."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings(record=True) as caught, \
                (contextlib.nullcontext() if args.command in LONG_RUNNING else paused()):
            warnings.simplefilter("always", SolveWarning)
            code = args.func(args)
        for w in caught:                 # one line each, after the summary (the files are written)
            if issubclass(w.category, SolveWarning):
                print(f"nurbsfold: warning: {w.message}", file=sys.stderr)
            else:
                warnings.showwarning(w.message, w.category, w.filename, w.lineno)
        return code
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
