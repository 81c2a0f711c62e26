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


def test_readme_python_blocks_run_alone(tmp_path):
    """Each ```python block, verbatim, in a fresh interpreter of its own (nothing it needs comes
    from an earlier block): every block prints what it made, and together they make what the
    README says (the mirror fold's files, a constructed cone, a closed tripod, a solved mesh, a
    fitted strip)."""
    blocks = _blocks("python")
    assert len(blocks) >= 3
    root = README.parent
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])}
    facts, printed = {}, ""
    for index, block in enumerate(blocks):
        cwd = tmp_path / f"block{index}"
        cwd.mkdir()
        done = subprocess.run([sys.executable, "-c", block + _FACTS], cwd=cwd, env=env,
                              capture_output=True, text=True)
        assert done.returncode == 0, (index, done.stderr[-2000:])
        lines = done.stdout.strip().splitlines()
        assert lines[-1].startswith("README-FACTS ") and len(lines) > 1, (index, "prints nothing")
        facts.update(json.loads(lines[-1].split(" ", 1)[1]))
        printed += done.stdout
    assert any((tmp_path / f"block{i}" / "out" / "arc.dxf").exists() and
               (tmp_path / f"block{i}" / "out" / "arc.json").exists() for i in range(len(blocks)))
    assert facts["step_isometry"] < 1e-9 and facts["tripod_closure"] < 1e-10
    assert "cone" in printed
    assert facts["m_isometry"] < 1e-10 and facts["res_converged"] and facts["fit_defect"] < 1e-2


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
