"""Fitting a B-spline to a curve given as a function of its parameter, on a given basis."""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import GeometryError
from .bspline_kernels import make_lsq_spline
from .nurbs import NurbsCurve

def fit_curve(points: Callable[[np.ndarray], np.ndarray], basis, tolerance: float,
              degree: int = 3, max_spans: int = 4096, spans: int = 0, pointwise: bool = False,
              halvings: int = 0) -> NurbsCurve:
    """A B-spline interpolating ``points(u)``, refined until the error between samples is below
    ``tolerance`` (absolute).

    ``basis`` is a :class:`NurbsCurve` whose knots the function inherits — its breakpoints become
    knots, with the multiplicity that lets the fit be as rough there as ``basis`` is (a C0 joint of
    the directrix gives a C0 joint of the fit) — or just an array of breakpoints.  ``spans`` adds
    that many uniform spans to start from (``tolerance=np.inf`` then fixes the fit there, for
    convergence studies).  Spans whose error is too large are halved until the fit holds.
    ``halvings`` starts with every span halved that many times (the knots the first rounds of
    refinement would reach where every span of them is too coarse, as for a design that knows its
    fits need them; the same knots, without those rounds' fits).

    ``pointwise=True`` declares that ``points`` gives each parameter's value whatever else it is
    asked for in the same call (a closed form, not an iteration seeded by earlier calls): each
    round then asks for its samples and its check points in one call instead of two (the same
    values, half the calls: a call's fixed cost dominates the small rounds of a rebuild).
    """
    if isinstance(basis, NurbsCurve):
        bp, counts = np.unique(basis.knots, return_counts=True)
        smooth = {float(b): basis.degree - int(m) for b, m in zip(bp[1:-1], counts[1:-1])}
    else:
        bp, smooth = np.asarray(basis, dtype=float), {}
    knots_inner = np.unique(np.r_[bp, np.linspace(bp[0], bp[-1], spans + 1)]) if spans else bp
    # each breakpoint's multiplicity as a knot of the fit (the ends' entries unused); the
    # midpoints a refinement adds are single knots
    repeats = np.array([max(1, degree - smooth.get(float(b), degree - 1)) for b in knots_inner])
    # (np.concatenate, not np.r_: this loop runs in every constructive step)
    at_samples = np.linspace(0.0, 1.0, degree + 2)[None, :-1]
    halfway = ((2 * np.arange(degree + 1) + 1) / (2 * degree + 2))[None, :]
    ends = np.ones(degree + 1)
    for _ in range(halvings):
        knots_inner, repeats = _halved(knots_inner, repeats, np.ones(len(knots_inner) - 1, bool))
    points = _Remembered(points)             # a refined span's neighbours keep their samples
    while True:
        spans = len(knots_inner) - 1
        # degree+2 samples per span, so the least-squares fit is well posed
        a, h = knots_inner[:-1, None], np.diff(knots_inner)[:, None]
        u = np.concatenate([(a + h * at_samples).ravel(), knots_inner[-1:]])
        inner = np.repeat(knots_inner[1:-1], repeats[1:-1])
        knots = np.concatenate([knots_inner[0] * ends, inner, knots_inner[-1] * ends])
        mids = (a + h * halfway).ravel()
        if pointwise:                                    # samples and check points in one call
            values = points(np.concatenate([u, mids]))
            samples, at_mids = values[:len(u)], values[len(u):]
        else:
            samples = points(u)
            at_mids = None
        spline = make_lsq_spline(u, samples.reshape(len(u), -1), knots, k=degree)
        curve = NurbsCurve.made(degree, spline.t, spline.c)
        # the error between samples (halfway) and at the samples inside each span (the fit
        # evaluated once at both)
        fitted = curve(np.concatenate([mids, u[:-1]]))
        if at_mids is None:
            at_mids = points(mids)
        between = np.linalg.norm(fitted[:len(mids)] - at_mids, axis=1).reshape(spans, -1).max(axis=1)
        on = np.linalg.norm(fitted[len(mids):] - samples[:-1], axis=1).reshape(spans, -1)[:, 1:]
        err = np.maximum(between, on.max(axis=1)) if degree else between
        bad = err > tolerance
        if not bad.any():
            return curve
        if spans >= max_spans:
            raise GeometryError(
                f"curve fit: {spans} spans still leave an error of {err.max():.3g} > {tolerance:.3g}"
            )
        knots_inner, repeats = _halved(knots_inner, repeats, bad)


def _halved(knots_inner: np.ndarray, repeats: np.ndarray, which: np.ndarray):
    """The breakpoints with the midpoints of the spans ``which`` added (single knots)."""
    extra = (knots_inner[:-1][which] + knots_inner[1:][which]) / 2
    knots_inner = np.concatenate([knots_inner, extra])
    order = np.argsort(knots_inner, kind="stable")
    return knots_inner[order], np.concatenate([repeats, np.ones(len(extra), int)])[order]


class _Remembered:
    """``points(u)`` evaluated once per parameter value: the samples of the spans a refinement
    leaves alone are not computed again (of a thick sheet's mitre fits, half the evaluations)."""

    def __init__(self, points):
        self.points, self.u, self.x = points, np.zeros(0), None

    def __call__(self, u) -> np.ndarray:
        u = np.asarray(u, float)
        if self.x is None:
            x = np.asarray(self.points(u), float)
            order = np.argsort(u, kind="stable")
            self.u, self.x = u[order], x[order]
            return x
        at = np.minimum(np.searchsorted(self.u, u), len(self.u) - 1)
        known = self.u[at] == u
        out = np.empty((len(u),) + self.x.shape[1:])
        out[known] = self.x[at[known]]
        if not known.all():
            fresh = u[~known]
            out[~known] = np.asarray(self.points(fresh), float)
            merged = np.r_[self.u, fresh]
            order = np.argsort(merged, kind="stable")
            self.u, self.x = merged[order], np.concatenate([self.x, out[~known]])[order]
        return out


def fit_curves(points, basis, tolerance: float, degree: int = 3) -> list[NurbsCurve]:
    """B-splines fitted by :func:`fit_curve` to several curves of one parameter at once, on one
    knot vector (the rows of a ruled surface, ready to be stacked into its poles).  ``points``: a
    list of functions of the parameter, one per curve, or one function returning the list (when
    the curves share their costly part, evaluated once)."""
    dims = []

    def stacked(u):
        parts = points(u) if callable(points) else [f(u) for f in points]
        parts = [np.asarray(p, float) for p in parts]
        dims[:] = [p.shape[1] for p in parts]
        return np.concatenate(parts, axis=1)

    if callable(points):
        first = basis.domain[0] if isinstance(basis, NurbsCurve) else float(np.asarray(basis)[0])
        count = len(points(np.array([first])))
    else:
        count = len(points)
    joint = fit_curve(stacked, basis, tolerance / np.sqrt(count), degree)
    cuts = np.cumsum([0] + dims)
    return [joint.with_poles(joint.poles[:, a:b]) for a, b in zip(cuts[:-1], cuts[1:])]
