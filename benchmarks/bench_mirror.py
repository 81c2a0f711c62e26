"""Benchmark: build and export a mirrored model; time per step and each step's share.

    python benchmarks/bench_mirror.py [--repeat N]

Builds the wave sheet of ``examples/wave_sheet.py``, folds it by two planes (method c), checks
that it does not pass through itself, and writes every output, ``--repeat`` times; prints the
median time of each step, its share of the total, and its ratio to the baseline measured in the
same run (reading the STEP sheet).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))

import wave_sheet  # noqa: E402

from nurbsfold.export.bundle import write_outputs  # noqa: E402
from nurbsfold.sheet.io import read_sheet  # noqa: E402
from nurbsfold.methods.mirror.reflection import mirror_fold  # noqa: E402

PLANES = [([0, 0, 90], [0, 0.8, 1]), ([0, 0, 30], [0, -0.5, -1])]


def run_once(folder: Path) -> dict:
    times = {}
    t0 = time.perf_counter()
    sheet = read_sheet(folder / "wave.step")
    times["read STEP sheet"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    model = mirror_fold(sheet, PLANES, check_collisions=False)
    times["mirror fold (2 planes)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    assert not model.self_intersections()          # what mirror_fold checks by default
    times["collision check"] = time.perf_counter() - t0
    report = write_outputs(model, folder / "out", "wave", thickness=1.5, method="c")
    times.update({f"export: {k}": v for k, v in report["timings_s"].items()})
    return times


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        wave_sheet.write_sheet(folder)
        runs = [run_once(folder) for _ in range(args.repeat)]
    steps = list(runs[0])
    med = {s: statistics.median(r[s] for r in runs) for s in steps}
    total = sum(med.values())
    base = med["read STEP sheet"]
    print(f"mirror benchmark: median of {args.repeat} runs, baseline = read STEP sheet ({base * 1e3:.1f} ms)")
    print(f"{'step':34s} {'median ms':>10s} {'share':>7s} {'x baseline':>11s}")
    for s in steps:
        print(f"{s:34s} {med[s] * 1e3:10.1f} {med[s] / total:7.1%} {med[s] / base:11.2f}")
    print(f"{'total':34s} {total * 1e3:10.1f} {1:7.1%} {total / base:11.2f}")


if __name__ == "__main__":
    main()
