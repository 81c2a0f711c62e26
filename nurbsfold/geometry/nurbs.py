"""Immutable NURBS curves with vectorised numpy evaluation.

A :class:`NurbsCurve` is a (rational) B-spline curve in any dimension: a degree, a full knot vector
(clamped, length ``n + degree + 1``), ``n`` poles and optional positive weights.  Evaluation runs on
homogeneous coordinates through :class:`scipy.interpolate.BSpline` (vectorised over parameters)
and applies the quotient rule for derivatives, so derivatives are *analytic*, never differenced.
scipy's compiled B-spline routines are loaded on a curve's first evaluation or fit, not with this
module, and without the rest of ``scipy.interpolate`` (:mod:`nurbsfold.geometry.bspline_kernels`):
``import nurbsfold`` and ``nurbsfold --help`` stay light, and so does a run's start.

The same container serves 3D directrices and creases, 2D curves of the flat pattern and scalar
functions (dimension 1).  Conversion to and from OCCT lives in :mod:`nurbsfold._occ`.

Examples
--------
>>> import numpy as np
>>> c = NurbsCurve.line([0, 0, 0], [2, 0, 0])
>>> c(np.array([0.0, 0.5, 1.0]))[:, 0].tolist()
[0.0, 1.0, 2.0]
>>> round(c.length(), 12)
2.0
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from math import comb

import numpy as np

from ..errors import InputError
from .bspline_kernels import evaluate as _evaluate, make_lsq_spline

def _derivative(t, c, k):
    """(knots, coefficients, degree) of the derivative spline, also across repeated interior
    knots (where it is one-sided)."""
    if k == 0:
        return t, np.zeros_like(c), 0
    dt = (t[k + 1 : -1] - t[1:-k - 1])[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        dc = np.where(dt > 0, k * (c[1:] - c[:-1]) / np.where(dt > 0, dt, 1.0), 0.0)
    return np.ascontiguousarray(t[1:-1]), np.ascontiguousarray(dc), k - 1



def _as_float_array(name: str, value, ndim: int) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.ndim != ndim:
        raise InputError(f"{name}: expected a {ndim}-dimensional array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0].tolist()
        raise InputError(f"{name}: non-finite value at index {bad}")
    return arr


@dataclass(frozen=True, eq=False)
class NurbsCurve:
    """A clamped (rational) B-spline curve.

    Parameters
    ----------
    degree:
        Polynomial degree (>= 1).
    knots:
        Full, non-decreasing knot vector of length ``len(poles) + degree + 1``, clamped at both
        ends (first and last knot repeated ``degree + 1`` times).
    poles:
        Control points, shape ``(n, dim)``.
    weights:
        Positive weights, shape ``(n,)``; ``None`` for a polynomial (non-rational) curve.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)    # exact quarter circle
    >>> arc.degree, arc.is_rational, len(arc.poles)
    (2, True, 3)
    >>> round(arc.length(), 12) == round(5 * np.pi, 12)                     # arc length, to rounding
    True
    >>> np.round(arc([np.pi / 4]), 9).tolist()                              # the parameter is the angle
    [[7.071067812, 7.071067812, 0.0]]
    >>> cubic = NurbsCurve(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0], [1, 2], [3, 2], [4, 0]])
    >>> cubic.dim, cubic(0.5).tolist(), cubic.derivatives(0.0, 1)[1].tolist()
    (2, [[2.0, 1.5]], [[3.0, 6.0]])
    """

    degree: int
    knots: np.ndarray
    poles: np.ndarray
    weights: np.ndarray | None = None

    def __post_init__(self):
        knots = _as_float_array("knots", self.knots, 1)
        poles = _as_float_array("poles", self.poles, 2)
        k = int(self.degree)
        if k < 1:
            raise InputError(f"degree: must be >= 1, got {self.degree}")
        n = len(poles)
        if n < k + 1:
            raise InputError(f"poles: degree {k} needs at least {k + 1} poles, got {n}")
        if len(knots) != n + k + 1:
            raise InputError(
                f"knots: expected {n + k + 1} knots for {n} poles of degree {k}, got {len(knots)}"
            )
        if np.any(np.diff(knots) < 0):
            raise InputError("knots: the knot vector must be non-decreasing")
        if not (np.all(knots[: k + 1] == knots[0]) and np.all(knots[-k - 1 :] == knots[-1])):
            raise InputError(f"knots: the knot vector must be clamped (end knots repeated {k + 1} times)")
        if knots[-1] <= knots[0]:
            raise InputError("knots: the parameter domain is empty")
        weights = None
        if self.weights is not None:
            weights = _as_float_array("weights", self.weights, 1)
            if len(weights) != n:
                raise InputError(f"weights: expected {n} weights, got {len(weights)}")
            if np.any(weights <= 0):
                i = int(np.argmin(weights))
                raise InputError(f"weights: must be positive, weight {i} is {weights[i]}")
            if np.all(weights == weights[0]):       # equal weights: a polynomial curve
                poles, weights = poles, None
        for arr in (knots, poles) + ((weights,) if weights is not None else ()):
            arr.setflags(write=False)
        object.__setattr__(self, "degree", k)
        object.__setattr__(self, "knots", knots)
        object.__setattr__(self, "poles", poles)
        object.__setattr__(self, "weights", weights)

    # ----------------------------------------------------------------------------- constructors
    @classmethod
    def made(cls, degree: int, knots: np.ndarray, poles: np.ndarray, weights=None) -> "NurbsCurve":
        """A curve the library's own fits made (clamped knots of the right count, positive
        weights), without the checks user input gets; non-finite poles (a fit gone singular)
        still go through them, to be refused.  Equal weights become ``None`` as in the checked
        constructor.

        >>> import numpy as np
        >>> c = NurbsCurve.made(1, np.array([0.0, 0, 1, 1]), np.array([[0.0, 0], [2.0, 1]]), np.ones(2))
        >>> c.weights is None, c([0.5]).tolist()
        (True, [[1.0, 0.5]])
        """
        knots, poles = np.asarray(knots, float), np.asarray(poles, float)
        if weights is not None:
            weights = np.asarray(weights, float)
            if weights.min() == weights.max():
                weights = None
        if poles.ndim != 2 or not np.isfinite(poles).all():
            return cls(degree, knots, poles, weights)
        curve = object.__new__(cls)
        for name, value in (("knots", knots), ("poles", poles), ("weights", weights)):
            if value is not None and value.flags.writeable:      # a copy: never freeze a caller's array
                value = value.copy()
                value.setflags(write=False)
            object.__setattr__(curve, name, value)
        object.__setattr__(curve, "degree", int(degree))
        return curve

    @classmethod
    def line(cls, a, b, domain=(0.0, 1.0)) -> "NurbsCurve":
        """The straight segment from ``a`` to ``b`` as a degree-1 curve."""
        u0, u1 = domain
        return cls(1, [u0, u0, u1, u1], np.array([a, b], dtype=float))

    @classmethod
    def polynomial(cls, degree: int, poles, domain=(0.0, 1.0)) -> "NurbsCurve":
        """A single-span (Bézier) curve of the given degree on ``domain``."""
        u0, u1 = domain
        return cls(degree, [u0] * (degree + 1) + [u1] * (degree + 1), poles)

    @classmethod
    def circular_arc(cls, center, radius: float, start_angle: float, end_angle: float,
                     x_axis=(1.0, 0.0, 0.0), y_axis=(0.0, 1.0, 0.0)) -> "NurbsCurve":
        """An exact rational quadratic arc of a circle (split into spans of at most 90 degrees).

        The arc lies in the plane through ``center`` spanned by the orthonormal ``x_axis`` and
        ``y_axis``; the parameter domain is the angle interval itself (for a clockwise arc,
        ``end_angle < start_angle``, it is the negated angle, so that knots increase).
        """
        if not radius > 0:
            raise InputError(f"radius: must be positive, got {radius}")
        sweep = end_angle - start_angle
        if sweep == 0 or abs(sweep) > 2 * np.pi + 1e-15:
            raise InputError(f"end_angle: the sweep must be in (0, 2 pi], got {sweep}")
        c, x, y = (np.asarray(a, dtype=float) for a in (center, x_axis, y_axis))
        if sweep < 0:       # clockwise: the same arc, parametrised by the negated angle
            return cls.circular_arc(c, radius, -start_angle, -end_angle, x, -y)
        spans = int(np.ceil(abs(sweep) / (np.pi / 2) - 1e-12))
        half = sweep / spans / 2
        poles, weights, knots = [], [], [start_angle] * 3
        for i in range(spans):
            a0 = start_angle + 2 * i * half
            am = a0 + half
            a1 = a0 + 2 * half
            if i == 0:
                poles.append(c + radius * (np.cos(a0) * x + np.sin(a0) * y))
                weights.append(1.0)
            r_mid = radius / np.cos(half)
            poles.append(c + r_mid * (np.cos(am) * x + np.sin(am) * y))
            weights.append(np.cos(half))
            poles.append(c + radius * (np.cos(a1) * x + np.sin(a1) * y))
            weights.append(1.0)
            knots += [a1, a1] if i < spans - 1 else [a1] * 3
        return cls(2, knots, np.array(poles), np.array(weights))

    @classmethod
    def interpolate(cls, u, points, degree: int = 3, knots=None) -> "NurbsCurve":
        """Least-squares B-spline of ``degree`` through ``points`` at parameters ``u``.

        With ``knots=None`` the interior knots are placed uniformly, one span per ~4 samples;
        when the function lies in the spline space (as for exact reparametrisations) the fit
        reproduces it to rounding.
        """
        u = _as_float_array("u", u, 1)
        pts = np.asarray(points, dtype=float).reshape(len(u), -1)
        if knots is None:
            spans = max(1, (len(u) - degree - 1) // 4)
            inner = np.linspace(u[0], u[-1], spans + 1)[1:-1]
            knots = np.r_[[u[0]] * (degree + 1), inner, [u[-1]] * (degree + 1)]
        spl = make_lsq_spline(u, pts, np.asarray(knots, float), k=degree)
        return cls(degree, spl.t, spl.c)

    # ------------------------------------------------------------------------------ properties
    @property
    def dim(self) -> int:
        return self.poles.shape[1]

    @property
    def domain(self) -> tuple[float, float]:
        return float(self.knots[0]), float(self.knots[-1])

    @property
    def is_rational(self) -> bool:
        return self.weights is not None

    @cached_property
    def breakpoints(self) -> np.ndarray:
        """The distinct knots, including both ends."""
        return np.unique(self.knots)

    @cached_property
    def _homogeneous(self) -> list[tuple[np.ndarray, np.ndarray, int]]:
        """``[(knots, coefficients, degree)]`` of the homogeneous curve (w·P, w) (or of P) and of
        its derivatives as far as they were asked for (:meth:`_homogeneous_upto`), contiguous,
        for :func:`~.bspline_kernels.evaluate`."""
        if self.weights is None:
            c = self.poles
        else:
            c = np.hstack([self.poles * self.weights[:, None], self.weights[:, None]])
        return [(np.ascontiguousarray(self.knots), np.ascontiguousarray(c), self.degree)]

    def _homogeneous_upto(self, order: int) -> list[tuple[np.ndarray, np.ndarray, int]]:
        """:attr:`_homogeneous` with the derivative splines up to ``order`` (derived spline by
        spline, also across repeated interior knots, where they are one-sided), derived on first
        need (a new list replaces the cached one: never a half-extended list)."""
        out = self._homogeneous
        if len(out) <= order:
            out = list(out)
            while len(out) <= order:
                out.append(_derivative(*out[-1]))
            self.__dict__["_homogeneous"] = out
        return out

    # ------------------------------------------------------------------------------ evaluation
    def derivatives(self, u, order: int = 1) -> list[np.ndarray]:
        """Point and derivatives up to ``order`` (<= 3) at parameters ``u``.

        Returns a list ``[C(u), C'(u), ..., C^(order)(u)]`` of arrays of shape ``(len(u), dim)``.
        """
        u = np.ascontiguousarray(np.atleast_1d(np.asarray(u, dtype=float)).ravel())
        if order > 3:
            raise InputError(f"order: derivatives up to order 3 are available, got {order}")
        hs = [_evaluate(*spline, u) for spline in self._homogeneous_upto(order)[:order + 1]]
        if self.weights is None:
            return hs
        # Quotient rule: A = w C  =>  C^(k) = (A^(k) - sum_{i=1..k} binom(k,i) w^(i) C^(k-i)) / w
        a = [h[:, :-1] for h in hs]
        w = [h[:, -1:] for h in hs]
        c: list[np.ndarray] = []
        for k in range(order + 1):
            acc = a[k].copy() if k else a[0]
            for i in range(1, k + 1):
                acc -= comb(k, i) * w[i] * c[k - i]
            c.append(acc / w[0])
        return c

    def homogeneous(self, u) -> tuple[np.ndarray, np.ndarray]:
        """The homogeneous numerator w(u)·C(u), shape (m, dim), and the weight w(u), shape (m,)."""
        u = np.ascontiguousarray(np.atleast_1d(np.asarray(u, dtype=float)).ravel())
        h = _evaluate(*self._homogeneous[0], u)
        if self.weights is None:
            return h, np.ones(len(u))
        return h[:, :-1], h[:, -1]

    def __call__(self, u) -> np.ndarray:
        """Points at parameters ``u``, shape ``(len(u), dim)``."""
        return self.derivatives(u, 0)[0]

    def sample(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """``count`` uniformly spaced parameters and the points there."""
        u = np.linspace(*self.domain, count)
        return u, self(u)

    # ------------------------------------------------------------------------------ arc length
    def arc_length_at(self, u, speed=None) -> np.ndarray:
        """Arc length from the start of the domain to each parameter in ``u`` (vectorised).

        ``speed(u) -> (m,)`` replaces |C'(u)| when given (used for the arc length of a curve's
        spherical image).  Quadrature: 16-point Gauss–Legendre on 2 pieces per knot span
        (halved until an 8-point rule agrees), exact to rounding for the smooth integrands met
        here.  For repeated queries of one integrand
        keep an :class:`~nurbsfold.geometry.integral.Integral` instead (it tabulates the pieces once).
        """
        from .integral import Integral

        return Integral(self, speed)(u)

    def length(self) -> float:
        """Total arc length."""
        return float(self.arc_length_at([self.domain[1]])[0])

    # ------------------------------------------------------------------------------ transforms
    def transformed(self, matrix: np.ndarray, offset=None) -> "NurbsCurve":
        """The curve mapped by the affine map x -> matrix @ x + offset (exact: acts on poles)."""
        m = np.asarray(matrix, dtype=float)
        poles = self.poles @ m.T
        if offset is not None:
            poles = poles + np.asarray(offset, dtype=float)
        return self.with_poles(poles)

    def with_poles(self, poles) -> "NurbsCurve":
        """The same basis (degree, knots, weights) with other poles, of any dimension (only the
        poles are checked: the basis is this curve's, valid already)."""
        poles = _as_float_array("poles", poles, 2)
        if len(poles) != len(self.poles):
            raise InputError(f"poles: expected {len(self.poles)} poles on this basis, got {len(poles)}")
        poles.setflags(write=False)
        curve = object.__new__(NurbsCurve)
        for name, value in (("degree", self.degree), ("knots", self.knots), ("poles", poles),
                            ("weights", self.weights)):
            object.__setattr__(curve, name, value)
        return curve

    def reparametrized(self, domain=(0.0, 1.0)) -> "NurbsCurve":
        """The same curve with its domain mapped linearly onto ``domain``."""
        u0, u1 = self.domain
        a, b = domain
        knots = a + (self.knots - u0) * (b - a) / (u1 - u0)
        return NurbsCurve(self.degree, knots, self.poles, self.weights)

    def reversed(self) -> "NurbsCurve":
        """The same curve run backwards on the same domain."""
        u0, u1 = self.domain
        w = None if self.weights is None else self.weights[::-1]
        return NurbsCurve(self.degree, (u0 + u1) - self.knots[::-1], self.poles[::-1], w)

    def elevated_to(self, degree: int) -> "NurbsCurve":
        """The same curve at a higher degree (interior knot multiplicities raised accordingly).

        Exact up to rounding: the curve lies in the higher-degree space, so a least-squares
        fit at many points reproduces it.  Only polynomial curves are supported.
        """
        if degree == self.degree:
            return self
        if degree < self.degree:
            raise InputError(f"degree: cannot lower the degree from {self.degree} to {degree}")
        if self.is_rational:
            raise InputError("elevated_to: rational curves cannot be degree-elevated here")
        raise_by = degree - self.degree
        bp = self.breakpoints
        mult = {float(b): int(np.sum(self.knots == b)) for b in bp[1:-1]}
        inner = np.concatenate([[b] * (m + raise_by) for b, m in mult.items()]) if mult else []
        knots = np.r_[[bp[0]] * (degree + 1), inner, [bp[-1]] * (degree + 1)]
        return _refit(self, degree, knots)


def _refit(curve: NurbsCurve, degree: int, knots: np.ndarray) -> NurbsCurve:
    """Least-squares fit of a polynomial ``curve`` in the spline space (degree, knots)."""
    bp = np.unique(knots)
    u = np.concatenate(
        [np.linspace(bp[i], bp[i + 1], degree + 4)[:-1] for i in range(len(bp) - 1)] + [bp[-1:]]
    )
    spl = make_lsq_spline(u, curve(u), knots, k=degree)
    return NurbsCurve(degree, spl.t, spl.c)


def common_basis(curves: list[NurbsCurve]) -> list[NurbsCurve]:
    """The curves re-expressed on one common degree and knot vector (polynomial curves only).

    Used to put the two boundary curves of a ruled patch into one B-spline surface.
    """
    if any(c.is_rational for c in curves):
        first = curves[0]
        if all(
            c.degree == first.degree and np.array_equal(c.knots, first.knots)
            and np.array_equal(c.weights, first.weights)
            for c in curves
        ):
            return list(curves)
        raise InputError(
            "curves: rational boundary curves must share degree, knots and weights "
            "(build them on one basis)"
        )
    degree = max(c.degree for c in curves)
    lifted = [c.elevated_to(degree) for c in curves]
    domains = {c.domain for c in lifted}
    if len(domains) != 1:
        lifted = [c.reparametrized(lifted[0].domain) for c in lifted]
    # union of breakpoints with the max multiplicity of each
    knots = _common_knots(lifted, degree)
    return [c if np.array_equal(c.knots, knots) else _refit(c, degree, knots) for c in lifted]


def _common_knots(curves: list[NurbsCurve], degree: int) -> np.ndarray:
    """The union of the curves' breakpoints, each with its largest multiplicity (knots within
    1e-14 of a breakpoint counted as it), clamped for ``degree``: sorted searches, linear in the
    number of knots."""
    bps = np.unique(np.concatenate([c.breakpoints for c in curves]))
    inner = bps[1:-1]
    mult = np.ones(len(inner), dtype=int)
    for c in curves:
        near = (np.searchsorted(c.knots, inner + 1e-14, side="right")
                - np.searchsorted(c.knots, inner - 1e-14, side="left"))
        np.maximum(mult, near, out=mult)
    return np.r_[[bps[0]] * (degree + 1), np.repeat(inner, mult), [bps[-1]] * (degree + 1)]


def product_knots(knots: np.ndarray, degree: int, factors: int = 2,
                  other: tuple[np.ndarray, int] | None = None) -> tuple[int, np.ndarray]:
    """Degree and knot vector of the space holding products of splines.

    Either ``factors`` splines of ``degree`` on ``knots``, or one on (knots, degree) times one on
    ``other = (knots_b, degree_b)``.  At a breakpoint where a factor has multiplicity m it is
    C^(degree − m) (C^∞ where it has no knot); the product is as smooth as its roughest factor,
    which sets the product knot's multiplicity.
    """
    parts = [(np.asarray(knots, float), degree)] * (factors if other is None else 1)
    if other is not None:
        parts.append((np.asarray(other[0], float), int(other[1])))
    deg = sum(d for _, d in parts)
    bps = np.unique(np.concatenate([k for k, _ in parts]))
    inner = bps[1:-1]
    smooth = np.full(len(inner), deg)
    for k, d in parts:              # multiplicities by sorted search (the knots are non-decreasing)
        mult = np.searchsorted(k, inner, side="right") - np.searchsorted(k, inner, side="left")
        np.minimum(smooth, np.where(mult > 0, d - mult, deg), out=smooth)
    inner = np.repeat(inner, np.maximum(0, deg - smooth))
    return deg, np.r_[[bps[0]] * (deg + 1), inner, [bps[-1]] * (deg + 1)]


def spans_samples(breakpoints: np.ndarray, per_span: int) -> np.ndarray:
    """``per_span`` uniform parameters per span from each breakpoint on, and the last breakpoint:
    each span's ``np.linspace`` without its end, for all spans in one call (the same values).

    >>> spans_samples(np.array([0.0, 1.0, 3.0]), 2).tolist()
    [0.0, 0.5, 1.0, 2.0, 3.0]
    """
    bp = np.asarray(breakpoints, dtype=float)
    inner = np.linspace(bp[:-1], bp[1:], per_span + 1, axis=1)[:, :-1]
    return np.r_[inner.ravel(), bp[-1:]]


def fit_rational(numerator, denominator, degree: int, knots: np.ndarray,
                 max_refinements: int = 12) -> NurbsCurve:
    """The exact NURBS with homogeneous ``numerator(u)`` (m, dim) and ``denominator(u)`` (m,),
    both known to lie in the spline space (degree, knots) (e.g. products of splines).

    Both are reproduced by least squares in that space (exact up to rounding); where the
    denominator's coefficients are not all positive — possible even for a positive function —
    the knot vector is refined (midpoints inserted) until they are, as NURBS weights must be.
    """
    knots = np.asarray(knots, dtype=float)
    for _ in range(max_refinements + 1):
        bp = np.unique(knots)
        u = spans_samples(bp, degree + 2)
        num = np.asarray(numerator(u), dtype=float).reshape(len(u), -1)
        den = np.asarray(denominator(u), dtype=float)
        if np.all(den < 0):
            num, den = -num, -den
        spl = make_lsq_spline(u, np.hstack([num, den[:, None]]), knots, k=degree)
        w = spl.c[:, -1]
        if np.all(w > 0):
            return NurbsCurve.made(degree, spl.t, spl.c[:, :-1] / w[:, None], w)
        mids = (bp[:-1] + bp[1:]) / 2
        knots = np.sort(np.r_[knots, mids])
    raise InputError("fit_rational: the denominator changes sign (no positive NURBS weights exist)")


def split_curve(curve: NurbsCurve, u: float) -> tuple[NurbsCurve, NurbsCurve]:
    """The two pieces of ``curve`` on either side of the parameter ``u`` (exact: Boehm knot
    insertion on the homogeneous poles until ``u`` has full multiplicity)."""
    u0, u1 = curve.domain
    if not u0 < u < u1:
        raise InputError(f"split: parameter {u} is not inside the domain ({u0}, {u1})")
    k = curve.degree
    w = np.ones(len(curve.poles)) if curve.weights is None else curve.weights
    pw = np.hstack([curve.poles * w[:, None], w[:, None]])
    knots = curve.knots.copy()
    while np.count_nonzero(knots == u) < k:
        span = int(np.searchsorted(knots, u, side="right") - 1)
        new = np.empty((len(pw) + 1, pw.shape[1]))
        for i in range(len(new)):
            if i <= span - k:
                new[i] = pw[i]
            elif i > span:
                new[i] = pw[i - 1]
            else:
                a = (u - knots[i]) / (knots[i + k] - knots[i])
                new[i] = (1 - a) * pw[i - 1] + a * pw[i]
        pw, knots = new, np.insert(knots, span + 1, u)
    cut = int(np.searchsorted(knots, u, side="left"))       # first of the k copies of u
    left_knots = np.r_[knots[:cut + k], u]
    right_knots = np.r_[u, knots[cut:]]
    n_left = len(left_knots) - k - 1
    pieces = []
    for kn, ctrl in ((left_knots, pw[:n_left]), (right_knots, pw[n_left - 1:])):
        weights = None if curve.weights is None else ctrl[:, -1]
        pieces.append(NurbsCurve(k, kn, ctrl[:, :-1] / ctrl[:, -1:], weights))
    return pieces[0], pieces[1]


def restricted(curve: NurbsCurve, domain) -> NurbsCurve:
    """The piece of ``curve`` over ``domain`` = (a, b), a sub-interval of its own (exact: the same
    curve, by :func:`split_curve` at a and b where they lie inside).

    >>> import numpy as np
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 1.0, 0.0, np.pi)
    >>> piece = restricted(arc, (0.5, 2.0))
    >>> piece.domain, bool(np.abs(piece([0.5, 1.0, 2.0]) - arc([0.5, 1.0, 2.0])).max() < 1e-15)
    ((0.5, 2.0), True)
    """
    a, b = float(domain[0]), float(domain[1])
    u0, u1 = curve.domain
    if not u0 <= a < b <= u1:
        raise InputError(f"restrict: ({a}, {b}) is not a sub-interval of the domain ({u0}, {u1})")
    if a > u0:
        curve = split_curve(curve, a)[1]
    if b < u1:
        curve = split_curve(curve, b)[0]
    return curve
