"""Developments against closed forms, the ODE path against the closed forms, orientation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from conftest import (HELIX_A, HELIX_B, circular_cone, circular_cylinder, cubic_cylinder, general_patch,
                      plane_patch, skew_cone, tangent_patch)
from nurbsfold import DevelopablePatch
from nurbsfold.geometry.develop import Development, develop
from nurbsfold.geometry.strain import interior_samples, metric_strain

ALL = {
    "plane": plane_patch, "circular_cylinder": circular_cylinder, "cubic_cylinder": cubic_cylinder,
    "circular_cone": circular_cone, "skew_cone": skew_cone, "tangent": tangent_patch,
    "tangent_other_side": lambda: tangent_patch(-1.5, -0.2),
}


def kabsch_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance between b and the best proper rigid motion of a (2D point sets)."""
    ca, cb = a.mean(0), b.mean(0)
    u, _, vt = np.linalg.svd((a - ca).T @ (b - cb))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, d]) @ u.T
    assert d > 0, "the best alignment needs a reflection: orientations differ"
    return float(np.linalg.norm((a - ca) @ r.T + cb - b, axis=1).max())


def signed_cell_areas(pts: np.ndarray) -> np.ndarray:
    a = pts[1:, :-1] - pts[:-1, :-1]
    b = pts[:-1, 1:] - pts[:-1, :-1]
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


# ------------------------------------------------------------------------ isometry
@pytest.mark.parametrize("name", ["plane", "circular_cylinder", "cubic_cylinder", "circular_cone"])
def test_closed_forms_are_isometric(name):
    patch = ALL[name]()
    dev = patch.development
    assert dev.method == patch.kind
    assert dev.isometry_error() <= 1e-12


@pytest.mark.parametrize("name", ["plane", "circular_cylinder", "cubic_cylinder", "circular_cone", "skew_cone",
                                  "tangent", "tangent_other_side", "tangent_many_spans"])
def test_closed_form_derivatives_are_the_developments_own(name):
    """p̃′ and ẽ′ in closed form agree with Richardson differences of p̃ and ẽ (the gauge that
    ruled_strain uses for developments without them), and with them the closed forms measure
    isometric to rounding (they measured 1e-12 to 6e-11 with differences, the quadrature's
    rounding divided by the step)."""
    patch = tangent_patch(samples=161) if name == "tangent_many_spans" else ALL[name]()
    dev = patch.development
    u, du = interior_samples(patch.p.breakpoints, 32)
    exact = dev.ruling_derivatives(u)
    scale = np.abs(exact[0]).max()            # the speed of p̃ (ẽ′ is 0 on a cylinder)
    for k in (0, 1):
        diff = np.stack([_richardson(lambda x: dev.rulings(np.atleast_1d(x))[k][0], ui, hi)
                         for ui, hi in zip(u, du)])
        assert np.abs(diff - exact[k]).max() <= 1e-8 * scale
    # tangent developables: the quadratures of the developed edge of regression leave ~4e-14
    assert dev.isometry_error() <= (1e-13 if "tangent" in name else 1e-14)


def test_tangent_closed_form_is_isometric():
    """A tangent developable measured with its closed-form p̃′, ẽ′: at rounding even with many
    knot spans, where differences of the development (step 0.8 % of a span) measured 4e-12 at 39
    spans: the gauge's rounding divided by the step, not the development (the slow property run's
    8.2e-12 draw)."""
    for samples in (41, 161):
        dev = tangent_patch(samples=samples).development
        assert dev.method == "tangent"
        assert dev.isometry_error() <= 1e-13


def test_skew_cone_isometric_with_a_finer_gauge():
    # with differences in both frames (metric_strain), the default step leaves ~6e-11 of the
    # gauge's own truncation error on this strongly curved cone; a 4x finer step shows the
    # development itself is isometric to ~3e-12
    patch = skew_cone()
    dev = patch.development
    u, du = interior_samples(patch.p.breakpoints, 64)
    assert metric_strain(patch.points, dev.points, u, np.linspace(0, 1, 5), du, 0.1) <= 1e-10
    assert metric_strain(patch.points, dev.points, u, np.linspace(0, 1, 5), du / 4) <= 1e-11


def test_the_gauge_detects_a_wrong_development():
    patch = circular_cylinder()
    dev = patch.development
    fake = Development(patch, "fake", lambda u: tuple(x * (1 + 1e-6) for x in dev.rulings(u)))
    assert fake.isometry_error() == pytest.approx(2e-6, rel=1e-3)
    # the same through closed-form derivatives (stretched along u only: E off by 2e-6, G exact)
    along = np.diag([1 + 1e-6, 1.0])
    fake = Development(patch, "fake", lambda u: tuple(x @ along for x in dev.rulings(u)),
                       lambda u: tuple(x @ along for x in dev.ruling_derivatives(u)))
    assert 1e-7 < fake.isometry_error() <= 2.1e-6


