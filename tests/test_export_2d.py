"""Tests of the 2D exporters (DXF, SVG, PNG preview) and of the atomic writers.

The files are read back with independent readers (ezdxf, xml.etree, matplotlib.image) and the
geometry is compared with the exact NurbsCurve evaluation.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import ezdxf
import numpy as np
import pytest
from matplotlib.image import imread

from nurbsfold.errors import ExportError, InputError
from nurbsfold.atomic import atomic_bundle, atomic_write
from nurbsfold.export.dxf import write_dxf
from nurbsfold.export.preview import write_preview
from nurbsfold.export.svg import write_svg
from nurbsfold.geometry.nurbs import NurbsCurve
from nurbsfold.sheet.pattern import FlatPattern, PatternCurve

SVG_NS = "{http://www.w3.org/2000/svg}"


def _arc_2d(center, radius, a0, a1) -> NurbsCurve:
    arc = NurbsCurve.circular_arc([*center, 0.0], radius, a0, a1)
    return NurbsCurve(arc.degree, arc.knots, arc.poles[:, :2], arc.weights)


@pytest.fixture
def curves():
    arc = _arc_2d((60.0, 40.0), 35.0, 0.2, 2.9)            # rational, 2 spans, domain [0.2, 2.9]
    cubic = NurbsCurve(3, [0, 0, 0, 0, 0.3, 0.7, 1, 1, 1, 1],
                       [[0, 0], [20, 30], [45, -10], [70, 25], [95, 5], [120, 0]])
    quintic = NurbsCurve.polynomial(5, [[0, 0], [10, -40], [30, -20], [50, 40], [70, -5], [90, 10]])
    line = NurbsCurve.line([0.0, 0.0], [120.0, 80.0])
    poly = NurbsCurve(1, [0, 0, 1, 2, 2], [[0, 0], [0, 80], [120, 80]])
    ruling = NurbsCurve.line([10.0, 5.0], [30.0, 70.0])
    return {"arc": arc, "cubic": cubic, "quintic": quintic, "line": line, "poly": poly,
            "ruling": ruling}


@pytest.fixture
def pattern(curves):
    return FlatPattern((
        PatternCurve(curves["poly"], "OUTLINE", "panel 0 boundary"),
        PatternCurve(curves["line"], "OUTLINE", "diagonal <&>"),
        PatternCurve(curves["arc"], "MOUNTAIN", "crease 1"),
        PatternCurve(curves["cubic"], "VALLEY", "crease 2"),
        PatternCurve(curves["quintic"], "VALLEY", "crease 3"),
        PatternCurve(curves["ruling"], "RULINGS", "ruling 0"),
    ))


# ----------------------------------------------------------------------------------- model
def test_pattern_model_validates_and_filters(pattern, curves):
    with pytest.raises(InputError):
        PatternCurve(curves["arc"], "CUT")
    with pytest.raises(InputError):
        PatternCurve(NurbsCurve.line([0, 0, 0], [1, 0, 0]), "OUTLINE")
    with pytest.raises(InputError):
        pattern.by_layer("outline")
    assert [c.name for c in pattern.by_layer("VALLEY")] == ["crease 2", "crease 3"]
    xmin, ymin, xmax, ymax = pattern.bounds()
    assert (xmin, xmax, ymax) == pytest.approx((0.0, 120.0, 80.0), abs=1e-9)
    assert ymin < -1  # the quintic dips below the outline
    # exact box of a large arc whose top (angle pi/2) falls between samples
    big = FlatPattern((PatternCurve(_arc_2d((0.0, 0.0), 5000.0, 0.3, 2.0), "MOUNTAIN"),))
    expected = (5000 * np.cos(2.0), 5000 * np.sin(0.3), 5000 * np.cos(0.3), 5000.0)
    assert big.bounds() == pytest.approx(expected, abs=1e-6)


# ------------------------------------------------------------------------------------- DXF
def test_dxf_round_trip_is_exact(tmp_path, pattern, curves):
    path = tmp_path / "pattern.dxf"
    write_dxf(pattern, path)
    doc = ezdxf.readfile(path)
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes, (auditor.errors, auditor.fixes)
    assert doc.dxfversion == "AC1024"  # R2010
    assert doc.header["$INSUNITS"] == 4
    layers = {layer.dxf.name: layer for layer in doc.layers}
    assert {"OUTLINE", "MOUNTAIN", "VALLEY", "RULINGS"} <= set(layers)
    assert layers["OUTLINE"].dxf.color == 7 and layers["MOUNTAIN"].dxf.color == 1
    assert layers["VALLEY"].dxf.color == 5 and layers["RULINGS"].dxf.color == 8
    assert layers["VALLEY"].dxf.linetype.upper() == "DASHED"

    msp = doc.modelspace()
    splines = {e.dxf.layer + str(i): e for i, e in enumerate(msp.query("SPLINE"))}
    assert len(splines) == 3
    lines = msp.query("LINE")
    assert sorted(e.dxf.layer for e in lines) == ["OUTLINE", "RULINGS"]
    line = next(e for e in lines if e.dxf.layer == "OUTLINE")
    assert np.allclose([*line.dxf.start][:2], [0, 0]) and np.allclose([*line.dxf.end][:2], [120, 80])
    (poly,) = msp.query("LWPOLYLINE")
    assert np.allclose(np.array(list(poly.get_points("xy"))), curves["poly"].poles, atol=1e-12)

    expected = {"MOUNTAIN": [curves["arc"]], "VALLEY": [curves["cubic"], curves["quintic"]]}
    for entity in msp.query("SPLINE"):
        candidates = expected[entity.dxf.layer]
        curve = next(c for c in candidates if len(c.poles) == entity.control_point_count()
                     and c.degree == entity.dxf.degree)
        cps = np.asarray(entity.control_points)
        assert np.allclose(cps[:, :2], curve.poles, rtol=0, atol=1e-12)
        assert np.all(cps[:, 2] == 0)
        assert np.allclose(np.asarray(entity.knots), curve.knots, rtol=0, atol=1e-12)
        if curve.weights is None:
            assert len(entity.weights) == 0
        else:
            assert np.allclose(np.asarray(entity.weights), curve.weights, rtol=0, atol=1e-12)
        # independent evaluation: ezdxf's own B-spline evaluator (it renormalises the knots to
        # [0, 1] when the first knot is not 0)
        tool = entity.construction_tool()
        u0, u1 = curve.domain
        u = np.linspace(u0, u1, 257)
        t = (u - u0) / (u1 - u0) if u0 != 0 else u
        got = np.array([tuple(p) for p in tool.points(t)])
        assert np.abs(got[:, :2] - curve(u)).max() < 1e-9
        assert np.abs(got[:, 2]).max() == 0


def test_dxf_without_rulings(tmp_path, pattern):
    path = tmp_path / "p.dxf"
    write_dxf(pattern, path, rulings=False)
    doc = ezdxf.readfile(path)
    assert "RULINGS" not in {layer.dxf.name for layer in doc.layers}
    assert not [e for e in doc.modelspace() if e.dxf.layer == "RULINGS"]
    assert not doc.audit().has_errors


# ------------------------------------------------------------------------------------- SVG
def _parse_points(text: str) -> np.ndarray:
    return np.array([[float(v) for v in pair.split(",")] for pair in text.split()])


def _bezier(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """De Casteljau evaluation of one Bézier segment."""
    pts = np.repeat(ctrl[None], len(t), axis=0)
    while pts.shape[1] > 1:
        pts = (1 - t)[:, None, None] * pts[:, :-1] + t[:, None, None] * pts[:, 1:]
    return pts[:, 0]


def _path_points(d: str) -> np.ndarray:
    """Dense points of an absolute M/L/Q/C path (the only commands the writer uses)."""
    tokens = re.findall(r"[MLQC]|[-+0-9.eE]+,[-+0-9.eE]+", d)
    order = {"L": 1, "Q": 2, "C": 3}
    assert tokens[0] == "M"
    current = np.array([float(v) for v in tokens[1].split(",")])
    out, i, cmd = [current[None]], 2, None
    while i < len(tokens):
        if tokens[i] in order:
            cmd = tokens[i]
            i += 1
        n = order[cmd]
        ctrl = np.vstack([current] + [[float(v) for v in tokens[i + j].split(",")] for j in range(n)])
        i += n
        out.append(_bezier(ctrl, np.linspace(0, 1, 65)[1:]))
        current = ctrl[-1]
    return np.vstack(out)


def _distance_to_curve(points: np.ndarray, curve: NurbsCurve) -> np.ndarray:
    """Distance of each point to a 400k-point polyline of the curve (chord error < 1e-7 mm).

    The nearest dense vertex is found with a k-d tree; the distance is then taken to the two
    polyline segments next to it.
    """
    from scipy.spatial import cKDTree

    _, dense = curve.sample(400_001)
    _, idx = cKDTree(dense).query(points)
    best = np.full(len(points), np.inf)
    for lo in (np.maximum(idx - 1, 0), np.minimum(idx, len(dense) - 2)):
        a, b = dense[lo], dense[lo + 1]
        d = b - a
        t = np.clip(np.einsum("ij,ij->i", points - a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
        best = np.minimum(best, np.linalg.norm(a + t[:, None] * d - points, axis=1))
    return best


def test_svg_geometry_and_layers(tmp_path, pattern, curves):
    path = tmp_path / "pattern.svg"
    write_svg(pattern, path)
    root = ET.parse(path).getroot()
    assert root.tag == SVG_NS + "svg"
    groups = {g.get("id"): g for g in root.iter(SVG_NS + "g")}
    assert set(groups) == {"OUTLINE", "MOUNTAIN", "VALLEY", "RULINGS"}
    assert groups["MOUNTAIN"].get("stroke") == "#ff0000" and groups["MOUNTAIN"].get("stroke-dasharray")
    assert groups["VALLEY"].get("stroke") == "#0000ff" and groups["VALLEY"].get("stroke-dasharray")

    xmin, ymin, xmax, ymax = pattern.bounds()
    assert float(root.get("width").removesuffix("mm")) == pytest.approx(xmax - xmin, abs=1e-5)
    assert float(root.get("height").removesuffix("mm")) == pytest.approx(ymax - ymin, abs=1e-5)
    assert root.get("width").endswith("mm") and root.get("height").endswith("mm")
    vb = [float(v) for v in root.get("viewBox").split()]
    assert vb == pytest.approx([xmin, -ymax, xmax - xmin, ymax - ymin], abs=1e-5)

    by_name = {c.name: c.curve for c in pattern.curves}
    seen = set()
    for layer, g in groups.items():
        for el in g:
            name = el.find(SVG_NS + "title").text
            seen.add(name)
            curve = by_name[name]
            if el.tag == SVG_NS + "polyline":
                pts = _parse_points(el.get("points"))
            else:
                assert el.tag == SVG_NS + "path"
                pts = _path_points(el.get("d"))
            pts[:, 1] *= -1  # SVG y down -> pattern y up
            a, b = curve(np.array(curve.domain))
            assert np.allclose(pts[0], a, atol=1e-5) and np.allclose(pts[-1], b, atol=1e-5)
            assert _distance_to_curve(pts, curve).max() < 1e-3, name
            if el.tag == SVG_NS + "polyline":
                # chord error: the curve between consecutive vertices stays within 0.01 mm
                u = np.linspace(*curve.domain, 20_001)
                dense = curve(u)
                seg = _distance_to_polyline(dense, pts)
                assert seg.max() < 0.01, name
    assert seen == set(by_name)
    # the rational arc and the quintic cannot be Bézier paths in SVG; the rest are exact paths
    kinds = {el.find(SVG_NS + "title").text: el.tag.removeprefix(SVG_NS) for el in root.iter()
             if el.find(SVG_NS + "title") is not None}
    assert kinds["crease 1"] == "polyline" and kinds["crease 3"] == "polyline"
    assert kinds["crease 2"] == "path" and kinds["panel 0 boundary"] == "path"
    assert "diagonal &lt;&amp;&gt;" in path.read_text()


def _distance_to_polyline(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance of each point to the polyline ``poly`` (brute force over all segments)."""
    a, b = poly[:-1], poly[1:]
    d = b - a
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    out = []
    for chunk in np.array_split(points, max(1, len(points) // 500)):
        rel = chunk[:, None, :] - a[None]
        t = np.clip(np.einsum("kij,ij->ki", rel, d) / dd, 0, 1)
        diff = rel - t[..., None] * d[None]
        out.append(np.sqrt(np.min(np.einsum("kij,kij->ki", diff, diff), axis=1)))
    return np.concatenate(out)


def test_svg_without_rulings(tmp_path, pattern):
    path = tmp_path / "p.svg"
    write_svg(pattern, path, rulings=False)
    ids = {g.get("id") for g in ET.parse(path).getroot().iter(SVG_NS + "g")}
    assert ids == {"OUTLINE", "MOUNTAIN", "VALLEY"}


# ------------------------------------------------------------------------------------- PNG
def test_preview_png(tmp_path, pattern):
    s, t = np.meshgrid(np.linspace(0, 1, 12), np.linspace(0, 1, 8), indexing="ij")
    panel0 = np.dstack([s * 100, t * 60, np.zeros_like(s)])
    panel1 = np.dstack([100 + s * 50 * np.cos(0.6), t * 60, s * 50 * np.sin(0.6)])
    crease = (np.array([[100.0, 0, 0], [100.0, 60, 0]]), "MOUNTAIN")
    path = tmp_path / "preview.png"
    write_preview(path, pattern, [panel0, panel1], [crease], title="test <preview>")
    img = imread(path)
    assert img.shape[:2] == (900, 1800)
    assert img[..., :3].var() > 1e-4
    # both halves carry drawing, not just one
    assert img[:, :900, :3].var() > 1e-5 and img[:, 900:, :3].var() > 1e-5
    assert [p.name for p in tmp_path.iterdir()] == ["preview.png"]


def test_png_encoding_keeps_the_pixels():
    import io

    from PIL import Image

    from nurbsfold.export.preview import png_bytes

    rng = np.random.default_rng(5)
    pixels = rng.integers(0, 256, size=(7, 11, 4), dtype=np.uint8)     # not opaque: RGBA kept
    with Image.open(io.BytesIO(png_bytes(pixels))) as im:
        assert im.mode == "RGBA" and np.array_equal(np.asarray(im), pixels)
    pixels[..., 3] = 255                                                # opaque: written as RGB
    with Image.open(io.BytesIO(png_bytes(pixels))) as im:
        assert im.mode == "RGB" and np.array_equal(np.asarray(im), pixels[..., :3])
        assert round(im.info["dpi"][0]) == 150 and im.info["Software"].startswith("nurbsfold")


def test_preview_rejects_bad_grid(tmp_path, pattern):
    with pytest.raises(InputError):
        write_preview(tmp_path / "x.png", pattern, [np.zeros((4, 3))], [])
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------------------------- atomic
def _read_only_dir(tmp_path):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        (d / "probe").write_text("x")
    except OSError:
        return d
    (d / "probe").unlink()
    d.chmod(0o700)
    pytest.skip("chmod 0o500 does not stop this user from writing (root?)")


def test_atomic_write_read_only_dir(tmp_path, pattern):
    d = _read_only_dir(tmp_path)
    try:
        for writer, name in ((write_dxf, "p.dxf"), (write_svg, "p.svg")):
            with pytest.raises(ExportError, match=name):
                writer(pattern, d / name)
        assert list(d.iterdir()) == []
    finally:
        d.chmod(0o700)


def test_atomic_write_unwritable_parent_is_export_error(tmp_path, pattern):
    # works as root too: the 'folder' is a regular file
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    with pytest.raises(ExportError, match="p.dxf") as info:
        write_dxf(pattern, blocker / "p.dxf")
    assert "\n" not in str(info.value)
    assert blocker.read_text() == "keep"


def test_atomic_write_failure_keeps_old_file(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_write(target) as fh:
            fh.write("new, half")
            raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
    with atomic_write(target, "wb") as fh:
        fh.write(b"new")
    assert target.read_bytes() == b"new"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_atomic_bundle_success_and_failure(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    (out / "a.txt").write_text("old a")
    with pytest.raises(RuntimeError):
        with atomic_bundle(out) as stage:
            assert stage.parent == out and stage.name.startswith(".")
            (stage / "a.txt").write_text("new a")
            (stage / "b.txt").write_text("new b")
            raise RuntimeError("halfway")
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "keep.txt"]
    assert (out / "a.txt").read_text() == "old a" and (out / "keep.txt").read_text() == "old"

    with atomic_bundle(out) as stage:
        (stage / "a.txt").write_text("new a")
        (stage / "b.txt").write_text("new b")
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "b.txt", "keep.txt"]
    assert (out / "a.txt").read_text() == "new a"


def test_atomic_bundle_creates_and_cleans_missing_dir(tmp_path):
    out = tmp_path / "new" / "deeper"
    with pytest.raises(RuntimeError):
        with atomic_bundle(out) as stage:
            (stage / "x").write_text("x")
            raise RuntimeError
    assert not out.exists()
    with atomic_bundle(out) as stage:
        (stage / "x").write_text("x")
    assert [p.name for p in out.iterdir()] == ["x"]


def test_atomic_bundle_unwritable(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    with pytest.raises(ExportError, match="file"):
        with atomic_bundle(blocker / "out"):
            pass
    d = _read_only_dir(tmp_path)
    try:
        with pytest.raises(ExportError):
            with atomic_bundle(d):
                pass
        assert list(d.iterdir()) == []
    finally:
        d.chmod(0o700)


def test_atomic_write_permission_error_simulated(tmp_path, pattern, monkeypatch):
    # root-independent stand-in for the read-only folder: the OS refuses the temp file
    import nurbsfold.atomic as atomic

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(atomic.tempfile, "mkstemp", refuse)
    with pytest.raises(ExportError, match=r"p\.svg.*Permission denied"):
        write_svg(pattern, tmp_path / "p.svg")
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_failed_rename_removes_temp(tmp_path, pattern, monkeypatch):
    import nurbsfold.atomic as atomic

    def refuse(src, dst):
        raise PermissionError(13, "Permission denied")

    (tmp_path / "p.dxf").write_text("old")
    monkeypatch.setattr(atomic.os, "replace", refuse)
    with pytest.raises(ExportError, match=r"p\.dxf"):
        write_dxf(pattern, tmp_path / "p.dxf")
    assert [p.name for p in tmp_path.iterdir()] == ["p.dxf"]
    assert (tmp_path / "p.dxf").read_text() == "old"


def test_preview_exaggerates_a_flat_ish_model_and_turns_the_pattern_onto_its_axes(tmp_path):
    """A 10 mm tall sheet over 200 mm is drawn with z stretched (the factor in the title); a
    rectangle laid at 17 degrees is drawn turned back onto its axes (the title says by how much),
    which the drawn outline's bounding box confirms: 100 x 30 mm, axis-aligned."""
    from matplotlib.figure import Figure

    from nurbsfold.export import preview
    from nurbsfold.sheet.pattern import PatternCurve

    t = np.radians(17.0)
    c, s = np.cos(t), np.sin(t)
    corners = [np.array(p) for p in ([0, 0], [100 * c, 100 * s], [100 * c - 30 * s, 100 * s + 30 * c], [-30 * s, 30 * c])]
    pattern = FlatPattern([PatternCurve(NurbsCurve.line(a, b), "OUTLINE") for a, b in zip(corners, corners[1:] + corners[:1])])
    fig = Figure()
    ax = fig.add_subplot(1, 1, 1)
    preview.draw_flat(ax, pattern)
    xy = np.vstack([line.get_xydata() for line in ax.get_lines()])
    assert np.ptp(xy[:, 0]) == pytest.approx(100.0, abs=1e-9) and np.ptp(xy[:, 1]) == pytest.approx(30.0, abs=1e-9)
    assert "turned -17.0°" in ax.get_title()
    u, v = np.meshgrid(np.linspace(0, 200, 5), np.linspace(0, 150, 4), indexing="ij")
    grid = np.stack([u, v, 10 * np.sin(u / 60)], axis=2)
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    preview.draw_folded(ax3, [grid], [])
    span = np.ptp(grid.reshape(-1, 3), axis=0)
    k = preview.vertical_exaggeration(span)
    assert k > 1 and f"×{k:g}" in ax3.get_title()
    pad = 0.02 * span.max()
    box = ax3.get_box_aspect()
    assert box[2] / box[0] == pytest.approx(k * (span[2] + 2 * pad) / (span[0] + 2 * pad), rel=1e-9)
    assert 0.2 <= k * span[2] / span[0] <= 0.4 + 1e-12     # drawn at 20 to 40% of the width


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_bezier_segments_are_the_curve(degree):
    """Each span's Bézier control points (from the one-sided derivatives at its start), evaluated
    by de Casteljau, give the B-spline's own points on that span, also across repeated knots."""
    from nurbsfold.export.svg import bezier_segments
    from nurbsfold.geometry.nurbs import NurbsCurve

    rng = np.random.default_rng(degree)
    inner = np.r_[0.3, 0.3, 1.1, 2.5] if degree > 1 else np.r_[0.3, 1.1, 2.5]   # a double knot: C^(degree-2)
    knots = np.r_[[0.0] * (degree + 1), inner, [3.0] * (degree + 1)]
    curve = NurbsCurve(degree, knots, rng.normal(size=(len(knots) - degree - 1, 2)) * 50)
    segments = bezier_segments(curve)
    bp = curve.breakpoints
    assert len(segments) == len(bp) - 1
    for (a, b), seg in zip(zip(bp[:-1], bp[1:]), segments):
        t = np.linspace(0.0, 1.0, 7)
        pts = np.repeat(seg[None], len(t), axis=0)
        for r in range(degree):                             # de Casteljau
            pts = (1 - t)[:, None, None] * pts[:, :-1] + t[:, None, None] * pts[:, 1:]
        np.testing.assert_allclose(pts[:, 0], curve(a + t * (b - a)), rtol=0, atol=1e-11)
