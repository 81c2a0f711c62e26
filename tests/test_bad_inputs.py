"""The catalogue of bad inputs: each one refused through the API with a
:class:`~nurbsfold.errors.NurbsfoldError` that names what is wrong and where, and through the CLI
(``nurbsfold.cli.main``) with exit code 2, exactly one line on stderr, no traceback, no file left
in the output folder and the files that were there before untouched (same names, bytes and
modification times).

Covered elsewhere and not repeated here: mirror planes that miss the sheet, are parallel to the
rulings they must cut, leave a panel, or are malformed (API: ``test_mirror.test_errors``; CLI with
an earlier file in the folder: ``test_cli.test_bad_planes_one_line_exit_2``); a single saddle face
(``test_cli.test_non_developable_face_refused``, ``test_acceptance_mirror``); a missing STEP file
(``test_cli.test_missing_and_broken_input``); exact P1 = P2 (``test_constructive``); unknown,
non-numeric and out-of-range tripod parameters, the tripod (b) leg dropping below the ground and
the straight variant that cannot close (``test_tripod.ERRORS``, API and CLI); method (c)'s
impossible variants and its short legs (``test_tripod_mirror``); FoldMesh validation of arrays
(``test_isometry.test_mesh_validation_names_the_index``) and OBJ syntax (``test_isometry``);
atomic writes into read-only or file-blocked folders (``test_export_2d``).

OBJ meshes (non-manifold edges, duplicate vertices, a twin with other faces or vertices, a missing
file) and single constructive steps (an apex on the input's tangent plane, P1 = P2, NaN and
malformed vectors, a non-developable face, a missing file) are refused here through the API and
through the CLI in ``test_cli_methods`` (``nurbsfold isometry`` and ``nurbsfold construct``, with
this file's :func:`cli_refuses` and :func:`api_refuses`); the constructive method is also reached
through the CLI by the tripod (b) (creases that cross).
"""

from __future__ import annotations

import errno
import os
import re
from pathlib import Path

import build123d as bd
import numpy as np
import pytest

from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.cli import main
from nurbsfold.designs.tripod import TripodParameters, build_tripod
from nurbsfold.designs.tripod_isometry import build_isometry_tripod
from nurbsfold.designs.tripod_mirror import MirrorTripodParameters, build_mirror_tripod
from nurbsfold.errors import ExportError, FileFormatError, GeometryError, InputError, NotDevelopableError
from nurbsfold import atomic as _atomic
from nurbsfold.export.bundle import write_outputs
from nurbsfold.export.bundle import write_mesh_outputs
from nurbsfold.sheet.io import read_sheet
from nurbsfold.meshes.fold_mesh import FoldMesh
from nurbsfold.methods.constructive.construction import Cone, Cylinder, construct
from nurbsfold.meshes.model import ruling_mesh
from nurbsfold.sheet.model import FoldedModel

PLANE = "0,0,20,0,0.2,1"          # a plane that folds the test sheet (one crease)
NAN = float("nan")


# ------------------------------------------------------------------------------ harness
def _snapshot(folder: Path) -> dict:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(folder.iterdir())}


