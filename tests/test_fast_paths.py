"""The fast paths against the previous computation, on every tripod variant: arc lengths and
turning angles from the piecewise polynomials tabulated once per patch (Integral.__call__)
against the 16-point quadrature per query (Integral.quadrature) they replaced; the straight
tripod's closure by Broyden steps against the trust-region solve; the evaluation shortcuts of a
rebuild against what they replace (bit for bit)."""

from __future__ import annotations

import numpy as np
import pytest

from nurbsfold.designs import tripod as T
from nurbsfold.geometry.integral import Integral
from nurbsfold.geometry.nurbs import NurbsCurve


def _geometry(tri) -> np.ndarray:
    """Patch points, development points and crease points of every panel and crease."""
    out = []
    for panel in tri.model.panels:
        uu, vv = np.meshgrid(np.linspace(*panel.patch.domain, 9), np.linspace(0, 1, 5))
        out += [panel.patch.points(uu, vv).ravel(), panel.patch.development.points(uu, vv).ravel()]
    for crease in tri.model.creases:
        out.append(crease.points3d(np.linspace(*crease.domain, 17)).ravel())
    return np.concatenate(out)


@pytest.fixture(scope="module")
def quadrature_tripods():
    """The tripods as computed before the fast paths (quadrature per query)."""
    mp = pytest.MonkeyPatch()
    mp.setattr(Integral, "__call__", Integral.quadrature)
    try:
        return {v: T.build_tripod(v) for v in T.VARIANTS}
    finally:
        mp.undo()


