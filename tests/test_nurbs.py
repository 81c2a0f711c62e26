"""NurbsCurve against independent oracles: OCCT's own B-spline evaluation and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.gp import gp_Pnt, gp_Vec

from nurbsfold import _occ
from nurbsfold.errors import InputError
from nurbsfold.geometry.nurbs import NurbsCurve, common_basis, fit_rational, product_knots

ARC = NurbsCurve.circular_arc([1, 2, 3], 2.5, 0.3, 4.0)  # rational, 3 spans, C1 at the knots
# cubic with a double interior knot at 0.3 (only C1 there) and a simple one at 0.7
CUBIC = NurbsCurve(3, [0, 0, 0, 0, 0.3, 0.3, 0.7, 1, 1, 1, 1],
                   np.random.default_rng(1).normal(size=(7, 3)))


def _occ_d2(curve: NurbsCurve, u: np.ndarray) -> np.ndarray:
    """Point, first and second derivative from Geom_BSplineCurve.D2, shape (3, m, 3)."""
    g = _occ.curve_to_occ(curve)
    out = []
    for x in u:
        p, v1, v2 = gp_Pnt(), gp_Vec(), gp_Vec()
        g.D2(float(x), p, v1, v2)
        out.append([[p.X(), p.Y(), p.Z()], [v1.X(), v1.Y(), v1.Z()], [v2.X(), v2.Y(), v2.Z()]])
    return np.array(out).transpose(1, 0, 2)


@pytest.mark.parametrize("curve", [ARC, CUBIC], ids=["rational_arc", "cubic_double_knot"])
def test_derivatives_match_occt(curve):
    # avoid the knots themselves: at a C1 knot the second derivative is one-sided, and the two
    # libraries may take different sides
    u = np.linspace(*curve.domain, 401)
    u = u[np.min(np.abs(u[:, None] - curve.breakpoints[None, 1:-1]), axis=1) > 1e-9] \
        if len(curve.breakpoints) > 2 else u
    ours = curve.derivatives(u, 2)
    occ = _occ_d2(curve, u)
    for k in range(3):
        scale = np.abs(occ[k]).max()
        np.testing.assert_allclose(ours[k], occ[k], rtol=0, atol=2e-14 * scale, err_msg=f"order {k}")


def test_third_derivative_matches_occt():
    g = _occ.curve_to_occ(ARC)
    u = np.linspace(0.31, 3.99, 97)
    d3 = ARC.derivatives(u, 3)[3]
    occ = np.array([_occ.common._points(g.DN(float(x), 3)) for x in u])
    np.testing.assert_allclose(d3, occ, rtol=0, atol=1e-13 * np.abs(occ).max())


def test_derivative_order_above_three_is_refused():
    with pytest.raises(InputError, match="order"):
        CUBIC.derivatives([0.5], 4)


def test_circular_arc_is_exact():
    center, r = np.array([0.0, 0.0, 0.0]), 1e3
    x = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    y = np.array([0.0, 0.0, 1.0])
    arc = NurbsCurve.circular_arc(center, r, -1.0, 5.2, x, y)
    u = np.linspace(-1.0, 5.2, 2001)
    pts = arc(u)
    assert np.abs(np.linalg.norm(pts - center, axis=1) - r).max() <= 1e-14 * r
    assert np.abs(pts @ np.cross(x, y)).max() <= 1e-14 * r          # in the plane of x, y
    assert abs(arc.length() - r * 6.2) <= 1e-13 * r * 6.2
    # the end points are at the requested angles
    for a, p in zip((-1.0, 5.2), arc(np.array([-1.0, 5.2]))):
        np.testing.assert_allclose(p, r * (np.cos(a) * x + np.sin(a) * y), atol=1e-12 * r)


def test_arc_length_at_closed_form():
    # the rational parametrisation is not by angle: compare with R * (angle of the point − start)
    u = np.linspace(*ARC.domain, 1001)
    rel = ARC(u) - [1, 2, 3]
    angle = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    assert angle[0] == pytest.approx(0.3, abs=1e-15)
    s = ARC.arc_length_at(u)
    np.testing.assert_allclose(s, 2.5 * (angle - 0.3), rtol=0, atol=1e-13 * 2.5 * 3.7)
    assert np.all(np.diff(s) > 0)


def test_arc_length_of_a_polynomial_closed_form():
    # c(u) = (u − u³/3, u², 0) has |c'| = 1 + u² (a Pythagorean-hodograph cubic): s = u + u³/3
    t = np.linspace(0, 2, 30)
    c = NurbsCurve.interpolate(t, np.stack([t - t**3 / 3, t**2, 0 * t], 1),
                               degree=3, knots=[0, 0, 0, 0, 0.7, 1.3, 2, 2, 2, 2])
    u = np.linspace(0, 2, 77)
    np.testing.assert_allclose(c.arc_length_at(u), u + u**3 / 3, rtol=0, atol=1e-13)


def test_elevation_and_common_basis_reproduce_the_curves():
    u = np.linspace(0, 1, 1001)
    lifted = CUBIC.elevated_to(5)
    assert lifted.degree == 5
    # a double knot of a cubic (C1) becomes multiplicity 4 at degree 5 (still C1)
    assert np.sum(lifted.knots == 0.3) == 4 and np.sum(lifted.knots == 0.7) == 3
    assert np.abs(lifted(u) - CUBIC(u)).max() <= 1e-13 * np.abs(CUBIC.poles).max()

    quad = NurbsCurve(2, [0, 0, 0, 0.5, 1, 1, 1], np.random.default_rng(3).normal(size=(4, 3)))
    a, b = common_basis([CUBIC, quad])
    assert a.degree == b.degree == 3
    np.testing.assert_array_equal(a.knots, b.knots)
    np.testing.assert_array_equal(a.knots, [0, 0, 0, 0, 0.3, 0.3, 0.5, 0.5, 0.7, 1, 1, 1, 1])
    assert np.abs(a(u) - CUBIC(u)).max() <= 1e-13 * np.abs(CUBIC.poles).max()
    assert np.abs(b(u) - quad(u)).max() <= 1e-13 * np.abs(quad.poles).max()


def test_common_basis_reparametrises_other_domains():
    other = NurbsCurve.polynomial(2, [[0, 0, 0], [1, 2, 0], [3, 0, 1]], domain=(2.0, 5.0))
    a, b = common_basis([CUBIC, other])
    assert b.domain == (0.0, 1.0)
    t = np.linspace(0, 1, 101)
    np.testing.assert_allclose(b(t), other(2 + 3 * t), atol=1e-13)


def test_rational_common_basis_requires_one_basis():
    with pytest.raises(InputError, match="share"):
        common_basis([ARC, NurbsCurve.circular_arc([0, 0, 0], 1.0, 0.3, 2.0)])
    with pytest.raises(InputError, match="rational"):
        ARC.elevated_to(3)


def test_fit_rational_reproduces_products_of_splines():
    rng = np.random.default_rng(5)
    kn = np.array([0, 0, 0, 0, 0.3, 0.3, 0.7, 1, 1, 1, 1.0])
    f = NurbsCurve(3, kn, rng.normal(size=(7, 3)))
    g = NurbsCurve(3, kn, rng.normal(size=(7, 1)) ** 2 + 0.5)      # positive coefficients
    degree, knots = product_knots(kn, 3, 2)
    assert degree == 6
    # degree 6; at the double knot the factors are C1, so the product has multiplicity 6 − 1 = 5
    assert np.sum(knots == 0.3) == 5 and np.sum(knots == 0.7) == 4
    u = np.linspace(0, 1, 2001)
    poly = fit_rational(lambda t: f(t) * g(t), lambda t: np.ones(len(t)), 6, knots)
    np.testing.assert_allclose(poly(u), f(u) * g(u), rtol=0, atol=1e-13 * np.abs(f(u) * g(u)).max())
    # (f·g) / g is f again, now as an exact rational curve of degree 6
    ratio = fit_rational(lambda t: f(t) * g(t), lambda t: g(t)[:, 0], 6, knots)
    assert ratio.degree == 6 and ratio.is_rational
    np.testing.assert_allclose(ratio(u), f(u), rtol=0, atol=1e-13 * np.abs(f(u)).max())


def test_product_space_with_too_few_knots_does_not_reproduce():
    # the oracle above can fail: with the knot multiplicities of the factors the fit is poor
    rng = np.random.default_rng(5)
    kn = np.array([0, 0, 0, 0, 0.3, 0.3, 0.7, 1, 1, 1, 1.0])
    f = NurbsCurve(3, kn, rng.normal(size=(7, 3)))
    wrong = np.r_[[0.0] * 7, 0.3, 0.3, 0.7, [1.0] * 7]
    bad = fit_rational(lambda t: f(t) * f(t), lambda t: np.ones(len(t)), 6, wrong)
    u = np.linspace(0, 1, 501)
    assert np.abs(bad(u) - f(u) * f(u)).max() > 1e-6


def test_transforms_are_exact():
    m = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    u = np.linspace(*ARC.domain, 57)
    np.testing.assert_allclose(ARC.transformed(m, [1, 0, 0])(u), ARC(u) @ m.T + [1, 0, 0], atol=1e-14)
    r = ARC.reversed()
    np.testing.assert_allclose(r(u), ARC(ARC.domain[0] + ARC.domain[1] - u), atol=1e-14)
    rp = CUBIC.reparametrized((-2.0, 2.0))
    np.testing.assert_allclose(rp(4 * np.linspace(0, 1, 9) - 2), CUBIC(np.linspace(0, 1, 9)), atol=1e-15)


@pytest.mark.parametrize("kwargs, match", [
    (dict(degree=2, knots=[0, 0, 0, 1, 1, 1], poles=[[0, 0], [np.nan, 1], [2, 0]]), "non-finite"),
    (dict(degree=2, knots=[0, 0, 0, 1, 1, 1], poles=[[0, 0], [np.inf, 1], [2, 0]]), "non-finite"),
    (dict(degree=2, knots=[0, 0, 0.2, 1, 1, 1], poles=[[0, 0], [1, 1], [2, 0]]), "clamped"),
    (dict(degree=2, knots=[0, 0, 0, 0.5, 1, 1, 1], poles=[[0, 0], [1, 1], [2, 0]]), "expected 6 knots"),
    (dict(degree=2, knots=[0, 0, 0, 1, 0.5, 1, 1], poles=[[0, 0], [1, 1], [2, 0], [3, 0]]), "non-decreasing"),
    (dict(degree=2, knots=[0, 0, 0, 1, 1, 1], poles=[[0, 0], [1, 1], [2, 0]], weights=[1, 0, 1]), "positive"),
    (dict(degree=2, knots=[0, 0, 0, 1, 1, 1], poles=[[0, 0], [1, 1], [2, 0]], weights=[1, -2, 1]), "positive"),
    (dict(degree=2, knots=[0, 0, 0, 1, 1, 1], poles=[[0, 0], [1, 1], [2, 0]], weights=[1, 1]), "weights"),
    (dict(degree=3, knots=[0, 0, 0, 0, 1, 1, 1, 1], poles=[[0, 0], [1, 1], [2, 0]]), "at least 4"),
    (dict(degree=0, knots=[0, 1], poles=[[0, 0]]), "degree"),
    (dict(degree=1, knots=[1, 1, 1, 1], poles=[[0, 0], [1, 1]]), "empty"),
    (dict(degree=1, knots=[0, 0, 1, 1], poles=[0, 1]), "2-dimensional"),
])
def test_bad_input_raises_input_error(kwargs, match):
    with pytest.raises(InputError, match=match):
        NurbsCurve(**kwargs)


def test_circular_arc_bad_input():
    with pytest.raises(InputError, match="radius"):
        NurbsCurve.circular_arc([0, 0, 0], 0.0, 0, 1)
    with pytest.raises(InputError, match="sweep"):
        NurbsCurve.circular_arc([0, 0, 0], 1.0, 0, 7.0)
    with pytest.raises(InputError, match="sweep"):
        NurbsCurve.circular_arc([0, 0, 0], 1.0, 1.0, 1.0)


def test_curves_are_immutable():
    with pytest.raises(ValueError):
        CUBIC.poles[0, 0] = 1.0


def test_product_knots_of_different_spaces():
    """A cubic on [0, .3, .3, .7, 1] times a quadratic with a knot at 0.5 only: degree 5; at 0.3 the
    cubic is C1 (multiplicity 5 - 1 = 4), at 0.7 C2 (3), at 0.5 the quadratic is C1 (4)."""
    ka = np.array([0, 0, 0, 0, 0.3, 0.3, 0.7, 1, 1, 1, 1.0])
    kb = np.array([0, 0, 0, 0.5, 1, 1, 1.0])
    degree, knots = product_knots(ka, 3, other=(kb, 2))
    assert degree == 5
    assert [int(np.sum(knots == b)) for b in (0.0, 0.3, 0.5, 0.7, 1.0)] == [6, 4, 4, 3, 6]
    rng = np.random.default_rng(1)
    f = NurbsCurve(3, ka, rng.normal(size=(7, 2)))
    g = NurbsCurve(2, kb, rng.normal(size=(4, 1)))
    u = np.linspace(0, 1, 1001)
    prod = fit_rational(lambda t: f(t) * g(t), lambda t: np.ones(len(t)), degree, knots)
    np.testing.assert_allclose(prod(u), f(u) * g(u), rtol=0, atol=1e-12)


def test_clockwise_arc_is_the_same_circle():
    cw = NurbsCurve.circular_arc([0, -60, 0], 60.0, np.pi / 2, np.pi / 2 - np.pi / 3)
    u = np.linspace(*cw.domain, 101)
    pts = cw(u)
    assert np.abs(np.linalg.norm(pts - [0, -60, 0], axis=1) - 60.0).max() <= 1e-12
    np.testing.assert_allclose(pts[0], [0, 0, 0], atol=1e-12)                 # starts at 90 deg
    end = np.pi / 2 - np.pi / 3
    np.testing.assert_allclose(pts[-1], [60 * np.cos(end), -60 + 60 * np.sin(end), 0], atol=1e-12)
    assert cw.length() == pytest.approx(60.0 * np.pi / 3, rel=1e-13)
