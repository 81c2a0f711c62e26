"""Integrals along a curve's parameter, tabulated once: arc lengths, developed angles and
coordinates as piecewise polynomials (16-point Gauss–Legendre pieces, refined where an 8-point rule
disagrees), evaluated for any number of parameters at once.

The developments of cylinders, cones and tangent developables (:mod:`nurbsfold.geometry.develop`)
and the arc lengths of curves (:meth:`NurbsCurve.arc_length_at`) are such integrals.
"""

from __future__ import annotations

import numpy as np

# Gauss–Legendre nodes for arc-length quadrature: 16 points per piece, 2 pieces per knot span
# to start with (halved where an 8-point rule disagrees: an integrand that varies sharply, as the speed of a
# curve that nearly stops).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL8_X, _GL8_W = np.polynomial.legendre.leggauss(8)
_PIECES_PER_SPAN = 2
_REFINE_TOL = 1e-13          # relative to the integral of |f| over the domain
_REFINE_LEVELS = 40


def _antiderivative_matrix() -> np.ndarray:
    """(17, 16): values of f at the 16 Gauss–Legendre nodes -> Legendre coefficients of the
    antiderivative (zero at x = -1) of the degree-15 polynomial through them (discrete
    orthogonality of the 16-point rule: c_j = (2j + 1)/2 · Σ w_i f_i P_j(x_i))."""
    leg = np.polynomial.legendre
    vander = leg.legvander(_GL_X, 15)                                  # (16 nodes, 16 P_j)
    coeffs = (np.arange(16)[:, None] + 0.5) * vander.T * _GL_W[None, :]
    return leg.legint(coeffs, lbnd=-1, axis=0)


_ANTIDERIVATIVE = _antiderivative_matrix()


def _power_matrix(orders: int) -> np.ndarray:
    """(orders, orders): Legendre coefficients -> coefficients of the powers of x (column j: P_j
    in powers of x)."""
    out = np.zeros((orders, orders))
    for j in range(orders):
        out[: j + 1, j] = np.polynomial.legendre.leg2poly(np.eye(orders)[j])[: j + 1]
    return out


_POWERS = _power_matrix(len(_ANTIDERIVATIVE))


