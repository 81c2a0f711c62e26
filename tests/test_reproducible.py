"""Reproducibility: the same inputs give byte-identical DXF, FOLD and SVG files and
geometrically identical STEP files.

Each case builds its model twice from the same inputs (through the CLI or the API) into two
folders and compares: DXF, SVG and FOLD byte for byte; both STEP files re-read by gmsh (its own
OCCT build: same numbers of solids and faces, volumes and areas equal to 1e-12 relative) and as
text, equal once the FILE_NAME header entry (which holds the time of writing) is removed.  The
JSON report differs by its timings only (checked with those removed).

The mesh bundle of one given mesh model is compared in ``test_mesh_outputs.test_deterministic``;
here method (a) runs twice end to end, the solver included.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gmsh_reader import read_step_gmsh
from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.cli import main
from nurbsfold.export.bundle import write_outputs

BYTES = (".dxf", ".svg", ".fold")
#: what a second run writes: every file compared (the PNG preview is not: matplotlib's own)
COMPARED = "step,surface,dxf,svg,fold,json"
STEPS = (".step", "-surface.step")
_FILE_NAME = re.compile(r"FILE_NAME\(.*?\);\s*", re.DOTALL)
# OCCT names every product 'Open CASCADE STEP translator 7.9 N' (and numbers the assembly usages)
# with counters of what the process wrote so far: the same from process to process, not from one
# write to the next in one process
_COUNTERS = (re.compile(r"(Open CASCADE STEP translator [0-9.]+) [0-9.]+"),
             re.compile(r"(NEXT_ASSEMBLY_USAGE_OCCURRENCE\()'[0-9]+'"))


def _step_text(path: Path, counters: bool = False) -> str:
    text = _FILE_NAME.sub("", path.read_text())
    for pattern in _COUNTERS if counters else ():
        text = pattern.sub(r"\1 N", text)
    return text


def _ok(code: int) -> None:
    assert code == 0


def _twice(run, tmp_path) -> tuple[Path, Path]:
    folders = tmp_path / "first", tmp_path / "second"
    for folder in folders:
        run(folder)
    return folders


def _same_step(a: Path, b: Path, counters: bool) -> None:
    ga, gb = read_step_gmsh(a), read_step_gmsh(b)
    assert (ga["n_solids"], ga["n_faces"]) == (gb["n_solids"], gb["n_faces"]) and ga["n_faces"] > 0
    for key in ("volumes", "areas"):
        x, y = np.array(ga[key]), np.array(gb[key])
        assert np.all(np.abs(x - y) <= 1e-12 * np.abs(x).max(initial=0.0)), key
    assert "FILE_NAME" in a.read_text()
    assert _step_text(a, counters) == _step_text(b, counters), f"{a.name}: STEP text differs beyond FILE_NAME"


def _same_report(a: Path, b: Path) -> None:
    ra, rb = (json.loads(p.read_text()) for p in (a, b))
    for r in (ra, rb):
        r.pop("timings_s")
        r["files"] = [f for f in r["files"] if not f.endswith(".png")]
        solve = r.get("solve", {})           # method (a): solver histories are (residual, seconds)
        solve.pop("build_time_s", None)
        for step in ("flatten", "equalize"):
            if step in solve:
                solve[step]["history"] = [row[0] for row in solve[step]["history"]]
    assert ra == rb


def check_same(first: Path, second: Path, name: str, counters: bool = True) -> None:
    """``counters``: the two runs were made in one process (normalise OCCT's product counter)."""
    for suffix in BYTES:
        x, y = (f / f"{name}{suffix}" for f in (first, second))
        assert x.read_bytes() == y.read_bytes(), f"{name}{suffix} differs"
    for suffix in STEPS:
        _same_step(first / f"{name}{suffix}", second / f"{name}{suffix}", counters)
    _same_report(first / f"{name}.json", second / f"{name}.json")


# -------------------------------------------------------------------------------- the cases
def test_mirror_command_twice_in_two_processes(tmp_path):
    """The smooth bundle from a STEP sheet through ``nurbsfold mirror`` (method c), run as two
    separate processes with different string hash seeds (set iteration orders): the DXF, SVG and
    FOLD bytes agree and the STEP text is identical but for FILE_NAME."""
    arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    sheet = tmp_path / "arc.step"
    _occ.write_step(DevelopablePatch.cylinder(arc, [0, 0, 40.0]).to_face(), sheet)
    seeds = iter(["1", "4"])          # 1 and 4 ordered ezdxf's CLASSES section differently

    def run(out):
        subprocess.run([sys.executable, "-m", "nurbsfold", "mirror", str(sheet), "--plane", "0,0,20,0,0.2,1",
                        "-o", str(out), "-q"], check=True, capture_output=True,
                       env={**os.environ, "PYTHONHASHSEED": next(seeds)})

    first, second = _twice(run, tmp_path)
    check_same(first, second, "arc", counters=False)


def test_tripod_c_command_twice(tmp_path, built):
    """The session's run of ``nurbsfold tripod --method c`` and a second run from scratch."""
    second = tmp_path / "second"
    _ok(main(["tripod", "--method", "c", "--variant", "basic", "-o", str(second), "-q", "--outputs", COMPARED]))
    check_same(built.tripod_run("c", "basic"), second, "tripod-c-basic")


def test_tripod_b_command_twice(tmp_path, built):
    """The session's run of ``nurbsfold tripod --method b`` and a second build from scratch."""
    second = tmp_path / "second"
    _ok(main(["tripod", "--method", "b", "--variant", "basic", "-o", str(second), "-q", "--outputs", COMPARED]))
    check_same(built.tripod_run("b", "basic"), second, "tripod-b-basic")


def test_tripod_a_command_twice(tmp_path):
    """Method (a) end to end: the guess, both solves and the mesh bundle."""
    first, second = _twice(lambda out: _ok(main(["tripod", "--method", "a", "--variant", "plane", "--resolution",
                                                  "4", "-o", str(out), "-q", "--outputs", COMPARED])), tmp_path)
    check_same(first, second, "tripod-a-plane")


def test_dxf_is_written_with_fixed_metadata(tmp_path):
    """The smooth bundle's DXF carries no time stamp or random GUID (ezdxf's fixed metadata)."""
    arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    from nurbsfold.sheet.model import FoldedModel

    write_outputs(FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])]), tmp_path, "arc")
    text = (tmp_path / "arc.dxf").read_text()
    tdcreate = re.search(r"\$TDCREATE\n\s*40\n([0-9.]+)", text)
    assert tdcreate and float(tdcreate.group(1)) == pytest.approx(2451544.5)      # 2000-01-01
