"""Every figure the issues ask for, in one run, with a summary (about 5–10 minutes on 2 cores).

    python benchmarks/run_all.py [--quick] [--table]

0. the speed table of a parametric rebuild (``bench_speed``): every figure beside its target,
   the ratio and a baseline measured in the same run (``--table``: only this);
1. per-ruling evaluation rates (rulings per second, median of 5) of a patch, its development and
   the constructive crease's closed form v*(u), against evaluating the directrix alone (baseline);
2. the tripod's rebuild per variant and the exports of tripod-b-straight (``bench_tripod``);
3. method (a): newton vs relax on the same tripod meshes of about 1k and 10k vertices
   (``bench_isometry``; ``--quick`` only 1k; 100k with ``bench_isometry.py``'s default sizes);
4. method (b): the convergence order of the constructive crease (cubic and quintic fits of t(u));
5. the mirror bench (read, fold, export a STEP sheet).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_isometry  # noqa: E402
import bench_speed  # noqa: E402
import bench_mirror  # noqa: E402
import bench_tripod  # noqa: E402
from nurbsfold.designs import tripod as T  # noqa: E402
from nurbsfold.methods.constructive.construction import Cone, crease_terms, solutions_2d  # noqa: E402


def _median(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def per_ruling_rates(n: int = 100_000) -> dict:
    """Rulings per second of the core evaluations on a leg of the tripod (a rational quadratic
    generalised cylinder) and of the closed-form crease on it."""
    par = T.TripodParameters()
    lay = T.layout(par)
    legs = [T._leg_panel(lay, k, par.radius, par) for k in range(3)]
    apices = [T._apex(lay, k, par.tilt, par, "plane") for k in range(3)]
    (leg, tangent, hint), _ = T._crease_inputs(lay, legs, apices, 0)
    patch = leg.patch
    u = np.linspace(*patch.domain, n)
    v = np.full(n, 0.5)
    gen = Cone(apices[0])
    cands, p13, p12 = solutions_2d(leg, gen, tangent=tangent)
    a2 = min(cands, key=lambda c: np.linalg.norm(c - hint))
    runs = {
        "directrix point (baseline)": lambda: patch.p(u),
        "patch point": lambda: patch.points(u, v),
        "development point": lambda: patch.development.points(u, v),
        "crease v*(u), closed form": lambda: crease_terms(leg, u, gen, a2, p13, p12),
    }
    rates = {name: n / _median(fn) for name, fn in runs.items()}
    base = rates["directrix point (baseline)"]
    print(f"per-ruling evaluation rates ({n} rulings, CPU median of 5)")
    print(f"{'evaluation':30s} {'rulings/s':>12s} {'x baseline time':>16s}")
    for name, r in rates.items():
        print(f"{name:30s} {r:12.3g} {base / r:16.2f}")
    return rates


def isometry(quick: bool) -> dict:
    sizes = [1000] if quick else [1000, 10000]
    print(f"\nmethod (a): newton vs relax on tripod meshes ({', '.join(map(str, sizes))} vertices; "
          "100k: bench_isometry.py with its default sizes)")
    return bench_isometry.main(["--sizes", *map(str, sizes)])     # relax gets 10x newton's time, <= 120 s


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats; (a) up to 10k vertices")
    parser.add_argument("--table", action="store_true", help="only the speed table (bench_speed)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    table = bench_speed.main(["--repeat", "1" if args.quick else "3"])
    if args.table:
        return
    print()
    rates = per_ruling_rates()
    print()
    rebuild = bench_tripod.rebuild(3 if args.quick else 5)
    exports = bench_tripod.export()
    orders = bench_tripod.convergence()
    iso = isometry(args.quick)
    print()
    bench_mirror.main(["--repeat", "1" if args.quick else "3"])
    print(f"\n===== summary ({time.perf_counter() - t0:.0f} s) =====")
    for name, value, target, unit, _ in table:
        print(f"{name.strip()}: {value:.3g} {unit} (target {target:.3g})")
    print(f"patch evaluation: {rates['patch point']:.3g} rulings/s; development {rates['development point']:.3g}; "
          f"closed-form crease {rates['crease v*(u), closed form']:.3g}")
    print("tripod (b) rebuild: " + ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in rebuild.items() if k != "baseline")
          + " (target 20 ms)")
    print(f"tripod (b) straight exports: {sum(exports.values()):.2f} s in all (target 1 s); slowest "
          + ", ".join(f"{k} {v:.2f} s" for k, v in sorted(exports.items(), key=lambda kv: -kv[1])[:3]))
    print("(b) convergence order: " + ", ".join(f"degree {d}: {o:.2f}" for d, o in orders.items())
          + " (expected degree + 1)")
    for n, r in (iso or {}).items():
        print(f"(a) {n} vertices: newton {r['newton']['time']:.2f} s ({r['newton']['iterations']} it, "
              f"{r['newton']['residual']:.1e}), relax {r['relax']['time']:.2f} s ({r['relax']['residual']:.1e}); "
              f"relax / newton time {r['relax']['time'] / r['newton']['time']:.1f}x")


if __name__ == "__main__":
    main()
