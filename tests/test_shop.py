"""Shop-ready 2D files: crease tooling, cutter-safe curves, profiles and the shop report.

Every file is read back by an independent reader — ezdxf for DXF (its own ARC/LINE explosion of
polylines and its own spline flattening), shapely for distances, lengths and areas,
``tests/origami_reader.py`` for the Origami Simulator SVG (the simulator's import rules) — and
compared with the exact curves of the model (dense polylines of the creases as the oracle of arc
length, the creases' own fold angles).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import ezdxf
import numpy as np
import pytest
import shapely
from shapely.geometry import LinearRing, LineString, Point, Polygon

from origami_reader import read_crease_pattern
from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.cli import main
from nurbsfold.designs.tripod import TripodParameters, build_tripod
from nurbsfold.errors import InputError
from nurbsfold.export.bundle import write_outputs
from nurbsfold.export.dxf import write_dxf
from nurbsfold.export.origami_svg import write_origami_svg
from nurbsfold.export.profiles import load_profile, profile_from_toml
from nurbsfold.export.shop import ShopOptions
from nurbsfold.export.svg import write_svg
from nurbsfold.export.tooling import Tooling, apply_tooling
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel
from nurbsfold.sheet.pattern import FlatPattern, PatternCurve

RADIUS, HEIGHT = 50.0, 40.0
_C = RADIUS / np.sqrt(2.0)
PLANES = [([0.0, 0.0, 85.0], [1.0, 1.0, 1.0]), ([_C, _C, 8.0], [-0.3, -0.3, -1.0])]


@pytest.fixture(scope="module")
def arc_model():
    arc = NurbsCurve.circular_arc([0, 0, 0], RADIUS, 0.0, np.pi / 2)
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, HEIGHT])])
    return mirror_fold(sheet, PLANES)


@pytest.fixture(scope="module")
def tripod(built):
    return built.tripod("straight").model


def _distances(points: np.ndarray, lines) -> np.ndarray:
    """Each point's distance to the nearest of the polylines ``lines`` (what ``shapely.distance``
    to their MultiLineString gives), by nearest-segment queries in an STRtree of the lines'
    segments instead of GEOS's loop over every segment for every point."""
    segments = np.concatenate([np.stack([q[:-1], q[1:]], axis=1) for q in lines])
    tree = shapely.STRtree(shapely.linestrings(segments))
    return tree.query_nearest(shapely.points(points), return_distance=True, all_matches=False)[1]


def _hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    """The Hausdorff distance of two polylines as shapely's ``hausdorff_distance`` measures it
    (GEOS's discrete one: each one's vertices to the other polyline, both ways; 15 s for two
    20001-point lines by GEOS's all-pairs loop)."""
    return float(max(_distances(a, [b]).max(), _distances(b, [a]).max()))


def _dense(curve: NurbsCurve, n: int = 20001) -> np.ndarray:
    return curve(np.linspace(*curve.domain, n))


def _along(poly: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Arc length along the polyline ``poly`` of the projections of ``points`` (shapely)."""
    line = LineString(poly)
    return np.array([line.project(Point(p)) for p in points])


def _xy(points) -> np.ndarray:
    return np.array([(float(v[0]), float(v[1])) for v in points])


def _pieces(entity, sagitta: float = 1e-6) -> list:
    """``(kind, points, centre)`` of every piece of a DXF polyline, by ezdxf's explosion into LINE
    and ARC entities, each piece's points oriented along the polyline (an ARC is always counter-
    clockwise in DXF)."""
    out, last = [], None
    for sub in entity.virtual_entities():
        if sub.dxftype() == "LINE":
            pts, centre = _xy([sub.dxf.start, sub.dxf.end]), None
        else:
            pts, centre = _xy(sub.flattening(sagitta)), np.array(sub.dxf.center)[:2]
            if len(pts) < 2:                  # ezdxf gives no points for a nearly straight arc
                pts = _xy([sub.start_point, sub.end_point])
        if last is not None and np.linalg.norm(pts[-1] - last) < np.linalg.norm(pts[0] - last):
            pts = pts[::-1]
        out.append((sub.dxftype(), pts, centre))
        last = pts[-1]
    if len(out) > 1 and np.linalg.norm(out[0][1][-1] - out[1][1][0]) > np.linalg.norm(out[0][1][0] - out[1][1][0]):
        out[0] = (out[0][0], out[0][1][::-1], out[0][2])
    return out


def _flatten(entity, sagitta: float = 1e-6) -> np.ndarray:
    """Points along a DXF entity by ezdxf: splines by their own flattening, polylines exploded
    into ezdxf's LINE and ARC entities."""
    kind = entity.dxftype()
    if kind == "SPLINE":
        return _xy(entity.construction_tool().flattening(sagitta, segments=8))
    if kind == "LINE":
        return _xy([entity.dxf.start, entity.dxf.end])
    pts = [p for _, p, _ in _pieces(entity, sagitta)]
    return np.concatenate([pts[0]] + [p[1:] for p in pts[1:]])


