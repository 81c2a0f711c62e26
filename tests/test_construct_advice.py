"""``construct`` on a face of one's own: its U and V ranges shown, crease points as fractions of
them, and a refusal that says what would work.

The face is ``examples/spline_face.step``: a spline extruded by 40 mm in build123d (made by
``examples/spline_construct.py``).  Oracles: OCCT's own parameter bounds of the face
(BRepTools.UVBounds) for the ranges; for the advice, the suggested generator is built with the
full construction and measured, and generators outside the reported intervals are refused.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from nurbsfold import _occ
from nurbsfold.analysis import analyze
from nurbsfold.cli import main
from nurbsfold.errors import GeometryError, InputError
from nurbsfold.sheet.io import read_patches
from nurbsfold.methods.constructive import Cone, Cylinder
from nurbsfold.methods.constructive.sheet_step import construct_on_sheet

FACE = Path(__file__).resolve().parents[1] / "examples" / "spline_face.step"
APEX = (-60.0, 140.0, 160.0)
THROUGH = [(0.1, 0.5), (0.9, 0.5)]


@pytest.fixture(scope="module")
def patches():
    return read_patches(FACE)


def _numbers(text: str) -> np.ndarray:
    return np.array([float(x) for x in text.split(",")])


def test_ranges_are_the_faces_own(patches, capsys):
    """``analyze`` prints the U and V ranges a crease point is given in: OCCT's U bounds of the
    face (the spline's parameter, about 0 .. 150 here) and V 0 .. 1 along the rulings."""
    u0, u1, _, _ = _occ.face_info(_occ.read_step_faces(FACE)[0])["uv_bounds"]
    assert patches[0].domain == pytest.approx((u0, u1), abs=1e-9) and u1 > 100
    report = analyze(FACE)
    assert report.patches[0].parameters == {"u": pytest.approx([u0, u1], abs=1e-9), "v": [0.0, 1.0]}
    assert main(["analyze", str(FACE)]) == 0
    out = capsys.readouterr().out
    assert f"U {u0:.6g} .. {u1:.6g}, V 0 .. 1" in out and "surface of extrusion" in out
    assert "(STEP, 1 patch)" in out and "the patch is" in out


def test_analyze_quiet_prints_the_verdict(capsys):
    assert main(["analyze", "-q", str(FACE)]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.startswith("spline_face: developable: the patch is")


def test_fractions_build_a_cone_isometric_to_rounding(patches):
    step = construct_on_sheet(patches, Cone(APEX), through=THROUGH, fractions=True)
    u0, u1 = patches[0].domain
    used = np.array([p["uv"] for p in step.points])
    assert np.allclose(used, [[u0 + 0.1 * (u1 - u0), 0.5], [u0 + 0.9 * (u1 - u0), 0.5]], rtol=1e-12)
    assert step.construction.generated.patch.kind == "cone"
    assert step.construction.isometry_error() <= 1e-10 and step.model.metrics().isometry <= 1e-10


@pytest.mark.parametrize("through, words", [
    ([(0.1, 1.5), (0.9, 0.5)], "must lie in [0, 1]"),
    ([(10.0, 20.0, 20.0), (0.9, 0.5)], "as fractions, a crease point is two numbers"),
])
def test_bad_fractions_refused(patches, through, words):
    with pytest.raises(InputError, match=re.escape(words)) as err:
        construct_on_sheet(patches, Cone(APEX), through=through, fractions=True)
    assert "U in [0, 149.565]" in str(err.value) or "two numbers" in words


def test_refused_cone_says_which_apex_heights_work(patches):
    """A low apex: refused, with the face's ranges and the apex heights that keep the crease
    inside; the suggested apex builds a cone, and apices far outside the intervals are refused."""
    low = (-60.0, 140.0, 60.0)
    through = [(0.1, 0.5), (0.5, 0.5)]
    with pytest.raises(GeometryError) as err:
        construct_on_sheet(patches, Cone(low), through=through, fractions=True)
    text = str(err.value)
    assert "'face 1' has U in [0, 149.565] and V in [0, 1]" in text
    m = re.search(r"apex heights (.*?) mm along the surface normal \(([-\d.e,]+)\)", text)
    assert m, text
    runs = [tuple(float(x) for x in r.split(" .. ")) for r in m.group(1).replace(" mm", "").split(", ")]
    apex = re.search(r"--apex ([-\d.e,]+) builds", text)
    assert apex, text
    step = construct_on_sheet(patches, Cone(_numbers(apex.group(1))), through=through, fractions=True)
    assert step.construction.isometry_error() <= 1e-10
    # a height in a gap of the reported intervals (inside the scanned range) is refused
    normal = _numbers(m.group(2))
    height = float(re.search(r"given apex is at ([-\d.e]+) mm", text).group(1))
    bounds = sorted(x for run in runs for x in run)
    gaps = [(a + b) / 2 for a, b in zip(bounds[1::2], bounds[2::2])]
    gaps += [h for h in (bounds[0] / 2, bounds[-1] / 2, -bounds[0], -bounds[-1]) if not any(a <= h <= b for a, b in runs)]
    assert gaps
    for h in gaps[:3]:
        assert not any(a <= h <= b for a, b in runs)
        with pytest.raises(GeometryError):
            construct_on_sheet(patches, Cone(np.array(low) + (h - height) * normal), through=through, fractions=True)


def test_refused_cylinder_says_which_directions_work(patches):
    with pytest.raises(GeometryError) as err:
        construct_on_sheet(patches, Cylinder([0, 0, 1.0], None), through=THROUGH, fractions=True)
    text = str(err.value)
    assert "has U in [0, 149.565]" in text and ("elevations" in text or "no direction" in text), text
    d = re.search(r"--direction ([-\d.e,]+) builds", text)
    if d:
        step = construct_on_sheet(patches, Cylinder(_numbers(d.group(1)), None), through=THROUGH, fractions=True)
        assert step.construction.isometry_error() <= 1e-10


def test_cli_fractions_and_refusal(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["construct", str(FACE), "--fractions", "--through", "0.1,0.5", "--through", "0.9,0.5",
            "--apex", ",".join(map(str, APEX)), "--name", "cone", "-o", str(out), "-q"]
    assert main(argv) == 0
    assert "construction: a cone across the crease" in capsys.readouterr().out
    assert main(["construct", str(FACE), "--fractions", "--through", "1,2,3", "--through", "0.9,0.5",
                 "--apex", "0,0,100", "-o", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "FU,FV (fractions, --fractions)" in err
    assert not (tmp_path / "bad").exists()
