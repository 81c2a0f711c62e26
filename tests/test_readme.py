"""The README's Python examples run as written (in a scratch folder) and print sensible values."""

from __future__ import annotations

import re
from pathlib import Path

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
