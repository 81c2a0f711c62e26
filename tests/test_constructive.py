"""Method (b), the constructive crease: closed forms, an independent method (c), convergence,
chains and the errors.

Oracles: a planar crease on a circular cylinder made by mirror reflection (method (c), exact NURBS)
must be what (b) finds when asked for the mirror image of the rulings; the cone condition
|γ − A| = |γ̃ − A'| and the cylinder condition (γ − P1)·d = (γ̃ − P1')·d' are re-measured here from
the panels' own 3D and 2D points (the 2D apex taken from the generated panel's development, not
from the construction's record); the model metrics are nurbsfold's but measure other things (first
fundamental forms, OCCT curvature, crease gaps).
"""

from __future__ import annotations

import numpy as np
import pytest

from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.errors import GeometryError, InputError
from nurbsfold.methods.constructive.chain import Step, build_chain
from nurbsfold.methods.constructive.construction import Cone, Cylinder, _check_rulings_do_not_cross, construct
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel
from nurbsfold.sheet.panel import Panel

R, H, SWEEP = 40.0, 60.0, 2.0
APEX = np.array([0.0, 0.0, 130.0])
THROUGH = [(0.2, 0.5), (1.8, 0.55)]
PLANE = (np.array([0.0, 0.0, 30.0]), np.array([0.0, 0.3, 1.0]) / np.linalg.norm([0.0, 0.3, 1.0]))
U = np.linspace(0.0, SWEEP, 4001)


def _sheet() -> FoldedModel:
    arc = NurbsCurve.circular_arc([0, 0, 0], R, 0.0, SWEEP)
    return FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, H])])


@pytest.fixture(scope="module")
def sheet():
    return _sheet()


@pytest.fixture(scope="module")
def cone_step(sheet):
    return construct(sheet.panels[0], Cone(APEX), through=THROUGH)


def _ruling_2d(panel, u):
    e = panel.points2d([u], [1.0])[0] - panel.points2d([u], [0.0])[0]
    return e / np.linalg.norm(e)


def _apex_2d(panel: Panel, crease_side: str) -> np.ndarray:
    """The 2D image of a generated cone's apex, from its own development (the edge opposite the
    crease)."""
    s = 0.0 if crease_side == "upper" else 1.0
    return panel.points2d([panel.domain[0]], [s])[0]


# --------------------------------------------------------------- (b) against (c): closed form
@pytest.mark.parametrize("how", ["through", "tangent"])
def test_cylinder_across_a_planar_crease_is_the_mirror_fold(sheet, how):
    o, n = PLANE
    mirror = mirror_fold(sheet, [PLANE]).creases[0]
    size = mirror_fold(sheet, [PLANE]).size
    z = np.array([0.0, 0.0, 1.0])
    d = z - 2 * np.dot(n, z) * n                      # the mirror image of the ruling direction
    panel = sheet.panels[0]
    u1, u2 = 0.3, 1.7
    p1, p2 = (u1, float(mirror.cut(u1)[0])), (u2, float(mirror.cut(u2)[0]))
    kw = (dict(through=[p1, p2]) if how == "through"
          else dict(tangent=(p1, mirror.curve3d.derivatives([u1], 1)[1][0])))
    c = construct(panel, Cylinder(d, 50.0), **kw)
    dev = np.abs(c.crease.points3d(U) - mirror.points3d(U)).max() / size
    heights = np.abs((c.crease.points3d(U) - o) @ n).max() / size       # and it lies in the plane
    print(f"{how}: (b) vs (c) crease {dev:.2e}, off the plane {heights:.2e}, "
          f"2D direction {c.direction_2d}, isometry {c.isometry_error():.2e}")
    assert dev <= 1e-12 and heights <= 1e-12
    # rulings continue straight across a planar crease: d' is the input's own 2D ruling direction
    assert np.abs(c.direction_2d - _ruling_2d(panel, 1.0)).max() <= 1e-12
    assert c.generated.patch.kind == "cylinder"
    assert abs(abs(np.dot(c.generated.patch.direction, d)) - 1) <= 1e-12
    assert c.isometry_error() <= 1e-12


