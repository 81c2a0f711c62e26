"""Benchmark: method (a), newton vs relax on perturbed developable meshes.

    python benchmarks/bench_isometry.py [--sizes 1000 10000] [--huge] [--budget SECONDS]

Each mesh is a ruling-sampled generalised cylinder (planar quads, exact planar twin) whose 3D
vertices get a smooth bump of 0.5 % of the size plus noise; ``equalize`` (EqualLength on edges and
quad diagonals, Planarize, one Anchor) drives it back.  Newton runs to 1e-10; relax runs until it
reaches 1e-10 or the time budget (default: 10 x newton's time, at least 5 s) runs out.  Printed per
backend: time, iterations, final max relative residual, peak traced memory (tracemalloc), and the
newton/relax ratios.  ``--huge`` adds a 100k-vertex mesh.  tracemalloc sees numpy/scipy's Python-side allocations, not
SuperLU's factor storage (C heap), so newton's peak is a lower bound.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np

from nurbsfold.mesh import FoldMesh
from nurbsfold.methods.isometry import equalize


def perturbed_cylinder(n_vertices: int, seed: int = 0) -> FoldMesh:
    nu = nv = int(round(np.sqrt(n_vertices)))
    r, sweep, h = 10.0, 3.0, 10.0
    th, z = np.meshgrid(np.linspace(0, sweep, nu), np.linspace(0, h, nv), indexing="ij")
    v3 = np.stack([r * np.cos(th), r * np.sin(th) + 0.3 * r * np.cos(2 * th), z], -1).reshape(-1, 3)
    sec = v3.reshape(nu, nv, 3)[:, 0, :2]
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(sec, axis=0), axis=1))])
    v2 = np.stack(np.broadcast_arrays(s[:, None], np.linspace(0, h, nv)[None]), -1).reshape(-1, 2)
    i, j = np.meshgrid(np.arange(nu - 1), np.arange(nv - 1), indexing="ij")
    a = (i * nv + j).ravel()
    quads = np.stack([a, a + nv, a + nv + 1, a + 1], 1)
    size = np.linalg.norm(np.ptp(v3, axis=0))
    c = (v3 - v3.mean(0)) / size
    bump = 0.005 * size * np.stack([np.sin(5 * c[:, 1]), np.cos(4 * c[:, 2]), np.sin(6 * c[:, 0])], 1)
    noise = 0.02 * (size / nu) * np.random.default_rng(seed).normal(size=v3.shape)
    return FoldMesh(v3 + bump + noise, quads, v2)


def run(mesh: FoldMesh, method: str, budget: float | None) -> dict:
    stop = {}
    progress = None
    if budget is not None:
        t_end = time.perf_counter() + budget

        def stop_at_budget(it, residual):
            if time.perf_counter() > t_end:
                raise TimeoutError
            stop["it"], stop["res"] = it, residual

        progress = stop_at_budget
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        res = equalize(mesh, anchors=[0], method=method, check=False,
                       max_iter=100 if method == "newton" else 10 ** 7, progress=progress)
        out = {"iterations": res.iterations, "residual": res.history[-1, 0], "converged": res.converged}
    except TimeoutError:
        out = {"iterations": stop.get("it", 0), "residual": stop.get("res", np.nan), "converged": False}
    out["time"] = time.perf_counter() - t0
    out["peak_mb"] = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1000, 10000])
    parser.add_argument("--huge", action="store_true", help="also 100k vertices")
    parser.add_argument("--budget", type=float, default=None, help="relax time budget in seconds")
    args = parser.parse_args(argv)
    sizes = args.sizes + ([100000] if args.huge else [])
    print(f"{'vertices':>9s} {'backend':>7s} {'time s':>8s} {'iters':>7s} {'residual':>10s} {'conv':>5s} {'peak MB':>8s}")
    for n in sizes:
        mesh = perturbed_cylinder(n)
        newton = run(mesh, "newton", None)
        budget = args.budget if args.budget is not None else max(5.0, 10 * newton["time"])
        relax = run(mesh, "relax", budget)
        for name, r in (("newton", newton), ("relax", relax)):
            print(f"{mesh.n_vertices:9d} {name:>7s} {r['time']:8.2f} {r['iterations']:7d} {r['residual']:10.2e} "
                  f"{str(r['converged']):>5s} {r['peak_mb']:8.1f}")
        print(f"{'':9s} {'ratio':>7s} {newton['time'] / relax['time']:8.3f} "
              f"{newton['iterations'] / max(relax['iterations'], 1):7.4f} "
              f"{newton['residual'] / relax['residual']:10.2e} {'':5s} {newton['peak_mb'] / relax['peak_mb']:8.2f}"
              "   (newton / relax)")


if __name__ == "__main__":
    main()
