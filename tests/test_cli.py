"""The command line: outputs re-read by independent readers, errors as one line + exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import ezdxf
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import wave_sheet  # noqa: E402

from fold_reader import read_fold  # noqa: E402
from gmsh_reader import panel_areas_gmsh, read_step_gmsh  # noqa: E402
from nurbsfold import DevelopablePatch, NurbsCurve, _occ  # noqa: E402
from nurbsfold.cli import main  # noqa: E402
from nurbsfold.export.bundle import output_paths  # noqa: E402
from nurbsfold.sheet.io import read_sheet  # noqa: E402
from nurbsfold.methods.mirror.reflection import mirror_fold  # noqa: E402

PLANES = ["0,0,90,0,0.8,1", "0,0,30,0,-0.5,-1"]


def _parse(text):
    values = [float(x) for x in text.split(",")]
    return values[:3], values[3:]


@pytest.fixture(scope="module")
def folded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    step = wave_sheet.write_sheet(folder)
    argv = ["mirror", str(step), "-o", str(folder / "out"), "--thickness", "1.5", "-q"]
    for plane in PLANES:
        argv += ["--plane", plane]
    assert main(argv) == 0
    return folder / "out"


def _shoelace_area(pattern_outline: np.ndarray) -> float:
    x, y = pattern_outline[:, 0], pattern_outline[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_all_outputs_written_and_reported(folded):
    report = json.loads((folded / "wave.json").read_text())
    assert sorted(report["files"]) == sorted(p.name for p in output_paths(folded, "wave"))
    assert all((folded / f).stat().st_size > 0 for f in report["files"])
    m = report["metrics"]
    assert m["isometry"] <= 1e-10 and m["developability"] <= 1e-10 and m["g1"] <= 1e-9
    assert sorted(c["assignment"] for c in m["creases"]) == ["M", "M", "V", "V"]


def test_step_read_back_by_gmsh(folded):
    report = json.loads((folded / "wave.json").read_text())
    solid = read_step_gmsh(str(folded / "wave.step"))
    assert solid["n_solids"] >= 1 and min(solid["volumes"]) > 0
    assert sum(solid["volumes"]) == pytest.approx(report["solid"]["volume_mm3"], rel=1e-6)
    surface = read_step_gmsh(str(folded / "wave-surface.step"))
    assert surface["n_faces"] == report["model"]["panels"]


def test_surface_area_equals_flat_area(folded, tmp_path):
    """The folded shell's area, integrated on the surfaces gmsh reads from the STEP file, equals
    the area of the flat sheet (a rectangle: height x developed length) to 1e-9."""
    sheet = read_sheet(folded.parent / "wave.step")
    model = mirror_fold(sheet, [_parse(p) for p in PLANES])
    areas = panel_areas_gmsh(folded / "wave-surface.step", model.panels)
    flat_area = wave_sheet.HEIGHT * sum(p.p.length() for p in wave_sheet.wave_patches())
    assert sum(areas) == pytest.approx(flat_area, rel=1e-9)


def test_dxf_audits_clean_and_layers(folded):
    doc = ezdxf.readfile(folded / "wave.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    layers = {e.dxf.layer for e in doc.modelspace()}
    assert {"OUTLINE", "MOUNTAIN", "VALLEY"} <= layers
    creases = [e for e in doc.modelspace() if e.dxf.layer in ("MOUNTAIN", "VALLEY")]
    assert len(creases) == 4 and all(e.dxftype() == "SPLINE" for e in creases)
    # the outline of the developed sheet is a rectangle: its area from the DXF's own geometry
    pts = np.concatenate([np.array(list(e.flattening(0.001)))[:, :2] if e.dxftype() == "SPLINE"
                          else np.array([e.dxf.start, e.dxf.end])[:, :2]
                          for e in doc.modelspace() if e.dxf.layer == "OUTLINE"])
    width = sum(p.development.curve(0).length() for p in wave_sheet.wave_patches())
    assert np.ptp(pts[:, 0]) == pytest.approx(width, rel=1e-9)
    assert np.ptp(pts[:, 1]) == pytest.approx(wave_sheet.HEIGHT, rel=1e-12)


def test_fold_frames_agree(folded):
    fold = read_fold(folded / "wave.fold")
    v2, v3, edges = fold.vertices2d, fold.vertices3d, fold.edges
    l2 = np.linalg.norm(v2[edges[:, 0]] - v2[edges[:, 1]], axis=1)
    l3 = np.linalg.norm(v3[edges[:, 0]] - v3[edges[:, 1]], axis=1)
    size = np.linalg.norm(np.ptp(v3, axis=0))
    assert np.abs(l2 - l3).max() <= 1e-6 * size
    assert sorted(set(fold.assignment)) == ["B", "F", "M", "V"]


def test_non_developable_face_refused(tmp_path, capsys):
    saddle = DevelopablePatch.__new__(DevelopablePatch)  # build the face without the check
    p = NurbsCurve.line([0, 0, 0], [100, 0, 0])
    q = NurbsCurve.line([0, 0, 50], [100, 60, 50])
    surface = _occ.surface_to_occ(np.stack([p.poles, q.poles], axis=1), None, p.knots, [0, 0, 1, 1], 1, 1)
    path = tmp_path / "saddle.step"
    _occ.write_step(_occ.face_from_surface(surface), path)
    del saddle
    out = tmp_path / "out"
    code = main(["mirror", str(path), "--plane", "0,0,25,0,0,1", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "not developable" in err and "u=" in err
    assert not out.exists()


@pytest.mark.parametrize("args, message", [
    (["--plane", "0,0,500,0,0,1"], "misses the sheet"),
    (["--plane", "100,0,60,1,0,0"], "lies in the plane"),
    (["--plane", "1,2,3"], "six numbers"),
    (["--plane", "0,0,60,0,0,0"], "zero"),
])
def test_bad_planes_one_line_exit_2(tmp_path, capsys, args, message):
    """In-process (the process itself: ``test_missing_and_broken_input``): one line on stderr, exit
    2, no traceback, the folder as it was."""
    step = wave_sheet.write_sheet(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("earlier file")
    try:
        code = main(["mirror", str(step), "-o", str(out), *args])
    except SystemExit as exc:                   # a value argparse refuses
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and message in err, err
    assert "Traceback" not in err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_missing_and_broken_input(tmp_path, capsys):
    """A broken file as a real process (exit 2, one line, no traceback); a missing one in-process."""
    broken = tmp_path / "broken.step"
    broken.write_text("ISO-10303-21;\nthis is not STEP\n")
    proc = subprocess.run([sys.executable, "-m", "nurbsfold", "mirror", str(broken), "--plane",
                           "0,0,1,0,0,1", "-o", str(tmp_path / "o")], capture_output=True, text=True)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "Traceback" not in proc.stderr and "broken.step" in proc.stderr
    assert main(["mirror", str(tmp_path / "missing.step"), "--plane", "0,0,1,0,0,1", "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "missing.step" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv, option, value", [
    (["mirror", "s.step", "--plane", "-5,0,0,1,0,0"], "plane", ["-5,0,0,1,0,0"]),
    (["mirror", "s.step", "--plane", "-.5,-1e-3,0,-1,0,0"], "plane", ["-.5,-1e-3,0,-1,0,0"]),
    (["construct", "s.step", "--apex", "-9.2,38.9,33", "--through", "-1,0.5", "--through", "0.5,0.5"],
     "through", ["-1,0.5", "0.5,0.5"]),
])
def test_values_starting_with_a_minus(argv, option, value):
    """Comma-separated values may start with a minus without an equals sign."""
    from nurbsfold.cli import build_parser

    assert getattr(build_parser().parse_args(argv), option) == value


def test_a_minus_word_is_still_an_option(capsys):
    from nurbsfold.cli import build_parser

    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(["mirror", "s.step", "--plane", "-x"])
    assert info.value.code == 2 and "--plane: expected one argument" in capsys.readouterr().err


def test_solve_progress_bar_and_throttle(capsys):
    """The solver's progress line: a bar filled on a log scale from the first residual to tol,
    and off a terminal at most one line a second (the first and the converged one always)."""
    from nurbsfold.cli.common import SolveProgress

    show = SolveProgress(False, tol=1e-10)
    for k, r in enumerate([1e-2, 1e-4, 1e-6, 1e-8, 1e-11]):
        show("equalize", k, r)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2                                 # iterations 1-3 within the same second
    assert lines[0].startswith("equalize: [" + "-" * 20 + "] iteration 0, largest residual 1.00e-02")
    assert lines[1].startswith("equalize: [" + "#" * 20 + "] iteration 4, largest residual 1.00e-11")
    assert SolveProgress.bar(1e-2, 1e-6, 1e-10) == "[" + "#" * 10 + "-" * 10 + "]"   # half way in log
    SolveProgress(True)("equalize", 0, 1.0)                # quiet: nothing
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("files, solid, expect", [
    (["a.json"], None, ["wrote 1 file to out: a.json"]),
    (["a.step", "a.json"], {"thickness_mm": 1.5, "construction": "per-panel solids", "solids": 18,
                            "volume_mm3": 63519.3},
     ["; 1.5 mm sheet: per-panel solids (18 parts), 63519.3 mm3", "wrote 2 files to out: a.step, a.json"]),
    (["a.step"], {"thickness_mm": 1.0, "construction": "one solid", "solids": 1, "volume_mm3": 2.0},
     ["; 1 mm sheet: one solid (1 part), 2 mm3", "wrote 1 file"]),
])
def test_summary_counts_in_words(capsys, files, solid, expect):
    from nurbsfold.cli.common import summary

    report = {"name": "a", "model": {"panels": 1, "creases": 1}, "files": files,
              "metrics": {"isometry": 1e-15, "developability": 0.0, "g1": 0.0}}
    if solid:
        report["solid"] = solid
    summary(report, "out")
    out = capsys.readouterr().out
    assert out.startswith("a: 1 panel, 1 crease; isometry 1.0e-15")
    assert all(part in out for part in expect), out
    assert ("sheet:" in out) == bool(solid)