def _earlier_files(out: Path, name: str) -> dict:
    """An output folder that already holds an unrelated file and an earlier ``name.dxf``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "keep.txt").write_text("an earlier file")
    (out / f"{name}.dxf").write_text("an earlier drawing of the same name")
    return _snapshot(out)


def _run(argv) -> int:
    try:
        return main(argv)
    except SystemExit as exc:        # argparse's refusals (one line, exit 2 as well)
        return exc.code


def cli_refuses(capsys, argv, out: Path, *messages, name: str = "x") -> str:
    """Run the CLI into ``out`` (holding earlier files); assert the refusal; return its line."""
    before = _earlier_files(out, name)
    code = _run([*argv, "-o", str(out), "-q"])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and re.match(r"nurbsfold( tripod| mirror| construct| isometry)?: error: ", lines[0]), err
    assert "Traceback" not in err
    for message in messages:
        assert message in lines[0], lines[0]
    assert _snapshot(out) == before, "the output folder changed"
    return lines[0]


def api_refuses(call, error, *messages) -> str:
    with pytest.raises(error) as info:
        call()
    text = str(info.value)
    assert "\n" not in text and text.strip()
    for message in messages:
        assert message in text, text
    return text


# ---------------------------------------------------------------------------- STEP inputs
def _arc_patch() -> DevelopablePatch:
    arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    return DevelopablePatch.cylinder(arc, [0, 0, 40.0], name="arc")


def _saddle_face(dx: float = 0.0):
    """A bilinear face whose rulings twist: a hyperbolic paraboloid (not developable)."""
    p = NurbsCurve.line([dx, 0, 0], [dx + 100, 0, 0])
    q = NurbsCurve.line([dx, 0, 50], [dx + 100, 60, 50])
    return _occ.face_from_surface(
        _occ.surface_to_occ(np.stack([p.poles, q.poles], axis=1), None, p.knots, [0, 0, 1, 1], 1, 1))


def _bicubic_face():
    """A smooth degree (3, 3) face: degree > 1 in both directions."""
    t = np.linspace(0.0, 1.0, 4)
    poles = np.array([[[30 * x, 30 * y, 5 * np.sin(3 * x + 2 * y)] for y in t] for x in t])
    knots = [0, 0, 0, 0, 1, 1, 1, 1]
    return _occ.face_from_surface(_occ.surface_to_occ(poles, None, knots, knots, 3, 3))


def _empty_compound():
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    compound = TopoDS_Compound()
    BRep_Builder().MakeCompound(compound)
    return compound


@pytest.fixture(scope="module")
def steps(tmp_path_factory) -> dict:
    """STEP files, good and bad, written with OCP (through nurbsfold._occ) and build123d."""
    d = tmp_path_factory.mktemp("steps")
    shapes = {
        "arc": _arc_patch().to_face(),
        "second_twisted": _occ.compound([_arc_patch().to_face(), _saddle_face(200.0)]),
        "bicubic": _bicubic_face(),
        "edge": bd.Edge.make_line((0, 0, 0), (10, 0, 0)),
        "box": bd.Solid.make_box(10, 10, 10),
        "sheet_and_solid": _occ.compound([_arc_patch().to_face(), bd.Solid.make_box(5, 5, 5).wrapped]),
        "empty": _empty_compound(),
        "strip": DevelopablePatch.cylinder(NurbsCurve.line([0, 0, 0], [0, 20, 0]), [100.0, 0, 0]).to_face(),
    }
    paths = {}
    for name, shape in shapes.items():
        paths[name] = d / f"{name}.step"
        _occ.write_step(shape, paths[name])
    good = paths["box"].read_text()
    for name, text in (("syntax", "ISO-10303-21;\nHEADER;\nthis is not STEP\n"), ("blank", ""),
                       ("truncated", good[: len(good) // 2])):
        paths[name] = d / f"{name}.step"
        paths[name].write_text(text)
    paths["binary"] = d / "binary.step"
    paths["binary"].write_bytes(bytes(range(256)) * 8)
    paths["folder"] = d / "folder.step"
    paths["folder"].mkdir()
    return paths


STEP_CASES = [  # (file, API error, what the one line must say)
    ("second_twisted", NotDevelopableError, ["face 2", "not developable", "worst ruling at u="]),
    ("bicubic", NotDevelopableError, ["face 1", "degree (3, 3)", "4×4 poles", "ruled surface"]),
    ("edge", FileFormatError, ["contains no faces"]),
    ("empty", FileFormatError, ["holds no transferable geometry"]),
    ("box", FileFormatError, ["contains 1 solid(s)", "faces/shell only"]),
    ("sheet_and_solid", FileFormatError, ["contains 1 solid(s)"]),
    ("syntax", FileFormatError, ["not a readable STEP file", "(Line ", "Incorrect syntax"]),
    ("blank", FileFormatError, ["not a readable STEP file", "Line"]),
    ("truncated", FileFormatError, ["not a readable STEP file", "Line"]),
    ("binary", FileFormatError, ["not a readable STEP file"]),
    ("folder", FileFormatError, ["is a folder, not a STEP file"]),
]


@pytest.mark.parametrize("name, error, messages", STEP_CASES, ids=[c[0] for c in STEP_CASES])
def test_step_input_refused(steps, tmp_path, capsys, name, error, messages):
    path = steps[name]
    text = api_refuses(lambda: read_sheet(path), error, str(path), *messages)
    line = cli_refuses(capsys, ["mirror", str(path), "--plane", PLANE], tmp_path / "out", *messages, name=name)
    assert line == f"nurbsfold: error: {text}"


def test_occt_parser_messages_stay_off_stdout(steps, capfd):
    """The STEP parser's complaint goes into the error, not onto stdout."""
    with pytest.raises(FileFormatError, match="Incorrect syntax"):
        read_sheet(steps["syntax"])
    out, _ = capfd.readouterr()
    assert "StepFile" not in out and "ERR" not in out


