"""Benchmark: many variants of the (b) tripod with their outputs — ``nurbsfold batch`` on a Dask
LocalCluster of 1 and of 2 worker processes against the one-process-per-variant loop
(``nurbsfold tripod`` once per variant), in one run.

    python benchmarks/bench_batch.py [--variants N] [--sample K] [--outputs LIST] [--workers 1,2]

The variants are the default tripod (``straight``) with N heights from 55 to 65 mm, every one
built and exported.  The process loop runs K of them (evenly spread over the N) as separate
processes and extrapolates its time to N (mean per process x N, printed as such): the full loop
of 100 variants is about half an hour of CPU.

Printed per configuration: the wall time for the N variants (cluster start included, and
without it), the wall time per variant, and the speed-up against the process loop, beside the
target (the loop's per-variant cost over the warm workers' per-variant cost, times the number
of workers: the imports are paid once per worker, not once per variant).  For the warm
workers the per-variant cost is split into build and export (from the results table), and
their sum compared with the task's wall time on the worker (what the imports would add shows
up as the difference).  Timings depend on the machine's load, printed too.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from nurbsfold import batch  # noqa: E402


def table(n: int) -> list[dict]:
    heights = [55.0 + 10.0 * i / max(n - 1, 1) for i in range(n)]
    return [{"name": f"v{i:03d}", "height": round(h, 6)} for i, h in enumerate(heights)]


def process_loop(rows: list[dict], sample: int, outputs: str | None) -> tuple[float, list[float]]:
    """Mean wall time of one ``nurbsfold tripod`` process, over ``sample`` rows spread evenly."""
    picks = [rows[round(i * (len(rows) - 1) / max(sample - 1, 1))] for i in range(min(sample, len(rows)))]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for row in picks:
            argv = [sys.executable, "-m", "nurbsfold", "tripod", "--set", f"height={row['height']}",
                    "-o", str(Path(tmp) / row["name"]), "-q"] + (["--outputs", outputs] if outputs else [])
            t0 = time.perf_counter()
            subprocess.run(argv, check=True, env=env, stdout=subprocess.DEVNULL)
            times.append(time.perf_counter() - t0)
    return statistics.mean(times), times


def import_time() -> float:
    """Wall time of a process that only imports what a tripod build and its export need."""
    code = "import nurbsfold.designs.tripod, nurbsfold.export.bundle, nurbsfold.cli"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    return time.perf_counter() - t0


def on_cluster(rows: list[dict], workers: int, outputs: str | None) -> dict:
    """Run the rows on a fresh LocalCluster of ``workers`` processes."""
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        client.run(batch._warm_up)
        started = time.perf_counter()
        with tempfile.TemporaryDirectory() as out:
            results = batch.run(rows, out, client=client, outputs=outputs)
        end = time.perf_counter()
    ok = results[results["status"] == "ok"]
    return {"total": end - t0, "startup": started - t0, "run": end - started, "ok": len(ok),
            "build": statistics.median(ok["build_s"]), "export": statistics.median(ok["export_s"]),
            "wall": statistics.median(ok["wall_s"]), "workers_used": ok["worker"].nunique()}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=100, metavar="N", help="variants (default 100)")
    parser.add_argument("--sample", type=int, default=4, metavar="K",
                        help="processes of the loop actually run, extrapolated to N (default 4)")
    parser.add_argument("--outputs", default=None, metavar="LIST", help="output kinds (default all)")
    parser.add_argument("--workers", default="1,2", metavar="LIST", help="cluster sizes (default 1,2)")
    args = parser.parse_args(argv)
    rows = table(args.variants)
    print(f"{args.variants} variants of tripod-b-straight (height 55..65 mm), outputs "
          f"{args.outputs or 'all'}; {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at start")
    t_import = import_time()
    per_process, sample = process_loop(rows, args.sample, args.outputs)
    loop = per_process * args.variants
    print(f"process loop: {len(sample)} processes run ({', '.join(f'{t:.1f}' for t in sample)} s), "
          f"mean {per_process:.1f} s per variant; extrapolated to {args.variants}: {loop:.0f} s "
          f"(of which imports {t_import:.1f} s per process)")
    print(f"{'configuration':22s} {'wall s':>8s} {'w/o start':>9s} {'s/variant':>9s} {'speed-up':>9s} "
          f"{'target':>7s}  warm per variant: build + export vs task wall (s)")
    print(f"{'process loop (extrap.)':22s} {loop:8.0f} {loop:9.0f} {per_process:9.2f} {1.0:9.2f} {'':>7s}")
    out = {"loop": loop, "per_process": per_process, "import": t_import}
    for workers in (int(w) for w in args.workers.split(",")):
        r = on_cluster(rows, workers, args.outputs)
        per_variant = r["run"] / args.variants
        target = workers * per_process / (r["build"] + r["export"])
        print(f"{f'dask, {workers} worker(s)':22s} {r['total']:8.0f} {r['run']:9.0f} {per_variant:9.2f} "
              f"{loop / r['total']:9.2f} {target:7.2f}  {r['build']:.2f} + {r['export']:.2f} vs "
              f"{r['wall']:.2f} ({r['ok']} ok on {r['workers_used']} workers)")
        out[workers] = r
    print(f"load average {os.getloadavg()[0]:.1f} at the end (the machine is shared: other "
          "processes slow every configuration)")
    return out


if __name__ == "__main__":
    main()