@pytest.mark.parametrize("variant", T.VARIANTS)
def test_tripod_same_geometry_as_quadrature(variant, quadrature_tripods):
    fast, ref = T.build_tripod(variant), quadrature_tripods[variant]
    assert fast.model.name == ref.model.name
    a, b = _geometry(fast), _geometry(ref)
    assert a.shape == b.shape
    assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(b).max())
    np.testing.assert_allclose(fast.radii, ref.radii, rtol=1e-12, atol=0)
    np.testing.assert_allclose(fast.tilts, ref.tilts, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("curve", [
    NurbsCurve.circular_arc([1, 2, 0], 3.0, 0.2, 5.5),
    NurbsCurve(3, [0, 0, 0, 0, 0.2, 0.2, 0.6, 1, 1, 1, 1], np.random.default_rng(3).normal(size=(7, 3))),
], ids=["arc", "cubic_double_knot"])
def test_integral_polynomial_against_quadrature(curve):
    s = Integral(curve)
    u = np.r_[np.linspace(*curve.domain, 2001), curve.breakpoints]
    total = s.quadrature([curve.domain[1]])[0]
    assert np.abs(s(u) - s.quadrature(u)).max() <= 1e-13 * total
    # at the knots: the tabulated sums themselves
    fine, cumulative, _ = s._table
    at = np.isin(fine, curve.breakpoints)
    np.testing.assert_allclose(s(fine[at]), cumulative[at], rtol=1e-15, atol=1e-15 * total)
    if curve.is_rational:          # the circle: arc length = radius x angle, in closed form
        u = np.sort(u)
        p = curve(u) - np.array([1, 2, 0])
        angle = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
        np.testing.assert_allclose(s(u), 3.0 * (angle - angle[0]), rtol=0, atol=1e-13 * total)


def test_straight_closure_broyden_same_solution_as_least_squares():
    """Broyden's Newton steps (cold, then warm from the solved tripod with its Jacobian) against
    the bounded trust-region solve with finite differences that they replaced."""
    from dataclasses import replace

    par = T.TripodParameters()
    tri = T.build_tripod("straight", par)
    for p, start in ((par, None), (replace(par, height=par.height + 0.02), tri)):
        lay = T.layout(p)
        radii, tilts, res, jac, calls = T._solve_straight(lay, p, start)
        ref_radii, ref_tilts, ref_res, _, ref_calls = T._solve_straight(lay, p, method="least_squares")
        assert res <= 1e-13 and ref_res <= 1e-13
        np.testing.assert_allclose(radii, ref_radii, rtol=1e-12, atol=0)
        np.testing.assert_allclose(tilts, ref_tilts, rtol=0, atol=1e-12)
        assert jac.shape == (6, 6) and calls < ref_calls
    assert tri.closure_evaluations > 0 and tri.closure_jacobian is not None


def _common_knots_by_loop(curves, degree):
    """The common knot vector as common_basis computed it before (a loop over breakpoints)."""
    bps = np.unique(np.concatenate([c.breakpoints for c in curves]))
    inner = []
    for b in bps[1:-1]:
        m = max(int(np.sum(np.isclose(c.knots, b, rtol=0, atol=1e-14))) for c in curves)
        inner += [b] * max(m, 1)
    return np.r_[[bps[0]] * (degree + 1), inner, [bps[-1]] * (degree + 1)]


def test_common_basis_knots_as_before_and_curves_unchanged():
    from nurbsfold.geometry.nurbs import _common_knots, common_basis

    rng = np.random.default_rng(5)
    for trial in range(60):
        curves = []
        for j in range(3):
            d = int(rng.integers(1, 4))
            inner = np.unique(np.round(rng.uniform(0.05, 0.95, rng.integers(0, 6)), 2))
            if len(inner) and j == 1 and d > 1:
                inner = np.sort(np.r_[inner, inner[:1]])                        # a double knot
            if len(inner) and j == 2 and trial % 2:
                inner = np.sort(np.r_[inner[1:], inner[0] + 4e-15])             # within 1e-14 of one
            knots = np.r_[[0.0] * (d + 1), inner, [1.0] * (d + 1)]
            curves.append(NurbsCurve(d, knots, rng.normal(size=(len(knots) - d - 1, 3))))
        degree = max(c.degree for c in curves)
        lifted = [c.elevated_to(degree) for c in curves]
        expect = _common_knots_by_loop(lifted, degree)
        assert np.array_equal(_common_knots(lifted, degree), expect)
        if trial % 2 == 0:             # (near-coincident knots make spans too short to refit)
            u = np.linspace(0, 1, 101)
            for c, o in zip(curves, common_basis(curves)):
                assert np.array_equal(o.knots, expect)
                assert np.abs(o(u) - c(u)).max() < 1e-12


def test_straight_closure_in_closed_form_equals_the_one_from_leg_patches():
    """The closure's residual from closed-form ground points equals the one from built leg
    patches, their developments and the constructive crease v* (the previous computation), at
    the default start, perturbed radii and tilts, and a non-symmetric tripod."""
    from dataclasses import replace

    rng = np.random.default_rng(7)
    for par in (T.TripodParameters(), replace(T.TripodParameters(), angle_1=50.0, apex_shift=6.0)):
        lay = T.layout(par)
        for trial in range(3):
            radii = par.radius * (1 + (0.2 * rng.uniform(-1, 1, 3) if trial else np.zeros(3)))
            tilts = par.tilt + (5 * rng.uniform(-1, 1, 3) if trial else np.zeros(3))
            closed = T._closure(lay, par, radii, tilts)
            built = T._closure_from_patches(lay, par, radii, tilts)
            assert np.abs(built).max() > 1e-3                    # away from the solution: a real residual
            np.testing.assert_allclose(closed, built, rtol=0, atol=1e-13)
    with pytest.raises(T.GeometryError, match="leg 2: an arc of radius"):
        T._closure(T.layout(T.TripodParameters()), T.TripodParameters(), [150.0, 1e4, 150.0], [10.0] * 3)


def test_evaluation_shortcuts_give_the_same_values_bit_for_bit():
    """The shortcuts of a rebuild against what they replace, compared exactly: a patch's two
    boundary curves evaluated as one 6D curve, a panel's points and its bounds from one
    evaluation of the rulings, row-wise cross and dot products, the per-span
    samples in one linspace, least-squares fits by scipy's compiled steps, derivative splines
    derived on first need; and, to rounding, the Legendre series of an Integral evaluated in
    powers of x (its pieces' series decay with the order: the 8- and 16-point rules agree)."""
    from nurbsfold import DevelopablePatch
    from nurbsfold.geometry.nurbs import spans_samples
    from nurbsfold.geometry.rows import cross as _cross
    from nurbsfold.methods.constructive.construction import _row_dot

    arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.5)                 # rational, 2 spans
    cubic = NurbsCurve(3, [0, 0, 0, 0, 0.4, 1, 1, 1, 1], [[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 1], [5, 1, 0]])
    rng = np.random.default_rng(5)
    for patch in (DevelopablePatch.cylinder(arc, [0, 0, 30.0]), DevelopablePatch.cylinder(cubic, [0, 0, 2.0])):
        u = np.sort(rng.uniform(*patch.domain, 300))
        for order in (0, 1, 2):
            ps, es = patch.rulings(u, order)
            p_alone, q_alone = patch.p.derivatives(u, order), patch.q.derivatives(u, order)
            for k in range(order + 1):
                assert np.array_equal(ps[k], p_alone[k])
                assert np.array_equal(es[k], q_alone[k] - p_alone[k])
    a, b = rng.normal(size=(2, 500, 3))
    assert np.array_equal(_cross(a, b), np.cross(a, b))
    assert np.array_equal(_row_dot(a, b), np.sum(a * b, 1))
    assert np.array_equal(_row_dot(a[:, :2], b[:, :2]), np.sum(a[:, :2] * b[:, :2], 1))
    bp = np.unique(np.r_[0.0, rng.uniform(0, 3, 7), 3.0])
    for per_span in (2, 7):
        expected = np.concatenate([np.linspace(bp[i], bp[i + 1], per_span + 1)[:-1] for i in range(len(bp) - 1)]
                                  + [bp[-1:]])
        assert np.array_equal(spans_samples(bp, per_span), expected)
    from scipy.interpolate import make_lsq_spline as scipy_lsq

    from nurbsfold.geometry.bspline_kernels import make_lsq_spline

    knots = np.r_[[0.0] * 6, np.sort(rng.uniform(0, 1, 9)), [1.0] * 6]
    x = np.sort(np.r_[0.0, rng.uniform(0, 1, 80), 1.0])
    y = np.stack([np.sin(3 * x), np.exp(x)], axis=1)
    ours, theirs = make_lsq_spline(x, y, knots, 5), scipy_lsq(x, y, knots, k=5)
    assert np.array_equal(ours.t, theirs.t) and np.array_equal(ours.c, theirs.c)
    with pytest.raises(ValueError):                  # bad input still gets scipy's own checks
        make_lsq_spline(x[::-1], y, knots, 5)
    from nurbsfold.geometry.integral import _POWERS, _series_at

    for orders in (2, 3, 17):
        series = rng.normal(size=(orders, 40)) * 0.2 ** np.arange(orders)[:, None]
        idx, t = np.sort(rng.integers(0, 40, 1000)), np.r_[-1.0, 1.0, rng.uniform(-1, 1, 998)]
        powers = np.ascontiguousarray((_POWERS[:orders, :orders] @ series).T)
        expected = np.polynomial.legendre.legval(t, series[:, idx], tensor=False)
        scale = np.abs(series[:, idx]).sum(axis=0)
        assert np.all(np.abs(_series_at(powers, idx, t) - expected) <= 4e-16 * orders * scale)
    from nurbsfold import FoldedModel, mirror_fold

    folded = mirror_fold(FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 30.0])]),
                         [([0, 0, 20.0], [0.1, 0.3, 1.0])])      # panels bounded by a plane's cut
    for panel in folded.panels:                                  # the rulings once for bounds and points
        uu, ss = np.meshgrid(np.linspace(*panel.domain, 31), np.linspace(0, 1, 4), indexing="ij")
        assert np.array_equal(panel.points3d(uu, ss), panel.motion(panel.patch.points(uu, panel.v(uu, ss))))
    fresh, used = (NurbsCurve(arc.degree, arc.knots, arc.poles, arc.weights) for _ in range(2))
    used.derivatives(u[:3], 0)                       # then extended to order 3 on first need
    assert all(np.array_equal(x, y) for x, y in zip(used.derivatives(u, 3), fresh.derivatives(u, 3)))