def test_good_step_still_folds(steps, tmp_path):
    """The reference the refusals are measured against: the same command on a good sheet."""
    out = tmp_path / "out"
    assert main(["mirror", str(steps["arc"]), "--plane", PLANE, "-o", str(out), "-q"]) == 0
    assert len(list(out.iterdir())) == 7


# ------------------------------------------------------------------------ parameters (CLI)
PARAMETER_CASES = [  # (method, --set, what the line must say)
    ("b", "size=nan", "tripod parameter size: must be a finite number, got nan"),
    ("b", "size=0", "tripod parameter size: must be positive, got 0.0"),
    ("b", "size=-160", "tripod parameter size: must be positive"),
    ("b", "height=inf", "tripod parameter height: must be a finite number, got inf"),
    ("b", "truncation=0", "tripod parameter truncation: must be positive"),
    ("b", "radius=0", "tripod parameter radius: must be positive"),
    ("b", "leg_angle=0", "tripod parameter leg_angle: must be positive"),
    ("b", "apex_shift=nan", "tripod parameter apex_shift: must be a finite number"),
    ("b", "angle_1=0", "tripod parameter angle_1: must be positive"),
    ("c", "size=nan", "tripod parameter size: must be a finite number"),
    ("c", "reach=0", "tripod parameter reach: must be positive"),
    ("c", "tilt=nan", "tripod parameter tilt: must be a finite number"),
    ("c", "radius=0", "tripod parameter radius: must be positive"),
    ("a", "size=nan", "tripod parameter size: must be a finite number"),
    ("a", "height=0", "tripod parameter height: must be positive"),
]


def _parameters(method, assignment):
    key, value = assignment.split("=")
    return (MirrorTripodParameters if method == "c" else TripodParameters), {key: float(value)}


@pytest.mark.parametrize("method, assignment, message", PARAMETER_CASES,
                         ids=[f"{m}-{a}" for m, a, _ in PARAMETER_CASES])
def test_nan_and_zero_parameters(tmp_path, capsys, method, assignment, message):
    cls, kw = _parameters(method, assignment)
    api_refuses(lambda: cls(**kw), InputError, message)
    if method == "a":       # the same parameter set reaches method (a) through its own entry point
        api_refuses(lambda: build_isometry_tripod("basic", resolution=4, **kw), InputError, message)
    cli_refuses(capsys, ["tripod", "--method", method, "--set", assignment], tmp_path / "out", message,
                name=f"tripod-{method}-basic")


@pytest.mark.parametrize("argv, message", [
    (["tripod", "--thickness", "nan"], "--thickness: must be a non-zero number of mm (negative: the solid lies on the sheet's other side), got 'nan'"),
    (["tripod", "--thickness", "0"], "--thickness: must be a non-zero number of mm (negative: the solid lies on the sheet's other side), got '0'"),
    (["tripod", "--method", "a", "--resolution", "1"], "--resolution: must be 2 or more"),
    (["tripod", "--method", "a", "--guess", "nan"], "--guess: must be a distance >= 0 mm"),
    (["tripod", "--set", "size"], "expected NAME=VALUE"),
], ids=["thickness-nan", "thickness-0", "resolution-1", "guess-nan", "set-no-value"])
def test_bad_numbers_on_the_command_line(tmp_path, capsys, argv, message):
    cli_refuses(capsys, argv, tmp_path / "out", message)


