"""``tools/setup-env`` installs only when the environment is not current, and ``tools/run-tests``
(the README's test command, which CI runs) leaves the slow runs out unless ``--slow`` is given.

The environment's python is a stand-in that logs its arguments and answers ``-m pip`` and
``-m pytest`` without running them (everything else goes to the real interpreter, which has
cadquery-ocp installed), so the tests see which installs the scripts would make.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def project(tmp_path):
    """A copy of the tools and pyproject.toml, and an environment whose python logs its calls."""
    root = tmp_path / "clone"
    shutil.copytree(ROOT / "tools", root / "tools")
    shutil.copy(ROOT / "pyproject.toml", root / "pyproject.toml")
    venv = tmp_path / "venv"
    (venv / "bin").mkdir(parents=True)
    log = tmp_path / "calls.log"
    fake = venv / "bin" / "python"
    fake.write_text(f"""#!/usr/bin/env bash
echo "$*" >> {log}
if [ "$1" = "-m" ] && {{ [ "$2" = "pip" ] || [ "$2" = "pytest" ]; }}; then exit 0; fi
exec {sys.executable} "$@"
""")
    fake.chmod(0o755)
    env = {**os.environ, "NURBSFOLD_VENV": str(venv)}
    return root, venv, log, env


def _run(root, env, *argv) -> str:
    done = subprocess.run([str(root / "tools" / argv[0]), *argv[1:]], env=env, capture_output=True, text=True,
                          check=True)
    return done.stdout


def _calls(log: Path) -> list[str]:
    calls = log.read_text().splitlines() if log.exists() else []
    log.write_text("")
    return [c for c in calls if c.startswith("-m ")]


def test_setup_env_installs_once_and_again_when_pyproject_changes(project):
    root, venv, log, env = project
    assert _run(root, env, "setup-env", "test").splitlines()[-1] == str(venv)
    first = _calls(log)
    assert len(first) == 1 and first[0].startswith("-m pip install -q -e ") and first[0].endswith("[test]")
    _run(root, env, "setup-env", "test")
    assert _calls(log) == []                        # current: no install, no forced reinstall of OCP
    _run(root, env, "setup-env")
    assert len(_calls(log)) == 1                    # the runtime install is its own stamp
    with open(root / "pyproject.toml", "a") as fh:
        fh.write("\n# changed\n")
    _run(root, env, "setup-env", "test")
    assert len(_calls(log)) == 1


def test_run_tests_leaves_the_slow_runs_out_unless_asked(project):
    root, venv, log, env = project
    _run(root, env, "run-tests", "-x", "tests/test_nurbs.py")
    assert [c for c in _calls(log) if c.startswith("-m pytest")] == ["-m pytest -q -n auto --dist loadgroup -m not slow -x tests/test_nurbs.py"]
    _run(root, env, "run-tests", "--slow")
    assert [c for c in _calls(log) if c.startswith("-m pytest")] == ["-m pytest -q -n auto --dist loadgroup"]


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()[-1]
    assert ci == "tools/run-tests" and "\ntools/run-tests " in readme
