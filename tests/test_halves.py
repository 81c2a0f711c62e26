"""The outputs in two processes (``write_outputs(jobs=2)``, :mod:`nurbsfold.export.halves`): the
same files and report as in one process, the child's steps reported, its errors raised in the
parent, a child of a failed block killed."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nurbsfold.errors import InputError
from nurbsfold.export.halves import ForkedHalf, can_fork, resolve_jobs

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(not hasattr(os, "fork") or (os.cpu_count() or 1) < 2,
                                reason="needs fork and two CPUs")


def test_child_value_timings_and_progress():
    seen = []

    def work(step):
        a = step("first", lambda: os.getpid())
        b = step("second", lambda: 21 * 2)
        return {"pid": a, "answer": b}

    with ForkedHalf(work, seen.append) as half:
        value, timings = half.result()
    assert value["answer"] == 42 and value["pid"] != os.getpid()      # it ran in another process
    assert seen == ["first", "second"] and list(timings) == ["first", "second"]
    assert all(t >= 0 for t in timings.values())


def test_child_error_is_raised_in_the_parent():
    def work(step):
        step("fine", lambda: None)
        raise InputError("panel 3: no such ruling")

    with pytest.raises(InputError, match="panel 3: no such ruling"):
        with ForkedHalf(work) as half:
            half.result()


def test_child_of_a_failed_block_is_killed(tmp_path):
    marker = tmp_path / "late"

    def work(step):
        time.sleep(3)
        marker.write_text("written after the parent failed")

    with pytest.raises(RuntimeError):
        with ForkedHalf(work) as half:
            pid = half.pid
            raise RuntimeError("the parent's half failed")
    with pytest.raises(ChildProcessError):          # killed and reaped: no such child any more
        os.waitpid(pid, os.WNOHANG)
    time.sleep(3.5)
    assert not marker.exists()


def test_jobs_falls_back_where_no_fork_is_safe():
    import OCP.TopoDS  # noqa: F401  (OpenCascade loaded here: a fork could break its thread pool)

    assert not can_fork()
    assert resolve_jobs(1) == resolve_jobs(2) == resolve_jobs("auto") == 1
    with pytest.raises(InputError, match="jobs"):
        resolve_jobs(3)


def test_auto_forks_only_with_a_cpu_idle(monkeypatch):
    from nurbsfold.export import halves

    monkeypatch.setattr(halves, "can_fork", lambda: True)
    monkeypatch.setattr(halves.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(halves.os, "getloadavg", lambda: (0.6, 3.0, 3.0))
    assert halves.resolve_jobs("auto") == 2
    monkeypatch.setattr(halves.os, "getloadavg", lambda: (1.4, 0.0, 0.0))       # no CPU idle
    assert halves.resolve_jobs("auto") == 1 and halves.resolve_jobs(2) == 2


_SCRIPT = """
import sys
import numpy as np
from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold, write_outputs
arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
wall = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])
# built with scipy's compiled B-splines alone (geometry.bspline_kernels), OpenCascade not loaded
assert "OCP" not in sys.modules and "scipy.interpolate" not in sys.modules
seen = []
write_outputs(wall, sys.argv[1], "wall", jobs=2, progress=seen.append)
print(sorted(seen), "OCP" in sys.modules)
write_outputs(wall, sys.argv[2], "wall", jobs=1)
"""


def test_two_processes_write_what_one_does(tmp_path):
    a, b = tmp_path / "two", tmp_path / "one"
    a.mkdir(), b.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    run = subprocess.run([sys.executable, "-c", _SCRIPT, str(a), str(b)], capture_output=True, text=True,
                         env=env, cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    steps = ["dxf", "flat pattern", "fold", "metrics", "png", "shell", "step solid", "step surface", "svg"]
    # every step reported once; OpenCascade was loaded by the child only
    assert run.stdout.split("\n")[0] == f"{steps} False"
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir()) and len(names) == 7
    for name in names:
        x, y = (a / name).read_bytes(), (b / name).read_bytes()
        if name.endswith(".json"):
            rx, ry = json.loads(x), json.loads(y)
            assert list(rx.pop("timings_s")) == list(ry.pop("timings_s")) == steps
            assert rx == ry
        elif name.endswith(".step"):           # the same but for the time stamp in FILE_NAME
            strip = lambda t: [line for line in t.splitlines() if not line.startswith(b"FILE_NAME")]  # noqa: E731
            assert strip(x) == strip(y)
        else:
            assert x == y, name


def test_cli_jobs_option(capsys):
    from nurbsfold.cli import main
    from nurbsfold.cli.common import jobs

    assert [jobs("1"), jobs("2"), jobs("auto")] == [1, 2, "auto"]
    with pytest.raises(SystemExit) as exit_:
        main(["tripod", "--jobs", "3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert exit_.value.code == 2 and len(err) == 1 and "--jobs: must be 1, 2 or auto, got '3'" in err[0]
