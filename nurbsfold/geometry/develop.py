"""Developments: the isometric flat image of a developable patch.

A :class:`Development` maps patch parameters (u, v) to the plane: X̃(u, v) = p̃(u) + v·ẽ(u), with
|ẽ| = |e|, |p̃'| = |p'| and the same angle between directrix and ruling, oriented so that the
surface normal X_u × X_v becomes +z.

Closed forms, their integrals (arc lengths, turning angles) tabulated once per patch as piecewise
polynomials from Gauss–Legendre quadrature of analytic integrands (:class:`~.integral.Integral`:
exact to rounding at the knots, ~1e-13 in between, no quadrature per evaluated ruling):

- plane: orthogonal projection onto the plane (exact: the development is a B-spline again);
- cylinder: unroll the orthogonal section (arc length) against the height along the rulings;
- cone: polar coordinates around the apex, radius |X − A|, angle = arc length of unit(X − A);
- tangent developable: the edge of regression becomes the planar curve with the same curvature.

The general path (any developable 1×n patch, ``"ode"``) develops the mid curve m = p + e/2 from
its geodesic curvature κg = det[m', m'', n] / |m'|³ on the *analytic* B-spline derivatives: the
ODE of its developed direction and position separates into three such tabulated integrals.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .fitting import fit_curve
from .strain import interior_samples, ruled_strain
from .integral import Integral
from .nurbs import NurbsCurve
from .rows import cross as _cross

RulingMap = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


class Development:
    """The flat image of a patch, X̃(u, v) = p̃(u) + v·ẽ(u).

    Attributes
    ----------
    patch:
        The developed :class:`~nurbsfold.geometry.patch.DevelopablePatch`.
    method:
        ``"plane"``, ``"cylinder"``, ``"cone"``, ``"tangent"`` (closed forms) or ``"ode"``.

    A patch's development is :attr:`DevelopablePatch.development` (the closed form for its kind);
    :func:`nurbsfold.geometry.develop.develop` makes one on purpose (``"ode"``: the general path).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, NurbsCurve
    >>> from nurbsfold.geometry.develop import develop
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
    >>> dev = DevelopablePatch.cylinder(arc, [0, 0, 5.0]).development
    >>> dev.method, dev.points([0.0, np.pi / 2], [0.0, 1.0]).round(9).tolist()   # unrolled
    ('cylinder', [[0.0, 0.0], [15.707963268, 5.0]])
    >>> edge = dev.curve(1.0)                          # the developed top edge as a 2D B-spline
    >>> edge.dim, round(edge.length(), 9), dev.isometry_error() < 1e-12
    (2, 15.707963268, True)
    >>> ode = develop(dev.patch, "ode")                # the general path agrees, up to a rigid motion
    >>> a, b = ode.points([0.0, np.pi / 2], [0.0, 1.0])
    >>> ode.method, round(float(np.linalg.norm(b - a)), 9), round(float(np.hypot(5 * np.pi, 5)), 9)
    ('ode', 16.484541547, 16.484541547)
    """

    def __init__(self, patch, method: str, rulings: RulingMap, derivatives: RulingMap | None = None):
        self.patch = patch
        self.method = method
        self._rulings = rulings
        self._derivatives = derivatives

    def ruling_derivatives(self, u) -> tuple[np.ndarray, np.ndarray] | None:
        """p̃′(u) and ẽ′(u), each shape (m, 2), in closed form where the development has one
        (planes, cylinders, cones, tangent developables), else ``None`` (then
        :func:`ruled_strain` differentiates)."""
        if self._derivatives is None:
            return None
        return self._derivatives(np.atleast_1d(np.asarray(u, dtype=float)))

    def rulings(self, u) -> tuple[np.ndarray, np.ndarray]:
        """Developed base point p̃(u) and ruling ẽ(u), each shape (m, 2)."""
        return self._rulings(np.atleast_1d(np.asarray(u, dtype=float)))

    def points(self, u, v) -> np.ndarray:
        """X̃(u, v) for arrays of one shape; returns shape ``u.shape + (2,)``."""
        u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
        p, e = self.rulings(u.ravel())
        return (p + v.reshape(-1, 1) * e).reshape(u.shape + (2,))

    def curve(self, v: float = 0.0, tolerance: float | None = None) -> NurbsCurve:
        """The developed iso-curve at ``v`` as a 2D B-spline (exact for planes, else fitted to
        ``tolerance``, default 1e-10 of the patch size)."""
        if self.method == "plane":
            proj = self._plane_frame
            c = self.patch.p.with_poles(self.patch.p.poles + v * (self.patch.q.poles - self.patch.p.poles))
            return c.with_poles(proj(c.poles))
        tol = (tolerance or 1e-10) * self.patch.size
        return fit_curve(lambda u: self.points(u, np.full_like(u, v)), self.patch.p, tol, pointwise=True)

    def isometry_error(self, nu: int = 64, nv: int = 5) -> float:
        """Largest strain between the 3D patch and this development (see :func:`metric_strain`)."""
        u, du = interior_samples(self.patch.p.breakpoints, nu)
        v = np.linspace(0.0, 1.0, nv)
        return ruled_strain(self.patch, self, u, np.broadcast_to(v, (len(u), len(v))), du)


# ----------------------------------------------------------------------------- closed forms
def _develop_plane(patch) -> Development:
    n = patch.normals([np.mean(patch.domain)])[0]
    (p0, dp0), _ = patch.rulings([patch.domain[0]], 1)
    a = dp0[0] - np.dot(dp0[0], n) * n
    if np.linalg.norm(a) < 1e-300:
        a = np.cross(n, [1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.cross(n, [0.0, 1.0, 0.0])
    a = a / np.linalg.norm(a)
    b = _cross(n[None], a[None])[0]
    origin = p0[0]
    frame = np.stack([a, b])

    def proj(x):
        return (x - origin) @ frame.T

    def rulings(u):
        (p,), (e,) = patch.rulings(u)
        return proj(p), e @ frame.T

    def derivatives(u):
        (_, dp), (_, de) = patch.rulings(u, 1)
        return dp @ frame.T, de @ frame.T

    dev = Development(patch, "plane", rulings, derivatives)
    dev._plane_frame = proj
    dev.origin, dev.frame = origin, frame      # X̃ = (X − origin) · frameᵀ
    return dev


def _develop_cylinder(patch) -> Development:
    d = patch.direction
    section = patch.p

    def speed(t):
        dp = section.derivatives(t, 1)[1]
        return np.linalg.norm(dp - np.outer(dp @ d, d), axis=1)

    h0 = float(patch.p(patch.domain[0])[0] @ d)
    # the section's arc length: the one its construction measured (a directrix perpendicular to
    # the rulings is its own orthogonal section), else tabulated here
    unrolled = Integral(section, speed) if patch._unrolled is None else patch._unrolled
    # the heights p·d and e·d along the rulings: one scalar NURBS each, on the patch's basis
    # (p and q share degree, knots and weights, so e = q − p has the poles Q − P)
    heights = patch.p.with_poles(np.stack([patch.p.poles @ d, (patch.q.poles - patch.p.poles) @ d], axis=1))

    def rulings(u):
        (h,) = heights.derivatives(u, 0)
        zero = np.zeros(len(u))
        return np.stack([unrolled(u), h[:, 0] - h0], axis=1), np.stack([zero, h[:, 1]], axis=1)

    def derivatives(u):        # the unrolled length's derivative is the section's speed
        _, dh = heights.derivatives(u, 1)
        return np.stack([speed(u), dh[:, 0]], axis=1), np.stack([np.zeros(len(u)), dh[:, 1]], axis=1)

    return Development(patch, "cylinder", rulings, derivatives)


def _develop_cone(patch) -> Development:
    apex = patch.apex
    # a cone from a curve to its apex (one boundary all at the apex, as a construction makes it):
    # m − A = (c − A)/2 for the other boundary c, so unit(m − A) is unit(c − A), from c alone
    at_apex = [bool(np.all(b.poles == apex)) for b in (patch.p, patch.q)]
    towards = patch.q if at_apex[0] else patch.p if at_apex[1] else None

    def w_and_speed(t):  # unit(m − A) and its derivative, m = p + e/2 (never the apex itself)
        if towards is not None:
            r, dp = towards.derivatives(t, 1)
            r = r - apex
        else:
            (p, dp), (e, de) = patch.rulings(t, 1)
            r = p + 0.5 * e - apex
            dp = dp + 0.5 * de
        rn = np.linalg.norm(r, axis=1)
        w = r / rn[:, None]
        dw = (dp - w * _dot(dp, w)[:, None]) / rn[:, None]
        return w, dw

    u_mid = np.linspace(*patch.domain, 7)[1:-1]
    w, dw = w_and_speed(u_mid)
    orient = _dot(_cross(w, dw), patch.normals(u_mid))
    sign = 1.0 if orient[np.argmax(np.abs(orient))] > 0 else -1.0

    angle = Integral(patch.p, lambda t: np.linalg.norm(w_and_speed(t)[1], axis=1))

    def rulings(u):
        (p,), (e,) = patch.rulings(u)
        r = p - apex
        m = p + 0.5 * e - apex             # unit(m − A) as in w_and_speed, without derivatives
        w = m / np.linalg.norm(m, axis=1)[:, None]
        phi = sign * angle(u)
        radial = np.stack([np.cos(phi), np.sin(phi)], axis=1)
        r_signed = _dot(r, w)          # |p − A|, signed along w (0 where p is the apex)
        return r_signed[:, None] * radial, _dot(e, w)[:, None] * radial

    def derivatives(u):        # of (r·w) R(φ) and (e·w) R(φ), with φ′ = ±|w′|
        (p, dp), (e, de) = patch.rulings(u, 1)
        w, dw = w_and_speed(u)
        phi = sign * angle(u)
        radial = np.stack([np.cos(phi), np.sin(phi)], axis=1)
        turn = (sign * np.linalg.norm(dw, axis=1))[:, None] * np.stack([-np.sin(phi), np.cos(phi)], axis=1)
        r = p - apex
        return ((_dot(dp, w) + _dot(r, dw))[:, None] * radial + _dot(r, w)[:, None] * turn,
                (_dot(de, w) + _dot(e, dw))[:, None] * radial + _dot(e, w)[:, None] * turn)

    return Development(patch, "cone", rulings, derivatives)


def _develop_tangent(patch) -> Development:
    curve, start, stop = patch.regression
    delta = stop - start
    side = np.sign((start + stop) / 2 * delta)  # which side of the edge of regression
    base = curve

    def turning(t):
        _, d1, d2 = base.derivatives(t, 2)
        return -side * np.linalg.norm(np.cross(d1, d2), axis=1) / _dot(d1, d1)

    theta = Integral(base, turning)

    def velocity(t, component):
        speed = np.linalg.norm(base.derivatives(t, 1)[1], axis=1)
        return speed * (np.cos(theta(t)) if component == 0 else np.sin(theta(t)))

    x_of = Integral(base, lambda t: velocity(t, 0))
    y_of = Integral(base, lambda t: velocity(t, 1))

    def rulings(u):
        x, y = x_of(u), y_of(u)
        th = theta(u)
        tangent = np.stack([np.cos(th), np.sin(th)], axis=1)
        speed = np.linalg.norm(base.derivatives(u, 1)[1], axis=1)[:, None]
        c2 = np.stack([x, y], axis=1)
        return c2 + start * speed * tangent, delta * speed * tangent

    def derivatives(u):        # c̃′ = |c′| T(θ), θ′ = the turning, (|c′| T)′ = |c′|′ T + |c′| θ′ N
        _, d1, d2 = base.derivatives(u, 2)
        speed = np.linalg.norm(d1, axis=1)
        th = theta(u)
        tangent = np.stack([np.cos(th), np.sin(th)], axis=1)
        normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
        moving = ((_dot(d1, d2) / speed)[:, None] * tangent
                  + (speed * turning(u))[:, None] * normal)
        return speed[:, None] * tangent + start * moving, delta * moving

    return Development(patch, "tangent", rulings, derivatives)


# ------------------------------------------------------------------------------- general path
def develop_general(patch) -> Development:
    """Develop any developable 1×n patch from its developed mid curve m = p + e/2.

    The development's ODE separates: the mid curve's developed direction θ has θ' = det[m', m'',
    n] / |m'|² (its geodesic curvature times its speed, n = unit(m' × e)), which depends on u
    alone, and then (x, y)' = |m'| (cos θ, sin θ).  So θ, x and y are three integrals along u,
    each tabulated once as a piecewise polynomial (:class:`~.integral.Integral`: Gauss–Legendre
    pieces per knot span, refined where an 8-point rule disagrees; exact to rounding at the
    knots, ~1e-13 rad and ~1e-13 of the patch size in between), evaluated for all rulings at once.  The rulings
    are placed by their angle to m' in the tangent plane.
    """

    def mid(t, order):
        ps, es = patch.rulings(t, order)
        return [a + 0.5 * b for a, b in zip(ps, es)], es[0]

    def turning(t):
        (_, m1, m2), e = mid(t, 2)
        return _dot(np.cross(m1, m2), _unit(np.cross(m1, e))) / _dot(m1, m1)

    theta = Integral(patch.p, turning, scale=1.0)          # radians (zero on a geodesic mid curve)

    def velocity(t, trig):
        (_, m1), _ = mid(t, 1)
        return np.linalg.norm(m1, axis=1) * trig(theta(t))

    x_of = Integral(patch.p, lambda t: velocity(t, np.cos), scale=patch.size)
    y_of = Integral(patch.p, lambda t: velocity(t, np.sin), scale=patch.size)

    def rulings(u):
        (_, m1), e = mid(u, 1)
        n = _unit(np.cross(m1, e))
        t3 = _unit(m1)
        a = _dot(e, t3)
        b = _dot(e, np.cross(n, t3))
        th = theta(u)
        tangent = np.stack([np.cos(th), np.sin(th)], axis=1)
        normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
        e2 = a[:, None] * tangent + b[:, None] * normal
        return np.stack([x_of(u), y_of(u)], axis=1) - 0.5 * e2, e2

    return Development(patch, "ode", rulings)


_CLOSED = {"plane": _develop_plane, "cylinder": _develop_cylinder, "cone": _develop_cone,
           "tangent": _develop_tangent}


def develop(patch, method: str | None = None) -> Development:
    """The development of ``patch``: the closed form for its kind, else the ODE path.

    ``method="ode"`` forces the general path (used to cross-check the closed forms).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
    >>> cone = DevelopablePatch.cone(arc, [0, 0, 20.0], reach=0.5)
    >>> [(d.method, d.isometry_error() < 1e-10) for d in (develop(cone), develop(cone, "ode"))]
    [('cone', True), ('ode', True)]
    """
    if method == "ode" or (method is None and patch.kind not in _CLOSED):
        return develop_general(patch)
    return _CLOSED[method or patch.kind](patch)