# ------------------------------------------------------------------ a cone from a cylinder
def test_cone_through_two_points(sheet, cone_step):
    c, panel = cone_step, sheet.panels[0]
    size = sheet.size
    g3, g2 = c.crease.points3d(U), c.crease.points2d(U, 1)      # 2D as the cone places it
    a2 = _apex_2d(c.generated, c.crease.sides[1])
    mismatch = np.abs(np.linalg.norm(g3 - APEX, axis=1) - np.linalg.norm(g2 - a2, axis=1)).max() / size
    print(f"cone: |γ−A| vs |γ̃−A'| {mismatch:.2e}, isometry_error {c.isometry_error():.2e}")
    assert mismatch <= 1e-9 and c.isometry_error() <= 1e-9
    assert np.linalg.norm(a2 - c.apex_2d) <= 1e-9 * size
    assert c.generated.patch.kind == "cone"
    assert np.linalg.norm(c.generated.patch.apex - APEX) <= 1e-9 * size
    for u, v in THROUGH:
        x3 = panel.patch.points([u], [v])[0]
        x2 = panel.points2d([u], [v])[0]
        assert np.linalg.norm(c.crease.points3d([u])[0] - x3) <= 1e-9 * size
        for side in (0, 1):
            assert np.linalg.norm(c.crease.points2d([u], side)[0] - x2) <= 1e-9 * size
    m = FoldedModel([c.input, c.generated], [c.crease]).metrics()
    print(f"cone model: isometry {m.isometry:.2e} developability {m.developability:.2e} gap {m.crease_gap:.2e}")
    assert m.isometry <= 1e-9 and m.developability <= 1e-9 and m.crease_gap <= 1e-9


# -------------------------------------------------------------------------- convergence
def _fit(panel, **kw):
    c = construct(panel, Cone(APEX), through=THROUGH, **kw)
    return c.isometry_error(), len(c.crease.cut.t.knots)


def test_fit_error_follows_the_tolerance(sheet):
    """Looser → tighter tolerance: the error decreases (not strictly while the patch's own spans
    already meet the target) and stays within the target; degree 5 needs fewer knots than 3."""
    panel = sheet.panels[0]
    tolerances = [10.0 ** -k for k in range(2, 13)]
    runs = {(d, t): _fit(panel, tolerance=t, degree=d) for d in (3, 5) for t in tolerances}
    for d in (3, 5):
        errors = np.array([runs[d, t][0] for t in tolerances])
        print(f"degree {d}: errors {np.array2string(errors, precision=2)}, "
              f"knots {[runs[d, t][1] for t in tolerances]}")
        assert np.all(np.diff(errors) <= 0) and errors[-1] < 1e-3 * errors[0]
        assert np.all(errors <= 10 * np.array(tolerances))
    tight = [t for t in tolerances if t <= 1e-4]
    assert all(runs[3, a][0] > runs[3, b][0] for a, b in zip(tight, tight[1:]))   # strictly, degree 3
    assert all(runs[5, t][1] < runs[3, t][1] for t in tolerances if t <= 1e-6)


@pytest.mark.parametrize("degree, order", [(3, 3.0), (5, 5.0)])
def test_observed_order_when_halving_spans(sheet, degree, order):
    """``spans=n, tolerance=inf`` fixes the fit on n uniform spans: halving h divides the error
    by 2^(degree+1) in the asymptotic range (measured 4.0 and 6.0 on 16 → 32 → 64 spans)."""
    panel = sheet.panels[0]
    errors = [_fit(panel, tolerance=np.inf, degree=degree, spans=n)[0] for n in (16, 32, 64)]
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(f"degree {degree}: errors {errors}, observed orders {observed}")
    assert np.all(observed >= order)


# ------------------------------------------------------------------------------- chains
@pytest.fixture(scope="module")
def chain(sheet):
    """cylinder → cone → cylinder by :func:`build_chain`, and the second step again by hand."""
    root = sheet.panels[0]
    first = construct(root, Cone(APEX), through=THROUGH, name="cone")
    vs = [float(first.generated.v([u], [0.5])[0]) for u in (0.3, 1.7)]
    direction = np.array([0.0, 0.3, 1.0]) / np.linalg.norm([0.0, 0.3, 1.0])
    through2 = [(0.3, vs[0]), (1.7, vs[1])]
    second = construct(first.generated, Cylinder(direction, 40.0), through=through2, name="cyl")
    panels, creases = build_chain(root, [Step("cone", root.name, Cone(APEX), through=THROUGH),
                                         Step("cyl", "cone", Cylinder(direction, 40.0), through=through2)])
    return first, second, direction, FoldedModel(panels, creases)


def test_chain_cylinder_cone_cylinder(chain):
    first, second, direction, model = chain
    assert [p.patch.kind for p in model.panels] == ["cylinder", "cone", "cylinder"]
    assert len(model.creases) == 2
    size = model.size
    m = model.metrics()
    u = np.linspace(*second.crease.domain, 2001)
    crease = model.creases[1]
    assert np.abs(crease.points3d(u) - second.crease.points3d(u)).max() <= 1e-12 * size
    gap = np.linalg.norm(crease.points2d(u, 0) - crease.points2d(u, 1), axis=1).max() / size
    # the cylinder condition with d' read off the new cylinder's own 2D rulings
    cyl = crease.panels[1]
    d2 = cyl.points2d([1.0], [1.0])[0] - cyl.points2d([1.0], [0.0])[0]
    d2 *= (1 if crease.sides[1] == "lower" else -1) / np.linalg.norm(d2)
    g3, g2 = crease.points3d(u), crease.points2d(u, 1)
    heights = np.abs((g3 - g3[0]) @ direction - (g2 - g2[0]) @ d2).max() / size
    print(f"chain: isometry {m.isometry:.2e} developability {m.developability:.2e} "
          f"crease gap {m.crease_gap:.2e}, crease 2 gap {gap:.2e}, cylinder condition {heights:.2e}")
    assert m.isometry <= 1e-9 and m.developability <= 1e-9 and m.crease_gap <= 1e-9
    assert gap <= 1e-9 and heights <= 1e-9
    assert np.abs(d2 - second.direction_2d).max() <= 1e-9
    # the flat pattern of all three panels in one frame: crease 2 as drawn = as the new cylinder sees it
    drawn = [pc.curve for pc in model.flat_pattern().curves if pc.name == crease.name]
    assert len(drawn) == 1
    assert np.linalg.norm(drawn[0](u) - crease.points2d(u, 1), axis=1).max() <= 1e-9 * size


