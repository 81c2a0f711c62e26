"""``nurbsfold construct`` (method (b) on a STEP face) and ``nurbsfold isometry`` (method (a) on an
OBJ mesh): the outputs re-read by programs that are not nurbsfold, and the bad inputs refused
through the API and the CLI (one line, exit code 2, the output folder untouched).

Oracles: the input is a circular cylinder of radius R, so crease points and the mirror plane of
the cylinder test are known in closed form; the folded STEP is read by gmsh (its own OCCT), the
DXF by ezdxf, the FOLD file by ``fold_reader`` (json + numpy).  For the cone, isometry means: the
folded area (integrated on gmsh's surfaces) equals the flat area (the DXF's outline, by the
shoelace formula), the crease is as long folded (gmsh's edge) as flat (ezdxf's spline), and its
distance to the apex as a function of arc length is the same in 3D and in 2D.  For the mesh, every
edge of the FOLD file is as long in its folded frame as in its crease-pattern frame, and the M/V
edges are those of the smooth model the mesh was sampled from.
"""

from __future__ import annotations

import json

import ezdxf
import gmsh
import numpy as np
import pytest

from fold_reader import read_fold
from gmsh_reader import _opened, panel_areas_gmsh, read_step_gmsh
from test_bad_inputs import QUAD_AND_TRIANGLE, _obj, _saddle_face, api_refuses, cli_refuses
from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.cli import main
from nurbsfold.errors import FileFormatError, GeometryError, InputError, NotDevelopableError
from nurbsfold.meshes.pattern import mesh_edges
from nurbsfold.sheet.io import read_patches
from nurbsfold.meshes.fold_mesh import write_obj
from nurbsfold.meshes.model import ruling_mesh
from nurbsfold.methods.constructive.construction import Cone, Cylinder
from nurbsfold.methods.isometry.on_mesh import isometry_on_mesh, read_meshes
from nurbsfold.methods.constructive.sheet_step import construct_on_sheet

R, H, SWEEP = 40.0, 60.0, 2.0
APEX = (0.0, 0.0, 130.0)
PLANE_O, PLANE_N = np.array([0.0, 0.0, 30.0]), np.array([0.0, 0.3, 1.0]) / np.linalg.norm([0.0, 0.3, 1.0])


def _on_cylinder(theta: float, z: float) -> np.ndarray:
    return np.array([R * np.cos(theta), R * np.sin(theta), z])


def _text(values) -> str:
    return ",".join(repr(float(x)) for x in values)


def _arc_patch() -> DevelopablePatch:
    return DevelopablePatch.cylinder(NurbsCurve.circular_arc([0, 0, 0], R, 0.0, SWEEP), [0, 0, H], name="cyl")


@pytest.fixture(scope="module")
def steps(tmp_path_factory) -> dict:
    d = tmp_path_factory.mktemp("construct")
    paths = {"cyl": d / "cyl.step", "two": d / "two.step", "saddle": d / "saddle.step"}
    _occ.write_step(_arc_patch().to_face(), paths["cyl"])
    moved = _arc_patch().transformed(np.eye(3), [200.0, 0.0, 0.0])
    _occ.write_step(_occ.compound([_arc_patch().to_face(), moved.to_face()]), paths["two"])
    _occ.write_step(_saddle_face(), paths["saddle"])
    return paths


# ----------------------------------------------------------------------- independent readers
def _crease_edge(path) -> np.ndarray:
    """Dense points of the one curve shared by two faces of a STEP shell, as gmsh evaluates it."""
    with _opened(path, "crease"):
        shared = [tag for _, tag in gmsh.model.getEntities(1)
                  if len(gmsh.model.getAdjacencies(1, tag)[0]) == 2]
        assert len(shared) == 1, shared
        lo, hi = gmsh.model.getParametrizationBounds(1, shared[0])
        t = np.linspace(lo[0], hi[0], 20001)
        return np.array(gmsh.model.getValue(1, shared[0], list(t))).reshape(-1, 3)


def _spline_points(entity, count: int = 20001) -> np.ndarray:
    bs = entity.construction_tool()
    t = np.linspace(0.0, bs.max_t, count)
    return np.array([bs.point(x) for x in t])[:, :2]


