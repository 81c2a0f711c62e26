"""A sheet folded through itself is never accepted silently.

Two ways a mirror fold can pass through itself: along its crease, the fold angle reaches 180 deg or
changes sign (the reflected side swings through the kept side), and away from it, reflected
rulings reach back across the kept sheet.  The library refuses both (:mod:`nurbsfold.sheet.collisions`);
these tests check the refusals on the case a user met (a wall of one's own from build123d, a plane
nearly perpendicular to its rulings), check the fold angle against its closed form, and check, over
random planes through random sheets, that no accepted model has faces that meet away from their
creases — by an oracle independent of the library's own check: the written STEP faces re-read by
OCCT's STEP reader, a slab around every crease plane cut away by OCCT Booleans, and OCCT's exact
face-to-face distance (BRepExtrema) between what is left.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, _occ
from nurbsfold.sheet.collisions import collisions, fold_defects
from nurbsfold.errors import GeometryError, NurbsfoldError
from nurbsfold.cli import main
from nurbsfold.methods.mirror import mirror_fold

WAVE = [(0, 0, 0), (40, 25, 0), (80, -10, 0), (125, 10, 0)]
STEEP = ([0, 0, 25.0], [0.2, 0, 1.0])      # nearly perpendicular to the wall's vertical rulings


@pytest.fixture(scope="module")
def wall_step(tmp_path_factory):
    """A wall of one's own: build123d's Face.extrude of a Spline, written to STEP by build123d."""
    from build123d import Face, Spline, export_step

    path = tmp_path_factory.mktemp("wall") / "gencyl.step"
    export_step(Face.extrude(Spline(*WAVE), (0, 0, 40)), str(path))
    return path


@pytest.fixture(scope="module")
def wall(wall_step):
    from nurbsfold.sheet.io import read_sheet

    return read_sheet(wall_step)


# ------------------------------------------------------------------------- the user's case
def test_steep_plane_is_refused_naming_crease_and_fold_angle(wall):
    with pytest.raises(GeometryError) as exc:
        mirror_fold(wall, [STEEP])
    text = str(exc.value)
    assert "\n" not in text and "'crease 1 on face 1'" in text
    assert "changes sign" in text and "180 deg" in text and "fold angle from -179" in text


def test_steep_plane_kept_on_request_is_reported_and_still_collides(wall):
    kept = mirror_fold(wall, [STEEP], flat_folds="keep", check_collisions=False)
    crease = kept.metrics().creases[0]
    assert crease["fold_angle_sign_changes"] >= 1
    assert crease["fold_angle_range_deg"][0] < -179 and crease["fold_angle_range_deg"][1] > 179
    # away from the crease, reflected rulings cross the wall: found by the library ...
    hits = collisions(kept)
    assert [(h.a, h.b) for h in hits] == [(0, 1)]
    point = np.array(hits[0].point)
    # ... at a point on both folded panels (OCCT's own distance from the exact faces)
    faces = kept.faces()
    vertex = _occ_vertex(point)
    assert max(_distance(vertex, f.wrapped) for f in faces) < 1e-3 * kept.size
    # ... and by the independent oracle, on the written faces
    assert _closest_away_from_creases(kept, faces_from_step(kept)) <= 1e-7 * kept.size
    with pytest.raises(GeometryError, match=r"'face 1\.1a' and 'face 1\.1b' intersect away from their creases"):
        mirror_fold(wall, [STEEP], flat_folds="keep")


def test_steep_plane_through_the_cli(wall_step, tmp_path, capsys):
    """``nurbsfold mirror`` (in-process; the CLI's refusals as a process: ``test_cli``)."""
    out = tmp_path / "out"
    assert main(["mirror", str(wall_step), "--plane", "0,0,25,0.2,0,1", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert "'crease 1 on face 1'" in lines[0] and "fold angle" in lines[0]
    assert not out.exists()


def test_gentle_plane_on_the_same_wall_is_accepted(wall):
    model = mirror_fold(wall, [([0, 0, 25.0], [0, 0.6, 1.0])])
    assert fold_defects(model.creases[0]).sound and collisions(model) == []
    assert _closest_away_from_creases(model, faces_from_step(model)) > 1e-3 * model.size


# --------------------------------------------------------------------- fold angle, closed form
@pytest.mark.parametrize("tilt", [0.0, 0.2, 1.0, 3.0])
def test_fold_angle_of_a_flat_wall_against_its_closed_form(tilt):
    """A flat wall x = 0 (normal e_x) reflected in a plane of normal n: ρ = 2γ with
    cos γ = |n_S·n_Π| (the paper's section on mirror reflection); ρ = 180 deg for tilt 0."""
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(NurbsCurve.line([0, 0, 0], [0, 50, 0]),
                                                                [0, 0, 40.0])])
    normal = np.array([tilt, 0.0, 1.0]) / np.hypot(tilt, 1.0)
    expected = 2 * np.degrees(np.arccos(abs(normal[0])))
    model = mirror_fold(sheet, [([0, 0, 20.0], normal)], flat_folds="keep", check_collisions=False)
    d = fold_defects(model.creases[0])
    assert abs(d.largest_deg - expected) < 1e-9
    assert d.folds_flat == d.flat_inside == (tilt == 0.0) and d.sign_changes == 0
    if tilt == 0.0:
        assert model.metrics().creases[0]["flat_folded"]
        with pytest.raises(GeometryError, match=r"reaches 180 deg \(the sheet folds flat onto itself\)"):
            mirror_fold(sheet, [([0, 0, 20.0], normal)])


# ----------------------------------------------------------- property: random planes, random sheets
@st.composite
def sheets(draw):
    """A cylinder over a random planar wave (rulings along z) or a cone over it."""
    n = draw(st.integers(4, 6))
    xs = np.linspace(0.0, 120.0, n)
    ys = draw(st.lists(st.floats(-30, 30), min_size=n, max_size=n))
    curve = NurbsCurve.interpolate(np.linspace(0.0, 1.0, n), np.column_stack([xs, ys, np.zeros(n)]))
    if draw(st.booleans()):
        return DevelopablePatch.cylinder(curve, [0.0, 0.0, 40.0])
    apex = [draw(st.floats(20, 100)), draw(st.floats(-20, 20)), draw(st.floats(60, 120))]
    return DevelopablePatch.cone(curve, apex, draw(st.floats(0.3, 0.7)))


@st.composite
def planes(draw, patch):
    count = draw(st.integers(1, 2))
    out = []
    for _ in range(count):
        u = draw(st.floats(*patch.domain))
        v = draw(st.floats(0.15, 0.85))
        normal = [draw(st.floats(-1, 1)) for _ in range(3)]
        if np.linalg.norm(normal) < 0.1:
            normal = [0.0, 0.0, 1.0]
        out.append((patch.points([u], [v])[0], normal))
    return out


@settings(max_examples=6, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_planes_through_random_sheets(data):
    _check_random_fold(data)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_planes_through_random_sheets_slow(data):
    _check_random_fold(data)


def _check_random_fold(data):
    patch = data.draw(sheets())
    sheet = FoldedModel.from_patches([patch])
    try:
        model = mirror_fold(sheet, data.draw(planes(patch)))
    except NurbsfoldError as exc:
        text = str(exc)
        assert text and "\n" not in text and len(text) < 600
        return
    for crease in model.creases:
        assert fold_defects(crease).sound, crease.name
    assert _closest_away_from_creases(model, faces_from_step(model)) > 1e-7 * model.size


# ------------------------------------------------------------------------------- the oracle
def faces_from_step(model, tmp=None):
    """The model's folded faces, written to STEP by the library and re-read with OCCT's reader."""
    import tempfile
    from pathlib import Path

    from OCP.STEPControl import STEPControl_Reader

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "faces.step"
        _occ.write_step(_occ.compound(model.faces()), path)
        reader = STEPControl_Reader()
        assert reader.ReadFile(str(path)) == 1
        reader.TransferRoots()
        shape = reader.OneShape()
    return _faces_of(shape)


def _faces_of(shape):
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    out, exp = [], TopExp_Explorer(shape, TopAbs_FACE)
    while exp.More():
        out.append(TopoDS.Face_s(exp.Current()))
        exp.Next()
    return out


def _crease_planes(model):
    """The plane of each (planar) mirror crease: its points' centroid and least-squares normal."""
    out = []
    for crease in model.creases:
        pts = crease.points3d(np.linspace(*crease.domain, 65))
        centre = pts.mean(axis=0)
        out.append((centre, np.linalg.svd(pts - centre)[2][2]))
    return out


def _off_slabs(face, slabs, delta):
    """What is left of ``face`` outside the slabs |n·(x − o)| < delta (OCCT Booleans)."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeHalfSpace
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt

    shapes = [face]
    for origin, normal in slabs:
        kept = []
        for sign in (1.0, -1.0):
            o = np.asarray(origin) + sign * delta * np.asarray(normal)
            plane = BRepBuilderAPI_MakeFace(gp_Pln(gp_Pnt(*o), gp_Dir(*normal))).Face()
            half = BRepPrimAPI_MakeHalfSpace(plane, gp_Pnt(*(o + sign * np.asarray(normal)))).Solid()
            for s in shapes:
                kept += _faces_of(BRepAlgoAPI_Common(s, half).Shape())
        shapes = kept
    return shapes


def _closest_away_from_creases(model, faces, slab: float = 0.02):
    """The smallest OCCT distance between two faces, each with a slab of half-width ``slab`` of
    the size cut away around every crease plane (where neighbours meet by design)."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    delta = slab * model.size
    slabs = _crease_planes(model)
    trimmed = [_off_slabs(f, slabs, delta) for f in faces]
    best = np.inf
    for i in range(len(faces)):
        for j in range(i + 1, len(faces)):
            if _one_piece(model.panels[i], model.panels[j]):
                continue
            for a, b in ((faces[i], trimmed[j]), (trimmed[i], faces[j])):
                if isinstance(b, list):
                    b = _compound(b, BRep_Builder, TopoDS_Compound)
                if isinstance(a, list):
                    a = _compound(a, BRep_Builder, TopoDS_Compound)
                if a is None or b is None:
                    continue
                best = min(best, _distance(a, b))
    return best


def _one_piece(a, b) -> bool:
    """Pieces of one patch placed by the same motion (a panel split where a plane's crease meets
    its bounds) are one smooth sheet: they meet along a ruling, not a crease."""
    return (a.patch is b.patch and np.allclose(a.motion.matrix, b.motion.matrix)
            and np.allclose(a.motion.offset, b.motion.offset))


def _compound(shapes, builder_class, compound_class):
    if not shapes:
        return None
    builder, compound = builder_class(), compound_class()
    builder.MakeCompound(compound)
    for s in shapes:
        builder.Add(compound, s)
    return compound


def _distance(a, b) -> float:
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape

    d = BRepExtrema_DistShapeShape(a, b)
    d.Perform()
    assert d.IsDone()
    return d.Value()


def _occ_vertex(point):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.gp import gp_Pnt

    return BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, point))).Vertex()