@pytest.mark.parametrize("name", list(ALL))
def test_ode_path_is_isometric_and_matches_the_closed_form(name):
    patch = ALL[name]()
    ode = develop(patch, "ode")
    assert ode.method == "ode"
    assert ode.isometry_error() <= 1e-10
    uu, vv, _ = patch.grid(101, 5)
    gap = kabsch_gap(ode.points(uu, vv).reshape(-1, 2), patch.development.points(uu, vv).reshape(-1, 2))
    assert gap <= 1e-10 * patch.size


# --------------------------------------------------------------------- closed forms
def test_circular_cylinder_unrolls_to_a_rectangle():
    r, sweep, h = 10.0, 1.5, 5.0
    patch = circular_cylinder(r, sweep, h)
    uu, vv, x = patch.grid(61, 4)
    d = patch.development.points(uu, vv)
    angle = np.arctan2(x[..., 1], x[..., 0])
    np.testing.assert_allclose(d[..., 0], r * angle, rtol=0, atol=1e-13 * r)
    np.testing.assert_allclose(d[..., 1], h * vv, rtol=0, atol=1e-13 * h)
    assert d[-1, 0, 0] == pytest.approx(r * sweep, rel=1e-14)


def test_cubic_cylinder_unrolls_its_orthogonal_section():
    patch = cubic_cylinder()
    d = np.array([1.0, 2.0, 5.0]) / np.sqrt(30.0)
    proj = np.eye(3) - np.outer(d, d)

    def section_speed(t):
        return np.linalg.norm(proj @ patch.p.derivatives([t], 1)[1][0])

    u = np.linspace(0, 1, 9)
    width = [quad(section_speed, 0, min(t, 0.5), epsabs=0, epsrel=1e-13)[0]
             + quad(section_speed, 0.5, max(t, 0.5), epsabs=0, epsrel=1e-13)[0] for t in u]
    dev = patch.development.points(u, np.zeros_like(u))
    np.testing.assert_allclose(dev[:, 0], width, rtol=0, atol=1e-13 * patch.size)
    # the rulings stand vertical, of the 3D ruling length
    _, e = patch.development.rulings(u)
    np.testing.assert_allclose(e, np.tile([0, np.sqrt(30.0)], (len(u), 1)), atol=1e-13)


def test_circular_cone_develops_to_a_sector():
    r, h, sweep, reach = 6.0, 8.0, 1.5, 0.6
    slant = np.hypot(r, h)
    patch = circular_cone(r, h, sweep, reach)
    dev = patch.development
    u = np.linspace(0, sweep, 41)
    # the apex (v = 1/reach on every ruling) develops to one point
    apex2 = dev.points(u, np.full_like(u, 1 / reach))
    assert np.abs(apex2 - apex2[0]).max() <= 1e-13 * slant
    base = dev.points(u, np.zeros_like(u)) - apex2[0]
    np.testing.assert_allclose(np.linalg.norm(base, axis=1), slant, rtol=1e-14)
    angles = np.unwrap(np.arctan2(base[:, 1], base[:, 0]))
    # the full cone's sector angle is 2πr/s: a sweep θ of the base circle opens θ·r/s
    assert abs(angles[-1] - angles[0]) == pytest.approx(sweep * r / slant, rel=1e-13)
    # and uniformly in the base angle
    x = patch.points(u, np.zeros_like(u))
    base_angle = np.arctan2(x[:, 1], x[:, 0])
    np.testing.assert_allclose(np.abs(angles - angles[0]), base_angle * r / slant, rtol=0, atol=1e-13)


def test_plane_development_preserves_all_distances():
    patch = plane_patch()
    rng = np.random.default_rng(2)
    u, v = rng.uniform(0, 1, 60), rng.uniform(0, 1, 60)
    x, d = patch.points(u, v), patch.development.points(u, v)
    d3 = np.linalg.norm(x[:, None] - x[None], axis=-1)
    d2 = np.linalg.norm(d[:, None] - d[None], axis=-1)
    assert np.abs(d3 - d2).max() <= 1e-13 * patch.size


def _richardson(f, u, h):
    def c(k):
        return (f(u + k) - f(u - k)) / (2 * k)
    d1, d2, d4 = c(h), c(h / 2), c(h / 4)
    return (16 * (4 * d4 - d2) / 3 - (4 * d2 - d1) / 3) / 15