def _outline_area(doc) -> float:
    """Shoelace area of the closed loop the OUTLINE entities of a DXF form (chained end to end)."""
    pieces = []
    for e in doc.modelspace().query("*[layer=='OUTLINE']"):
        if e.dxftype() == "LINE":
            pieces.append(np.array([e.dxf.start, e.dxf.end])[:, :2])
        else:
            pieces.append(_spline_points(e, 4001))
    loop = [pieces.pop(0)]
    while pieces:
        end = loop[-1][-1]
        k = min(range(len(pieces)), key=lambda i: min(np.linalg.norm(pieces[i][[0, -1]] - end, axis=1)))
        piece = pieces.pop(k)
        if np.linalg.norm(piece[-1] - end) < np.linalg.norm(piece[0] - end):
            piece = piece[::-1]
        assert np.linalg.norm(piece[0] - end) <= 1e-9 * 100, "the outline is not one closed loop"
        loop.append(piece)
    pts = np.concatenate(loop)
    assert np.linalg.norm(pts[-1] - pts[0]) <= 1e-9 * 100
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _arc_length(points: np.ndarray) -> np.ndarray:
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]


def _length(points: np.ndarray) -> float:
    """A smooth curve's length from dense samples (an odd count, uniform in some parameter): the
    polylines through all and through every other sample, Richardson-extrapolated (error h⁴)."""
    fine, coarse = _arc_length(points)[-1], _arc_length(points[::2])[-1]
    return (4 * fine - coarse) / 3