def test_a_flat_fold_at_the_end_of_a_crease_is_a_touch_and_reported():
    """A quarter cylinder whose first ruling is perpendicular to the plane: ρ = 180 deg there
    only (the edge ruling lies on the sheet), less inside."""
    arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    model = mirror_fold(sheet, [([0, 0, 20.0], [0, 0.2, 1.0])])
    d = fold_defects(model.creases[0])
    assert d.folds_flat and not d.flat_inside and d.sound
    assert model.metrics().creases[0]["flat_folded"] and abs(d.largest_deg - 180) < 1e-6


def test_a_fan_is_meshed_as_finely_as_its_curved_edge_asks():
    """A cone panel reaching its apex (a fan: one edge shrunk to a point, which rounding scatters
    by ~1e-13 in every direction) gets the columns of its curved edge: those of the cylinder over
    the same directrix, whose two edges turn like it (not the most columns, which made a (b)
    tripod's check take ~40 s)."""
    from nurbsfold.sheet.collisions import panel_mesh

    arc = NurbsCurve.circular_arc([700.0, -300.0, 50.0], 80.0, 0.2, 1.9)        # off the origin: rounding
    fan = FoldedModel.from_patches([DevelopablePatch.cone(arc, [700.0, -300.0, 110.0])]).panels[0]
    wall = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])]).panels[0]
    columns = [len(panel_mesh(p)[0]) // 16 for p in (fan, wall)]
    assert columns[0] == columns[1] and 16 < columns[1] < 512
