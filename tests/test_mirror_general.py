"""Method (c) in general position: planes that enter and leave panels through their bounding
curves, cut a panel in separate pieces, pass through a corner or end on an earlier crease.

Oracles: closed forms of the plane sections of circular cylinders (where the crease meets a
boundary), the plane equation for every crease, and the corners of the panels around a vertex of
the pattern seen from each of them in 3D and in the flat pattern.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import circular_cylinder
from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.errors import GeometryError
from nurbsfold.methods.mirror import mirror_fold
from nurbsfold.sheet.model import FoldedModel

R, H = 10.0, 60.0        # the wall: radius, height; x = R cos θ, y = R sin θ, θ in [0, π/2]


def _wall():
    return FoldedModel.from_patches([circular_cylinder(R, np.pi / 2, H)])


def _angle(x):
    return np.arctan2(x[..., 1], x[..., 0])


def _heights(points, plane):
    o, n = (np.asarray(a, float) for a in plane)
    return (np.asarray(points) - o) @ (n / np.linalg.norm(n))


def _check_creases(model, planes, tol=1e-12):
    """Every crease lies in the plane that made it (moved as the later planes moved it)."""
    size = model.size
    for crease in model.creases:
        cut = crease.cut
        u = np.linspace(*crease.domain, 201)
        made = cut.motion(cut.curve3d(u))           # where the plane cut it
        assert np.abs(_heights(made, (cut.origin, cut.normal))).max() <= tol * size, crease.name
        assert np.abs(made - cut.motion(crease.patch.points(u, cut(u)))).max() <= tol * size
        np.testing.assert_allclose(crease.curve3d(u), crease.points3d(u), rtol=0, atol=tol * size)
        gap = np.linalg.norm(crease.points2d(u, 0) - crease.points2d(u, 1), axis=1).max()
        assert gap <= tol * size, crease.name


def _corners(model):
    """Every panel's four corners: (name, 3D points (4, 3), 2D points (4, 2))."""
    out = []
    for p in model.panels:
        u0, u1 = p.domain
        uu, ss = np.array([u0, u0, u1, u1]), np.array([0.0, 1.0, 0.0, 1.0])
        out.append((p.name, p.points3d(uu, ss), p.points2d(uu, ss)))
    return out


def test_a_plane_entering_through_a_boundary_curve():
    """x + 0.1 (z − 30) = 0 meets the wall's bottom edge z = 0 at x = 3 (θ = acos 0.3) and its end
    ruling θ = π/2 at z = 30: the wall is split at that ruling, the crease runs from there to the end."""
    plane = ([0, 0, 30.0], [1, 0, 0.1])
    model = mirror_fold(_wall(), [plane])
    names = sorted(p.name for p in model.panels)
    assert names == ["patch 0.1.1", "patch 0.1.2a", "patch 0.1.2b"]
    (crease,) = model.creases
    u0, u1 = crease.domain
    start, end = crease.points3d([u0, u1])
    assert abs(_angle(start) - np.arccos(0.3)) <= 1e-15 and abs(start[2]) <= 1e-13
    assert abs(_angle(end) - np.pi / 2) <= 1e-15 and abs(end[2] - 30.0) <= 1e-13
    whole = next(p for p in model.panels if p.name == "patch 0.1.1")
    assert whole.domain == (0.0, u0) and whole.motion.orientation == -1      # beyond: reflected
    _check_creases(model, [plane])
    m = model.metrics(samples=16)
    assert m.isometry <= 1e-12 and m.crease_gap <= 1e-12 and m.developability <= 1e-10
    outline = [c.name for c in model.flat_pattern(rulings=0).curves if c.layer == "OUTLINE"]
    assert "patch 0.1.1 end ruling" not in outline and "patch 0.1.2a start ruling" not in outline


def test_a_plane_cutting_a_wave_in_separate_pieces():
    """A wall over y = 4 sin x (x in [0, 4π]) sliced by y = 2 + 0.05 z: four separate creases, on
    both flanks of each crest, from the bottom edge to the top; the crests are reflected."""
    x = np.linspace(0, 4 * np.pi, 65)
    wave = NurbsCurve.interpolate(x / x[-1], np.stack([x, 4 * np.sin(x), 0 * x], axis=1))
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(wave, [0, 0, 20.0])])
    plane = ([0, 2.0, 0], [0, 1.0, -0.05])
    model = mirror_fold(sheet, [plane])
    labels = sorted({c.name.split(" on ")[0] for c in model.creases})
    assert labels == ["crease 1.1", "crease 1.2", "crease 1.3", "crease 1.4"]
    reflected = [p for p in model.panels if p.motion.orientation < 0]
    assert len(reflected) == 6                  # per crest: two crease pieces and the part between
    for crease in model.creases:               # from z = 0 (y = 2) to z = 20 (y = 3), on the wave
        a, b = crease.points3d(np.array(crease.domain))
        assert {round(a[2], 9), round(b[2], 9)} == {0.0, 20.0}
        ends = np.array([a, b])
        np.testing.assert_allclose(ends[:, 1], 2.0 + 0.05 * ends[:, 2], atol=1e-12)
    _check_creases(model, [plane])
    assert model.metrics(samples=16).isometry <= 1e-12


def test_a_crease_from_a_corner():
    """A plane through the corner (R, 0, 0) that crosses every other ruling: the panel below the
    crease narrows to that corner; its face has no edge there."""
    plane = ([R, 0, 0], [1, 0, 0.2])
    model = mirror_fold(_wall(), [plane])
    (crease,) = model.creases
    np.testing.assert_allclose(crease.points3d([0.0])[0], [R, 0, 0], atol=1e-13)
    edges = sorted(len(p.face().edges()) for p in model.panels)
    assert edges == [3, 4]                      # the narrowing panel has no edge at the corner
    assert _occ.is_valid(model.shell())
    _check_creases(model, [plane])