def test_nan_in_a_mirror_plane(steps, tmp_path, capsys):
    cli_refuses(capsys, ["mirror", str(steps["arc"]), "--plane", "0,0,nan,0,0,1"], tmp_path / "out",
                "--plane #1 '0,0,nan,0,0,1': expected six numbers")
    sheet = read_sheet(steps["arc"])
    from nurbsfold.methods.mirror.reflection import mirror_fold

    api_refuses(lambda: mirror_fold(sheet, [([0, 0, NAN], [0, 0, 1])]), InputError, "plane 1", "non-finite")


def test_mirror_planes_that_fold_the_sheet_through_itself(steps, tmp_path, capsys):
    """The Z-fold of ``test_mirror.test_a_sheet_folded_through_itself_is_refused``, from a file."""
    from nurbsfold.methods.mirror.reflection import mirror_fold

    planes = [([30.0, 0.0, 0.0], [1.0, 0.0, 0.15]), ([10.87, 0.0, -5.87], [-1.456, 0.0, -1.159])]
    message = "passes through itself: panels 'face 1.1a.2b' and 'face 1.1b.2b' intersect"
    api_refuses(lambda: mirror_fold(read_sheet(steps["strip"]), planes), GeometryError, message)
    argv = ["mirror", str(steps["strip"])] + [f"--plane={','.join(map(str, o + n))}" for o, n in planes]
    cli_refuses(capsys, argv, tmp_path / "out", "'strip' folded by 2 planes " + message, name="strip")


@pytest.mark.parametrize("thickness", [0.0, NAN, "1"])
def test_bad_thickness_through_the_api(tmp_path, thickness):
    out = tmp_path / "out"
    before = _earlier_files(out, "arc")
    model = FoldedModel.from_patches([_arc_patch()])
    api_refuses(lambda: write_outputs(model, out, "arc", thickness=thickness), InputError, "thickness")
    assert _snapshot(out) == before


# ------------------------------------------------------------------------ constructive step
def _cylinder_panel():
    arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    return FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])]).panels[0]


def _plane_panel():
    p, q = NurbsCurve.line([0, 0, 0], [100, 0, 0]), NurbsCurve.line([0, 60, 0], [100, 60, 0])
    return FoldedModel.from_patches([DevelopablePatch.ruled(p, q)]).panels[0]


THROUGH = [(0.2, 0.5), (1.8, 0.55)]


def test_apex_on_the_tangent_plane_at_a_crease_point():
    panel = _cylinder_panel()
    x = panel.patch.points([0.2], [0.5])[0]
    n = panel.normals([0.2])[0]
    along = np.cross(n, [0.0, 0.0, 1.0])                          # in the tangent plane at P1
    for apex in (x + 60 * along, x + 30 * np.array([0.0, 0.0, 1.0]), x + 40 * along + 20 * np.array([0, 0, 1.0])):
        api_refuses(lambda: construct(panel, Cone(apex), through=THROUGH), GeometryError,
                    "the apex lies on the input surface's tangent plane at P1 (u=0.2, v=0.5)", "'patch 0'")
    api_refuses(lambda: construct(panel, Cone(x + 60 * along), tangent=((0.2, 0.5), [0, 0, 1.0])),
                GeometryError, "tangent plane at P1")
    # an apex above the axis, off every tangent plane of the crease, is fine
    assert construct(panel, Cone([0, 0, 130.0]), through=THROUGH).isometry_error() <= 1e-11