def test_with_poles_still_checks_the_poles():
    from nurbsfold import InputError

    arc = NurbsCurve.circular_arc([0, 0, 0], 1.0, 0.0, 2.0)
    moved = arc.with_poles(arc.poles + 1.0)
    assert moved.knots is arc.knots and np.array_equal(moved.weights, arc.weights)
    np.testing.assert_allclose(moved([0.7]), arc([0.7]) + 1.0, rtol=0, atol=1e-14)
    with pytest.raises(InputError, match="expected 5 poles"):
        arc.with_poles(arc.poles[:2])
    with pytest.raises(InputError, match="non-finite"):
        arc.with_poles(np.where(np.arange(15).reshape(5, 3) == 4, np.nan, arc.poles))
    with pytest.raises(InputError, match="2-dimensional"):
        arc.with_poles(arc.poles.ravel())


def test_a_pointwise_fit_asks_half_as_often_for_the_same_curve():
    """``fit_curve(pointwise=True)`` asks for each round's samples and check points in one call:
    the same knots and poles bit for bit as two calls a round, in about half the calls."""
    from nurbsfold.geometry.fitting import fit_curve

    arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.5)
    calls = {False: 0, True: 0}

    def points(pointwise):
        def f(u):
            calls[pointwise] += 1
            return np.stack([np.sin(3 * u) / (1.5 + np.cos(u)), np.exp(-u) * u], axis=1)
        return f

    two, one = (fit_curve(points(flag), arc, 1e-12, degree=5, pointwise=flag) for flag in (False, True))
    assert np.array_equal(two.knots, one.knots) and np.array_equal(two.poles, one.poles)
    assert len(two.knots) > 2 * 6 + 4                                  # it refined: several rounds
    assert calls[True] <= calls[False] // 2 + 1


