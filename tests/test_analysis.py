"""Patch and crease analysis: the three tripods are read back as built,
warped faces are found and located, the crease geometry is measured, bad inputs are refused."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nurbsfold import _occ
from nurbsfold.analysis import analyze
from nurbsfold.analysis.curves import split_into_pieces
from nurbsfold.analysis.fits import circle_fit, common_point
from nurbsfold.cli import main
from nurbsfold.designs.tripod_isometry import build_isometry_tripod
from nurbsfold.errors import FileFormatError, InputError
from nurbsfold.export.fold import write_fold_document
from nurbsfold.export.fold import fold_dict
from nurbsfold.export.step import write_step_surface
from nurbsfold.meshes.fold_mesh import write_obj

from conftest import circular_cone, cubic_cylinder, tangent_patch


# ------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("analysis")


@pytest.fixture(scope="module")
def tripod_b(built):
    return built.tripod("plane")


@pytest.fixture(scope="module")
def b_step(folder, tripod_b):
    path = folder / "tripod-b-plane-surface.step"
    write_step_surface(tripod_b.model, path, tripod_b.model.shell())
    return analyze(path)


@pytest.fixture(scope="module")
def c_step(folder, built):
    model = built.mirror_tripod("basic").model
    path = folder / "tripod-c-basic-surface.step"
    write_step_surface(model, path, model.shell())
    return analyze(path)


@pytest.fixture(scope="module")
def tripod_a():
    return build_isometry_tripod("plane", resolution=8)


@pytest.fixture(scope="module")
def a_files(folder, tripod_a):
    mm = tripod_a.mesh_model
    obj, fold = folder / "tripod-a-plane.obj", folder / "tripod-a-plane.fold"
    write_obj(obj, mm.mesh.vertices3d, mm.mesh.faces)
    write_fold_document(fold_dict(mm), fold)
    return obj, fold


def _by_kind(analysis, kind):
    return [p for p in analysis.patches if p.kind == kind]


# ----------------------------------------------------------------------- (b) constructive
def test_b_patches_as_built(b_step, tripod_b):
    """Method (b): planes (top fan, flaps), one cylinder per leg, two cones per flap, and each
    cone's apex is its flap's apex P3, each leg's rulings horizontal."""
    assert b_step.kinds() == {"plane": 9, "cylinder": 3, "cone": 6}
    assert b_step.verdict["developable"] and b_step.verdict["twin_plausible"]
    built = {p.patch.kind for p in tripod_b.model.panels}
    assert built == set(b_step.kinds())
    apices = np.array([p.patch.apex for p in tripod_b.model.panels if p.patch.kind == "cone"])
    size = b_step.size
    for cone in _by_kind(b_step, "cone"):
        assert np.linalg.norm(apices - cone.apex, axis=1).min() < 1e-8 * size
        assert cone.fit_error < 1e-10 and len(cone.rulings) >= 5
    for cyl in _by_kind(b_step, "cylinder"):
        assert abs(cyl.direction[2]) < 1e-10
        assert "degree 1 in v" in cyl.ruling_source
    for plane in _by_kind(b_step, "plane"):
        assert plane.max_kl2 < 1e-20 and plane.rulings == []
    assert b_step.timings["analysis"] > 0 and b_step.timings["read"] > 0   # reported (speed: benchmarks/)


def test_b_creases_curved_parts_non_planar_straight_parts_lines(b_step):
    """Each crease runs leg → straight top segment → leg: the whole crease and its curved parts are
    not planar, the top part is a straight segment, and the rulings are not aligned across it (as
    Fuchs–Tabachnikov says a non-planar crease must)."""
    assert len(b_step.creases) == 3
    kinds = {p.index: p.kind for p in b_step.patches}
    for c in b_step.creases:
        assert not c.planar and c.planarity > 1e-5
        curved = [pt for pt in c.parts if {kinds[i] for i in pt["patches"]} == {"cylinder", "cone"}]
        straight = [pt for pt in c.parts if {kinds[i] for i in pt["patches"]} == {"plane"}]
        assert len(curved) == 2 and len(straight) == 1
        assert all(pt["planarity"] > 1e-5 for pt in curved)
        assert straight[0]["straightness"] < 1e-12
        lines = [p for p in c.pieces if p["kind"] == "line"]
        middle = [p for p in lines if p["from"] < 0.5 < p["to"]]
        assert len(middle) == 1 and middle[0]["fit_error"] < 1e-12
        assert middle[0]["length"] == pytest.approx(straight[0]["length"], rel=1e-9)
        assert any(p["kind"] == "curve" for p in c.pieces)
        assert c.assignment in ("M", "V") and abs(c.fold_angle_deg["min"]) > 30
        ft = c.fuchs_tabachnikov
        assert ft["aligned"] is False and ft["agrees_with_planarity"] is True and ft["max_mismatch_deg"] > 5


