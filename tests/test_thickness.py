"""The thick sheet: offsets, offset creases against closed forms, mitred solids against OCCT's own
Booleans and distances."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps

from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
from nurbsfold.errors import InputError
from nurbsfold.sheet.offset import SheetOffset, crease_shift, meet, parse_fraction
from nurbsfold.sheet.solid import sheet_solid

R, SWEEP, HEIGHT, H0, THETA = 50.0, 1.2, 60.0, 20.0, np.radians(30.0)


def _volume(shape) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return props.Mass()


@pytest.fixture(scope="module")
def folded_cylinder():
    """A circular cylinder (radius R, axis z) folded by the mirror plane z = H0 + x·tan θ."""
    cyl = DevelopablePatch.cylinder(NurbsCurve.circular_arc([0, 0, 0], R, 0.0, SWEEP), [0, 0, HEIGHT])
    return mirror_fold(FoldedModel.from_patches([cyl]), [([0, 0, H0], [-np.sin(THETA), 0, np.cos(THETA)])])


@pytest.fixture(scope="module")
def folded_plane():
    """A flat sheet folded by a mirror plane oblique to its rulings (by about 90.3°)."""
    flat = DevelopablePatch.plane_region(NurbsCurve.line([0, 0, 0], [40, 0, 0]), NurbsCurve.line([0, 30, 0], [40, 30, 0]))
    return mirror_fold(FoldedModel.from_patches([flat]), [([0, 10, 0], [0.1, 1, -1])])


def _cylinder_crease_height(t, d):
    """Closed form: the height on the ruling at angle t of the cylinder's offset by d (radius R + d)
    where it meets the other panel's offset, the mirror image of the cylinder of radius R − d (the
    sheet normal flips under the reflection).  With σ the signed distance to the mirror plane,
    |(X − 2σn)_xy| = R − d gives σ = (√((R−d)² − (R+d)² sin² t) − (R+d) cos t) / (2 sin θ), and
    z = H0 + (σ + (R+d) cos t · sin θ) / cos θ.

    Where the mirror image X − 2σn falls past the sheet's end rulings (angle 0 or SWEEP), the other
    panel goes on by its tangent plane there (nurbsfold.sheet.continuation): the mirror image of
    the plane x cos tₑ + y sin tₑ = R − d, which gives σ = (R − d − (R+d) cos(t − tₑ)) / (2 sin θ cos tₑ)."""
    c = (R + d) * np.cos(t)
    sigma = (np.sqrt((R - d) ** 2 - ((R + d) * np.sin(t)) ** 2) - c) / (2 * np.sin(THETA))
    mirrored = np.arctan2((R + d) * np.sin(t), c + 2 * sigma * np.sin(THETA))    # the image's angle (y stays)
    for end, past in ((0.0, mirrored < 0), (SWEEP, mirrored > SWEEP)):
        plane = (R - d - (R + d) * np.cos(t - end)) / (2 * np.sin(THETA) * np.cos(end))
        sigma = np.where(past, plane, sigma)
    return H0 + (sigma + c * np.sin(THETA)) / np.cos(THETA)


@pytest.mark.parametrize("d", [-0.5, 0.5, 1.0])
def test_cylinder_offset_crease_is_its_closed_form(folded_cylinder, d):
    crease = folded_cylinder.creases[0]
    a, b = crease.panels
    u = np.linspace(*a.domain, 41)
    found = meet(a, b, d, u)
    t = np.arctan2(found.points[:, 1], found.points[:, 0])
    assert np.abs(np.hypot(found.points[:, 0], found.points[:, 1]) - (R + d)).max() < 1e-9
    assert np.abs(found.points[:, 2] - _cylinder_crease_height(t, d)).max() < 1e-9
    # the shift along the rulings in the pattern: against the designed crease (d = 0) on the same rulings
    shift = crease_shift(crease, d)
    uu = np.linspace(*a.domain, 97)
    x = a.points3d(uu, np.zeros_like(uu))
    tt = np.arctan2(x[:, 1], x[:, 0])
    expected = np.abs(_cylinder_crease_height(tt, d) - _cylinder_crease_height(tt, 0.0))
    assert abs(shift["panel_a"]["max_mm"] - expected.max()) < 1e-9
    assert abs(shift["panel_a"]["mean_mm"] - expected.mean()) < 1e-9
    assert shift["panel_a"]["max_mm"] > 0.1 * abs(d)          # it does move

def test_seeded_meeting_finds_the_same_roots_in_fewer_steps(folded_cylinder):
    """A Meeting started from the roots and slopes another one found (shared Meetings) lands on
    the closed form as a fresh meet does, with fewer evaluations of the other panel."""
    from nurbsfold.sheet import offset

    a, b = folded_cylinder.creases[0].panels
    d, u = 0.5, np.linspace(*a.domain, 41)
    known = offset.Meetings()
    offset.Meeting(a, b, d, known=known)(np.linspace(*a.domain, 9))        # another fit's samples
    calls = {"fresh": 0, "seeded": 0}
    rulings = offset.offset_rulings

    def counted(key):
        def wrapped(panel, *args, **kw):
            calls[key] += panel is b
            return rulings(panel, *args, **kw)
        return wrapped

    try:
        offset.offset_rulings = counted("fresh")
        fresh = meet(a, b, d, u)
        offset.offset_rulings = counted("seeded")
        seeded = offset.Meeting(a, b, d, known=known).meet(u)
    finally:
        offset.offset_rulings = rulings
    t = np.arctan2(seeded.points[:, 1], seeded.points[:, 0])
    assert np.abs(seeded.points[:, 2] - _cylinder_crease_height(t, d)).max() < 1e-9
    assert np.abs(seeded.u_other - fresh.u_other).max() < 1e-13 * (a.domain[1] - a.domain[0])
    assert calls["seeded"] < calls["fresh"], calls


@pytest.mark.parametrize("d", [-0.7, 0.3])
def test_plane_fold_shift_is_d_tan_half_angle(folded_plane, d):
    crease = folded_plane.creases[0]
    n = np.array([0.1, 1, -1]) / np.linalg.norm([0.1, 1, -1])
    z = np.array([0.0, 0.0, 1.0])
    n_b = -(z - 2 * np.dot(z, n) * n)                   # the reflected panel's sheet normal
    rho = np.arccos(np.dot(z, n_b))
    along = np.cross(n, z)
    sin_psi = np.linalg.norm(np.cross(along / np.linalg.norm(along), [0, 1, 0]))
    expected = abs(d) * np.tan(rho / 2) / sin_psi
    shift = crease_shift(crease, d)
    for side in ("panel_a", "panel_b"):
        assert abs(shift[side]["max_mm"] - expected) < 1e-9
        assert abs(shift[side]["mean_mm"] - expected) < 1e-9


def test_sheet_offset_places_the_faces():
    assert (SheetOffset(2.0, "inner").inner, SheetOffset(2.0, "inner").outer) == (0.0, 2.0)
    assert (SheetOffset(2.0, "outer").inner, SheetOffset(2.0, "outer").outer) == (-2.0, 0.0)
    assert SheetOffset(1.0, 0.25, neutral="mid").reference == 0.25
    assert parse_fraction(" Outer ") == 1.0
    for bad in ("1.5", -0.1, "side", None, True):
        with pytest.raises(InputError, match="offset"):
            parse_fraction(bad)


@pytest.fixture(scope="module", params=["mid", "inner"])
def cylinder_solid(request, folded_cylinder):
    return request.param, sheet_solid(folded_cylinder, 1.0, offset=request.param).handed_out()  # build123d


@pytest.mark.parametrize("cylinder_solid", ["mid", pytest.param("inner", marks=pytest.mark.slow)], indirect=True)
def test_mitred_panels_touch_without_overlap(folded_cylinder, cylinder_solid):
    """OCCT's Boolean common of the two mitred panel solids (about 10 s each on this machine: the
    inner sheet's is a slow run; the placement of both is checked by the next test)."""
    _, solid = cylinder_solid
    a, b = (folded_cylinder.panels.index(p) for p in folded_cylinder.creases[0].panels)
    sa, sb = solid.parts[a].wrapped, solid.parts[b].wrapped
    common = BRepAlgoAPI_Common(sa, sb)
    assert common.IsDone()
    assert abs(_volume(common.Shape())) <= 1e-9 * min(_volume(sa), _volume(sb))
    dist = BRepExtrema_DistShapeShape(sa, sb)
    assert dist.IsDone() and dist.Value() < 1e-9


