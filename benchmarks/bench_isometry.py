"""Benchmark: method (a), newton vs relax on the same tripod meshes.

    python benchmarks/bench_isometry.py [--sizes 1000 10000] [--huge] [--budget SECONDS] [--variant plane]

Each mesh is the guessed tripod of :mod:`nurbsfold.designs.tripod_isometry` (quad strips along
the layout's rulings and cone fans, the creases guessed 2 mm off) with as many strips as give
about the asked number of vertices, flattened once; then the equalize goals of the tripod build
(EqualLength, Anchor on the top, Planarize, Rod on the creases decaying, a decaying pull to the
guess, OnPlane on the ground; relax fades its decaying goals over 400 sweeps, newton over 8
iterations) are solved by each backend from the same start.  Newton runs to
1e-12 or 100 iterations or the time budget; relax runs until it reaches 1e-12 or the budget
(default: 10 x newton's time, at least 5 s, at most 120 s).  Printed per backend: time,
iterations, final max relative residual (what each reaches in its time), peak traced memory
(tracemalloc: numpy/scipy's Python-side allocations, not the sparse factor's C heap, so newton's
peak is a lower bound), the linear solver, and the ratios relax / newton.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np

from nurbsfold.designs.tripod_isometry import equalize_goals, guess_mesh
from nurbsfold.methods.isometry.enforcement import flatten, solve

_TOL = 1e-12


#: (strips per curved panel, edges per ruling) for the benchmark sizes: whole-ruling strips at 1k,
#: rulings cut into segments above (whole-ruling strips of 10k vertices are ~600:1 slivers)
SHAPES = {1000: (164, 1), 10000: (120, 8), 100000: (400, 26)}


def tripod_mesh(n_vertices: int, variant: str = "plane"):
    """The guessed and flattened tripod with about ``n_vertices`` vertices."""
    strips, segments = SHAPES.get(n_vertices, (max(4, int(round(n_vertices / 6.1))), 1))
    guessed = guess_mesh(variant, resolution=strips, segments=segments)
    flat = flatten(guessed.mesh, tol=_TOL, max_iter=20)
    return guessed, flat.mesh


def run(guessed, mesh, variant: str, method: str, budget: float | None) -> dict:
    stop = {}
    t_end = None if budget is None else time.perf_counter() + budget

    def watch(it, residual):
        stop["it"], stop["res"] = it, residual
        if t_end is not None and time.perf_counter() > t_end:
            raise TimeoutError

    goals = equalize_goals(guessed, mesh, variant)
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        res = solve(mesh, goals, method, tol=_TOL, check=False, progress=watch,
                    max_iter=100 if method == "newton" else 10 ** 7,
                    decay_iterations=8 if method == "newton" else 400)      # relax: fade over 400 sweeps
        out = {"iterations": res.iterations, "residual": float(res.history[-1, 0]), "converged": res.converged,
               "solver": res.linear_solver}
    except TimeoutError:
        out = {"iterations": stop.get("it", 0), "residual": stop.get("res", np.nan), "converged": False,
               "solver": "(budget)"}
    out["time"] = time.perf_counter() - t0
    out["peak_mb"] = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    return out


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1000, 10000])
    parser.add_argument("--huge", action="store_true", help="also about 100k vertices (slow: see the README)")
    parser.add_argument("--budget", type=float, default=None, help="time budget per backend run, seconds")
    parser.add_argument("--variant", default="plane", choices=["basic", "plane", "straight"])
    args = parser.parse_args(argv)
    print(f"{'vertices':>9s} {'backend':>7s} {'time s':>8s} {'iters':>7s} {'residual':>10s} {'conv':>5s} "
          f"{'peak MB':>8s}  linear solver")
    out = {}
    for n in args.sizes + ([100000] if args.huge else []):
        t0 = time.perf_counter()
        guessed, mesh = tripod_mesh(n, args.variant)
        prep = time.perf_counter() - t0
        newton = run(guessed, mesh, args.variant, "newton", args.budget or 60.0)
        budget = args.budget if args.budget is not None else min(max(5.0, 10 * newton["time"]), 120.0)
        relax = run(guessed, mesh, args.variant, "relax", budget)
        for name, r in (("newton", newton), ("relax", relax)):
            print(f"{mesh.n_vertices:9d} {name:>7s} {r['time']:8.2f} {r['iterations']:7d} {r['residual']:10.2e} "
                  f"{str(r['converged']):>5s} {r['peak_mb']:8.1f}  {r['solver']}")
        print(f"{'':9s} {'ratio':>7s} {relax['time'] / newton['time']:8.2f} "
              f"{relax['iterations'] / max(newton['iterations'], 1):7.1f} "
              f"{relax['residual'] / newton['residual']:10.2e} {'':5s} {relax['peak_mb'] / newton['peak_mb']:8.2f}"
              f"   (relax / newton; mesh built and flattened in {prep:.1f} s)")
        out[mesh.n_vertices] = {"newton": newton, "relax": relax}
    return out


if __name__ == "__main__":
    main()