def _tangent(piece, at_end: bool) -> np.ndarray:
    """The unit tangent of an oriented piece at its start or end: a line's direction, an arc's
    radius turned a quarter, signed by the direction of travel."""
    kind, pts, centre = piece
    travel = pts[-1] - pts[-2] if at_end else pts[1] - pts[0]
    if kind == "LINE":
        t = travel
    else:
        r = (pts[-1] if at_end else pts[0]) - centre
        t = np.array([-r[1], r[0]])
        t = t if t @ travel > 0 else -t
    return t / np.linalg.norm(t)


# --------------------------------------------------------------------------------- perforation
@pytest.mark.parametrize("cut, bridge", [(2.5, 0.7), (6.0, 2.0)])
def test_perforation_dashes_read_back_by_ezdxf(tmp_path, arc_model, cut, bridge):
    pattern = arc_model.flat_pattern()
    tooled = apply_tooling(pattern, Tooling(mountain="perforate", valley="perforate", cut=cut, bridge=bridge))
    write_dxf(tooled.front, tmp_path / "p.dxf")
    doc = ezdxf.readfile(tmp_path / "p.dxf")
    dashes = [_flatten(e) for e in doc.modelspace().query("*[layer=='PERFORATION']")]
    assert not doc.modelspace().query("*[layer=='MOUNTAIN' | layer=='VALLEY']")
    creases = [_dense(c.curve) for c in (*pattern.by_layer("MOUNTAIN"), *pattern.by_layer("VALLEY"))]
    assert len(creases) == 2
    total = 0
    for crease in creases:
        line = LineString(crease)
        near = _distances(np.array([d[len(d) // 2] for d in dashes]), [crease]) < 1e-6
        mine = [d for d, on in zip(dashes, near) if on]
        assert mine
        total += len(mine)
        samples = np.concatenate([d[:: max(1, len(d) // 20)] for d in mine])
        assert _distances(samples, [crease]).max() < 1e-6          # on the exact crease
        s = np.sort(np.array([_along(crease, d[[0, -1]]) for d in mine]), axis=1)
        s = s[np.argsort(s[:, 0])]
        length = line.length
        np.testing.assert_allclose(s[:, 1] - s[:, 0], cut, atol=1e-6)          # dashes
        np.testing.assert_allclose(s[1:, 0] - s[:-1, 1], bridge, atol=1e-6)    # bridges
        ends = np.array([s[0, 0], length - s[-1, 1]])
        assert ends[0] == pytest.approx(ends[1], abs=1e-6) and ends.min() >= bridge / 2 - 1e-6
        assert ends.min() < bridge / 2 + (cut + bridge) / 2                   # no missing dash
        covered = np.sum(s[:, 1] - s[:, 0]) + np.sum(s[1:, 0] - s[:-1, 1]) + ends.sum()
        assert covered == pytest.approx(length, abs=1e-6)
        # each dash's own length by ezdxf's flattening, independent of the projection
        np.testing.assert_allclose([LineString(d).length for d in mine], cut, atol=1e-6)
    assert total == len(dashes)


def test_tooling_rejects_bad_values():
    with pytest.raises(InputError, match="mountain"):
        Tooling(mountain="drill")
    with pytest.raises(InputError, match="bridge"):
        Tooling(bridge=0.0)


# ------------------------------------------------------------------------- scores, back side
def test_scores_and_back_side_through_write_outputs(tmp_path, arc_model):
    shop = ShopOptions(tooling=Tooling(mountain="score", valley="score", back=True))
    report = write_outputs(arc_model, tmp_path, "arc", shop=shop, outputs="dxf,json")   # what the shop reads
    assert "arc-back.dxf" in report["files"]
    assert sorted(report["files"]) == sorted(p.name for p in tmp_path.iterdir())
    front, back = ezdxf.readfile(tmp_path / "arc.dxf"), ezdxf.readfile(tmp_path / "arc-back.dxf")
    for doc in (front, back):
        auditor = doc.audit()
        assert not auditor.has_errors
    pattern = arc_model.flat_pattern()
    mountain, valley = pattern.by_layer("MOUNTAIN")[0].curve, pattern.by_layer("VALLEY")[0].curve
    scores = list(front.modelspace().query("*[layer=='SCORE']"))
    assert len(scores) == 1
    assert _hausdorff(_dense(mountain), _flatten(scores[0])) < 1e-6
    back_scores = list(back.modelspace().query("*[layer=='SCORE']"))
    assert len(back_scores) == 1 and not back.modelspace().query("*[layer=='RULINGS']")
    # turned over about the vertical axis through the outline's box, the back registers with the front
    outline_front = np.concatenate([_flatten(e) for e in front.modelspace().query("*[layer=='OUTLINE']")])
    outline_back = np.concatenate([_flatten(e) for e in back.modelspace().query("*[layer=='OUTLINE']")])
    x0, x1 = outline_front[:, 0].min(), outline_front[:, 0].max()
    flip = lambda p: np.c_[x0 + x1 - p[:, 0], p[:, 1]]          # noqa: E731
    assert _hausdorff(outline_front, flip(outline_back)) < 1e-6
    assert _hausdorff(_dense(valley), flip(_flatten(back_scores[0]))) < 1e-6
    shop_r = report["shop"]
    assert shop_r["crease_length_mm"]["score"] == pytest.approx(
        LineString(_dense(mountain)).length + LineString(_dense(valley)).length, rel=1e-9)


# ----------------------------------------------------------------------------- cutter curves
def _hole_pattern():
    """A 40 x 30 sheet (its edges in mixed directions) with a circular hole of radius 5."""
    lines = [([0, 0], [40, 0]), ([40, 30], [40, 0]), ([40, 30], [0, 30]), ([0, 0], [0, 30])]
    curves = [PatternCurve(NurbsCurve.line(np.array(a, float), np.array(b, float)), "OUTLINE") for a, b in lines]
    for a0, a1 in ((0.0, np.pi), (np.pi, 2 * np.pi)):
        c = NurbsCurve.circular_arc([20.0, 15.0, 0.0], 5.0, a0, a1)
        curves.append(PatternCurve(NurbsCurve(c.degree, c.knots, c.poles[:, :2], c.weights), "OUTLINE"))
    return FlatPattern(tuple(curves))


@pytest.mark.parametrize("mode, version", [("arcs", "R2010"), ("arcs", "R12"), ("polyline", "R2010"),
                                           ("polyline", "R12")])
@pytest.mark.parametrize("tolerance", [0.01, 0.002])
def test_cutter_curves_within_tolerance(tmp_path, arc_model, mode, version, tolerance):
    pattern = arc_model.flat_pattern()
    path = tmp_path / "c.dxf"
    write_dxf(pattern, path, curves=mode, tolerance=tolerance, version=version)
    if version == "R12":
        head = path.read_text().splitlines()[:2]
        assert head[0] == "999" and "mm" in head[1]
    doc = ezdxf.readfile(path)
    assert doc.dxfversion == ("AC1009" if version == "R12" else "AC1024")
    assert not doc.audit().has_errors
    msp = doc.modelspace()
    assert {e.dxftype() for e in msp} == {"POLYLINE" if version == "R12" else "LWPOLYLINE"}
    outline = list(msp.query("*[layer=='OUTLINE']"))
    assert len(outline) == 1 and outline[0].is_closed                  # one closed loop
    for layer in ("OUTLINE", "MOUNTAIN", "VALLEY"):
        written = [_flatten(e, 1e-6) for e in msp.query(f"*[layer=='{layer}']")]
        for item in pattern.by_layer(layer):
            d = _distances(_dense(item.curve, 3000), written)
            assert d.max() <= tolerance, (layer, item.name, d.max())
    if mode == "arcs":
        for e in msp.query("*[layer=='MOUNTAIN' | layer=='VALLEY']"):
            parts = _pieces(e)
            assert any(kind == "ARC" for kind, _, _ in parts)
            for a, b in zip(parts[:-1], parts[1:]):              # G1 at every joint
                assert np.linalg.norm(a[1][-1] - b[1][0]) < 1e-9
                t, u = _tangent(a, True), _tangent(b, False)
                assert abs(float(np.arctan2(t[0] * u[1] - t[1] * u[0], t @ u))) < 1e-7


@pytest.mark.parametrize("mode", ["arcs", "polyline"])
def test_outline_loops_with_a_hole(tmp_path, mode):
    pattern = _hole_pattern()
    write_dxf(pattern, tmp_path / "h.dxf", curves=mode, tolerance=0.01)
    write_svg(pattern, tmp_path / "h.svg", curves=mode, tolerance=0.01)
    loops = list(ezdxf.readfile(tmp_path / "h.dxf").modelspace().query("*[layer=='OUTLINE']"))
    assert len(loops) == 2 and all(e.is_closed for e in loops)
    rings = sorted((LinearRing(_flatten(e, 1e-7)) for e in loops), key=lambda r: -Polygon(r).area)
    assert rings[0].is_ccw and not rings[1].is_ccw                     # outer CCW, hole CW
    sheet = Polygon(rings[0], [rings[1]])
    assert sheet.is_valid and sheet.area == pytest.approx(1200 - 25 * np.pi, abs=0.01 * (140 + 10 * np.pi))
    assert '<path d="M' in (tmp_path / "h.svg").read_text() and " Z" in (tmp_path / "h.svg").read_text()


def test_cutter_options_refused():
    pattern = _hole_pattern()
    with pytest.raises(InputError, match="R12"):
        write_dxf(pattern, "never.dxf", version="R12")
    with pytest.raises(InputError, match="tolerance"):
        write_dxf(pattern, "never.dxf", curves="arcs", tolerance=0.0)
    with pytest.raises(InputError, match="--curves"):
        write_svg(pattern, "never.svg", curves="bezier")


# ---------------------------------------------------------------------------------- profiles
def test_laser_profile_layers_and_hairlines(tmp_path, arc_model):
    pattern = apply_tooling(arc_model.flat_pattern(), Tooling(mountain="perforate", valley="score")).front
    write_dxf(pattern, tmp_path / "l.dxf", profile="laser")
    write_svg(pattern, tmp_path / "l.svg", profile="laser")
    doc = ezdxf.readfile(tmp_path / "l.dxf")
    layers = {layer.dxf.name: layer.color for layer in doc.layers}
    assert layers["CUT"] == 1 and layers["PERFORATE"] == 3 and layers["SCORE"] == 5
    assert "OUTLINE" not in layers and "MOUNTAIN" not in {e.dxf.layer for e in doc.modelspace()}
    import xml.etree.ElementTree as ET
    groups = {g.get("id"): g for g in ET.parse(tmp_path / "l.svg").getroot()
              if g.tag.endswith("g")}
    assert groups["CUT"].get("stroke") == "#ff0000"
    assert all(float(g.get("stroke-width")) <= 0.001 * 25.4 / 72 for g in groups.values())


def test_profile_file_and_errors(tmp_path):
    path = tmp_path / "shop.toml"
    path.write_text('name = "shop"\n[layers.OUTLINE]\nname = "KERF"\ncolor = 2\nstroke = "#123456"\n')
    p = load_profile(str(path))
    assert (p.name, p.style("OUTLINE").name, p.style("OUTLINE").color) == ("shop", "KERF", 2)
    assert p.style("VALLEY") == load_profile("default").style("VALLEY")       # the rest: default
    for text, message in [('[layers.OUTLINE]\ncolour = 2\n', "unknown keys"),
                          ('[layers.CUT]\nname = "X"\n', "unknown pattern layers"),
                          ('[layers.OUTLINE]\ncolor = 300\n', "colour index"),
                          ('[layers.OUTLINE]\nstroke = "red"\n', "#rrggbb"),
                          ('[layers.OUTLINE]\nname = "VALLEY"\n', "share one layer name"),
                          ("name = \n", "not valid TOML")]:
        with pytest.raises(InputError, match=message):
            profile_from_toml(text, "shop.toml")
    with pytest.raises(InputError, match="neither a built-in"):
        load_profile("nonesuch")


def test_origami_simulator_svg(tmp_path, tripod):
    pattern = tripod.flat_pattern()
    write_origami_svg(pattern, tmp_path / "o.svg")
    cp = read_crease_pattern(tmp_path / "o.svg")
    assert cp.rejected == []
    # the border closes: every vertex of the black segments meets exactly two of them
    ends = np.array([p for s in cp.of("border") for p in (s.a, s.b)]).round(6)
    _, counts = np.unique(ends, axis=0, return_counts=True)
    assert len(counts) > 3 and set(counts) == {2}
    # every ruling is a yellow facet line
    facets = [(s.a, s.b) for s in cp.of("facet")]
    rulings = pattern.by_layer("RULINGS")
    assert len(facets) == len(rulings)
    for r in rulings:
        a, b = r.curve(np.array(r.curve.domain))
        assert min(min(np.abs(a - f[0]).max() + np.abs(b - f[1]).max(),
                       np.abs(a - f[1]).max() + np.abs(b - f[0]).max()) for f in facets) < 1e-5
    # every crease recovered with its fold angle to 1 degree
    segments = {k: cp.of(k) for k in ("mountain", "valley")}
    for crease in tripod.creases:
        kind = "valley" if crease.assignment == "V" else "mountain"
        segs = segments[kind]
        lines = [LineString([s.a, s.b]) for s in segs]
        tree = shapely.STRtree(lines)
        u = np.linspace(*crease.domain, 101)
        pts, rho = crease.points2d(u), np.degrees(np.abs(crease.fold_angle(u)))
        for p, angle in zip(pts, rho):
            k = tree.nearest(Point(p))
            assert lines[k].distance(Point(p)) < 0.01
            assert abs(segs[k].angle_deg - angle) < 1.0, (crease.name, segs[k].angle_deg, angle)


# -------------------------------------------------------------------------------- the report
def test_shop_report_against_the_files(tmp_path, arc_model):
    shop = ShopOptions(curves="arcs", tolerance=0.001,
                       tooling=Tooling(mountain="perforate", valley="line", cut=4.0, bridge=1.5))
    report = write_outputs(arc_model, tmp_path, "arc", shop=shop, outputs="dxf,json")
    r = json.loads((tmp_path / "arc.json").read_text())["shop"]
    assert r == json.loads(json.dumps(report["shop"]))
    msp = ezdxf.readfile(tmp_path / "arc.dxf").modelspace()
    ring = LinearRing(_flatten(next(iter(msp.query("*[layer=='OUTLINE']"))), 1e-7))
    lo, hi = np.array(ring.bounds[:2]), np.array(ring.bounds[2:])
    np.testing.assert_allclose(r["flat_size_mm"], hi - lo, atol=2e-3)
    assert r["sheet_area_mm2"] == pytest.approx(Polygon(ring).area, abs=1e-3 * ring.length)
    dashes = [_flatten(e) for e in msp.query("*[layer=='PERFORATION']")]
    assert r["perforations"] == len(dashes) > 0
    cut = ring.length + sum(LineString(d).length for d in dashes)
    assert r["cut_length_mm"] == pytest.approx(cut, abs=1e-3 * len(dashes) + 1e-3 * ring.length)
    by = {c.assignment: c for c in arc_model.creases}
    lengths = {k: float(np.linalg.norm(np.diff(c.points3d(np.linspace(*c.domain, 20001)), axis=0), axis=1).sum())
               for k, c in by.items()}                                # folded (3D) lengths: isometry
    assert r["crease_length_mm"]["M"] == pytest.approx(lengths["M"], rel=1e-8)
    assert r["crease_length_mm"]["V"] == pytest.approx(lengths["V"], rel=1e-8)
    for entry in r["creases"]:
        c = next(c for c in arc_model.creases if c.name == entry["crease"])
        rho = np.degrees(np.abs(c.fold_angle(np.linspace(*c.domain, 2001))))
        np.testing.assert_allclose(entry["fold_angle_deg"], [rho.min(), rho.max()], atol=1e-3)


# ---------------------------------------------------------------------------------- the CLI
def test_cli_shop_options(tmp_path):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    import wave_sheet

    step = wave_sheet.write_sheet(tmp_path)
    out = tmp_path / "out"
    argv = ["mirror", str(step), "-o", str(out), "-q", "--plane", "0,0,90,0,0.8,1", "--plane", "0,0,30,0,-0.5,-1",
            "--profile", "laser", "--curves", "arcs", "--dxf-version", "R12", "--mountain", "perforate",
            "--valley", "score", "--back-side", "--cut", "5", "--bridge", "2", "--outputs", "dxf,json"]
    assert main(argv) == 0                      # (the files a shop reads: the solid is checked elsewhere)
    report = json.loads((out / "wave.json").read_text())
    assert (out / "wave-back.dxf").exists() and "wave-back.dxf" in report["files"]
    s = report["shop"]
    assert (s["profile"], s["curves"], s["dxf_version"]) == ("laser", "arcs", "R12")
    assert "mm" in s["dxf_unit_note"]
    msp = ezdxf.readfile(out / "wave.dxf").modelspace()
    assert len(msp.query("*[layer=='PERFORATE']")) == s["perforations"] > 0
    back = ezdxf.readfile(out / "wave-back.dxf").modelspace()
    assert len(back.query("*[layer=='SCORE']")) == sum(c["assignment"] == "V" for c in s["creases"])


def test_cli_shop_errors_one_line(capsys, tmp_path):
    assert main(["tripod", "--dxf-version", "R12", "-o", str(tmp_path / "x"), "-q"]) == 2
    assert main(["tripod", "--profile", str(tmp_path / "missing.toml"), "-o", str(tmp_path / "x"), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("nurbsfold: error:") for line in err)
    assert not (tmp_path / "x").exists()


# ------------------------------------------------------------------------ STEP names, colours
def test_step_assembly_names_and_colours_read_by_gmsh(built, tripod):
    """The session's ``nurbsfold tripod --method b --variant straight`` STEP solid, read by gmsh."""
    from gmsh_reader import step_labels_gmsh
    from nurbsfold.export.step import KIND_COLOURS

    labels = step_labels_gmsh(built.tripod_run("b", "straight") / "tripod-b-straight.step")
    kinds = [p.patch.kind for p in tripod.panels]
    assert len(labels) == len(kinds) and len(set(kinds)) >= 3          # planes, cones, cylinders
    for k, ((name, rgba), kind) in enumerate(zip(labels, kinds)):
        assert name.startswith("Shapes/tripod-b-straight/")             # the assembly
        assert name.endswith(f"tripod-b-straight/panel {k + 1} ({kind})")
        np.testing.assert_allclose(rgba[:3], np.array(KIND_COLOURS[kind]) * 255, atol=1.0)
