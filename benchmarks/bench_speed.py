"""Benchmark: the speed figures of a parametric rebuild, each beside its target, the ratio, and a
baseline measured in the same run (the previous computation where it is still in the library).

    python benchmarks/bench_speed.py [--repeat N] [--rulings N] [--no-solid] [--no-export] [--no-process]

CPU seconds (``time.process_time``, median of N) for work in this process; wall seconds for
subprocesses (``nurbsfold --help``, a whole ``nurbsfold tripod`` run) and for the exports (the
per-step wall times ``write_outputs`` reports).  Baselines:

- per-ruling crease v*: the same evaluation with ``Integral.quadrature`` (16-point rule per
  ruling, the previous computation) in place of the tabulated piecewise polynomial;
- the straight tripod: its closure solved by the trust-region solve with finite differences
  (the previous solver), cold, on the closed-form residual; one residual evaluation against the
  same residual from built leg patches (the previous computation; target: 20 ms over the 18
  evaluations of a cold solve);
- ``nurbsfold --help``: the same help with the designs imported first (the previous start, whose
  parser read its defaults from them and so loaded scipy.optimize); ``import nurbsfold``: the bare
  interpreter (``python -c pass``);
- all seven outputs in a fresh process (imports included, from after the build): the same in
  one process (``jobs=1``) instead of two; the whole ``nurbsfold tripod`` run: the same with
  ``--jobs 1``;
- the thick sheet's mitred solids (``sheet_solid``, T = 1 mm, mid): the zero-thickness sheet's
  faces built and sewn (what OCCT does for the surface STEP), on a fresh model each time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from nurbsfold.designs import tripod as T
from nurbsfold.geometry.integral import Integral
from nurbsfold.methods.constructive.construction import Cone, crease_terms, solutions_2d

ROOT = Path(__file__).resolve().parents[1]


def cpu_median(fn, repeat: int) -> float:
    """Median CPU seconds of ``fn(i)`` over ``repeat`` calls."""
    times = []
    for i in range(repeat):
        t0 = time.process_time()
        fn(i)
        times.append(time.process_time() - t0)
    return statistics.median(times)


def _env() -> dict:
    """The environment of a subprocess: this checkout first on the path."""
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))


def _run(cmd: list[str]) -> tuple[float, str]:
    """Wall seconds of ``cmd`` (in a scratch folder, this checkout first on the path) and its stderr."""
    seconds, _, stderr = _timed(cmd)
    return seconds, stderr


def _timed(cmd: list[str]) -> tuple[float, float, str]:
    """Wall and CPU seconds (user + system, of the process and any child it waited for) of
    ``cmd``, and its stderr."""
    import resource

    def cpu():
        r = resource.getrusage(resource.RUSAGE_CHILDREN)
        return r.ru_utime + r.ru_stime

    with tempfile.TemporaryDirectory() as tmp:
        c0, t0 = cpu(), time.perf_counter()
        run = subprocess.run(cmd, cwd=tmp, env=_env(), check=True, capture_output=True, text=True)
        return time.perf_counter() - t0, cpu() - c0, run.stderr


def wall(cmd: list[str]) -> float:
    return _run(cmd)[0]


def _crease_setup():
    par = T.TripodParameters()
    lay = T.layout(par)
    legs = [T._leg_panel(lay, k, par.radius, par) for k in range(3)]
    apices = [T._apex(lay, k, par.tilt, par, "plane") for k in range(3)]
    (leg, tangent, hint), _ = T._crease_inputs(lay, legs, apices, 0)
    gen = Cone(apices[0])
    cands, p13, p12 = solutions_2d(leg, gen, tangent=tangent)
    a2 = min(cands, key=lambda c: np.linalg.norm(c - hint))
    return leg, gen, a2, p13, p12


def crease_rate(n: int, repeat: int, quadrature: bool = False) -> float:
    """Rulings per CPU second of the constructive crease's v*(u) on a tripod leg (fresh patch
    and development each time: the tabulation counts)."""
    call = Integral.__call__
    if quadrature:
        Integral.__call__ = Integral.quadrature
    try:
        def run(_):
            leg, gen, a2, p13, p12 = _crease_setup()
            crease_terms(leg, np.linspace(*leg.patch.domain, n), gen, a2, p13, p12)
        setup = cpu_median(lambda _: _crease_setup(), repeat)
        return n / max(cpu_median(run, repeat) - setup, 1e-9)
    finally:
        Integral.__call__ = call


def _occ_shell(model):
    """The zero-thickness sheet sewn (a fresh model's faces: nothing cached)."""
    from nurbsfold import _occ

    return _occ.sew(model.faces(occ=True), allow_many=True)


def rows(args) -> list[tuple[str, float, float, str, float | None]]:
    """(figure, measured, target, unit, baseline) per row; ratio = measured / target (rates:
    target / measured), <= 1 where the target is met."""
    par = T.TripodParameters()
    out = []
    for variant in ("plane", "basic"):
        T.build_tripod(variant)
        out.append((f"build_tripod (b) {variant}", cpu_median(
            lambda i: T.build_tripod(variant, replace(par, height=par.height + 0.01 * i)), args.repeat),
            0.020, "s", None))
    lay = T.layout(par)
    base = cpu_median(lambda _: T._solve_straight(lay, par, method="least_squares"), 1)
    out.append(("build_tripod (b) straight, cold", cpu_median(
        lambda i: T.build_tripod("straight", replace(par, height=par.height + 0.01 * i)), args.repeat),
        0.020, "s", None))
    out.append(("  its closure solve (base: trust region)", cpu_median(
        lambda _: T._solve_straight(lay, par), 1), 0.020, "s", base))
    x = (np.full(3, par.radius), np.full(3, par.tilt))
    out.append(("  one closure residual (base: from leg patches)", cpu_median(
        lambda _: T._closure(lay, par, *x), args.repeat), 0.020 / 18, "s",
        cpu_median(lambda _: T._closure_from_patches(lay, par, *x), args.repeat)))
    previous = T.build_tripod("straight", par)
    out.append(("build_tripod (b) straight, warm start", cpu_median(
        lambda i: T.build_tripod("straight", replace(par, height=par.height + 0.01 * (i + 1)), start=previous),
        args.repeat), 0.020, "s", None))
    from nurbsfold.designs.tripod_mirror import build_mirror_tripod

    build_mirror_tripod()
    out.append(("mirror tripod (c) basic", cpu_median(lambda _: build_mirror_tripod(), args.repeat), 0.020, "s", None))
    if args.solid:
        from nurbsfold.sheet.solid import sheet_solid

        for label, build in (("(b) basic", lambda: T.build_tripod("basic").model),
                             ("(c) mirror, 31 panels", lambda: build_mirror_tripod().model)):
            model = build()
            out.append((f"thick solid {label}, T = 1 mm (base: sewn shell)", cpu_median(
                lambda _: sheet_solid(model, 1.0), args.repeat), 1.0, "s",
                cpu_median(lambda _: _occ_shell(build()), args.repeat)))
    if args.export:
        from nurbsfold.export.bundle import write_outputs

        with tempfile.TemporaryDirectory() as tmp:
            timings = write_outputs(previous.model, tmp, "tripod-b-straight", thickness=1.0, method="b")["timings_s"]
        # the four files and what they are made from (the sewn shell, the flat pattern)
        core = sum(timings.get(k, 0.0) for k in ("shell", "step solid", "step surface", "flat pattern", "dxf", "fold"))
        out.append(("STEP + surface STEP + DXF + FOLD (wall)", core, 1.0, "s", None))
        out.append(("all seven outputs (wall)", sum(timings.values()), 1.5, "s", None))
        out.append(("  all but the STEP solid (wall)", sum(timings.values()) - timings.get("step solid", 0.0),
                    1.5, "s", None))
        out.append(("  its preview PNG (wall)", timings.get("png", 0.0), 0.2, "s", None))
        if args.process:
            # a fresh process, the model built: write_outputs with its imports (OCP, ezdxf,
            # matplotlib), in two processes and (base) in one
            py = sys.executable
            out.append(("  all seven, fresh process, --jobs 2 (wall; base: 1)",
                        _written([py, "-c", _WRITE, "2"]), 1.5, "s", _written([py, "-c", _WRITE, "1"])))
    rate = crease_rate(args.rulings, args.repeat)
    out.append(("per-ruling crease v* (base: quadrature)", rate, 1e6, "rulings/s",
                crease_rate(args.rulings, args.repeat, quadrature=True)))
    py = sys.executable
    out.append(("nurbsfold --help (wall; base: designs loaded first)",
                statistics.median(wall([py, "-m", "nurbsfold", "--help"]) for _ in range(3)), 0.3, "s",
                statistics.median(wall([py, "-c", _HELP_WITH_DESIGNS]) for _ in range(3))))
    out.append(("import nurbsfold (wall; base: python -c pass)",
                statistics.median(wall([py, "-c", "import nurbsfold"]) for _ in range(3)), 0.3, "s",
                statistics.median(wall([py, "-c", "pass"]) for _ in range(3))))
    if args.process:
        cmd = ["-m", "nurbsfold", "tripod", "--method", "b", "--variant", "plane", "-o", "out", "-q"]
        (two, two_cpu, _), (one, one_cpu, _) = _timed([py, *cmd]), _timed([py, *cmd, "--jobs", "1"])
        out.append(("nurbsfold tripod --method b --variant plane (wall; base: --jobs 1)", two, 2.0, "s", one))
        out.append(("  its CPU, user + system (base: --jobs 1)", two_cpu, 2.0, "s", one_cpu))
        # (in one process: a forked child's imports would be listed too, at the same time)
        seconds, share = import_share([py, "-X", "importtime", *cmd, "--jobs", "1"])
        out.append((f"  its imports, --jobs 1 (wall; {share:.0%} of that run)", seconds, 2.0, "s", None))
        # the floor of any run that writes STEP: OCP's own import (the run loads no build123d)
        out.append(("  import OCP alone (wall; base: build123d too)",
                    statistics.median(wall([py, "-c", "import OCP.TopoDS"]) for _ in range(3)), 2.0, "s",
                    statistics.median(wall([py, "-c", "import build123d"]) for _ in range(3))))
    return out


# the previous start: the parser built with the designs (and so scipy.optimize) imported
_HELP_WITH_DESIGNS = ("import nurbsfold.designs.tripod, nurbsfold.designs.tripod_mirror\n"
                      "from nurbsfold.cli import main\nmain(['--help'])")


# write_outputs of the (b) plane tripod in a fresh process, timed from after the build
_WRITE = ("import sys, tempfile, time\n"
          "from nurbsfold.designs.tripod import build_tripod\n"
          "from nurbsfold.export.bundle import write_outputs\n"
          "model = build_tripod('plane').model\n"
          "with tempfile.TemporaryDirectory() as tmp:\n"
          "    t0 = time.perf_counter()\n"
          "    write_outputs(model, tmp, 'tripod-b-plane', method='b', jobs=int(sys.argv[1]))\n"
          "    print(time.perf_counter() - t0)")


def _written(cmd: list[str]) -> float:
    """The wall seconds that a :data:`_WRITE` process prints."""
    run = subprocess.run(cmd, env=_env(), check=True, capture_output=True, text=True)
    return float(run.stdout.split()[-1])


def import_share(cmd: list[str]) -> tuple[float, float]:
    """Seconds a process spends importing (the top-level modules' cumulative times that
    ``-X importtime`` lists) and their share of its wall time."""
    total, stderr = _run(cmd)
    top = [line.split("|") for line in stderr.splitlines() if line.startswith("import time:")]
    seconds = sum(int(cum) for _, cum, name in top[1:] if not name.startswith("  ")) / 1e6
    return seconds, seconds / total


def main(argv=None) -> list:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--rulings", type=int, default=100_000)
    parser.add_argument("--no-export", dest="export", action="store_false")
    parser.add_argument("--no-solid", dest="solid", action="store_false")
    parser.add_argument("--no-process", dest="process", action="store_false")
    args = parser.parse_args(argv)
    table = rows(args)
    print(f"speed figures (CPU s, median of {args.repeat}, unless marked wall); ratio <= 1: target met")
    print(f"{'figure':52s} {'measured':>12s} {'target':>10s} {'ratio':>7s} {'baseline':>12s}")
    for name, value, target, unit, base in table:
        ratio = target / value if unit.endswith("/s") else value / target
        b = "" if base is None else f"{base:12.4g}"
        print(f"{name:52s} {value:12.4g} {target:10.3g} {ratio:7.2f} {b} {unit}")
    print("test suite without slow tests: not timed here (the README's test command: 5.0-6.3 min, 298 and 378 s on clean clones; 4.0 min, 237 s, with compiled modules cached; 2026-12-18)")
    return table


if __name__ == "__main__":
    main()
