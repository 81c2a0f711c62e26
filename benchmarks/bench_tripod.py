"""Benchmark: the tripod by method (b) — rebuild after a parameter change, exports, convergence.

    python benchmarks/bench_tripod.py [--repeat N] [--no-export]

1. Rebuild: change one parameter (the height, by a little each time) and rebuild the model
   without exporting, per variant; median time, and the ratio to the 20 ms target and to a
   baseline measured in the same run (building one leg patch and its development).
2. Export: the time of every output of the default tripod (``write_outputs``).
3. Convergence of the constructive crease: the isometry error of one cone construction (a leg of
   the tripod) against the number of spans of the fitted t(u), for cubic and quintic fits, with
   the observed order log(e1/e2) / log(h1/h2).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import replace

import numpy as np

from bench_speed import cpu_median as _median_time
from nurbsfold.designs import tripod as T
from nurbsfold.export.bundle import write_outputs
from nurbsfold.advice.compare import convergence as study


def rebuild(repeat: int) -> dict:
    """Median rebuild time per variant (s), printed against the 20 ms target and a baseline."""
    par = T.TripodParameters()
    lay = T.layout(par)
    base = _median_time(lambda i: T._leg_panel(lay, 0, par.radius, par).patch.development.points([0.5], [0.5]),
                        repeat)
    print(f"rebuild after a parameter change (median of {repeat}); baseline = one leg patch "
          f"+ development: {base * 1e3:.1f} ms")
    print(f"{'variant':10s} {'ms':>8s} {'x target 20 ms':>15s} {'x baseline':>11s}")
    out = {"baseline": base}
    for variant in T.VARIANTS:
        out[variant] = _median_time(lambda i: T.build_tripod(variant, replace(par, height=par.height + 0.01 * i)),
                                    repeat)
    previous = T.build_tripod("straight", par)
    out["straight, warm start"] = _median_time(
        lambda i: T.build_tripod("straight", replace(par, height=par.height + 0.01 * (i + 1)), start=previous), repeat)
    for name, t in out.items():
        if name != "baseline":
            print(f"{name:10s} {t * 1e3:8.1f} {t / 0.020:15.1f} {t / base:11.1f}")
    return out


def export() -> dict:
    """Time of every export step of tripod-b-straight (s)."""
    tri = T.build_tripod("straight")
    with tempfile.TemporaryDirectory() as tmp:
        report = write_outputs(tri.model, tmp, "tripod-b-straight", thickness=1.0, method="b")
    timings = report["timings_s"]
    total = sum(timings.values())
    print(f"\nexports of tripod-b-straight (one run; target all exports <= 1 s): total {total:.2f} s")
    for k, v in timings.items():
        print(f"  {k:14s} {v * 1e3:9.1f} ms {v / total:7.1%}")
    return timings


def convergence() -> dict:
    """RigidMotion error of the constructive crease vs spans of t(u); returns degree -> last order."""
    print("\nconvergence of the constructive crease (leg 1, cone 1a): isometry error vs uniform spans"
          " of t(u)")
    print(f"{'degree':>6s} {'spans':>6s} {'error':>10s} {'order':>6s}")
    orders = {}
    for degree, (spans, errors) in study().items():
        prev = None
        for n, err in zip(spans, errors):
            order = ""
            if prev and n != prev[0] and err < prev[1]:
                orders[degree] = np.log(prev[1] / err) / np.log(n / prev[0])
                order = f"{orders[degree]:6.2f}"
            print(f"{degree:6d} {n:6d} {err:10.2e} {order:>6s}")
            prev = (n, err)
    return orders


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--no-export", action="store_true")
    args = parser.parse_args(argv)
    rebuild(args.repeat)
    if not args.no_export:
        export()
    convergence()


if __name__ == "__main__":
    main()
