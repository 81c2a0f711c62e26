"""Benchmark: method (a), newton vs relax on the same tripod meshes at 1k, 10k and 100k vertices.

    python benchmarks/bench_isometry.py [--sizes 1000 10000 100000] [--budget SECONDS] [--variant plane]

Each mesh is the guessed tripod of :mod:`nurbsfold.designs.tripod_isometry` (quad strips along
the layout's rulings and cone fans, the creases guessed 2 mm off) with as many strips as give
about the asked number of vertices; its planar twin is the guess's conformal map with straight
rulings (:func:`~nurbsfold.designs.tripod_isometry.straighten_twin`: the joint equalize step moves
both frames, so a least-squares twin first is not needed).  Then the equalize goals of the
tripod build (EqualLength, Anchor on the top, Planarize, Rod on the creases decaying, a decaying
pull to the guess, straight rulings in both frames (StraightRulings: their inner vertices
eliminated), OnPlane on the ground) are solved by each
backend from the same start, to an isometry of 1e-10 (every goal's largest relative residual).

Printed per size and backend: wall and CPU time (the figure that counts on a shared machine) to 1e-10 (or what it reached in its budget),
iterations (Newton steps with the number of factorisations, or relaxation sweeps), peak memory
(traced Python-side allocations, in a second run of the same solve: the timed run is untraced;
and the process's resident high-water mark, which includes the sparse factor), the linear solver; then the ratio newton/relax in time and the iteration count at
each size against the one at 1k (target: within 2x).  Targets: 10k <= 2 s, 100k <= 30 s.  relax
gets 10x newton's CPU time (at least 5 s, at most 120 s): it is Kangaroo's update rule (momentum,
damped only on reversal) with one read of each Jacobian pattern, the fair baseline.

Two more rows per size:

- **kangaroo**: ``relax`` against an open re-implementation of Kangaroo's own solver
  (:func:`kangaroo_lengths`: plain numpy, edge-length goals only — every edge moves its ends by
  half its defect, a particle moves by the mean of its moves on top of its velocity, which is
  damped by 0.9 only where the move reverses it), on the same goals (the solved mesh's bracing
  edge lengths, from the guessed 3D mesh) for the same CPU time: the residual each reaches and
  its sweeps per second.
- **far start**: newton from the solved mesh shrunk by 6 % about vertex 0 (every edge 6 % short),
  the twin kept, EqualLength + Planarize + that vertex anchored (:func:`far_start`): time,
  iterations and the residual reached (target 1e-10).
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc

import numpy as np

from nurbsfold.designs.tripod_isometry import equalize_goals, guess_mesh, straighten_twin
from nurbsfold.meshes.fold_mesh import FoldMesh
from nurbsfold.methods.isometry.enforcement import equalize, flatten, solve
from nurbsfold.methods.isometry.goals import Length

TOL = 1e-10
TARGETS = {10000: 2.0, 100000: 30.0}
#: CPU seconds of the traced run that measures relax's memory
MEMORY_BUDGET = 3.0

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
    """One backend to :data:`TOL` or its time ``budget``; the figures of the run.  Time and memory
    come from two runs of the same solve: tracing Python's allocations costs time (measured: 0.5 s
    of 3.6 s CPU at 10k vertices), so the timed run is untraced; the memory run (for ``relax`` at
    most :data:`MEMORY_BUDGET` of CPU: its memory does not grow with the sweeps) is traced."""
    out = _solve(guessed, mesh, variant, method, budget)
    traced = _solve(guessed, mesh, variant, method, budget if method == "newton" else min(budget, MEMORY_BUDGET),
                    trace=True)
    out["peak_mb"] = traced["peak_mb"]
    out["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def _solve(guessed, mesh, variant: str, method: str, budget: float, trace: bool = False) -> dict:
    stop = {"it": 0, "res": np.nan}
    t_end = time.process_time() + budget            # CPU time: the machine is shared

    def watch(it, residual):
        stop["it"], stop["res"] = it, residual
        if time.process_time() > t_end:
            raise TimeoutError

    goals = equalize_goals(guessed, mesh, variant)
    if trace:
        tracemalloc.start()
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        res = solve(mesh, goals, method, tol=TOL, check=False, progress=watch,
                    max_iter=100 if method == "newton" else 10 ** 7,
                    decay_iterations=8 if method == "newton" else 400)      # relax: fade over 400 sweeps
        out = {"iterations": res.iterations, "residual": float(res.history[-1, 0]), "converged": res.converged,
               "solver": res.linear_solver or "-", "mesh": res.mesh,
               "factorisations": res.factorisations, "cg": res.cg_steps}
    except TimeoutError:
        out = {"iterations": stop["it"], "residual": stop["res"], "converged": False, "solver": "(budget)",
               "mesh": None, "factorisations": 0, "cg": 0}
    out["time"], out["cpu"] = time.perf_counter() - t0, time.process_time() - c0
    if trace:
        out["peak_mb"] = tracemalloc.get_traced_memory()[1] / 2 ** 20
        tracemalloc.stop()
    return out


def kangaroo_lengths(points, edges, lengths, size, tol: float, budget: float, damping: float = 0.9):
    """Kangaroo's solver on edge-length goals, re-implemented openly: the momentum step, every
    edge's projection (both ends by half the defect along it), the mean move per particle added
    to position and velocity, the velocity damped only where the move reverses it.  Returns
    ``(sweeps, largest relative length residual, CPU seconds)`` at ``tol`` or the budget."""
    p, v = np.array(points, float), np.zeros_like(points, dtype=float)
    i, j = edges[:, 0], edges[:, 1]
    n = len(p)
    count = (np.bincount(i, minlength=n) + np.bincount(j, minlength=n)).astype(float)[:, None]
    c0, sweeps = time.process_time(), 0
    while True:
        p += v
        d = p[j] - p[i]
        length = np.sqrt(np.sum(d * d, 1))
        worst = float(np.max(np.abs(length - lengths))) / size
        if worst <= tol or time.process_time() - c0 > budget:
            return sweeps, worst, time.process_time() - c0
        m = (0.5 * (length - lengths) / length)[:, None] * d          # moves point i towards j
        move = np.stack([np.bincount(i, m[:, k], n) - np.bincount(j, m[:, k], n) for k in range(p.shape[1])], 1) / count
        v = np.where(v * move < 0, damping * v, v) + move
        p += move
        sweeps += 1


def compare_kangaroo(guessed, solved: FoldMesh, budget: float) -> dict:
    """``relax`` and :func:`kangaroo_lengths` on the same edge-length goals for the same CPU time."""
    edges = solved.bracing_edges
    lengths = np.linalg.norm(solved.vertices2d[edges[:, 0]] - solved.vertices2d[edges[:, 1]], axis=1)
    start, size = guessed.mesh.vertices3d, solved.size
    out = {}
    sweeps, worst, cpu = kangaroo_lengths(start, edges, lengths, size, TOL, budget)
    out["kangaroo"] = {"iterations": sweeps, "residual": worst, "cpu": cpu}
    # relax's clock starts at its first sweep, as the re-implementation's does (it has no set-up to
    # speak of); relax's own set-up (mesh topology, the goals' index maps) is reported beside it
    stop = {"it": 0, "res": np.nan, "sweeps_from": None}
    c0 = time.process_time()

    def watch(it, residual):
        now = time.process_time()
        if stop["sweeps_from"] is None:
            stop["sweeps_from"] = now
        stop["it"], stop["res"] = it, residual
        if now - stop["sweeps_from"] > budget:
            raise TimeoutError

    try:
        res = solve(FoldMesh(start, solved.faces, solved.vertices2d), [Length(edges, target=lengths)], "relax",
                    tol=TOL, check=False, max_iter=10 ** 7, progress=watch)
        stop.update(it=res.iterations, res=float(res.history[-1, 0]))
    except TimeoutError:
        pass
    setup = (stop["sweeps_from"] or time.process_time()) - c0
    out["relax"] = {"iterations": stop["it"], "residual": stop["res"], "cpu": time.process_time() - c0,
                    "setup": setup}
    return out


def far_start(solved: FoldMesh, shrink: float = 1.06) -> dict:
    """newton from ``solved`` with its 3D mesh shrunk by ``shrink`` about vertex 0 (the twin kept)."""
    a = solved.vertices3d[0]
    start = FoldMesh(a + (solved.vertices3d - a) / shrink, solved.faces, solved.vertices2d)
    c0 = time.process_time()
    res = equalize(start, anchors=[0], tol=TOL, check=False, max_iter=100)
    return {"iterations": res.iterations, "residual": float(res.history[-1, 0]), "converged": res.converged,
            "cpu": time.process_time() - c0, "factorisations": res.factorisations}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1000, 10000, 100000])
    parser.add_argument("--budget", type=float, default=None, help="CPU time budget per relax run, seconds")
    parser.add_argument("--variant", default="plane", choices=["basic", "plane", "straight"])
    parser.add_argument("--kangaroo", type=float, default=5.0, help="CPU seconds of each solver in the Kangaroo row")
    parser.add_argument("--far-sizes", type=int, nargs="*", default=[1000, 10000],
                        help="sizes with the far-start row (up to 100 newton steps: minutes at 100k)")
    args = parser.parse_args(argv)
    print(f"{'vertices':>9s} {'backend':>7s} {'wall s':>8s} {'cpu s':>8s} {'target':>7s} {'iters':>7s} "
          f"{'residual':>9s} {'conv':>5s} {'peak MB':>8s} {'rss MB':>7s}  linear solver")
    out, first = {}, None
    for n in args.sizes:
        t0 = time.perf_counter()
        guessed, mesh = tripod_mesh(n, args.variant)
        prep = time.perf_counter() - t0
        newton = run(guessed, mesh, args.variant, "newton", 600.0)
        budget = args.budget if args.budget is not None else min(max(5.0, 10 * newton["cpu"]), 120.0)
        relax = run(guessed, mesh, args.variant, "relax", budget)
        relax.pop("mesh")
        target = TARGETS.get(n)
        for name, r in (("newton", newton), ("relax", relax)):
            goal = f"{target:7.1f}" if name == "newton" and target else f"{'':7s}"
            print(f"{mesh.n_vertices:9d} {name:>7s} {r['time']:8.2f} {r['cpu']:8.2f} {goal} {r['iterations']:7d} "
                  f"{r['residual']:9.1e} {str(r['converged']):>5s} {r['peak_mb']:8.1f} {r['rss_mb']:7.0f}  {r['solver']}"
                  + (f", {r['factorisations']} factorisations, {r['cg']} cg steps" if r["factorisations"] else ""))
        first = first or newton["iterations"]
        ratio = f"{newton['cpu'] / relax['cpu']:.2g}"
        ratio = ratio if relax["converged"] else f"< {ratio} (relax not at 1e-10 in its budget)"
        print(f"{'':9s} {'':7s} newton/relax time {ratio}; relax residual / newton {relax['residual'] / newton['residual']:.1e}"
              f" at {relax['cpu'] / newton['cpu']:.1f}x the CPU time; newton iterations / at 1k "
              f"{newton['iterations'] / first:.2f} (target <= 2); mesh built in {prep:.1f} s")
        solved = newton.pop("mesh")
        if solved is None:                  # newton stopped by its budget: no solved mesh to compare on
            print(f"{'':9s} {'':7s} (no Kangaroo or far-start rows: newton did not reach the isometry)")
            out[mesh.n_vertices] = {"newton": newton, "relax": relax, "prep": prep}
            continue
        kang = compare_kangaroo(guessed, solved, args.kangaroo)
        print(f"{'':9s} {'':7s} same edge-length goals, {args.kangaroo:.0f} s CPU each: Kangaroo's solver (numpy) "
              f"{kang['kangaroo']['residual']:.1e} in {kang['kangaroo']['iterations']} sweeps, relax "
              f"{kang['relax']['residual']:.1e} in {kang['relax']['iterations']} sweeps after "
              f"{kang['relax']['setup']:.2f} s of set-up (target: relax <= Kangaroo)")
        if n not in args.far_sizes:
            out[mesh.n_vertices] = {"newton": newton, "relax": relax, "prep": prep, "kangaroo": kang}
            continue
        far = far_start(solved)
        print(f"{'':9s} {'':7s} far start (every edge 6 % short): newton {far['residual']:.1e} in {far['iterations']} "
              f"iterations, {far['cpu']:.1f} s CPU (target 1e-10)")
        out[mesh.n_vertices] = {"newton": newton, "relax": relax, "prep": prep, "kangaroo": kang, "far": far}
    return out


if __name__ == "__main__":
    main()