def test_solid_lies_between_the_offsets(folded_cylinder, cylinder_solid):
    """The lower panel's solid: its vertices lie on the cylinders of radius R − K·T and R + (1 − K)·T."""
    k = parse_fraction(cylinder_solid[0])
    part = cylinder_solid[1].parts[folded_cylinder.panels.index(folded_cylinder.creases[0].panels[0])]
    radii = [np.hypot(v.X, v.Y) for v in part.vertices()]
    radii = np.array(radii)
    inner, outer = R - k * 1.0, R + (1 - k) * 1.0
    assert np.all(np.minimum(np.abs(radii - inner), np.abs(radii - outer)) < 1e-6)
    assert np.abs(radii - inner).min() < 1e-6 and np.abs(radii - outer).min() < 1e-6


# ------------------------------------------------------------------ the pattern of the reference surface
def _strain_on_reference(model, d):
    from nurbsfold.sheet.reference import ReferencePattern

    return ReferencePattern(model, d)


@pytest.mark.parametrize("d", [0.5, -0.5])
def test_reference_pattern_is_isometric_and_keeps_crease_lengths(folded_cylinder, d):
    from nurbsfold.geometry.strain import interior_samples, metric_strain
    from nurbsfold.sheet.offset import offset_points

    ref = _strain_on_reference(folded_cylinder, d)
    assert ref.isometry() <= 1e-12
    # independent of the closed-form derivatives: central differences of the exact offset points
    for panel in folded_cylinder.panels:
        u, du = interior_samples(panel.basis.breakpoints, 12)
        dev = ref.developments[id(panel)]
        v = np.linspace(0.3, 0.7, 3)
        strain = metric_strain(lambda uu, vv: offset_points(panel, uu, vv, d), dev.points, u, v, du)
        assert strain < 1e-9
    # the crease's length: in 3D on the offset (a fine polyline, Richardson-extrapolated) and in the pattern
    crease = folded_cylinder.creases[0]
    a, b = crease.panels

    def polyline(n):
        pts = meet(a, b, d, np.linspace(*a.domain, n)).points
        return np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()

    length3d = (4 * polyline(4001) - polyline(2001)) / 3
    curve = ref.crease_curve(crease)
    assert abs(curve.length() - length3d) < 1e-8 * length3d
    # the pattern draws the crease where the offsets meet, not where the designed one is
    design = crease.curve2d
    assert abs(curve.length() - design.length()) > 0.1 * abs(d)


