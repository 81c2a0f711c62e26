"""Benchmark: method (a), newton vs relax on the same tripod meshes at 1k, 10k and 100k vertices.

    python benchmarks/bench_isometry.py [--sizes 1000 10000 100000] [--budget SECONDS] [--variant plane]

Each mesh is the guessed tripod of :mod:`nurbsfold.designs.tripod_isometry` (quad strips along
the layout's rulings and cone fans, the creases guessed 2 mm off) with as many strips as give
about the asked number of vertices; its planar twin is the guess's conformal map with straight
rulings (:func:`~nurbsfold.designs.tripod_isometry.straighten_twin`: the joint equalize step moves
both frames, so a least-squares twin first is not needed).  Then the equalize goals of the
tripod build (EqualLength, Anchor on the top, Planarize, Rod on the creases decaying, a decaying
pull to the guess, straight rulings in both frames, OnPlane on the ground) are solved by each
backend from the same start, to an isometry of 1e-10 (every goal's largest relative residual).

Printed per size and backend: wall and CPU time (the figure that counts on a shared machine) to 1e-10 (or what it reached in its budget),
iterations (Newton steps with the number of factorisations, or relaxation sweeps), peak memory
(traced Python-side allocations, and the process's resident high-water mark, which includes the
sparse factor), the linear solver; then the ratio newton/relax in time and the iteration count at
each size against the one at 1k (target: within 2x).  Targets: 10k <= 2 s, 100k <= 30 s.  relax
gets 10x newton's CPU time (at least 5 s, at most 120 s): it is Kangaroo's update rule (momentum,
damped only on reversal) with one read of each Jacobian pattern, the fair baseline.
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc

import numpy as np

from nurbsfold.designs.tripod_isometry import equalize_goals, guess_mesh, straighten_twin
from nurbsfold.methods.isometry.enforcement import flatten, solve

TOL = 1e-10
TARGETS = {10000: 2.0, 100000: 30.0}

#: (strips per curved panel, edges per ruling) for the benchmark sizes: whole-ruling strips at 1k,
#: rulings cut into segments above (whole-ruling strips of 10k vertices are ~600:1 slivers)
SHAPES = {1000: (164, 1), 10000: (120, 8), 100000: (400, 26)}


def tripod_mesh(n_vertices: int, variant: str = "plane"):
    """The guessed tripod with about ``n_vertices`` vertices and its planar twin."""
    strips, segments = SHAPES.get(n_vertices, (max(4, int(round(n_vertices / 6.1))), 1))
    guessed = guess_mesh(variant, resolution=strips, segments=segments)
    twin = flatten(guessed.mesh, max_iter=0)
    return guessed, straighten_twin(guessed, twin.mesh)


def run(guessed, mesh, variant: str, method: str, budget: float) -> dict:
    """One backend to :data:`TOL` or its time ``budget``; the figures of the run."""
    stop = {"it": 0, "res": np.nan}
    t_end = time.process_time() + budget            # CPU time: the machine is shared

    def watch(it, residual):
        stop["it"], stop["res"] = it, residual
        if time.process_time() > t_end:
            raise TimeoutError

    goals = equalize_goals(guessed, mesh, variant)
    tracemalloc.start()
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        res = solve(mesh, goals, method, tol=TOL, check=False, progress=watch,
                    max_iter=100 if method == "newton" else 10 ** 7,
                    decay_iterations=8 if method == "newton" else 400)      # relax: fade over 400 sweeps
        out = {"iterations": res.iterations, "residual": float(res.history[-1, 0]), "converged": res.converged,
               "solver": res.linear_solver or "-"}
    except TimeoutError:
        out = {"iterations": stop["it"], "residual": stop["res"], "converged": False, "solver": "(budget)"}
    out["time"], out["cpu"] = time.perf_counter() - t0, time.process_time() - c0
    out["peak_mb"] = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    out["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1000, 10000, 100000])
    parser.add_argument("--budget", type=float, default=None, help="CPU time budget per relax run, seconds")
    parser.add_argument("--variant", default="plane", choices=["basic", "plane", "straight"])
    args = parser.parse_args(argv)
    print(f"{'vertices':>9s} {'backend':>7s} {'wall s':>8s} {'cpu s':>8s} {'target':>7s} {'iters':>7s} "
          f"{'residual':>9s} {'conv':>5s} {'peak MB':>8s} {'rss MB':>7s}  linear solver")
    out, first = {}, None
    for n in args.sizes:
        t0 = time.perf_counter()
        guessed, mesh = tripod_mesh(n, args.variant)
        prep = time.perf_counter() - t0
        newton = run(guessed, mesh, args.variant, "newton", 300.0)
        budget = args.budget if args.budget is not None else min(max(5.0, 10 * newton["cpu"]), 120.0)
        relax = run(guessed, mesh, args.variant, "relax", budget)
        target = TARGETS.get(n)
        for name, r in (("newton", newton), ("relax", relax)):
            goal = f"{target:7.1f}" if name == "newton" and target else f"{'':7s}"
            print(f"{mesh.n_vertices:9d} {name:>7s} {r['time']:8.2f} {r['cpu']:8.2f} {goal} {r['iterations']:7d} "
                  f"{r['residual']:9.1e} {str(r['converged']):>5s} {r['peak_mb']:8.1f} {r['rss_mb']:7.0f}  {r['solver']}")
        first = first or newton["iterations"]
        ratio = f"{newton['cpu'] / relax['cpu']:.2g}"
        ratio = ratio if relax["converged"] else f"< {ratio} (relax not at 1e-10 in its budget)"
        print(f"{'':9s} {'':7s} newton/relax time {ratio}; relax residual / newton {relax['residual'] / newton['residual']:.1e}"
              f" at {relax['cpu'] / newton['cpu']:.1f}x the CPU time; newton iterations / at 1k "
              f"{newton['iterations'] / first:.2f} (target <= 2); mesh built in {prep:.1f} s")
        out[mesh.n_vertices] = {"newton": newton, "relax": relax, "prep": prep}
    return out


if __name__ == "__main__":
    main()