def test_a_second_plane_crossing_the_first_crease_meets_it_at_a_vertex():
    """Plane 2 cuts across crease 1 (and across the panels on both sides of it): the creases meet
    at one point of the pattern, where the panels around it meet without gaps in 3D and in 2D."""
    planes = [([0, 0, 30.0], [1, 0, 0.1]), ([0, 0, 15.0], [0, -0.2, 1.0])]
    model = mirror_fold(_wall(), planes, check_collisions=False)
    size = model.size
    _check_creases(model, planes)
    first = [c for c in model.creases if c.name.startswith("crease 1 ")]
    second = [c for c in model.creases if c.name.startswith("crease 2 ")]
    assert len(first) == 2 and len(second) == 3
    # the vertex: where plane 2 splits crease 1, on both planes
    u = first[0].domain[1]
    assert first[1].domain[0] == u
    vertex = first[0].points3d([u])[0]
    o2, n2 = (np.asarray(a, float) for a in planes[1])
    assert abs(_heights(vertex, planes[1])) <= 1e-12 * size
    flat = first[0].points2d([u])[0]
    meeting = []
    for name, x3, x2 in _corners(model):
        near = np.linalg.norm(x3 - vertex, axis=1) <= 1e-6 * size
        if near.any():
            meeting.append(name)
            assert np.linalg.norm(x3[near] - vertex, axis=1).max() <= 1e-12 * size, name
            assert np.linalg.norm(x2[near] - flat, axis=1).max() <= 1e-12 * size, name
    assert len(meeting) >= 4, meeting           # two creases through one point: four panels at least
    # every pair of panels sharing an edge point meets there without gap, in 3D and in the pattern
    pts3 = np.concatenate([c[1] for c in _corners(model)])
    pts2 = np.concatenate([c[2] for c in _corners(model)])
    d3 = np.linalg.norm(pts3[:, None] - pts3[None], axis=2)
    d2 = np.linalg.norm(pts2[:, None] - pts2[None], axis=2)
    same = d3 <= 1e-6 * size
    assert d3[same].max() <= 1e-12 * size and d2[same].max() <= 1e-12 * size
    m = model.metrics(samples=16)
    assert m.isometry <= 1e-12 and m.crease_gap <= 1e-12


@pytest.mark.parametrize("plane, match", [
    (([R, 0, 0], [-1, 0, 1.0]), r"plane 1 .* only touches the sheet \(at ruling u=0 of 'patch 0'\)"),
    (([0, 0, 30.0], [0.3, 0.2, 1.0]), None),                   # a cut across every ruling still works
])
def test_touching_and_plain_cuts(plane, match):
    if match:
        with pytest.raises(GeometryError, match=match):
            mirror_fold(_wall(), [plane])
    else:
        model = mirror_fold(_wall(), [plane])
        assert [c.name for c in model.creases] == ["crease 1 on patch 0"]
        assert sorted(p.name for p in model.panels) == ["patch 0.1a", "patch 0.1b"]


# ------------------------------------------------------------------ trimming by a plane
def test_trim_keeps_the_near_side_exactly():
    """An oblique plane trims the wall: the new edge lies in the plane, the kept area is the
    closed form ∫ z(θ) R dθ with z = z0 − s·R cos θ, and a second trim by a vertical plane
    through a ruling ends the wall on that ruling (cos θ = 1/2), exactly."""
    from nurbsfold.methods.mirror.trimming import trim

    wall = _wall()
    z0, slope = 40.0, 0.3
    n = np.array([slope, 0.0, 1.0])
    cut = trim(wall, [0, 0, z0], n)
    (panel,) = cut.panels
    u = np.linspace(*panel.domain, 201)
    edge = panel.points3d(u, np.ones_like(u))
    assert np.abs(_heights(edge, ([0, 0, z0], n))).max() <= 1e-12 * cut.size
    assert np.all(_heights(panel.points3d(u, np.full_like(u, 0.5)), ([0, 0, z0], n)) < 0)
    # the flat panel's area (shoelace of its outline, dense) against the closed form
    lower, upper = panel.points2d(u, np.zeros_like(u)), panel.points2d(u[::-1], np.ones_like(u))
    loop = np.vstack([lower, upper])
    area = 0.5 * abs(np.dot(loop[:, 0], np.roll(loop[:, 1], -1)) - np.dot(loop[:, 1], np.roll(loop[:, 0], -1)))
    exact = R * (z0 * np.pi / 2 - slope * R)
    assert area == pytest.approx(exact, rel=1e-6)
    ended = trim(cut, [R / 2, 0, 0], [1.0, 0, 0])          # x > R/2 cut away: θ > 60 deg kept
    (piece,) = ended.panels
    start = piece.points3d([piece.domain[0]] * 2, [0.0, 0.5])
    assert np.abs(start[:, 0] - R / 2).max() <= 1e-12 * R
    assert "start" in ended.outline_edges(piece)           # the ruling it ends on is outline


def test_trim_refusals():
    from nurbsfold.methods.mirror.trimming import trim

    with pytest.raises(GeometryError, match="misses the sheet"):
        trim(_wall(), [0, 0, 100.0], [0, 0, 1.0])
    with pytest.raises(GeometryError, match="takes the whole sheet"):
        trim(_wall(), [0, 0, -1.0], [0, 0, 1.0])