def test_apex_in_the_plane_of_a_planar_input():
    """Every generated ruling would lie in the input's plane: no fold anywhere (it used to give a
    'crease' of fold angle 0 labelled a mountain)."""
    panel = _plane_panel()
    through = [(0.2, 0.5), (0.8, 0.5)]
    for choose in (None, 0, 1):
        api_refuses(lambda: construct(panel, Cone([50, 120, 0.0]), through=through, choose=choose),
                    GeometryError, "tangent plane")
    api_refuses(lambda: construct(panel, Cylinder([0.3, 1, 0.0], 50.0), through=through), GeometryError,
                "the direction lies on the input surface's tangent plane")


def test_apex_crossing_the_tangent_plane_along_the_crease():
    """An apex outside the cylinder whose tangent plane touches it along the ruling u = 2.2 −
    arccos(40/90) ≈ 1.09, between P1 and P2: there the generated rulings cross the input's
    tangent plane and the cone would fold through the input (it used to be accepted)."""
    panel = _cylinder_panel()
    apex = [90 * np.cos(2.2), 90 * np.sin(2.2), 30.0]
    text = api_refuses(lambda: construct(panel, Cone(apex), through=THROUGH), GeometryError,
                       "the apex lies on the input surface's tangent plane between rulings u=1.0",
                       "passes through 180 deg")
    assert "'patch 0'" in text
    # where the tangent ruling is off the crease's span, the cone is built
    assert construct(panel, Cone([90 * np.cos(1.0), 90 * np.sin(1.0), 30.0]), through=THROUGH).isometry_error() <= 1e-11


def test_a_straight_crease_makes_a_planar_cone_still_measured():
    """Regression: a cone generated across a straight crease is a planar patch (no apex of its
    own); measuring it raised TypeError."""
    c = construct(_plane_panel(), Cone([50, 120, 40.0]), through=[(0.2, 0.5), (0.8, 0.5)])
    assert c.generated.patch.kind == "plane" and c.crease.assignment in "MV"
    assert c.isometry_error() <= 1e-12


def test_crease_points_that_coincide_in_space():
    panel = _cylinder_panel()
    api_refuses(lambda: construct(panel, Cone([0, 0, 130.0]), through=[(0.2, 0.5), (0.2 + 1e-14, 0.5)]),
                InputError, "P1 (u=0.2, v=0.5) and P2", "coincide on 'patch 0'")
    # two parameter points on a cone's apex are one point in space
    arc = NurbsCurve.circular_arc([0, 0, 0], 30.0, 0.0, 1.5)
    cone = FoldedModel.from_patches([DevelopablePatch.cone(arc, [0, 0, 40.0], 1.0)]).panels[0]
    api_refuses(lambda: construct(cone, Cone([0, 60, 80.0]), through=[(0.2, 1.0), (1.2, 1.0)]),
                InputError, "coincide")


@pytest.mark.parametrize("kw, message", [
    (dict(through=[(0.2, 0.5), (1.8, 0.5), (1.0, 0.5)]), "through: expected two points"),
    (dict(through=[(0.2,), (1.8, 0.5)]), "through: expected two points"),
    (dict(through="P1P2"), "through: expected two points"),
    (dict(through=[(0.2, 1.5), (1.8, 0.5)]), "P1: parameter (u=0.2, v=1.5) is outside the input patch"),
    (dict(through=[(0.2, 0.5), (2.5, 0.5)]), "P2: parameter (u=2.5, v=0.5) is outside"),
    (dict(through=[(NAN, 0.5), (1.8, 0.5)]), "P1: parameter (u=nan"),
    (dict(tangent=(0.2, 0.5)), "tangent: expected ((u1, v1), T)"),
    (dict(tangent=((0.2, 0.5), [0.0, 1.0])), "tangent: T must be a 3D vector"),
    (dict(tangent=((0.2, 0.5), [0.0, 0.0, 0.0])), "finite non-zero vector"),
    (dict(), "exactly one of"),
], ids=["three-points", "short-point", "string", "v-outside", "u-outside", "nan", "tangent-shape",
        "tangent-2d", "tangent-zero", "no-input"])