def _series_at(powers: np.ndarray, idx: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Each query's piece's polynomial (a row of ``powers``: coefficients of 1, x, x², ...) at
    its ``x`` in [-1, 1]: the powers of all queries (running products) and their weighted sum in a
    few numpy calls, whatever the number of orders (a recursion over the orders costs a few calls an order, more
    than the arithmetic for the few dozen queries a constructive step asks at a time).  On
    [-1, 1] the large power coefficients of the high Legendre orders multiply the series' tiny
    high-order terms: the rounding stays at that of the series' leading terms."""
    xk = np.empty((len(x), powers.shape[1]))
    xk[:, 0] = 1.0
    np.cumprod(np.broadcast_to(x[:, None], (len(x), powers.shape[1] - 1)), axis=1, out=xk[:, 1:])
    return np.einsum("ij,ij->i", powers[idx], xk)


class Integral:
    """∫ f from the start of a curve's domain, for repeated vectorised queries.

    ``f(u) -> (m,)`` defaults to the curve's speed |C'(u)| (arc length).  The integrals over
    2 pieces per knot span are tabulated on first use (16-point Gauss–Legendre each; a piece
    where the 8-point rule differs by more than 1e-13 of the whole integral of |f| — or of
    ``scale``, the size the integral is measured against, if that is larger: an integrand that
    is zero up to rounding has no size of its own — is halved, until they agree), and with them, per piece, the antiderivative of the degree-15 polynomial
    through f at the 16 nodes (a Legendre series of degree 16; where the 8- and 16-point rules
    agree, f is that polynomial to ~1e-13 of the whole integral).  The integral is then a
    piecewise polynomial built once: a query costs no evaluation of f, and the values at the
    pieces' ends — the curve's knots among them — are the tabulated sums, exact to rounding.
    :meth:`quadrature` keeps the per-query 16-point rule on the partial piece (the reference
    the tests compare with).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 2.0, 0.0, 3.0)
    >>> s = Integral(arc)                      # arc length: 2 · angle for this circle
    >>> u = np.array([0.0, 0.7, 1.5, 3.0])
    >>> bool(np.abs(s(u) - 2 * np.arctan2(*arc(u)[:, 1::-1].T)).max() < 1e-13)
    True
    """

    def __init__(self, curve, f=None, scale: float = 0.0):
        self.curve = curve
        self.f = f if f is not None else (lambda t: np.linalg.norm(curve.derivatives(t, 1)[1], axis=1))
        self.scale = float(scale)
        self._table = None

    def _nodes(self, a, b):
        half, mid = (b - a)[:, None] / 2, (a + b)[:, None] / 2
        return mid + half * _GL_X[None, :], half * _GL_W[None, :]

    def _pieces(self, a, b):
        """16-point integrals over the pieces [a, b], their differences to 8-point ones and the
        integrand at the 16 nodes of each piece."""
        half, mid = (b - a)[:, None] / 2, (a + b)[:, None] / 2
        x = np.hstack([mid + half * _GL_X[None, :], mid + half * _GL8_X[None, :]])
        fx = self.f(x.ravel()).reshape(x.shape)
        i16 = (fx[:, :16] * half * _GL_W[None, :]).sum(axis=1)
        i8 = (fx[:, 16:] * half * _GL8_W[None, :]).sum(axis=1)
        return i16, np.abs(i16 - i8), fx[:, :16]

    def _tabulate(self):
        bp = self.curve.breakpoints
        # each span's np.linspace without its end, for all spans in one call (the same values)
        fine = np.r_[np.linspace(bp[:-1], bp[1:], _PIECES_PER_SPAN + 1, axis=1)[:, :-1].ravel(), bp[-1:]]
        a, b = fine[:-1], fine[1:]
        value, error, fx = self._pieces(a, b)
        scale = max(float(np.abs(value).sum()), self.scale)
        done_a, done_b, done_v, done_f = [], [], [], []
        for _ in range(_REFINE_LEVELS):
            bad = error > _REFINE_TOL * scale
            done_a.append(a[~bad])
            done_b.append(b[~bad])
            done_v.append(value[~bad])
            done_f.append(fx[~bad])
            if not bad.any():
                break
            a, b = a[bad], b[bad]
            m = (a + b) / 2
            a, b = np.r_[a, m], np.r_[m, b]
            value, error, fx = self._pieces(a, b)
        else:                             # a singular integrand: keep the finest pieces as they are
            done_a.append(a)
            done_b.append(b)
            done_v.append(value)
            done_f.append(fx)
        a, b, value, fx = (np.concatenate(d) for d in (done_a, done_b, done_v, done_f))
        order = np.argsort(a, kind="stable")
        fine = np.r_[a[order], bp[-1]]
        # per piece: the Legendre series (in x in [-1, 1]) of the antiderivative from the piece's
        # start of the interpolant of f at the 16 nodes (the values the rule took), times the
        # half-width
        half = (b[order] - a[order]) / 2
        series = _ANTIDERIVATIVE @ fx[order].T * half[None, :]          # (17, pieces)
        # drop the trailing orders negligible on every piece (below 1e-17 of the whole integral)
        keep = np.flatnonzero(np.abs(series).max(axis=1) > 1e-17 * max(scale, 1e-300))
        series = series[: max(int(keep[-1]) + 1 if len(keep) else 1, 2)]
        self._table = (fine, np.r_[0.0, np.cumsum(value[order])], series)
        self._powers = np.ascontiguousarray((_POWERS[: len(series), : len(series)] @ series).T)

    def __call__(self, u) -> np.ndarray:
        """∫ f from the start of the domain to each ``u`` (the tabulated piecewise polynomial)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        if self._table is None:
            if np.all(u == self.curve.domain[0]):
                return np.zeros(len(u))       # from the start to the start: nothing to tabulate
            self._tabulate()
        fine, cumulative, series = self._table
        idx = np.clip(np.searchsorted(fine, u, side="right") - 1, 0, len(fine) - 2)
        a, b = fine[idx], fine[idx + 1]
        x = (2 * u - a - b) / (b - a)
        inside = _series_at(self._powers, idx, x)
        # at a piece's start (a knot among them) the tabulated sum itself, not the series' rounding
        return cumulative[idx] + np.where(u == a, 0.0, inside)

    def since(self, start: float):
        """The same integral from ``start`` on: u -> ∫ f from ``start`` to u (the tabulated one,
        less its value at ``start``), e.g. the arc length of a piece of the curve from the
        piece's own start."""
        at = float(self([start])[0])
        return lambda u: self(u) - at

    def quadrature(self, u) -> np.ndarray:
        """The same integral by the 16-point rule on the partial piece up to each ``u``
        (16 evaluations of f per query)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        if self._table is None:
            self._tabulate()
        fine, cumulative, _ = self._table
        idx = np.clip(np.searchsorted(fine, u, side="right") - 1, 0, len(fine) - 2)
        x, w = self._nodes(fine[idx], u)
        return cumulative[idx] + (self.f(x.ravel()).reshape(x.shape) * w).sum(axis=1)
