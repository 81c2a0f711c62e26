"""Fast start: the CLI's help and ``import nurbsfold`` load neither OpenCascade nor scipy nor
matplotlib nor numpy (the parser's defaults and help texts come from light modules; scipy's B-splines
are imported on a curve's first evaluation, which still gives OCCT's values)."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from OCP.gp import gp_Pnt, gp_Vec

from nurbsfold import _occ
from nurbsfold.geometry.nurbs import NurbsCurve

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("OCP", "build123d", "scipy.interpolate", "scipy.optimize", "scipy.linalg", "scipy.sparse",
         "matplotlib", "numpy")


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [p for p in [env.get("PYTHONPATH")] if p])
    return env


def test_help_imports_no_heavy_module():
    # exactly the command of the docs: -X importtime lists every module the process imported
    run = subprocess.run([sys.executable, "-X", "importtime", "-m", "nurbsfold", "--help"],
                         capture_output=True, text=True, env=_env(), cwd=ROOT, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "usage: nurbsfold" in run.stdout
    imported = {line.split("|")[-1].strip() for line in run.stderr.splitlines()
                if line.startswith("import time:")}
    assert "nurbsfold.cli" in imported                       # the listing is what it claims
    loaded = sorted(m for m in imported if any(m == h or m.startswith(h + ".") for h in HEAVY))
    assert loaded == []


@pytest.mark.parametrize("argv", [["--help"], ["tripod", "--help"], ["advise", "--help"], None])
def test_sys_modules_after_help_or_import(argv):
    # None: a bare ``import nurbsfold``
    call = "import nurbsfold\n" if argv is None else (
        f"from nurbsfold.cli import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n    pass\n")
    code = ("import sys\n" + call +
            f"print(sorted(m for m in sys.modules if any(m == h or m.startswith(h + '.') for h in {HEAVY!r})))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(),
                         cwd=ROOT, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
@pytest.mark.parametrize("rational", [False, True])
def test_curve_matches_occt_at_and_between_knots(degree, rational):
    rng = np.random.default_rng(degree + 7 * rational)
    inner = np.sort(rng.uniform(0.1, 1.9, 4))
    knots = np.r_[[0.0] * (degree + 1), inner, [2.0] * (degree + 1)]
    n = len(knots) - degree - 1
    curve = NurbsCurve(degree, knots, rng.normal(size=(n, 3)),
                       rng.uniform(0.5, 2.0, n) if rational else None)
    g = _occ.curve_to_occ(curve)
    u = np.r_[np.linspace(0, 2, 57), inner]
    ours = curve.derivatives(u, 1)
    for x, p0, p1 in zip(u, *ours):
        p, v = gp_Pnt(), gp_Vec()
        g.D1(float(x), p, v)
        np.testing.assert_allclose(p0, [p.X(), p.Y(), p.Z()], rtol=0, atol=1e-13)
        if not np.any(np.isclose(x, inner, rtol=0, atol=1e-12)) or degree > 1:
            # (a degree-1 curve's tangent jumps at its knots: the sides may differ)
            np.testing.assert_allclose(p1, [v.X(), v.Y(), v.Z()], rtol=0, atol=1e-11 * max(1, np.abs(p1).max()))


def test_building_and_writing_a_model_imports_no_build123d(tmp_path):
    """Every output of a model (STEP solid and surface, DXF, SVG, FOLD, preview, report) and a
    STEP sheet read back: OCP only.  build123d (with scikit-learn behind it) is loaded on the first
    build123d object a user asks for (:func:`test_public_api_hands_out_build123d_objects`)."""
    code = f"""
import sys
from nurbsfold import DevelopablePatch, _occ, mirror_fold, read_sheet, write_outputs
from nurbsfold.geometry.nurbs import NurbsCurve
arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, 1.5)
wall = DevelopablePatch.cylinder(arc, [0, 0, 40.0])
_occ.write_step(wall.to_face(occ=True), {str(tmp_path / 'wall.step')!r})
model = mirror_fold(read_sheet({str(tmp_path / 'wall.step')!r}), [([0, 0, 80.0], [1, 1, 1])])
write_outputs(model, {str(tmp_path / 'out')!r}, "wall", thickness=1.0)
print(sorted(m for m in sys.modules if m.split('.')[0] in ('build123d', 'sklearn', 'OCP')))
"""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(),
                         cwd=ROOT, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    loaded = ast.literal_eval(run.stdout.strip().splitlines()[-1])
    assert "OCP" in loaded                                      # the listing is what it claims
    assert [m for m in loaded if m.split(".")[0] != "OCP"] == []
    assert {p.name for p in (tmp_path / "out").iterdir()} >= {"wall.step", "wall-surface.step", "wall.dxf"}


def test_public_api_hands_out_build123d_objects(wall):
    """The public API still gives build123d objects where a user asks for them (in this process,
    where the tests have loaded build123d anyway), and the raw OCCT shapes with ``occ=True``."""
    face, shell, solid = wall.panels[0].face(), wall.shell(), wall.solid(1.0)
    names = [type(x).__name__ for x in (face, shell, solid.shape, solid.parts[0], wall.faces(occ=True)[0])]
    assert names == ["Face", "Shell", "Compound", "Solid", "TopoDS_Face"]
    assert face.area == pytest.approx(_occ.area(wall.panels[0].face(occ=True)), rel=1e-12) and face.area > 0