def test_malformed_crease_inputs(kw, message):
    api_refuses(lambda: construct(_cylinder_panel(), Cone([0, 0, 130.0]), **kw), InputError, message)


@pytest.mark.parametrize("generator, message", [
    (Cone([0, NAN, 130.0]), "apex: non-finite"),
    (Cylinder([0, 0, 1.0], 0.0), "the length positive"),
    (Cylinder([0, 0, 1.0], NAN), "the length positive"),
    (Cylinder([0, 0, 0.0], 10.0), "non-zero"),
])
def test_zero_length_and_nan_generators(generator, message):
    api_refuses(lambda: construct(_cylinder_panel(), generator, through=THROUGH), InputError, message)


# ------------------------------------------------------------ tripod parameter sets (geometry)
GEOMETRY_CASES = [  # (method, variant, --set, API call, what the line must say)
    ("b", "basic", ["tilt=-30", "leg_angle=22"],
     lambda: build_tripod("basic", TripodParameters(tilt=-30, leg_angle=22)),
     ["the crease crosses the earlier crease that bounds 'leg 2'", "at ruling u="]),
    ("b", "plane", ["tilt=-30", "leg_angle=40"],
     lambda: build_tripod("plane", TripodParameters(tilt=-30, leg_angle=40)),
     ["crosses the earlier crease", "'leg 2'"]),
    ("b", "basic", ["radius=1000", "leg_angle=90"],     # (tilt=70 once left the legs: now they widen)
     lambda: build_tripod("basic", TripodParameters(radius=1000, leg_angle=90)),
     ["tripod leg 1: an arc of radius 1000 mm", "more than the height 60.0 mm"]),
    ("c", "basic", ["reach=0.9", "tilt=40"],
     lambda: build_mirror_tripod("basic", MirrorTripodParameters(reach=0.9, tilt=40)),
     ["'tripod-c-basic' folded at its three corners passes through itself", "intersect away from their creases"]),
    ("c", "plane", ["height=30"],                       # the boundary cannot reach the ground
     lambda: build_mirror_tripod("plane", height=30.0),
     ["variant 'plane': the boundary reaches the ground only for height/size below 0.1186",
      "got height/size = 0.1875"]),
    ("c", "basic", ["truncation=200", "size=600", "height=30", "radius=10"],
     lambda: build_mirror_tripod("basic", MirrorTripodParameters(truncation=200, size=600, height=30, radius=10)),
     ["tripod leg 1: the leg reaches the ground after", "before the sheet's corner"]),
    ("a", "basic", ["tilt=-30", "leg_angle=22"],
     lambda: build_isometry_tripod("basic", TripodParameters(tilt=-30, leg_angle=22), resolution=4),
     ["crosses the earlier crease"]),
    ("a", "basic", ["radius=1000", "leg_angle=90"],
     lambda: build_isometry_tripod("basic", TripodParameters(radius=1000, leg_angle=90), resolution=4),
     ["tripod leg 1: an arc of radius 1000 mm", "more than the height 60.0 mm"]),
    ("a", "straight", ["leg_angle=90"],
     lambda: build_isometry_tripod("straight", TripodParameters(leg_angle=90), resolution=4),
     ["tripod 'straight': the boundary cannot be closed"]),
]


@pytest.mark.parametrize("method, variant, sets, call, messages", GEOMETRY_CASES,
                         ids=[f"{c[0]}-{c[1]}-{'-'.join(c[2])}" for c in GEOMETRY_CASES])
def test_creases_cross_or_legs_miss_the_ground(tmp_path, capsys, method, variant, sets, call, messages):
    api_refuses(call, GeometryError, *messages)
    argv = ["tripod", "--method", method, "--variant", variant] + [a for s in sets for a in ("--set", s)]
    if method == "a":
        argv += ["--resolution", "4"]
    cli_refuses(capsys, argv, tmp_path / "out", *messages, name=f"tripod-{method}-{variant}")