def test_a_made_curve_equals_the_checked_one_and_still_refuses_non_finite_poles():
    """``NurbsCurve.made`` (the library's own fits) skips the checks but makes the checked
    constructor's curve: read-only copies, equal weights dropped; a singular fit's NaN poles are
    still refused."""
    from nurbsfold import InputError

    arc = NurbsCurve.circular_arc([0, 0, 0], 3.0, 0.0, 2.0)
    knots, poles, weights = (np.array(a) for a in (arc.knots, arc.poles, arc.weights))
    made, checked = NurbsCurve.made(2, knots, poles, weights), NurbsCurve(2, knots, poles, weights)
    u = np.linspace(0, 2, 7)
    assert np.array_equal(made(u), checked(u)) and np.array_equal(made.weights, checked.weights)
    assert knots.flags.writeable and not made.knots.flags.writeable and not made.poles.flags.writeable
    assert NurbsCurve.made(2, knots, poles, np.full(len(poles), 2.0)).weights is None
    with pytest.raises(InputError, match="non-finite"):
        NurbsCurve.made(2, knots, np.where(poles > 1, np.nan, poles))


@pytest.mark.parametrize("variant", ["basic", "plane"])
def test_leg_reach_in_closed_form_equals_the_crease_on_a_built_leg(variant):
    """The legs' widths come from v*(u) across each directrix in closed form; on a built leg of
    the nominal width (the previous computation: the constructive crease's v* on its patch and
    development) the same offsets to 1e-12 of a G1 width, on every crease."""
    from nurbsfold.geometry.integral import Integral

    par = T.TripodParameters()
    lay = T.layout(par)
    apices = [T._apex(lay, k, par.tilt, par, variant) for k in range(3)]
    legs = [T._leg_panel(lay, k, par.radius, par) for k in range(3)]
    lo, hi = -0.5 * T._WIDTH_MARGIN, 0.5 * T._WIDTH_MARGIN
    for k in range(3):
        flat = T._flat_apex(lay, k, apices[k])
        for j, (leg, tangent, hint) in zip((k, (k + 1) % 3), T._crease_inputs(lay, legs, apices, k)):
            u = np.linspace(*leg.domain, 257)
            v, _ = T._crease_v(leg, T.Cone(apices[k]), tangent, hint, u)
            directrix = T.leg_directrix(lay, j, par.radius, par)
            closed = T._crease_offsets(lay, j, directrix, Integral(directrix), apices[k], flat)
            np.testing.assert_allclose(closed, lo + v * (hi - lo), rtol=0, atol=1e-12)