@pytest.fixture(scope="module")
def basic_b(built):
    model = built.tripod("basic").model
    return model, analyze(model)


def test_symmetric_creases_have_equal_torsion(folder, basic_b):
    """The (b) basic tripod is symmetric under the rotation by 120 deg: its three creases have the
    same curvature and torsion, read from the model and from its STEP file (torsion is measured on
    the curved pieces of the exact edge curves, not on the straight ones, where it is undefined)."""
    model, from_model = basic_b
    path = folder / "tripod-b-basic-surface.step"
    write_step_surface(model, path, model.shell())
    for result in (from_model, analyze(path)):
        assert len(result.creases) == 3
        tau = np.array([c.torsion["max_abs"] for c in result.creases])
        kappa = np.array([c.curvature["max"] for c in result.creases])
        assert tau.min() > 1e-4, tau                      # the creases are twisted (not planar)
        assert np.ptp(tau) <= 1e-6 * tau.max(), tau
        assert np.ptp(kappa) <= 1e-6 * kappa.max(), kappa


def test_b_straight_thin_faces_and_creases_ending_at_corners(folder, built):
    """The straight variant: its cone faces are thin trimmed slivers of their patches (a grid of
    parameters would sample only a flat part of them) and the three creases meet pairwise at the
    sheet's corners, where they are three creases, not one chain."""
    model = built.tripod("straight").model
    path = folder / "tripod-b-straight-surface.step"
    write_step_surface(model, path, model.shell())
    a = analyze(path)
    assert a.kinds() == {"plane": 9, "cylinder": 3, "cone": 6}
    assert len(a.creases) == 3
    for c in a.creases:
        ends = np.array([c.pieces[0]["start_point"], c.pieces[-1]["end_point"]])
        assert np.abs(ends[:, 2]).max() < 1e-6          # from sheet corner to sheet corner, on the ground
        assert not c.planar and c.fuchs_tabachnikov["agrees_with_planarity"]


def test_ruling_angles_in_3d_match_the_development(tripod_b):
    """The Fuchs–Tabachnikov mismatch measured in 3D (angles between rulings and the crease
    tangent) equals the angle between the two sides' rulings in the flat pattern."""
    model = tripod_b.model
    analysis = analyze(model)
    assert analysis.kinds() == {"plane": 9, "cylinder": 3, "cone": 6}
    assert all(p.declared_kind == p.kind for p in analysis.patches)
    checked = 0
    for c in analysis.creases:
        s = c.samples
        ok = np.isfinite(s.mismatch)
        for crease in [c for c in model.creases if "plane" not in {p.patch.kind for p in c.panels}]:
            u = np.linspace(*crease.domain, 20001)
            pts = crease.points3d(u)
            for x, mm in zip(s.points[ok], s.mismatch[ok]):
                d = np.linalg.norm(pts - x, axis=1)
                k = int(np.argmin(d))
                if d[k] > 1e-3:
                    continue
                ra = float(crease.ruling_angle(u[k:k + 1])[0])
                assert np.degrees(mm) == pytest.approx(np.degrees(min(ra, np.pi - ra)), abs=0.05)
                checked += 1
    assert checked > 30


# ------------------------------------------------------------------------ (c) mirror
def test_c_cylinders_planes_and_planar_creases(c_step):
    assert c_step.kinds() == {"plane": 13, "cylinder": 18}   # the top's 7, the legs' 6 planar feet
    assert len(c_step.creases) == 3
    for c in c_step.creases:
        assert c.planar and c.planarity < 1e-12
        ft = c.fuchs_tabachnikov
        assert ft["aligned"] is True and ft["max_mismatch_deg"] < 1e-6 and ft["agrees_with_planarity"]
        kinds = [p["kind"] for p in c.pieces]
        # plane ∩ circular cylinder: an ellipse on each leg; the top part is a segment
        assert kinds == ["conic", "line", "conic"]
        assert all(p["conic"] == "ellipse" for p in c.pieces if p["kind"] == "conic")


