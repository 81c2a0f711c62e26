"""The README's Python examples run as written (in a scratch folder, together and each on its own)
and print sensible values; its ``nurbsfold construct`` example works as written."""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest


README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", README.read_text(), flags=re.S)


#: Run after a README block in its interpreter: what it made, as one JSON line.
_FACTS = """
import json as _json
_g, _facts = globals(), {}
if "step" in _g: _facts["step_isometry"] = float(step.isometry_error())
if "tripod" in _g and hasattr(tripod, "closure"): _facts["tripod_closure"] = float(tripod.closure)
if "m" in _g and hasattr(m, "isometry"): _facts["m_isometry"] = float(m.isometry)
if "res" in _g and hasattr(res, "converged"): _facts["res_converged"] = bool(res.converged)
if "fit" in _g and hasattr(fit, "defect"): _facts["fit_defect"] = float(fit.defect)
print("README-FACTS " + _json.dumps(_facts))
"""


#: fact -> (the README variable it reads, a check of its value)
_BOUNDS = {"step_isometry": ("step", lambda v: v < 1e-9), "tripod_closure": ("tripod", lambda v: v < 1e-10),
           "m_isometry": ("m", lambda v: v < 1e-10), "res_converged": ("res", lambda v: v is True),
           "fit_defect": ("fit", lambda v: v < 1e-2)}


def _assigns(block: str, name: str) -> bool:
    return re.search(rf"^{name}(\s*,\s*\w+)*\s*=[^=]", block, flags=re.M) is not None


def test_readme_python_blocks_make_what_it_says():
    """Together the blocks make what the README says: the mirror fold's files, a constructed
    cone, a closed tripod, a solved mesh, a fitted strip (each checked where it is made, by
    ``test_readme_python_block_runs_alone``)."""
    blocks = _blocks("python")
    assert len(blocks) >= 3
    for fact, (name, _) in _BOUNDS.items():
        assert any(_assigns(block, name) for block in blocks), (fact, name)
    assert any('"out"' in block and "write_outputs" in block for block in blocks)


@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_readme_python_block_runs_alone(tmp_path, index):
    """Each ```python block, verbatim, in a fresh interpreter of its own (nothing it needs comes
    from an earlier block): it prints what it made, and what it made holds its bounds (the mirror
    fold writes its files; isometry, closure, convergence and fit defect of what it builds)."""
    block = _blocks("python")[index]
    root = README.parent
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", block + _FACTS], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = done.stdout.strip().splitlines()
    assert lines[-1].startswith("README-FACTS ") and len(lines) > 1, "prints nothing"
    facts = json.loads(lines[-1].split(" ", 1)[1])
    for fact, (name, holds) in _BOUNDS.items():
        if _assigns(block, name):
            assert fact in facts and holds(facts[fact]), (fact, facts.get(fact))
    if "write_outputs" in block:
        assert (tmp_path / "out" / "arc.dxf").exists() and (tmp_path / "out" / "arc.json").exists()
    if "construct" in block:
        assert "cone" in done.stdout


def test_readme_construct_example_works_as_written(tmp_path):
    """The README's ``nurbsfold construct`` on the example face, run as written (from the
    repository's root, into a scratch folder): a cone, isometric to rounding."""
    root = README.parent
    lines = [line.split("#")[0].strip() for block in _blocks("sh") for line in block.splitlines()]
    cmds = [line for line in lines if line.startswith("nurbsfold construct examples/")]
    assert len(cmds) == 1, cmds
    argv = shlex.split(cmds[0])[1:]
    out = argv.index("-o") + 1
    argv[out] = str(tmp_path / argv[out])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])}
    subprocess.run([sys.executable, "-m", "nurbsfold", *argv], cwd=root, env=env, check=True,
                   capture_output=True)
    report = json.loads((tmp_path / "out" / "spline_cone.json").read_text())
    assert report["construction"]["generated_kind"] == "cone"
    assert report["metrics"]["isometry"] <= 1e-10 and report["construction"]["isometry_error"] <= 1e-10