def test_a_fit_keeps_the_basis_joints_and_adds_single_knots():
    """The fit's knots: a breakpoint of the basis keeps the multiplicity that lets the fit be as
    rough there as the basis (a C1 joint of a cubic: degree − 1 for a quintic fit), every knot a
    refinement adds is single."""
    from nurbsfold.geometry.fitting import fit_curve

    basis = NurbsCurve(3, [0, 0, 0, 0, 0.4, 0.4, 1, 1, 1, 1], np.random.default_rng(2).normal(size=(6, 2)))
    fit = fit_curve(lambda u: np.stack([np.sin(5 * u), np.abs(u - 0.4) ** 2.5], axis=1), basis, 1e-10,
                    degree=5, pointwise=True)
    values, counts = np.unique(fit.knots, return_counts=True)
    inner = dict(zip(values[1:-1].tolist(), counts[1:-1].tolist()))
    assert inner.pop(0.4) == 4 and len(inner) > 4 and set(inner.values()) == {1}


def test_a_fit_started_from_halved_spans_is_the_refined_fit():
    """``halvings`` starts the fit where the refinement would arrive when every span of its
    coarser rounds is too coarse: the same knots and poles bit for bit; started finer than the
    refinement would go, still a fit within the tolerance (then with more knots)."""
    from nurbsfold.geometry.fitting import fit_curve

    arc = NurbsCurve.circular_arc([0, 0, 0], 1.0, 0.0, 3.0)          # two spans
    calls = []

    def f(u):
        calls.append(len(u))
        return np.stack([np.sin(3 * u), np.cos(2 * u)], axis=1)

    ref = fit_curve(f, arc, 1e-8, degree=5, pointwise=True)
    rounds = len(calls)
    calls.clear()
    same = fit_curve(f, arc, 1e-8, degree=5, pointwise=True, halvings=3)
    assert np.array_equal(same.knots, ref.knots) and np.array_equal(same.poles, ref.poles)
    assert len(calls) == rounds - 3
    finer = fit_curve(f, arc, 1e-8, degree=5, pointwise=True, halvings=5)
    u = np.linspace(0.0, 3.0, 2001)
    assert len(finer.knots) > len(ref.knots) and np.abs(finer(u) - f(u)).max() <= 1e-8


def test_a_constructed_crease_knows_its_side_as_a_fresh_one_measures_it():
    """A constructive step tells its crease which side of the 2D tangent the input lies on (from
    its samples of the 2D crease): the side a fresh crease of the same panels measures, on both
    sides of the input, for cones and cylinders, and on a tripod's legs."""
    from nurbsfold import Cylinder, DevelopablePatch, FoldedModel, construct
    from nurbsfold.sheet.crease import Crease

    arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    panel = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])]).panels[0]
    steps = [construct(panel, T.Cone([0, 0, 130.0]), through=[(0.2, 0.5), (1.8, 0.55)], choose=1),
             construct(panel, T.Cone([0, 0, -70.0]), through=[(0.2, 0.5), (1.8, 0.55)], choose=0),
             construct(panel, Cylinder([0, 0.3, 1.0], 50.0), tangent=((1.0, 0.5), [-np.sin(1.0), np.cos(1.0), 0.2]),
                       choose=1)]
    par = T.TripodParameters()
    lay = T.layout(par)
    apices = [T._apex(lay, k, par.tilt, par, "plane") for k in range(3)]
    legs = T._fitted_legs(lay, par, np.full(3, par.radius), apices)
    for leg, tangent, hint in T._crease_inputs(lay, legs, apices, 0):
        steps.append(construct(leg, T.Cone(apices[0]), tangent=tangent, choose=hint))
    sides = [s.crease._a_side for s in steps]
    assert sides == [Crease(s.crease.panels, s.crease.sides)._a_side for s in steps] and {1.0, -1.0} <= set(sides)