# ----------------------------------------------------------------------- (a) isometry mesh
def _check_a(analysis, tripod_a):
    kinds = analysis.kinds()
    assert kinds.get("plane", 0) >= 1 and kinds.get("cylinder") == 3 and kinds.get("cone") == 3
    assert "non-developable" not in kinds and analysis.verdict["developable"]
    top = max(_by_kind(analysis, "plane"), key=lambda p: p.area)
    assert abs(top.normal[2]) == pytest.approx(1.0, abs=1e-9)
    for cyl in _by_kind(analysis, "cylinder"):
        assert abs(cyl.direction[2]) < 1e-3          # the legs' rulings are horizontal
    # the cones' apices: the flaps' lower corners, on the ground in the 'plane' variant
    for cone in _by_kind(analysis, "cone"):
        assert abs(cone.apex[2]) < 1e-6 * analysis.size and np.linalg.norm(cone.apex[:2]) > 40


def test_a_obj_planes_cylinders_cones(a_files, tripod_a):
    analysis = analyze(a_files[0])
    _check_a(analysis, tripod_a)
    # no M/V in an OBJ: creases are the edges folding more than 20 degrees, chained
    assert len(analysis.creases) == 3
    assert all(not c.planar for c in analysis.creases)


def test_a_fold_and_mesh_model(a_files, tripod_a):
    via_fold = analyze(a_files[1])
    _check_a(via_fold, tripod_a)
    assert len(via_fold.creases) == 3 and via_fold.drawing.flat
    direct = analyze(tripod_a.mesh_model)
    _check_a(direct, tripod_a)
    assert [c.name for c in direct.creases] == tripod_a.mesh_model.crease_names
    # the built kinds of the faces agree with the regions found (a flap triangle joins its cones)
    assert {p.declared_kind for p in _by_kind(direct, "cylinder")} == {"cylinder"}
    assert {p.declared_kind for p in _by_kind(direct, "cone")} == {"cone"}


# ----------------------------------------------------------------------- warped faces
def _bilinear_saddle(twist=30.0, side=100.0):
    poles = np.array([[[0, 0, 0], [0, side, 0]], [[side, 0, 0], [side, side, twist]]], float)
    return _occ.face_from_surface(_occ.surface_to_occ(poles, None, [0, 0, 1, 1], [0, 0, 1, 1], 1, 1))


def _bump(x0=200.0):
    g = np.linspace(0, 1, 4)
    net = np.array([[[x0 + 100 * a, 100 * b, 40 * np.sin(np.pi * a) * np.sin(np.pi * b)] for b in g] for a in g])
    return _occ.face_from_surface(_occ.surface_to_occ(net, None, [0] * 4 + [1] * 4, [0] * 4 + [1] * 4, 3, 3))


def test_warped_faces_flagged_and_located(folder):
    faces = [_bilinear_saddle(), _bump(), tangent_patch().to_face(), circular_cone().to_face(),
             cubic_cylinder().to_face()]
    path = folder / "warped.step"
    _occ.write_step(_occ.compound(faces), path)
    a = analyze(path)
    kinds = [p.kind for p in a.patches]
    assert kinds == ["non-developable", "non-developable", "tangent", "cone", "cylinder"]
    assert not a.verdict["developable"] and not a.verdict["twin_plausible"]
    assert [w["patch"] for w in a.verdict["warped"]] == ["face 1", "face 2"]
    saddle, bump = a.patches[:2]
    # z = 30 x y / 100²: K = -(0.003)² / (1 + |∇z|²)², largest where the gradient vanishes, at (0, 0)
    assert np.linalg.norm(saddle.worst_point) < 10.0
    assert saddle.max_abs_k == pytest.approx(9e-6, rel=0.05)
    assert saddle.max_kl2 == pytest.approx(9e-6 * saddle.size ** 2, rel=0.05)
    w = saddle.warped[0]
    assert w.fraction == 1.0 and np.allclose(w.box[0][:2], 0, atol=5) and np.allclose(w.box[1][:2], 100, atol=5)
    assert 200 <= bump.worst_point[0] <= 300 and bump.max_kl2 > 1.0
    for p in a.patches[2:]:
        assert p.developable and p.max_kl2 < 1e-15


def test_warped_mesh_region_located(folder):
    """A mesh: a flat strip beside a saddle z = x y / 40 is one developable plane and one warped region."""
    n = 9
    x, y = np.meshgrid(np.linspace(0, 40, n), np.linspace(0, 40, n), indexing="ij")
    z = np.where(x > 20, (x - 20) * (y - 20) / 40, 0.0)
    v = np.stack([x, y, z], -1).reshape(-1, 3)
    idx = np.arange(n * n).reshape(n, n)
    quads = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    path = folder / "saddle.obj"
    write_obj(path, v, tris.tolist())
    a = analyze(path)
    warped = _by_kind(a, "non-developable")
    assert len(warped) == 1 and not a.verdict["developable"]
    region = warped[0].warped[0]
    assert region.box[0][0] >= 20 - 1e-9 and region.worst_vertex is not None
    # the faces around a vertex with an angle defect are warped: the plane keeps x <= 15 (and two
    # triangles at the boundary, whose vertices have no defect)
    plane = max(_by_kind(a, "plane"), key=lambda p: p.area)
    assert 40 * 15 <= plane.area <= 40 * 15 + 25 and plane.centroid[0] < 10


