"""Method (c), mirror reflection: creases in their planes, isometry, fold angles, M/V, OCCT oracles."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from OCP.BRep import BRep_Tool
from OCP.BRepAlgoAPI import BRepAlgoAPI_Section
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.Geom import Geom_Plane
from OCP.GeomAPI import GeomAPI_IntSS, GeomAPI_ProjectPointOnCurve
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_EDGE
from OCP.gp import gp_Dir, gp_Pln, gp_Pnt

from conftest import circular_cone, circular_cylinder, tangent_patch
from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.errors import GeometryError, InputError
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


def _plane_through(patch, v: float, tilt: float):
    """A plane through points at v − tilt, v, v + tilt on the rulings u = start, mid, end, with
    its normal along the rulings (so it reflects the v > crease side)."""
    u0, u1 = patch.domain
    a, b, c = patch.points([u0, (u0 + u1) / 2, u1], [v - tilt, v, v + tilt])
    n = np.cross(b - a, c - a)
    e = patch.rulings([(u0 + u1) / 2])[1][0][0]
    return b, n * np.sign(n @ e)


def _config(name: str):
    """(patch, [plane 1, plane 2]): plane 1 reflects the v = 0 end, plane 2 the v = 1 end."""
    if name == "cylinder":
        return circular_cylinder(10.0, np.pi / 2, 60.0), [([0, 0, 10.0], [0.2, 0.2, -1.0]),   # folds apart
                                                          ([0, 0, 50.0], [0.25, 0.15, 1.0])]
    if name == "cone":   # apex (0, 0, 8); the patch spans z in [0, 4.8]
        return circular_cone(6.0, 8.0, 1.5, 0.6), [([0, 0, 1.0], [0.05, 0.05, -1.0]),
                                                   ([0, 0, 3.6], [0.1, 0.05, 1.0])]
    # the tangent developable of a helix, through OCCT (kind "general", developed by the ODE)
    patch = DevelopablePatch.from_face(tangent_patch(samples=9, t_end=1.0).to_face())
    o1, n1 = _plane_through(patch, 0.3, 0.1)
    return patch, [(o1, -n1), _plane_through(patch, 0.7, -0.1)]


CONFIGS = ["cylinder", "cone", "general"]


def _fold(name: str, planes: int):
    patch, pl = _config(name)
    model = mirror_fold(FoldedModel.from_patches([patch]), pl[:planes])
    return patch, pl, model


def _unit(n):
    n = np.asarray(n, float)
    return n / np.linalg.norm(n)


def _height(x, plane):
    o, n = plane
    return (np.asarray(x) - np.asarray(o, float)) @ _unit(n)


def test_general_config_is_general():
    assert _config("general")[0].kind == "general"
    assert _config("cone")[0].kind == "cone"


@pytest.mark.parametrize("planes", [1, 2])
@pytest.mark.parametrize("name", CONFIGS)
def test_metrics_and_topology(name, planes):
    patch, _, model = _fold(name, planes)
    assert len(model.panels) == planes + 1 and len(model.creases) == planes
    m = model.metrics()
    assert m.isometry <= 1e-10
    assert m.developability <= 1e-10
    assert m.crease_gap <= 1e-12              # one development, both sides see the same crease
    assert m.crease_length_mismatch <= 1e-9
    assert all(c["planarity"] <= 1e-12 for c in m.creases)


@pytest.mark.parametrize("name", CONFIGS)
def test_crease_lies_in_its_plane_and_on_the_patch(name):
    patch, planes, model = _fold(name, 1)
    crease, size = model.creases[0], model.size
    curve = crease.curve3d
    u = np.linspace(*patch.domain, 2001)
    assert np.abs(_height(curve(u), planes[0])).max() <= 1e-12 * size
    assert np.abs(_height(curve.poles, planes[0])).max() <= 1e-12 * size
    # the exact crease NURBS is the patch at v*(u) = n·(o − p) / n·e
    o, n = np.asarray(planes[0][0], float), _unit(planes[0][1])
    (p,), (e,) = patch.rulings(u)
    v_star = ((o - p) @ n) / (e @ n)
    np.testing.assert_allclose(crease.cut(u), v_star, rtol=0, atol=1e-13)
    assert np.all((v_star > 0) & (v_star < 1))
    np.testing.assert_allclose(crease.cut.curve3d(u), patch.points(u, v_star), rtol=0, atol=1e-12 * size)
    np.testing.assert_allclose(curve(u), crease.points3d(u), rtol=0, atol=1e-12 * size)


@pytest.mark.parametrize("name", CONFIGS)
def test_two_planes_each_crease_in_its_plane(name):
    patch, planes, model = _fold(name, 2)
    first, second = model.creases
    # plane 2 moves only the far end: crease 1's panels keep the motions plane 1 gave them
    one = _fold(name, 1)[2]
    for a, b in zip(first.panels, one.creases[0].panels):
        np.testing.assert_allclose(a.motion.matrix, b.motion.matrix, atol=1e-15)
    u = np.linspace(*patch.domain, 501)
    for crease, plane in zip((first, second), planes):
        assert np.abs(_height(crease.curve3d(u), plane)).max() <= 1e-12 * model.size
        assert np.abs(_height(crease.curve3d.poles, plane)).max() <= 1e-12 * model.size
        # the sheet is continuous across the crease
        np.testing.assert_allclose(crease.panels[0].points3d(u, np.ones_like(u)),
                                   crease.panels[1].points3d(u, np.zeros_like(u)), atol=1e-12 * model.size)


def _occ_plane(plane):
    o, n = plane
    return gp_Pln(gp_Pnt(*map(float, o)), gp_Dir(*map(float, _unit(n))))


@pytest.mark.parametrize("name", CONFIGS)
def test_crease_agrees_with_the_occt_section(name):
    # B-rep level: BRepAlgoAPI_Section approximates the intersection within its edge tolerance
    patch, planes, model = _fold(name, 1)
    crease = model.creases[0]
    sec = BRepAlgoAPI_Section(_occ.common._ts(patch.to_face()), _occ_plane(planes[0]))
    sec.Build()
    assert sec.IsDone()
    section = sec.Shape()
    edges = _occ.common._sub_shapes(section, TopAbs_EDGE)
    assert len(edges) == 1
    tolerance = BRep_Tool.Tolerance_s(edges[0])            # 5e-6 here
    props = GProp_GProps()
    BRepGProp.LinearProperties_s(section, props)
    assert props.Mass() == pytest.approx(crease.curve3d.length(), rel=1e-6)
    worst = 0.0
    for x in crease.cut.curve3d(np.linspace(*patch.domain, 41)):
        dist = BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*x)).Vertex(), section)
        assert dist.IsDone()
        worst = max(worst, dist.Value())
    assert worst <= 2 * tolerance


@pytest.mark.parametrize("name", CONFIGS)
def test_crease_agrees_with_the_occt_surface_intersection(name):
    # geometry level: GeomAPI_IntSS of the B-spline surface and the plane, both ways
    patch, planes, model = _fold(name, 1)
    exact = model.creases[0].cut.curve3d
    weights = None if patch.p.weights is None else np.stack([patch.p.weights] * 2, 1)
    surface = _occ.surface_to_occ(patch.poles, weights, patch.p.knots, [0, 0, 1, 1], patch.p.degree, 1)
    inter = GeomAPI_IntSS(surface, Geom_Plane(_occ_plane(planes[0])), 1e-10)
    assert inter.IsDone() and inter.NbLines() == 1
    occ_curve, exact_occ = inter.Line(1), _occ.curve_to_occ(exact)
    ours_to_occ = [GeomAPI_ProjectPointOnCurve(gp_Pnt(*x), occ_curve).LowerDistance()
                   for x in exact(np.linspace(*patch.domain, 41))]
    t0, t1 = occ_curve.FirstParameter(), occ_curve.LastParameter()
    occ_to_ours = [GeomAPI_ProjectPointOnCurve(occ_curve.Value(float(t)), exact_occ).LowerDistance()
                   for t in np.linspace(t0, t1, 41)]
    assert max(ours_to_occ) <= 1e-7 * model.size       # ~5e-8 measured (OCCT approximates)
    assert max(occ_to_ours) <= 1e-7 * model.size


@pytest.mark.parametrize("name", CONFIGS)
def test_reflected_panel_is_the_mirror_image(name):
    patch, planes, model = _fold(name, 1)
    o, n = np.asarray(planes[0][0], float), _unit(planes[0][1])
    kept, moved = sorted(model.panels, key=lambda p: -p.motion.orientation)
    assert kept.motion.is_identity and moved.motion.orientation == -1
    uu, ss = np.meshgrid(np.linspace(*patch.domain, 31), np.linspace(0, 1, 7), indexing="ij")
    x = patch.points(uu, moved.v(uu, ss))
    mirrored = x - 2 * ((x - o) @ n)[..., None] * n
    np.testing.assert_allclose(moved.points3d(uu, ss), mirrored, atol=1e-12 * model.size)
    np.testing.assert_allclose(kept.points3d(uu, ss), patch.points(uu, kept.v(uu, ss)), atol=0)
    # the original of the moved panel lay beyond the plane; now both panels are on the near side
    assert np.all((x - o) @ n >= -1e-12 * model.size)
    for panel in (kept, moved):
        assert np.all(_height(panel.points3d(uu, ss), planes[0]) <= 1e-12 * model.size)
    # sheet normals of the moved panel: mirrored and flipped (the sheet's +z side is kept)
    u = uu[:, 0]
    m = np.eye(3) - 2 * np.outer(n, n)
    np.testing.assert_allclose(moved.normals(u), -patch.normals(u) @ m.T, atol=1e-14)


@pytest.mark.parametrize("planes", [1, 2])
@pytest.mark.parametrize("name", CONFIGS)
def test_fold_angle_is_twice_the_plane_angle(name, planes):
    patch, pl, model = _fold(name, planes)
    u = np.linspace(*patch.domain, 101)
    for crease, (o, n) in zip(model.creases, pl):
        ns = crease.panels[0].normals(u)              # either side: |n_S·n_Π| is mirror-invariant
        gamma = np.arccos(np.abs(ns @ _unit(n)))
        np.testing.assert_allclose(np.abs(crease.fold_angle(u)), 2 * gamma, rtol=0, atol=1e-9)
        # the angle between the two panels' sheet normals, measured independently
        na, nb = crease.panels[0].normals(u), crease.panels[1].normals(u)
        between = np.arctan2(np.linalg.norm(np.cross(na, nb), axis=1), np.einsum("ij,ij->i", na, nb))
        np.testing.assert_allclose(np.abs(crease.fold_angle(u)), between, rtol=0, atol=1e-12)


def _flat_strip(reverse: bool = False):
    p = NurbsCurve.line([0, 0, 0], [10, 0, 0])
    q = NurbsCurve.line([0, 10, 0], [10, 10, 0])
    if reverse:
        p, q = p.reversed(), q.reversed()
    return DevelopablePatch.ruled(p, q)


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("nz, up", [(-1.0, True), (1.0, False)])
def test_mountain_valley_of_a_flat_strip(nz, up, reverse):
    # a 45° plane through y = 5 folds the y > 5 half by 90°, up (z > 0) or down
    strip = _flat_strip(reverse)
    sheet_normal = strip.normals([0.5])[0]
    np.testing.assert_allclose(sheet_normal, [0, 0, -1.0 if reverse else 1.0], atol=1e-15)
    model = mirror_fold(FoldedModel.from_patches([strip]), [([0, 5, 0], [0, 1, nz])])
    crease = model.creases[0]
    moved = next(p for p in model.panels if p.motion.orientation < 0)
    tip = moved.points3d([0.5], [0.5])[0]
    assert (tip[2] > 0) == up
    # the sheet's normal side closes up (valley) when the flap rises on that side
    valley = up == (sheet_normal[2] > 0)
    assert crease.assignment == ("V" if valley else "M")
    np.testing.assert_allclose(crease.fold_angle(np.linspace(0, 1, 9)), (1 if valley else -1) * np.pi / 2,
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", CONFIGS)
def test_rulings_straight_in_the_pattern_mirrored_in_space(name):
    patch, planes, model = _fold(name, 1)
    crease = model.creases[0]
    a, b = crease.panels
    u = np.linspace(*patch.domain, 61)
    s = np.ones_like(u)
    # 2D: the ruling of panel a and that of panel b are one straight line through the crease
    pa, c2, pb = a.points2d(u, 0 * s), crease.points2d(u), b.points2d(u, s)
    da, db = c2 - pa, pb - c2
    cross = da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]
    assert np.abs(cross).max() <= 1e-12 * np.linalg.norm(da, axis=1).max() * np.linalg.norm(db, axis=1).max()
    assert np.all(np.einsum("ij,ij->i", da, db) > 0)
    # 3D: the ruling leaving the crease into b is the mirror image (in the plane) of a's ruling
    n = _unit(planes[0][1])
    m = np.eye(3) - 2 * np.outer(n, n)
    ta = crease.points3d(u) - a.points3d(u, 0 * s)
    tb = b.points3d(u, s) - crease.points3d(u)
    ta /= np.linalg.norm(ta, axis=1)[:, None]
    tb /= np.linalg.norm(tb, axis=1)[:, None]
    np.testing.assert_allclose(tb, ta @ m.T, atol=1e-12)


def _developed_area(panel) -> float:
    """∫∫ det(X̃_u, X̃_v) over the panel: X̃ = p̃ + v ẽ, exact in v, Gauss–Legendre in u with
    Richardson differences for p̃', ẽ' (nodes never within the difference step of a knot)."""
    dev, bp = panel.patch.development, panel.patch.p.breakpoints
    fine = np.concatenate([np.linspace(a, b, 5)[:-1] for a, b in zip(bp[:-1], bp[1:])] + [bp[-1:]])
    half, mid = np.diff(fine)[:, None] / 2, (fine[:-1] + fine[1:])[:, None] / 2
    u, w = (mid + half * _GL_X).ravel(), (half * _GL_W).ravel()
    h = 1e-3 * np.diff(bp).min()       # the outermost Gauss node is 1.3e-3 of a span inside it

    def deriv(k):
        def c(step):
            return (dev.rulings(u + step)[k] - dev.rulings(u - step)[k]) / (2 * step)
        d1, d2, d4 = c(h), c(h / 2), c(h / 4)
        return (16 * (4 * d4 - d2) / 3 - (4 * d2 - d1) / 3) / 15

    _, e = dev.rulings(u)
    dp, de = deriv(0), deriv(1)
    det_a = dp[:, 0] * e[:, 1] - dp[:, 1] * e[:, 0]
    det_b = de[:, 0] * e[:, 1] - de[:, 1] * e[:, 0]
    lo, hi = panel.v(u, np.zeros_like(u)), panel.v(u, np.ones_like(u))
    return float(np.sum(w * (det_a * (hi - lo) + det_b * (hi ** 2 - lo ** 2) / 2)))


@pytest.mark.parametrize("planes", [1, 2])
@pytest.mark.parametrize("name", CONFIGS)
def test_shell_area_equals_flat_pattern_area(name, planes):
    patch, _, model = _fold(name, planes)
    shell = model.shell()
    assert _occ.is_valid(shell)
    flat = sum(_developed_area(p) for p in model.panels)
    assert _occ.area(shell) == pytest.approx(flat, rel=1e-9)
    if name == "cylinder":      # and both equal the closed form R·θ·H
        assert flat == pytest.approx(10.0 * np.pi / 2 * 60.0, rel=1e-12)


# ---------------------------------------------------------------------------- errors
def _cyl_sheet():
    return FoldedModel.from_patches([circular_cylinder(10.0, np.pi / 2, 60.0)])


@pytest.mark.parametrize("planes, error, match", [
    ([([0, 0, 100.0], [0, 0, 1.0])], GeometryError, "misses"),
    ([([0, 0, 100.0], [0, 0, -1.0])], GeometryError, "misses"),     # all beyond: no crease either
    ([([0, 0, 15.0], [0, 0, 1.0]), ([0, 0, 200.0], [0, 0, 1.0])], GeometryError, "plane 2 .*misses"),
    ([([5, 0, 0.0], [1, 0, 0.0])], GeometryError, r"ruling u=1\.0\d+ of 'patch 0' lies in the plane"),
    ([([10.0, 0, 60.0], [1, 0, 1.0])], GeometryError, r"only touches the sheet \(at ruling u=0 of 'patch 0'"),
    ([([0, 0, 0.0], [0, 0, 1.0])], GeometryError, "only touches"),           # the sheet's bottom edge
    ([(np.full(3, 5 * np.sqrt(2)) * [1, 1, 0], [1, 1, 0])], GeometryError,  # tangent along a ruling
     r"ruling u=0\.\d+ of 'patch 0' lies in the plane"),
    ([([0, 0, 30.0], [0, 0, 0.0])], InputError, "zero length"),
    ([([0, 0, np.nan], [0, 0, 1.0])], InputError, "non-finite"),
    ([([0, 0], [0, 0, 1.0])], InputError, "origin, normal"),
    ([], InputError, "at least one"),
])
def test_errors(planes, error, match):
    with pytest.raises(error, match=match):
        mirror_fold(_cyl_sheet(), planes)


# ----------------------------------------------------------------------------- collisions
def _z_fold(s: float):
    """A 100 × 20 mm strip along x folded at x = 30 (the far part turned back and down), then at
    s mm along the turned part so that what is left heads up at 60°.  Returns the two planes and,
    in closed form (everything is extruded along y), whether the last part crosses the first
    (the flat part x in [0, 30], z = 0) — or stops short of it, or passes beyond its end x = 0."""
    n1 = np.array([1.0, 0.0, 0.15])
    d2 = np.array([1.0, 0.0, 0.0]) - 2 * n1[0] * n1 / (n1 @ n1)        # the turned part's direction
    p = np.array([30.0, 0.0, 0.0]) + s * d2
    d3 = np.array([np.cos(np.pi / 3), 0.0, np.sin(np.pi / 3)])
    t = -p[2] / d3[2]                                                   # where it meets z = 0
    crosses = t <= 70.0 - s and 0.0 < p[0] + t * d3[0] < 30.0
    return [([30.0, 0.0, 0.0], list(n1)), (list(p), list(d2 - d3))], crosses


@pytest.mark.parametrize("s, crosses", [(20.0, True), (30.0, True), (40.0, False), (65.0, False)],
                         ids=["crosses", "crosses-further", "passes-beyond-the-end", "stops-short"])
def test_a_sheet_folded_through_itself_is_refused(s, crosses):
    planes, expected = _z_fold(s)
    assert expected == crosses                          # the closed form agrees with the case's name
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(NurbsCurve.line([0, 0, 0], [0, 20, 0]),
                                                                [100.0, 0, 0])])
    if crosses:
        # the flat part is 'patch 0.1a', or its piece 'patch 0.1a.2b' when plane 2 cuts it too
        with pytest.raises(GeometryError, match=r"passes through itself: panels 'patch 0\.1a(\.2b)?' and "
                                                r"'patch 0\.1b\.2b' intersect away from their creases"):
            mirror_fold(sheet, planes)
        model = mirror_fold(sheet, planes, check_collisions=False)
        flat = next(p.name for p in model.panels if p.name.startswith("patch 0.1a") and
                    np.allclose(p.motion.matrix, np.eye(3)) and np.allclose(p.motion.offset, 0))
        assert model.self_intersections() == [(flat, "patch 0.1b.2b")]
    else:
        model = mirror_fold(sheet, planes)
        assert model.self_intersections() == []
    assert model.metrics().isometry <= 1e-9          # the fold itself is exact either way
    # a second oracle, OCCT's exact distance between faces: 0 for the colliding pair, and every
    # pair of panels that share no crease is apart when none collide
    faces = {p.name: p.face().wrapped for p in model.panels}
    apart = [(a.name, b.name) for a, b in itertools.combinations(model.panels, 2)
             if not any({a, b} == set(c.panels) for c in model.creases)]
    for a, b in apart:
        distance = BRepExtrema_DistShapeShape(faces[a], faces[b])
        distance.Perform()
        assert (distance.Value() <= 1e-9) == ((a, b) in model.self_intersections()), (a, b, distance.Value())