def test_method_a_quads_no_longer_folded_through():
    """A parameter set (found by the property tests) where the solve used to meet every goal but
    fold the legs' last quads through themselves along their diagonals (bow-ties, refused after the
    solve).  Newton's step is now limited to a turn of every fold angle, so the solve stays on the
    unfolded side: the tripod builds, isometric, with every quad planar (no bow-tie is planar)."""
    kw = dict(size=140.0, height=55.0, truncation=38.0, radius=111.0, leg_angle=20.0, tilt=9.0, apex_height=8.0)
    tri = build_isometry_tripod("basic", TripodParameters(**kw), resolution=4, guess=1.0)
    m = tri.mesh_model.metrics()
    assert m.isometry <= 1e-10 and m.planarity <= 1e-10


def test_method_a_goals_that_cannot_be_met(tmp_path, capsys):
    """A crease guessed 30 mm off: the solver stalls and says which goals are left unmet."""
    messages = ["newton solve stalled", "largest residuals: equallength: edge ("]
    cli_refuses(capsys, ["tripod", "--method", "a", "--variant", "basic", "--resolution", "6", "--guess", "30"],
                tmp_path / "out", *messages, name="tripod-a-basic")


# ----------------------------------------------------------------------------- OBJ meshes
def _obj(path: Path, vertices, faces) -> Path:
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in vertices)
                    + "".join("f " + " ".join(str(i + 1) for i in f) + "\n" for f in faces))
    return path


QUAD_AND_TRIANGLE = ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0.5]], [[0, 1, 2, 3], [1, 4, 2]])


def test_obj_non_manifold_edge(tmp_path):
    path = _obj(tmp_path / "fan.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]],
                [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    api_refuses(lambda: FoldMesh.from_obj(path), InputError, str(path),
                "non-manifold edge (0, 1) is in 3 faces [0, 1, 2]", "counted from 0")


def test_obj_duplicate_vertices(tmp_path):
    path = _obj(tmp_path / "dup.obj", [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 0]],
                [[0, 1, 2, 3], [4, 2, 1]])
    api_refuses(lambda: FoldMesh.from_obj(path), InputError, str(path), "vertices3d: vertices 1 and 4 coincide")
    flat = _obj(tmp_path / "flat.obj", [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 0]],
                [[0, 1, 2, 3], [4, 2, 1]])
    good = _obj(tmp_path / "good.obj", [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0.5]],
                [[0, 1, 2, 3], [4, 2, 1]])
    api_refuses(lambda: FoldMesh.from_obj(good, flat), InputError, str(flat), "vertices2d: vertices 1 and 4 coincide")


def test_obj_twin_with_other_topology(tmp_path):
    folded = _obj(tmp_path / "folded.obj", *QUAD_AND_TRIANGLE)
    v2 = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2.1, 0, 0]]
    reversed_face = _obj(tmp_path / "reversed.obj", v2, [[0, 1, 2, 3], [1, 2, 4]])
    api_refuses(lambda: FoldMesh.from_obj(folded, reversed_face), InputError, f"{reversed_face}: the planar twin's "
                f"faces differ from those of {folded}: face 2 (counted from 1) is [2, 3, 5] against [2, 5, 3]")
    fewer = _obj(tmp_path / "fewer.obj", v2[:4], [[0, 1, 2, 3]])
    api_refuses(lambda: FoldMesh.from_obj(folded, fewer), InputError, "1 faces against 2")
    more = _obj(tmp_path / "more.obj", v2 + [[5, 5, 0]], QUAD_AND_TRIANGLE[1])
    api_refuses(lambda: FoldMesh.from_obj(folded, more), InputError, str(more),
                "vertices2d has 6 vertices but vertices3d has 5")


def test_obj_missing_file(tmp_path):
    api_refuses(lambda: FoldMesh.from_obj(tmp_path / "none.obj"), FileFormatError, "none.obj", "cannot read")


# ------------------------------------------------------------------ unwritable output folders
@pytest.fixture(scope="module")
def arc_model():
    from nurbsfold.methods.mirror.reflection import mirror_fold

    return mirror_fold(FoldedModel.from_patches([_arc_patch()]), [([0, 0, 20.0], [0, 0.2, 1.0])], name="arc")