def test_a_top_patch_placed_in_closed_form_as_by_the_rigid_fit_of_its_corners():
    """The top's patches (the tripod's fan, the mirror tripod's centre and trapezoids) are placed
    by the inverse of their development's frame: the rigid fit of their developed corners onto
    their own (x, y) gives the same motion to rounding, and every corner lands on its (x, y)."""
    from nurbsfold.designs.tripod_mirror import build_mirror_tripod
    from nurbsfold.sheet.panel import rigid_fit

    tops = [p for p in T.build_tripod("plane").model.panels if p.name.startswith("top")]
    tops += [p for p in build_mirror_tripod().sheet.panels if p.name.startswith("top")]
    assert len(tops) == 10
    for panel in tops:
        u = np.array(panel.patch.domain)
        corners = np.r_[u, u[:1]], [0.0, 0.0, 1.0]
        fit, residual = rigid_fit(panel.patch.development.points(*corners), panel.patch.points(*corners)[:, :2])
        np.testing.assert_allclose(panel.placement.matrix, fit.matrix, rtol=0, atol=1e-15)
        np.testing.assert_allclose(panel.placement.offset, fit.offset, rtol=0, atol=1e-14 * panel.patch.size)
        np.testing.assert_allclose(panel.points2d(*corners), panel.patch.points(*corners)[:, :2],
                                   rtol=0, atol=1e-14 * panel.patch.size)


def test_fold_text_of_coordinate_lists_at_once_is_the_text_item_by_item():
    """The FOLD writer encodes a list of flat number lists in one call and puts one item a line:
    the same text as encoding item by item, including empty items, -0.0 and nested or string
    items (which keep the item-by-item path); non-finite numbers are still refused."""
    import json

    from nurbsfold.export.fold import fold_text

    data = {"coords": [[0.1, -0.0, 1e-300], [], [2, 3]], "nested": [[[1, 2], [3]], [4]],
            "strings": [["a], [b"], [1.5]], "mixed": [[1.0], {"k": [[2.0, 3.0]]}]}
    expected = "{\n" + ",\n".join(
        f" {json.dumps(k)}: " + ("[\n" + ",\n".join(
            ("  " + json.dumps(v) if not isinstance(v, dict) else
             '  {\n   "k": [\n    [2.0, 3.0]\n   ]\n  }') for v in value) + "\n ]")
        for k, value in data.items()) + "\n}\n"
    assert fold_text(data) == expected
    with pytest.raises(ValueError):
        fold_text({"coords": [[float("nan"), 1.0]]})


def test_folded_rulings_remembered_per_patch_are_the_computed_ones():
    """A patch remembers its folded rulings at the last few parameter arrays for a panel's motion
    and placement: the values (read-only) are those computed afresh; another motion is another
    entry; the memo stays small."""
    import dataclasses

    from nurbsfold.methods.constructive import construction as C
    from nurbsfold.sheet.panel import RigidMotion

    leg = T._leg_panel(T.layout(T.TripodParameters()), 0, 30.0, T.TripodParameters())
    u = np.linspace(*leg.domain, 33)
    first = C._folded_rulings(leg, u)
    trimmed = dataclasses.replace(leg, upper=0.5)                       # same patch, motion, placement
    assert C._folded_rulings(trimmed, u.copy()) is first
    (p,), (e,) = leg.patch.rulings(u)
    p2, e2 = leg.patch.development.rulings(u)
    for a, b in zip(first, (p, e, leg.placement(p2), leg.placement.rotate(e2))):
        assert np.array_equal(a, b) and not a.flags.writeable
    moved = dataclasses.replace(leg, motion=RigidMotion(np.eye(3), np.array([0.0, 0.0, 5.0])))
    assert np.array_equal(C._folded_rulings(moved, u)[0], p + [0.0, 0.0, 5.0])
    for n in range(40):
        C._folded_rulings(leg, u[: 3 + n % 30])
    assert len(leg.patch.__dict__["_folded_rulings"]) <= C._REMEMBERED_RULINGS
