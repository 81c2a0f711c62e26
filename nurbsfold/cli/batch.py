"""``nurbsfold batch``: build every row of a table of variants on a Dask cluster
(:mod:`nurbsfold.batch`), with a progress bar over the variants."""

from __future__ import annotations

import argparse
import sys
import time

from ..errors import InputError
from .common import add_output_kinds


class BatchProgress:
    """A progress bar over the variants on stderr: ``[#####.....] 5/12 variants (4 ok, 1 refused)
    32 s, about 45 s left``; on a terminal one line redrawn, else one line per variant."""

    def __init__(self, quiet: bool = False, width: int = 24):
        self.quiet, self.width, self.tty = quiet, width, sys.stderr.isatty()
        self.start, self.ok, self.refused, self.resumed = time.perf_counter(), 0, 0, 0

    def __call__(self, done: int, total: int, result: dict):
        if result.get("status") == "ok":
            self.ok += 1
            self.resumed += bool(result.get("resumed"))
        else:
            self.refused += 1
        if self.quiet:
            return
        elapsed = time.perf_counter() - self.start
        built = done - self.resumed
        left = (total - done) * elapsed / built if built else 0.0
        fill = round(self.width * done / total) if total else self.width
        line = (f"[{'#' * fill}{'.' * (self.width - fill)}] {done}/{total} variants "
                f"({self.ok} ok{f', {self.resumed} resumed' if self.resumed else ''}, {self.refused} refused) "
                f"{elapsed:.0f} s" + (f", about {left:.0f} s left" if done < total and built else ""))
        if self.tty:
            sys.stderr.write("\r\033[K" + line + ("\n" if done == total else ""))
        else:
            sys.stderr.write(f"{line}: {result.get('name')} {result.get('status')}\n")
        sys.stderr.flush()


def _workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, got {text!r}")
    return n


def run(args) -> int:
    from .. import batch
    from ..batch_table import grid_table

    if (args.table is None) == (not args.grid):
        raise InputError("batch: give either a TABLE file or --grid NAME=START:STOP:STEP ... (not both)")
    if args.scheduler and args.workers:
        raise InputError("--workers applies to the local cluster; an existing cluster (--scheduler) "
                         "has the workers it has")
    table = args.table if args.table is not None else grid_table(args.grid)
    progress = BatchProgress(args.quiet)
    results = batch.run(table, args.output, workers=args.workers, scheduler=args.scheduler,
                        outputs=args.outputs, progress=progress, resume=not args.rebuild)
    refused = results[results["status"] != batch.STATUS_OK]
    for name, status in zip(refused["name"], refused["status"]):
        print(f"{name}: {status}")
    resumed = f" ({progress.resumed} from an earlier run)" if progress.resumed else ""
    print(f"{len(results)} variants: {progress.ok} ok{resumed}, {len(refused)} refused or failed; "
          f"results in {args.output}/results.csv and results.parquet")
    return 0


def register(subparsers) -> None:
    """Add ``batch`` to an argparse sub-parsers object."""
    batch = subparsers.add_parser(
        "batch", help="build many variants (a table or a grid) on a Dask cluster, with a results table",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Build every row of TABLE (CSV or Parquet: columns name, design, method, variant, "
                    "thickness, method a's resolution, guess and solver, and the parameters of "
                    "'nurbsfold tripod --set'; empty cells take the defaults) or of a --grid sweep, "
                    "each exactly as 'nurbsfold tripod' builds it, into DIR/<name>/, and write "
                    "DIR/results.csv and DIR/results.parquet: per variant its parameters, status (ok "
                    "or the error), accuracy figures, flat size, times and files. Rows built by an "
                    "earlier run with the same parameters are reused.",
        epilog="examples:\n"
               "  nurbsfold batch variants.csv -o facade --outputs dxf,svg,json\n"
               "  nurbsfold batch --grid height=40:80:10 --grid leg_angle=15,20,25 -o sweep\n"
               "  nurbsfold batch variants.csv -o facade --scheduler tcp://10.0.0.5:8786")
    batch.add_argument("table", nargs="?", default=None, help="CSV or Parquet file, one row per variant")
    batch.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    batch.add_argument("--grid", action="append", metavar="NAME=START:STOP:STEP",
                       help="sweep a column instead of a TABLE: START:STOP:STEP (STOP included) or "
                            "V1,V2,... (repeat: every combination)")
    batch.add_argument("--workers", type=_workers, default=None, metavar="N",
                       help="worker processes of the local Dask cluster (default: the number of cores)")
    batch.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on an existing Dask cluster (e.g. tcp://host:8786) instead; its "
                            "workers need nurbsfold installed and DIR on a shared file system")
    add_output_kinds(batch)
    batch.add_argument("--rebuild", action="store_true",
                       help="build every row, also those an earlier run built with the same parameters")
    batch.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    batch.set_defaults(func=run)