@pytest.fixture(scope="module")
def mesh_model(built):
    return ruling_mesh(built.tripod("plane").model, rulings=3)


def test_output_under_a_regular_file(steps, tmp_path, capsys, arc_model, mesh_model):
    """A folder path through a regular file cannot be created, even by root."""
    blocker = tmp_path / "blocker"
    blocker.write_text("a regular file")
    target = blocker / "out"
    for call in (lambda: write_outputs(arc_model, target, "arc"),
                 lambda: write_mesh_outputs(mesh_model, target, "mesh")):
        api_refuses(call, ExportError, "cannot write to folder", str(target), "Not a directory")
    for argv in (["mirror", str(steps["arc"]), "--plane", PLANE], ["tripod", "--variant", "basic"],
                 ["tripod", "--method", "a", "--variant", "plane", "--resolution", "3"]):
        assert _run([*argv, "-o", str(target), "-q"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "cannot write to folder" in err[0] and "Not a directory" in err[0], err
    assert blocker.read_text() == "a regular file" and sorted(os.listdir(tmp_path)) == ["blocker"]


def test_output_folder_is_a_file(steps, tmp_path, capsys, arc_model):
    target = tmp_path / "out.step"
    target.write_text("not a folder")
    api_refuses(lambda: write_outputs(arc_model, target, "arc"), ExportError, "it is a file, not a folder")
    assert _run(["mirror", str(steps["arc"]), "--plane", PLANE, "-o", str(target), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "it is a file, not a folder" in err[0]
    assert target.read_text() == "not a folder"


def _deny(*args, **kwargs):
    raise PermissionError(errno.EACCES, "Permission denied")


@pytest.mark.parametrize("existing", [True, False], ids=["existing-folder", "new-folder"])
def test_output_folder_without_permission(steps, tmp_path, capsys, monkeypatch, arc_model, existing):
    """Root writes into a chmod 0o500 folder anyway: the refusal is simulated where the OS would
    raise it (creating the staging folder).  A folder nurbsfold created for the run is removed."""
    monkeypatch.setattr(_atomic.tempfile, "mkdtemp", _deny)
    out = tmp_path / "out"
    if existing:
        cli_refuses(capsys, ["mirror", str(steps["arc"]), "--plane", PLANE], out,
                    "cannot write to folder", "Permission denied", name="arc")
        api_refuses(lambda: write_outputs(arc_model, out, "arc"), ExportError, "Permission denied")
    else:
        assert _run(["mirror", str(steps["arc"]), "--plane", PLANE, "-o", str(out), "-q"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "Permission denied" in err[0]
        api_refuses(lambda: write_outputs(arc_model, out, "arc"), ExportError, "Permission denied")
        assert not out.exists()


def _no_space(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device")


def test_full_disk_while_writing(steps, tmp_path, capsys, monkeypatch):
    """fsync reports ENOSPC (where a full disk shows with delayed allocation) on the first file
    written through Python (the DXF, after both STEP files were staged)."""
    monkeypatch.setattr(_atomic.os, "fsync", _no_space)
    out = tmp_path / "out"
    cli_refuses(capsys, ["mirror", str(steps["arc"]), "--plane", PLANE], out,
                "No space left on device", "arc.dxf", name="arc")
    assert not any(p.name.startswith(".") for p in out.iterdir())       # no staging folder left


def test_full_disk_when_moving_into_place(tmp_path, monkeypatch, arc_model):
    """The move of the first staged file into the output folder fails: nothing was replaced."""
    out = tmp_path / "out"
    before = _earlier_files(out, "arc")
    replace = os.replace

    def failing(src, dst):
        if Path(dst).parent == out:
            raise OSError(errno.ENOSPC, "No space left on device")
        return replace(src, dst)

    monkeypatch.setattr(_atomic.os, "replace", failing)
    api_refuses(lambda: write_outputs(arc_model, out, "arc"), ExportError,
                f"cannot move files into {str(out)!r}: No space left on device")
    assert _snapshot(out) == before