@pytest.mark.parametrize("start, stop", [(0.2, 1.5), (-1.5, -0.2)])
def test_tangent_edge_of_regression_keeps_its_curvature(start, stop):
    patch = tangent_patch(start, stop)
    curve = patch._regression[0]
    dev = patch.development
    v_edge = -start / (stop - start)        # where X = c(u): the edge of regression
    u, steps = interior_samples(curve.breakpoints, 60)
    h = float(steps.min())
    np.testing.assert_allclose(patch.points(u, np.full_like(u, v_edge)), curve(u), atol=1e-12)

    def edge2(t):
        return dev.points(t, np.full_like(t, v_edge))

    def heading(t):
        e = dev.rulings(t)[1] * np.sign(stop - start)
        return np.unwrap(np.arctan2(e[:, 1], e[:, 0]))

    _, c1, c2 = curve.derivatives(u, 2)
    speed3 = np.linalg.norm(c1, axis=1)
    kappa3 = np.linalg.norm(np.cross(c1, c2), axis=1) / speed3 ** 3
    # the developed edge has the same speed, its rulings are its tangents, and it turns at κ3D
    speed2 = np.linalg.norm(_richardson(edge2, u, h), axis=1)
    np.testing.assert_allclose(speed2, speed3, rtol=1e-9)
    tangent2 = _richardson(edge2, u, h) / speed2[:, None]
    e2 = dev.rulings(u)[1] * np.sign(stop - start)
    np.testing.assert_allclose(tangent2, e2 / np.linalg.norm(e2, axis=1)[:, None], atol=1e-9)
    kappa2 = np.abs(_richardson(heading, u, h)) / speed3
    np.testing.assert_allclose(kappa2, kappa3, rtol=1e-8)
    # the spline is close to the helix, whose curvature is a / (a² + b²)
    assert np.abs(kappa3 - HELIX_A / (HELIX_A ** 2 + HELIX_B ** 2)).max() < 1e-2


# ----------------------------------------------------------------------- orientation
@pytest.mark.parametrize("name", list(ALL))
def test_development_keeps_the_orientation(name):
    patch = ALL[name]()
    uu, vv, _ = patch.grid(41, 5)
    for dev in (patch.development, develop(patch, "ode")):
        assert signed_cell_areas(dev.points(uu, vv)).min() > 0, dev.method


def test_reversed_patch_develops_to_the_mirror_image():
    patch = cubic_cylinder()
    rev = DevelopablePatch(patch.p.reversed(), patch.q.reversed())
    uu, vv, _ = rev.grid(41, 5)
    for dev in (rev.development, develop(rev, "ode")):
        assert signed_cell_areas(dev.points(uu, vv)).min() > 0
    # same shape up to a reflection: compare with the original flipped in x
    a = rev.development.points(1 - uu, vv).reshape(-1, 2) * [-1, 1]
    assert kabsch_gap(a, patch.development.points(uu, vv).reshape(-1, 2)) <= 1e-12 * patch.size


# ----------------------------------------------------------------- rulings and curves
@pytest.mark.parametrize("name", list(ALL) + ["general"])
def test_distances_along_rulings_are_preserved(name):
    patch = general_patch() if name == "general" else ALL[name]()
    uu, vv, x = patch.grid(51, 6)
    d = patch.development.points(uu, vv)
    l3 = np.linalg.norm(x - x[:, :1], axis=-1)
    l2 = np.linalg.norm(d - d[:, :1], axis=-1)
    assert np.abs(l3 - l2).max() <= 1e-13 * patch.size
    # and the developed rulings are straight: points at v are p̃ + v ẽ exactly
    p2, e2 = patch.development.rulings(uu[:, 0])
    np.testing.assert_allclose(d, p2[:, None] + vv[..., None] * e2[:, None], atol=1e-13 * patch.size)


@pytest.mark.parametrize("name", ["plane", "circular_cylinder", "skew_cone", "tangent"])
def test_fitted_development_curve_matches_the_points(name):
    # the tangent closed form is slow to evaluate (nested quadrature): a one-span helix piece keeps it short
    patch = tangent_patch(samples=9, t_end=1.0) if name == "tangent" else ALL[name]()
    u = np.linspace(*patch.domain, 1999)
    for v in ((0.37,) if name == "tangent" else (0.0, 0.37, 1.0)):
        c = patch.development.curve(v)
        assert c.dim == 2
        err = np.linalg.norm(c(u) - patch.development.points(u, np.full_like(u, v)), axis=1).max()
        assert err <= 1e-9 * patch.size, (v, err)


def test_development_curve_length_equals_3d_length():
    patch = tangent_patch(samples=9, t_end=1.0)
    for v in (1.0,):
        c3 = patch.p.with_poles(patch.p.poles + v * (patch.q.poles - patch.p.poles))
        assert patch.development.curve(v).length() == pytest.approx(c3.length(), rel=1e-10)