# -------------------------------------------------------------------- curves and fits
def _s_curve():
    """A segment, a quarter circle turning left and one turning right (radius 10), by arc length,
    with exact derivatives."""
    s = np.linspace(0, 5 * np.pi, 41)[1:]
    c, sn, z = np.cos(s / 10), np.sin(s / 10), np.zeros_like(s)
    line = [np.stack([np.linspace(-30, 0, 31), np.zeros(31), np.zeros(31)], 1),
            np.tile([1.0, 0, 0], (31, 1)), np.zeros((31, 3)), np.zeros((31, 3))]
    left = [np.stack([10 * sn, 10 - 10 * c, z], 1), np.stack([c, sn, z], 1),
            np.stack([-sn, c, z], 1) / 10, np.stack([-c, -sn, z], 1) / 100]
    right = [np.stack([20 - 10 * c, 10 + 10 * sn, z], 1), np.stack([sn, c, z], 1),
             np.stack([c, -sn, z], 1) / 10, np.stack([-sn, -c, z], 1) / 100]
    return [np.vstack(parts) for parts in zip(line, left, right)]


def test_split_line_arcs_and_inflection():
    """The S: a line, two arcs of radius 10; the osculating plane flips once, where the arcs meet."""
    from nurbsfold.analysis.creases import CreaseSamples, crease_report
    from nurbsfold.analysis.options import EXACT

    p, d1, d2, d3 = _s_curve()
    pieces = split_into_pieces(p)
    assert [x.kind for x in pieces] == ["line", "arc", "arc"]
    assert [x.stop for x in pieces] == [30, 70, 110]
    assert all(x.parameters["radius"] == pytest.approx(10.0, rel=1e-9) for x in pieces[1:])
    assert pieces[0].length == pytest.approx(30.0, rel=1e-12)
    n = len(p)
    rep = crease_report(CreaseSamples(p, np.full(n, -0.5), np.full(n, np.nan), np.zeros(n, int), [[0, 1]],
                                      d1, d2, d3), 0, EXACT)
    assert rep.planar and rep.assignment == "M" and rep.curvature["max"] == pytest.approx(0.1)
    assert len(rep.inflections) == 1 and rep.inflections[0]["kind"] == "zero curvature"
    assert np.allclose(rep.inflections[0]["point"], [10, 10, 0], atol=0.5)
    assert rep.fuchs_tabachnikov["aligned"] is None


def test_fits_exact():
    t = np.linspace(0.2, 2.0, 30)
    centre, normal = np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.6, 0.8])
    e1 = np.array([1.0, 0, 0])
    e2 = np.cross(normal, e1)
    c = circle_fit(centre + 7.0 * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2))
    assert c.radius == pytest.approx(7.0, rel=1e-12) and np.allclose(c.centre, centre, atol=1e-10)
    rng = np.random.default_rng(1)
    apex = np.array([3.0, -1.0, 2.0])
    pts = rng.normal(size=(20, 3)) * 10
    normals = np.cross(pts - apex, rng.normal(size=(20, 3)))
    found, miss = common_point(pts, normals)
    assert np.allclose(found, apex, atol=1e-9) and miss < 1e-9


# -------------------------------------------------------------------------- bad inputs
def test_bad_inputs_raise_clear_errors(folder):
    empty = folder / "empty.step"
    empty.write_bytes(b"")
    with pytest.raises(FileFormatError, match="empty.step"):
        analyze(empty)
    text = folder / "notes.step"
    text.write_text("these are not the faces you are looking for\n")
    with pytest.raises(FileFormatError, match="not a readable STEP"):
        analyze(text)
    from build123d import Edge

    edge_only = folder / "edge.step"
    _occ.write_step(Edge.make_line((0, 0, 0), (1, 0, 0)), edge_only)
    with pytest.raises(FileFormatError, match="no faces"):
        analyze(edge_only)
    obj = folder / "fin.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n")
    with pytest.raises(InputError, match="non-manifold edge"):
        analyze(obj)
    flat_fold = folder / "flat.fold"
    flat_fold.write_text(json.dumps({"vertices_coords": [[0, 0], [1, 0], [0, 1]], "faces_vertices": [[0, 1, 2]]}))
    with pytest.raises(FileFormatError, match="3D"):
        analyze(flat_fold)
    junk = folder / "junk.dat"
    junk.write_bytes(bytes(range(256)))
    with pytest.raises(FileFormatError, match="not a STEP, OBJ or FOLD"):
        analyze(junk)
    with pytest.raises(FileFormatError, match="no such file"):
        analyze(folder / "missing.step")
    with pytest.raises(InputError, match="expected a file path"):
        analyze(42)


