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


def test_readme_python_blocks_run(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 3
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)
    assert (tmp_path / "out" / "arc.dxf").exists() and (tmp_path / "out" / "arc.json").exists()
    assert namespace["step"].isometry_error() < 1e-9
    assert namespace["tripod"].closure < 1e-10
    assert "cone" in capsys.readouterr().out
    assert namespace["m"].isometry < 1e-10 and namespace["res"].converged
    assert namespace["fit"].defect < 1e-2


def _blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", README.read_text(), flags=re.S)


@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_readme_python_block_runs_alone(index, tmp_path):
    """Each ```python block, verbatim, in a fresh interpreter: nothing it needs comes from an
    earlier block."""
    root = README.parent
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", _blocks("python")[index]], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip()                      # every block prints what it made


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