def test_reference_pattern_of_a_plane_fold_closes_and_moves_by_the_closed_form(folded_plane):
    d = 0.4
    ref = _strain_on_reference(folded_plane, d)
    assert max(ref.crease_gaps.values()) < 1e-12
    pattern = folded_plane.flat_pattern(reference=ref)
    creases = [c for c in pattern.curves if c.layer in ("MOUNTAIN", "VALLEY")]
    outline = [c for c in pattern.curves if c.layer == "OUTLINE"]
    assert len(creases) == 1 and outline
    # the crease in the pattern is a straight line parallel to the designed one, moved across it by d·tan(ρ/2)
    rho = abs(folded_plane.creases[0].fold_angle([0.5])[0])
    design = folded_plane.flat_pattern().curves
    old = [c for c in design if c.layer in ("MOUNTAIN", "VALLEY")][0].curve
    new = creases[0].curve
    t = np.linspace(*new.domain, 7)
    p, q = old(np.array(old.domain)), new(t)
    direction = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    normal = np.array([-direction[1], direction[0]])
    across = (q - p[0]) @ normal
    assert np.abs(across - across[0]).max() < 1e-9
    assert abs(abs(across[0]) - d * np.tan(rho / 2)) < 1e-9


# ------------------------------------------------------------------------------- the command line
def test_cli_offset_and_neutral_reported(tmp_path):
    import json
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    import wave_sheet

    from nurbsfold.cli import main

    step = wave_sheet.write_sheet(tmp_path)
    out = tmp_path / "out"
    argv = ["mirror", str(step), "-o", str(out), "--thickness", "1.5", "--offset", "inner", "--neutral", "mid",
            "--plane", "0,0,90,0,0.8,1", "-q"]
    assert main(argv) == 0
    report = json.loads((out / "wave.json").read_text())
    solid = report["solid"]
    assert (solid["offset_k"], solid["inner_offset_mm"], solid["outer_offset_mm"]) == (0.0, 0.0, 1.5)
    assert len(solid["crease_shift"]) == len(report["metrics"]["creases"]) >= 1
    for entry in solid["crease_shift"]:
        assert entry["inner"]["max_mm"] == 0.0                       # the designed surface is the inner face
        assert entry["outer"]["max_mm"] > entry["reference"]["max_mm"] > 0
    assert report["pattern_reference"]["offset_mm"] == 0.75
    assert report["pattern_reference"]["isometry"] <= 1e-12


def test_cli_bad_offset_one_line_exit_2(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "nurbsfold", "tripod", "--offset", "middle", "-o", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "--offset" in proc.stderr and "middle" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_plane_cut_of_a_mitre_holds_its_corner_in_one_knot():
    """A plane cutting a mitre across a C0 line of it (where a panel goes on past its end
    ruling): the cut has a corner there, and its fit a knot at it, exact to rounding in 2 spans.
    The mitre joins two polylines kinked at u = 1; the plane x = 1.2 cuts it in
    (1.2, max(0, 0.2 − w/2), w), cornered at w = 0.4."""
    from nurbsfold.sheet.mitre import _plane_cut, curve_kinks

    g_in = NurbsCurve(1, [0, 0, 1, 2, 2], np.array([[0, 0, 0], [1, 0, 0], [2, 1, 0]], float))
    g_out = NurbsCurve(1, [0, 0, 1, 2, 2], np.array([[0.5, 0, 1], [1.5, 0, 1], [2.5, 1, 1]], float))

    def on_mitre(u, w):
        return (1 - w)[:, None] * g_in(u) + w[:, None] * g_out(u)

    cut = _plane_cut(on_mitre, np.array([1.2, 0, 0]), np.array([1.0, 0, 0]), (1.2, 0.7), 1e-9, "test",
                     curve_kinks(g_in))
    w = np.linspace(0, 1, 1001)
    exact = np.stack([np.full_like(w, 1.2), np.maximum(0, 0.2 - w / 2), w], axis=1)
    assert np.abs(cut(w) - exact).max() < 1e-12
    assert np.unique(cut.knots).tolist() == pytest.approx([0.0, 0.4, 1.0], abs=1e-12)