# --------------------------------------------------------------------------------- CLI
def test_cli_writes_report_json_and_png(folder, c_step, capsys):
    out = folder / "cli-out"
    assert main(["analyze", c_step.path, "-o", str(out), "--json", str(folder / "c.json")]) == 0
    printed = capsys.readouterr().out
    assert "Fuchs–Tabachnikov" in printed and "18 cylinder" in printed
    stem = Path(c_step.path).stem
    data = json.loads((out / f"{stem}-analysis.json").read_text())
    assert data["kinds"] == json.loads((folder / "c.json").read_text())["kinds"]
    assert data["kinds"] == {"plane": 13, "cylinder": 18}
    assert all(c["planar"] for c in data["creases"]) and "polyline" not in data["creases"][0]
    assert (out / f"{stem}-analysis.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out.iterdir()) == [f"{stem}-analysis.json", f"{stem}-analysis.png"]


def test_cli_error_is_one_line_exit_2(folder, capsys):
    bad = folder / "bad.obj"
    bad.write_text("v 0 0 0\nthis is not obj\n")
    assert main(["analyze", str(bad), "-o", str(folder / "never")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nurbsfold: error:") and "bad.obj" in err[0]
    assert not (folder / "never").exists()


# ----------------------------------------------------------- FOLD polygons with straight corners
def _shoelace(p: np.ndarray) -> float:
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


@pytest.mark.parametrize("outline", [
    [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (1.5, 2), (0, 2), (0, 1)],     # straight corners
    [(0, 0), (4, 0), (4, 1), (1, 1), (1, 3), (0.5, 3), (0, 3), (0, 1.5)],            # an L, reflex corner
], ids=["rectangle-with-side-points", "L-shape"])
def test_ear_clipping_never_makes_a_degenerate_triangle(outline):
    from nurbsfold.analysis.sources import ear_clip

    pts = np.array(outline, float)
    tilt = np.array([[1, 0, 0], [0, 0.6, 0.8]], float)        # the polygon in a tilted plane in 3D
    for vertices in (pts, pts @ tilt):
        tris = ear_clip(vertices, list(range(len(pts))))
        assert len(tris) == len(pts) - 2
        areas = [_shoelace(pts[t]) for t in tris]
        assert min(areas) > 1e-3 and sum(areas) == pytest.approx(_shoelace(pts), rel=1e-12)


def test_ear_clipping_refuses_a_bow_tie():
    from nurbsfold.analysis.sources import ear_clip

    with pytest.raises(InputError, match=r"face \[0, 1, 2, 3\]: not a simple polygon"):
        ear_clip(np.array([(0, 0), (1, 1), (1, 0), (0, 1)], float), [0, 1, 2, 3])


def test_fold_of_the_mirror_tripod_reads_back(folder, built):
    """Its FOLD export closes T-junctions with polygons whose sides hold their neighbours' seam
    vertices; the reader cuts them into triangles and the analysis sees the whole sheet."""
    from nurbsfold.export.fold import write_fold

    model = built.mirror_tripod("basic").model
    path = write_fold(model, folder / "tripod-c-basic.fold")
    result = analyze(path)
    kinds = [p.kind for p in result.patches]
    assert set(kinds) == {"plane", "cylinder"} and len(result.creases) == 3
    assert all(c.assignment == "M" for c in result.creases) or all(c.assignment == "V" for c in result.creases)
    # the folded mesh's area (the analysis) is the crease pattern's (the file's own 2D faces), but
    # for the chords of the tight leg bends, which differ in the two frames by ~1.5e-6
    data = json.loads(path.read_text())
    flat = np.array(data["vertices_coords"])
    pattern_area = sum(_shoelace(flat[f]) for f in data["faces_vertices"])
    assert sum(p.area for p in result.patches) == pytest.approx(pattern_area, rel=2e-6)
    # three crease lines, each the model's leg | top | leg pieces chained
    total = sum(c.length for c in result.creases)
    assert total == pytest.approx(sum(c.curve3d.length() for c in model.creases), rel=5e-6)   # chords, sag <= 1e-6·size