def _profile(points: np.ndarray, values: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``values`` along a polyline, at fractions ``s`` of its arc length."""
    length = _arc_length(points)
    return np.interp(s, length / length[-1], values)


def _area2d(points: np.ndarray, face) -> float:
    x, y = points[face, 0], points[face, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


# ---------------------------------------------------------------------------- construct: cone
P1, P2 = _on_cylinder(0.2, 30.0), _on_cylinder(1.8, 33.0)


@pytest.fixture(scope="module")
def cone_run(steps, tmp_path_factory):
    out = tmp_path_factory.mktemp("cone")
    argv = ["construct", str(steps["cyl"]), "--apex", _text(APEX), f"--through={_text(P1)}",
            f"--through={_text(P2)}", "-o", str(out), "--name", "cone", "-q"]
    assert main(argv) == 0
    return out, json.loads((out / "cone.json").read_text())


def test_construct_cone_outputs(cone_run, capsys):
    out, report = cone_run
    assert sorted(report["files"]) == sorted(p.name for p in out.iterdir())
    c = report["construction"]
    assert c["generated_kind"] == "cone" and c["isometry_error"] <= 1e-9
    assert report["metrics"]["isometry"] <= 1e-9 and report["metrics"]["crease_gap"] <= 1e-9
    # the crease points given in 3D were found on the surface
    for given, used in zip((P1, P2), c["crease_points"]):
        assert np.linalg.norm(np.array(used["xyz"]) - given) <= 1e-9 * R
    surface = read_step_gmsh(out / "cone-surface.step")
    solid = read_step_gmsh(out / "cone.step")
    assert surface["n_faces"] == 2 and solid["n_solids"] == 2
    assert sum(solid["volumes"]) == pytest.approx(report["solid"]["volume_mm3"], rel=1e-6)


def test_construct_cone_is_isometric(cone_run, steps):
    """Folded area (gmsh) = flat area (DXF outline); crease length and its distances to the apex
    the same folded (gmsh's edge) and flat (ezdxf's spline, around the report's 2D apex)."""
    out, report = cone_run
    model = construct_on_sheet(read_patches(steps["cyl"]), Cone(APEX), through=[P1, P2]).model
    folded_area = sum(panel_areas_gmsh(out / "cone-surface.step", model.panels))
    doc = ezdxf.readfile(out / "cone.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    flat_area = _outline_area(doc)
    print(f"cone: folded area {folded_area:.9f}, flat area {flat_area:.9f} mm2")
    assert flat_area == pytest.approx(folded_area, rel=1e-6)
    g3 = _crease_edge(out / "cone-surface.step")
    (spline,) = doc.modelspace().query("*[layer=='MOUNTAIN' | layer=='VALLEY']")
    g2 = _spline_points(spline)
    l3, l2 = _length(g3), _length(g2)
    print(f"crease: {l3:.9f} mm folded, {l2:.9f} mm flat")
    assert l2 == pytest.approx(l3, rel=1e-9)
    # both crease points on the folded crease
    for p in (P1, P2):
        assert np.linalg.norm(g3 - p, axis=1).min() <= 1e-2       # sampling: 20001 points on 80 mm
    apex2 = np.array(report["construction"]["apex_2d"])
    s = np.linspace(0.0, 1.0, 501)
    r3 = _profile(g3, np.linalg.norm(g3 - np.array(APEX), axis=1), s)
    r2 = np.linalg.norm(g2 - apex2, axis=1)
    mismatch = min(np.abs(r3 - _profile(g2, r2, s)).max(), np.abs(r3 - _profile(g2[::-1], r2[::-1], s)).max())
    print(f"distance to the apex, 3D against 2D: {mismatch:.2e} mm")
    assert mismatch <= 1e-6 * R


def test_construct_summary_line(steps, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["construct", str(steps["cyl"]), "--apex", _text(APEX), "--through", "0.2,0.5",
                 "--through", "1.8,0.55", "-o", str(out), "-q"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("cyl: 2 panels, 1 crease; isometry ")
    assert lines[1].startswith(f"wrote 7 files to {out}: cyl.step, ")
    assert lines[2].startswith("construction: a cone across the crease, isometry error ")
    report = json.loads((out / "cyl.json").read_text())
    assert f"{report['construction']['isometry_error']:.1e}" in lines[2]


# ------------------------------------------------------------------------ construct: cylinder
def test_construct_cylinder_by_tangent_is_the_mirror_fold(steps, tmp_path):
    """A cylinder whose rulings are the mirror images of the input's in a plane, through a point of
    the plane's section with a tangent along it, is the mirror fold: the crease lies in the plane.
    The tangent is given tilted out of the surface (the command drops the normal component)."""
    theta = 0.5
    p1 = np.array([R * np.cos(theta), R * np.sin(theta), 0.0])
    p1[2] = PLANE_O[2] - (PLANE_N[1] * p1[1]) / PLANE_N[2]
    tangent = np.array([-R * np.sin(theta), R * np.cos(theta), -PLANE_N[1] / PLANE_N[2] * R * np.cos(theta)])
    normal = np.array([np.cos(theta), np.sin(theta), 0.0])
    z = np.array([0.0, 0.0, 1.0])
    d = z - 2 * np.dot(PLANE_N, z) * PLANE_N
    out = tmp_path / "cyl"
    assert main(["construct", str(steps["cyl"]), f"--direction={_text(d)}", "--length", "50",
                 "--through", _text(p1), f"--tangent={_text(tangent + 0.3 * np.linalg.norm(tangent) * normal)}",
                 "-o", str(out), "-q"]) == 0
    report = json.loads((out / "cyl.json").read_text())
    assert report["construction"]["generated_kind"] == "cylinder"
    assert report["construction"]["isometry_error"] <= 1e-9
    g3 = _crease_edge(out / "cyl-surface.step")
    off = np.abs((g3 - PLANE_O) @ PLANE_N).max()
    print(f"cylinder: crease off the mirror plane {off:.2e} mm")
    assert off <= 1e-9 * R
    doc = ezdxf.readfile(out / "cyl.dxf")
    (spline,) = doc.modelspace().query("*[layer=='MOUNTAIN' | layer=='VALLEY']")
    assert _length(_spline_points(spline)) == pytest.approx(_length(g3), rel=1e-9)


def test_construct_picks_a_face(steps, tmp_path):
    out = tmp_path / "o"
    assert main(["construct", str(steps["two"]), "--face", "2", "--apex", "200,0,130", "--through", "0.2,0.5",
                 "--through", "1.8,0.55", "-o", str(out), "-q"]) == 0
    report = json.loads((out / "two.json").read_text())
    assert report["model"]["panels"] == 2 and report["construction"]["isometry_error"] <= 1e-9
    used = np.array([p["xyz"] for p in report["construction"]["crease_points"]])
    assert used[:, 0].min() > 100            # on the second face, the one moved by 200 mm


# ----------------------------------------------------------------------- construct: bad inputs
def _tangent_plane_apex() -> np.ndarray:
    x = _on_cylinder(0.2, 30.0)
    along = np.cross([np.cos(0.2), np.sin(0.2), 0.0], [0.0, 0.0, 1.0])       # tangent to the arc at P1
    return x + 60 * along


THROUGH_UV = ["--through", "0.2,0.5", "--through", "1.8,0.55"]
THROUGH_3D = [f"--through={_text(P1)}", f"--through={_text(P2)}"]
TILTED = _text([np.cos(0.2), np.sin(0.2), 0.1])          # 84.3 deg off the surface at P1
CONSTRUCT_CASES = [  # (id, argv after the file, what the line must say)
    ("apex-on-tangent-plane", ["--apex", _text(_tangent_plane_apex())] + THROUGH_3D,
     ["the apex lies on the input surface's tangent plane at P1 (u=", "'face 1'"]),
    ("p1-equals-p2", ["--apex", _text(APEX), "--through", "0.2,0.5", "--through", "0.2,0.5"],
     ["P1 (u=0.2, v=0.5) and P2 (u=0.2, v=0.5) coincide on 'face 1'"]),
    ("p1-equals-p2-in-3d", ["--apex", _text(APEX), f"--through={_text(P1)}", f"--through={_text(P1)}"],
     ["coincide on 'face 1'"]),
    ("apex-nan", ["--apex", "nan,0,130"] + THROUGH_UV, ["--apex 'nan,0,130': expected three finite numbers X,Y,Z"]),
    ("apex-two-numbers", ["--apex", "0,130"] + THROUGH_UV, ["--apex '0,130': expected three finite numbers"]),
    ("apex-words", ["--apex", "a,b,c"] + THROUGH_UV, ["--apex 'a,b,c': expected three"]),
    ("through-one-number", ["--apex", _text(APEX), "--through", "0.2", "--through", "1.8,0.5"],
     ["--through #1 '0.2': expected two or three finite numbers U,V or X,Y,Z"]),
    ("through-inf", ["--apex", _text(APEX), "--through", "0.2,inf", "--through", "1.8,0.5"],
     ["--through #1 '0.2,inf'"]),
    ("through-outside", ["--apex", _text(APEX), "--through", "0.2,1.5", "--through", "1.8,0.5"],
     ["P1: parameter (u=0.2, v=1.5) is outside the input patch 'face 1'"]),
    ("point-off-surface", ["--apex", _text(APEX), f"--through={_text(P1 * 1.05)}", f"--through={_text(P2)}"],
     ["P1 (", "is 2 mm off the surface of 'face 1'", "the nearest surface point is"]),
    ("through-once", ["--apex", _text(APEX), "--through", "0.2,0.5"], ["--through given 1 time(s)"]),
    ("through-thrice-with-tangent", ["--apex", _text(APEX), "--tangent", "0,0,1"] + THROUGH_UV,
     ["--through given 2 times with --tangent"]),
    ("tangent-nan", ["--apex", _text(APEX), "--through", "0.2,0.5", "--tangent", "0,nan,1"],
     ["--tangent '0,nan,1': expected three finite numbers TX,TY,TZ"]),
    ("tangent-zero", ["--apex", _text(APEX), "--through", "0.2,0.5", "--tangent", "0,0,0"],
     ["the crease tangent must be a finite non-zero vector"]),
    ("tangent-normal", ["--apex", _text(APEX), f"--through={_text(P1)}", "--tangent", TILTED],
     ["tangent (", "leaves the surface of 'face 1' at P1 (u=", "by 84.3 deg (more than 45)"]),
    ("direction-zero", ["--direction", "0,0,0"] + THROUGH_UV, ["cylinder: the direction must be finite and non-zero"]),
    ("length-with-apex", ["--apex", _text(APEX), "--length", "5"] + THROUGH_UV, ["--length applies to --direction"]),
    ("length-negative", ["--direction", "0,0,1", "--length", "-5"] + THROUGH_UV,
     ["argument --length: must be a positive length in mm"]),
    ("thickness-nan", ["--apex", _text(APEX), "--thickness", "nan"] + THROUGH_UV, ["argument --thickness"]),
    ("choose-2", ["--apex", _text(APEX), "--choose", "2"] + THROUGH_UV, ["argument --choose: invalid choice"]),
    ("no-generator", THROUGH_UV, ["one of the arguments --apex --direction is required"]),
    ("name-with-folder", ["--apex", _text(APEX), "--name", "a/b"] + THROUGH_UV, ["--name 'a/b'"]),
    ("face-out-of-range", ["--apex", _text(APEX), "--face", "2"] + THROUGH_UV,
     ["face 2: the sheet has 1 face(s), counted from 1"]),
]


@pytest.mark.parametrize("argv, messages", [c[1:] for c in CONSTRUCT_CASES], ids=[c[0] for c in CONSTRUCT_CASES])
def test_construct_refuses(steps, tmp_path, capsys, argv, messages):
    cli_refuses(capsys, ["construct", str(steps["cyl"]), *argv], tmp_path / "out", *messages, name="cyl")


@pytest.mark.parametrize("call, error, messages", [
    (lambda p: construct_on_sheet(p, Cone(_tangent_plane_apex()), through=[P1, P2]),
     GeometryError, ["the apex lies on the input surface's tangent plane at P1"]),
    (lambda p: construct_on_sheet(p, Cone(APEX), through=[P1, P1]), InputError, ["coincide on 'face 1'"]),
    (lambda p: construct_on_sheet(p, Cone(APEX), through=[P1 * 1.05, P2]), InputError, ["is 2 mm off the surface"]),
    (lambda p: construct_on_sheet(p, Cone(APEX), tangent=(P1, [np.cos(0.2), np.sin(0.2), 0.1])),
     InputError, ["leaves the surface of 'face 1'", "by 84.3 deg"]),
    (lambda p: construct_on_sheet(p, Cone(APEX), through=[(0.2, 0.5)]), InputError, ["expected two crease points"]),
    (lambda p: construct_on_sheet(p, Cylinder([0, 0, 1.0], None)), InputError, ["exactly one of"]),
    (lambda p: construct_on_sheet(p + p, Cone(APEX), through=[P1, P2]), InputError,
     ["the sheet has 2 faces ('face 1', 'face 1')", "choose the input face"]),
], ids=["apex-on-tangent-plane", "p1-equals-p2", "off-surface", "tangent-normal", "one-point", "no-input",
        "several-faces"])
def test_construct_refuses_through_the_api(steps, call, error, messages):
    api_refuses(lambda: call(read_patches(steps["cyl"])), error, *messages)


@pytest.mark.parametrize("name, error, messages", [
    ("saddle", NotDevelopableError, ["face 1", "not developable", "worst ruling at u="]),
    ("missing", FileFormatError, ["no such file"]),
])
def test_construct_refuses_the_file(steps, tmp_path, capsys, name, error, messages):
    path = steps.get(name, tmp_path / "missing.step")
    text = api_refuses(lambda: read_patches(path), error, str(path), *messages)
    line = cli_refuses(capsys, ["construct", str(path), "--apex", _text(APEX)] + THROUGH_UV,
                       tmp_path / "out", *messages, name=path.stem)
    assert line == f"nurbsfold: error: {text}"


def test_construct_several_faces_need_face(steps, tmp_path, capsys):
    cli_refuses(capsys, ["construct", str(steps["two"]), "--apex", _text(APEX)] + THROUGH_UV, tmp_path / "out",
                "the sheet has 2 faces ('face 1', 'face 2')", "--face K", name="two")


# ----------------------------------------------------------------------------- isometry
@pytest.fixture(scope="module")
def sampled():
    """The cone-on-cylinder model sampled along its rulings: the mesh, its smooth model's creases
    (edges and M/V) and a folded copy bumped off the isometry."""
    model = construct_on_sheet([_arc_patch()], Cone(APEX), through=[(0.2, 0.5), (1.8, 0.55)]).model
    mm = ruling_mesh(model, rulings=8)
    crease = {tuple(sorted(e)) for line in mm.creases for e in zip(line[:-1], line[1:])}
    rng = np.random.default_rng(7)
    bumped = mm.mesh.vertices3d + rng.normal(0.0, 0.05, mm.mesh.vertices3d.shape)
    return mm, crease, model.creases[0].assignment, bumped


@pytest.fixture(scope="module")
def objs(sampled, tmp_path_factory):
    mm, _, _, bumped = sampled
    d = tmp_path_factory.mktemp("objs")
    write_obj(d / "folded.obj", bumped, mm.mesh.faces)
    write_obj(d / "flat.obj", mm.mesh.vertices2d, mm.mesh.faces)
    return d


def test_relax_at_its_budget_writes_its_best_state(objs, tmp_path, capsys):
    """--max-iter stops relax above --tol: exit 0, every file written, one warning line, the
    residual and the message in the JSON report, the FOLD file's edges as far off as reported."""
    out = tmp_path / "o"
    assert main(["isometry", str(objs / "folded.obj"), "--solver", "relax", "--max-iter", "40", "--tol", "1e-13",
                 "--name", "budget", "-o", str(out), "-q"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nurbsfold: warning: relax solve stopped at its budget")
    report = json.loads((out / "budget.json").read_text())
    eq = report["solve"]["equalize"]
    assert not eq["converged"] and eq["iterations"] == 40 and "stopped at its budget" in eq["message"]
    assert report["parameters"]["max_iter"] == 40 and report["parameters"]["tol"] == 1e-13
    fold, l3, l2, size = _fold_lengths(out / "budget.fold")
    assert 1e-13 < np.abs(l3 - l2).max() / size <= 1.01 * eq["residuals"]["equallength"]
    assert {p.name for p in out.iterdir()} >= {"budget.step", "budget.dxf", "budget.fold", "budget.json"}


def _fold_lengths(path):
    fold = read_fold(path)
    e = fold.edges
    l3 = np.linalg.norm(fold.vertices3d[e[:, 0]] - fold.vertices3d[e[:, 1]], axis=1)
    l2 = np.linalg.norm(fold.vertices2d[e[:, 0]] - fold.vertices2d[e[:, 1]], axis=1)
    return fold, l3, l2, np.linalg.norm(np.ptp(fold.vertices3d, axis=0))


def _check_creases(fold, crease: set, assignment: str):
    """The M/V edges of the FOLD file are exactly the smooth model's crease, with its M/V."""
    mv = {tuple(sorted(e)) for e, a in zip(fold.edges.tolist(), fold.assignment) if a in "MV"}
    assert mv == crease
    assert {a for a in fold.assignment if a in "MV"} == {assignment}


def test_isometry_with_the_twin(objs, sampled, tmp_path, capsys):
    mm, crease, assignment, _ = sampled
    out = tmp_path / "o"
    assert main(["isometry", str(objs / "folded.obj"), "--flat", str(objs / "flat.obj"), "--anchor", "0",
                 "-o", str(out), "-q"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith(f"folded: {mm.mesh.n_vertices} vertices, {len(mm.mesh.faces)} faces, 2 panels, "
                               "1 crease; isometry ")
    assert "twin given" in lines[0] and lines[1].startswith("wrote 7 files")
    report = json.loads((out / "folded.json").read_text())
    assert report["metrics"]["isometry"] <= 1e-10 and report["metrics"]["planarity"] <= 1e-10
    assert report["solve"]["equalize"]["converged"] and report["solve"]["twin"] == "given"
    fold, l3, l2, size = _fold_lengths(out / "folded.fold")
    print(f"isometry (twin given): FOLD edges 3D vs 2D {np.abs(l3 - l2).max() / size:.2e}, "
          f"{report['solve']['equalize']['iterations']} iterations")
    assert np.abs(l3 - l2).max() <= 1e-10 * size
    assert np.abs(fold.vertices2d - mm.mesh.vertices2d).max() <= 1e-12 * size    # the pattern as given
    given = np.loadtxt(objs / "folded.obj", usecols=(1, 2, 3), max_rows=2, comments="#")
    assert np.abs(fold.vertices3d[0] - given[0]).max() <= 1e-12 * size          # anchored
    _check_creases(fold, crease, assignment)
    doc = ezdxf.readfile(out / "folded.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    layer = {"M": "MOUNTAIN", "V": "VALLEY"}[assignment]
    (polyline,) = doc.modelspace().query(f"*[layer=='{layer}']")
    pts = np.array(polyline.get_points("xy"))
    v2 = mm.mesh.vertices2d
    line = next(iter(mm.creases))
    assert np.abs(pts - v2[line]).max() <= 1e-9 or np.abs(pts - v2[line[::-1]]).max() <= 1e-9
    assert not doc.modelspace().query(f"*[layer=='{'VALLEY' if layer == 'MOUNTAIN' else 'MOUNTAIN'}']")


def test_isometry_flattened_by_relaxation(objs, sampled, tmp_path):
    _, crease, assignment, _ = sampled
    out = tmp_path / "o"
    assert main(["isometry", str(objs / "folded.obj"), "--solver", "relax", "--name", "relaxed",
                 "-o", str(out), "-q"]) == 0
    report = json.loads((out / "relaxed.json").read_text())
    assert report["solve"]["twin"] == "flattened" and report["solve"]["equalize"]["method"] == "relax"
    fold, l3, l2, size = _fold_lengths(out / "relaxed.fold")
    print(f"isometry (flattened, relax): FOLD edges 3D vs 2D {np.abs(l3 - l2).max() / size:.2e}, "
          f"{report['solve']['equalize']['iterations']} sweeps")
    assert np.abs(l3 - l2).max() <= 1e-10 * size
    _check_creases(fold, crease, assignment)
    surface = read_step_gmsh(out / "relaxed-surface.step")
    assert surface["n_faces"] == report["mesh"]["polygons"]
    flat = sum(_area2d(fold.vertices2d, f) for f in fold.faces)
    assert sum(surface["areas"]) == pytest.approx(flat, rel=1e-9)      # folded area (gmsh) = flat area


def test_isometry_large_crease_angle_makes_one_panel(objs, tmp_path):
    out = tmp_path / "o"
    assert main(["isometry", str(objs / "folded.obj"), "--flat", str(objs / "flat.obj"), "--crease-angle", "179",
                 "-o", str(out), "-q"]) == 0
    report = json.loads((out / "folded.json").read_text())
    assert report["mesh"]["creases"] == 0 and report["mesh"]["panels"] == 1
    assert report["mesh"]["mountain_edges"] == report["mesh"]["valley_edges"] == 0


def test_clockwise_twin_is_reoriented(objs, sampled, tmp_path):
    """A twin whose faces all run clockwise (the OBJ's faces reversed) gives the same M/V."""
    mm, crease, assignment, bumped = sampled
    reversed_faces = [f[::-1] for f in mm.mesh.faces]
    write_obj(tmp_path / "f.obj", bumped, reversed_faces)
    write_obj(tmp_path / "t.obj", mm.mesh.vertices2d, reversed_faces)
    result = isometry_on_mesh(read_meshes(tmp_path / "f.obj", tmp_path / "t.obj"))
    assert result.reoriented
    labels = mesh_edges(result.mesh_model)
    mv = {tuple(e) for e, a in zip(labels.edges.tolist(), labels.assignment) if a in "MV"}
    assert mv == crease and set(labels.assignment[labels.assignment != "F"]) - {"B"} == {assignment}


# ------------------------------------------------------------------------ isometry: bad inputs
FAN = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
DUPLICATE = ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 0]], [[0, 1, 2, 3], [4, 2, 1]])
TWIN = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2.1, 0, 0]]


def _mesh_files(d):
    files = {"folded": _obj(d / "folded.obj", *QUAD_AND_TRIANGLE), "fan": _obj(d / "fan.obj", *FAN),
             "dup": _obj(d / "dup.obj", *DUPLICATE),
             "reversed": _obj(d / "reversed.obj", TWIN, [[0, 1, 2, 3], [1, 2, 4]]),
             "more": _obj(d / "more.obj", TWIN + [[5, 5, 0]], QUAD_AND_TRIANGLE[1]),
             "tilted": _obj(d / "tilted.obj", [[x, y, 0.3 * x] for x, y, _ in TWIN], QUAD_AND_TRIANGLE[1]),
             "overlap": _obj(d / "overlap.obj", [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 0]],
                             QUAD_AND_TRIANGLE[1]),
             "twin": _obj(d / "twin.obj", TWIN, QUAD_AND_TRIANGLE[1]),
             "apart": _obj(d / "apart.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]],
                           [[0, 1, 2], [3, 4, 5]])}
    files["missing"] = d / "none.obj"
    return files


ISOMETRY_CASES = [  # (id, mesh, twin, extra argv, API error, what the line must say)
    ("non-manifold-edge", "fan", None, [], InputError, ["fan.obj: non-manifold edge (0, 1) is in 3 faces [0, 1, 2]"]),
    ("duplicate-vertices", "dup", None, [], InputError, ["dup.obj: vertices3d: vertices 1 and 4 coincide"]),
    ("twin-other-faces", "folded", "reversed", [], InputError,
     ["reversed.obj: the planar twin's faces differ from those of", "face 2 (counted from 1) is [2, 3, 5] against [2, 5, 3]"]),
    ("twin-more-vertices", "folded", "more", [], InputError, ["more.obj", "vertices2d has 6 vertices but vertices3d has 5"]),
    ("twin-not-planar", "folded", "tilted", [], InputError,
     ["tilted.obj: the planar twin must lie in a plane z = const, but vertex 4 has z = 0.63"]),
    ("twin-folds-over", "folded", "overlap", [], GeometryError,
     ["the planar twin folds over itself: face 1 [1, 4, 2] runs the other way round"]),
    ("missing-mesh", "missing", None, [], FileFormatError, ["cannot read", "none.obj", "No such file"]),
    ("missing-twin", "folded", "missing", [], FileFormatError, ["cannot read", "none.obj"]),
    ("not-connected", "apart", None, [], InputError, ["flatten: the mesh is not connected"]),
    ("anchor-out-of-range", "folded", "twin", ["--anchor", "0,5"], InputError,
     ["anchor: vertex 5 is not a vertex index 0..4"]),
    ("anchor-everything", "folded", "twin", ["--anchor", "0,1,2,3,4"], GeometryError,
     ["newton solve stalled", "equallength: edge (", "[locked: 3d vertex"]),
]


def _isometry_api(files, mesh, twin, extra):
    anchors = [int(a) for a in extra[1].split(",")] if extra else None
    return lambda: isometry_on_mesh(read_meshes(files[mesh], None if twin is None else files[twin]), anchors=anchors)


@pytest.mark.parametrize("mesh, twin, extra, error, messages", [c[1:] for c in ISOMETRY_CASES],
                         ids=[c[0] for c in ISOMETRY_CASES])
def test_isometry_refuses(tmp_path, capsys, mesh, twin, extra, error, messages):
    files = _mesh_files(tmp_path)
    text = api_refuses(_isometry_api(files, mesh, twin, extra), error, *messages)
    argv = ["isometry", str(files[mesh])] + ([] if twin is None else ["--flat", str(files[twin])]) + extra
    line = cli_refuses(capsys, argv, tmp_path / "out", *messages, name=files[mesh].stem)
    assert line == f"nurbsfold: error: {text}"


@pytest.mark.parametrize("argv, message", [
    (["--anchor", "a"], "--anchor 'a': expected vertex indices"),
    (["--anchor", "1.5"], "--anchor '1.5': expected vertex indices"),
    (["--crease-angle", "nan"], "argument --crease-angle: must be an angle in [0, 180) degrees"),
    (["--crease-angle", "180"], "argument --crease-angle: must be an angle in [0, 180) degrees"),
    (["--solver", "kangaroo"], "argument --solver: invalid choice"),
    (["--thickness", "0"], "argument --thickness: must be a non-zero number of mm"),
    (["--max-iter", "0"], "argument --max-iter: must be 1 or more"),
    (["--tol", "1"], "argument --tol: must be a number in (0, 1)"),
], ids=["anchor-word", "anchor-fraction", "angle-nan", "angle-180", "solver", "thickness", "max-iter", "tol"])
def test_isometry_refuses_arguments(tmp_path, capsys, argv, message):
    files = _mesh_files(tmp_path)
    cli_refuses(capsys, ["isometry", str(files["folded"]), "--flat", str(files["twin"]), *argv], tmp_path / "out",
                message, name="folded")


def test_every_vertex_anchored_is_refused_by_both_solvers(tmp_path):
    """Nothing left to move: each solver stops at once and names the unmet goals (the Newton
    solver used to crash factorising an empty system, relaxation to sweep 20000 times)."""
    files = _mesh_files(tmp_path)
    mesh = read_meshes(files["folded"], files["twin"])
    for method in ("newton", "relax"):
        api_refuses(lambda: isometry_on_mesh(mesh, anchors=range(5), method=method), GeometryError,
                    f"{method} solve stalled", "after 0 iterations", "[locked: 3d vertex")


# ------------------------------------------------------------------------ --outputs on every command
@pytest.mark.parametrize("command", ["mirror", "construct", "isometry"])
def test_outputs_option_writes_those_files_only(steps, objs, tmp_path, capsys, command):
    """``--outputs`` as on ``nurbsfold tripod``: only the kinds named are written, the report lists
    them, the progress counts their steps, and what is written reads back (ezdxf)."""
    out = tmp_path / "o"
    argv = {"mirror": ["mirror", str(steps["cyl"]), "--plane", "0,0,20,0,0.2,1"],
            "construct": ["construct", str(steps["cyl"]), "--apex", _text(APEX), "--through", "0.2,0.5",
                          "--through", "1.8,0.55"],
            "isometry": ["isometry", str(objs / "folded.obj"), "--flat", str(objs / "flat.obj"), "--anchor", "0"]}[command]
    assert main([*argv, "-o", str(out), "--outputs", "json,dxf"]) == 0
    name = {"isometry": "folded"}.get(command, "cyl")
    written = sorted(p.name for p in out.iterdir())
    assert written == [f"{name}.dxf", f"{name}.json"]
    assert json.loads((out / f"{name}.json").read_text())["files"] == [f"{name}.dxf", f"{name}.json"]
    assert len(ezdxf.readfile(out / f"{name}.dxf").modelspace()) > 0
    assert "[3/3] metrics" in capsys.readouterr().err