def test_chain_isometry_error_of_the_cylinder_step(chain):
    assert chain[1].isometry_error() <= 1e-9


def test_tangent_with_a_normal_component(sheet):
    panel = sheet.panels[0]
    mirror = mirror_fold(sheet, [PLANE]).creases[0]
    p1 = (0.3, float(mirror.cut(0.3)[0]))
    t = mirror.curve3d.derivatives([0.3], 1)[1][0]
    d = np.array([0.0, 0.0, 1.0]) - 2 * PLANE[1][2] * PLANE[1]
    ref = construct(panel, Cylinder(d, 50.0), tangent=(p1, t)).crease.points3d(U)
    tilted = t + 0.5 * np.linalg.norm(t) * panel.normals([0.3])[0]
    try:
        got = construct(panel, Cylinder(d, 50.0), tangent=(p1, tilted)).crease.points3d(U)
    except InputError:
        return                                     # refusing a non-tangent T is fine too
    assert np.abs(got - ref).max() <= 1e-9 * sheet.size


# ------------------------------------------------------------------------------- errors
def test_no_2d_apex(sheet):
    x = sheet.panels[0].patch.points([0.2, 1.8], [0.5, 0.55])
    with pytest.raises(GeometryError, match="no 2D apex") as info:       # apex on the chord
        construct(sheet.panels[0], Cone(x.mean(axis=0)), through=THROUGH)
    assert "do not meet" in str(info.value)


def test_points_coincide(sheet):
    with pytest.raises(InputError, match="coincide"):
        construct(sheet.panels[0], Cone(APEX), through=[THROUGH[0], THROUGH[0]])


def test_crease_leaves_the_patch(sheet):
    with pytest.raises(GeometryError, match=r"leaves .*u=\d"):
        construct(sheet.panels[0], Cone(APEX), through=[(0.2, 0.1), (1.8, 0.9)])


def test_vanishing_denominator(sheet):
    """Cylinder direction = the input rulings (z) and d' = the 2D rulings: e·d − ẽ·d' = 0 on every
    ruling (every point satisfies the condition: no crease)."""
    panel = sheet.panels[0]
    with pytest.raises(GeometryError, match=r"u=0\b.*denominator"):
        construct(panel, Cylinder([0, 0, 1], 40.0), through=THROUGH, choose=_ruling_2d(panel, 1.0))


def test_generated_rulings_cross():
    """No public input was found that reaches this check: on a cylinder or cone input a generated
    ruling tangent to the crease makes the denominator vanish on every ruling (or puts v* at the
    input's apex).  A planar fan whose edge turns back as seen from its apex folds back on itself:
    the patch itself refuses it now (a generated patch doing so is a GeometryError of the
    construction); the check, on the pattern's rulings, passes a fan whose edge does not and
    refuses the rulings from the turning edge to its apex."""
    edge = NurbsCurve(3, [0, 0, 0, 0, 0.5, 1, 1, 1, 1],
                      np.array([[10, 0, 0], [10, 6, 0], [12, 8, 0], [14, 3, 0], [16, 1, 0]], float))
    u = np.linspace(0, 1, 101)
    with pytest.raises(InputError, match=r"singular near ruling u=0\.\d.*folds back on itself"):
        DevelopablePatch.cone(edge, [0, 0, 0], 0.8, name="fan")
    good = Panel(DevelopablePatch.cone(NurbsCurve.line([10, 0, 0], [0, 10, 0]), [0, 0, 0], 0.8))
    n = len(u)
    ends = good.points2d(np.r_[u, u], np.r_[np.zeros(n), np.ones(n)])
    _check_rulings_do_not_cross(ends[:n], ends[n:], "lower", u, "good")
    # the check on the pattern's rulings itself: the turning edge's rulings to its apex cross
    crease, apex = edge(u)[:, :2], np.zeros((n, 2))
    with pytest.raises(GeometryError, match=r"fan: generated rulings cross near u=0\.\d"):
        _check_rulings_do_not_cross(crease, apex, "lower", u, "fan")
