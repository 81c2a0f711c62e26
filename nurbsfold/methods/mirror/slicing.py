"""Slicing panels by a plane: where the crease of method (c) enters and leaves a panel.

On every ruling the plane Π (n·(x − o) = 0) meets the moved patch at v*(u) = α(u) / β(u)
(:class:`~nurbsfold.panel.PlaneCut`).  A panel's ruling runs from its lower bound to its upper
bound; the signed heights h(u) = n·(X(u, bound(u)) − o) = bound(u)·β(u) − α(u) of its two ends
tell where the ruling lies: both ≤ 0 on the near side, both ≥ 0 beyond, opposite signs where the
crease crosses it.  The crease enters or leaves the panel where a height changes sign — where it
meets a bounding curve (a boundary, an earlier crease, a trimming curve) — or touches zero; those
u are roots of h, an exact expression in the patch's B-splines, bracketed on a dense set of rulings
and refined by Brent's method to rounding (touches by a bounded minimisation of |h|).

Split at those u, every piece of the panel either lies wholly on one side of Π or is crossed on
each of its rulings, so that the crease is a graph v = v*(u) over the piece
(paper, section 2 (c): the slice is a plane section of the surface).

Examples
--------
A plane nearly along the rulings of a cylinder wall enters through its top and leaves through its
bottom: the wall is split at the two rulings where the crease meets them.

>>> import numpy as np
>>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
>>> from nurbsfold.sheet.panel import PlaneCut
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
>>> wall = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])]).panels[0]
>>> n = np.array([-1.0, 1.0, 0.2]) / np.sqrt(2.04)
>>> cut = PlaneCut(wall.patch, np.array([0, 0, 20.0]), n, wall.motion)
>>> u = crossings(wall, cut, 100.0, "plane 1")                   # where it meets v = 1, then v = 0
>>> x = wall.patch.points(u, [1.0, 0.0])
>>> angle = np.pi / 4 + np.array([-1, 1]) * np.arcsin(0.08 / np.sqrt(2))   # the closed form
>>> bool(np.abs(np.arctan2(x[:, 1], x[:, 0]) - angle).max() < 1e-15)
True
>>> bool(np.abs(heights(wall, cut, u)).min(axis=0).max() < 1e-13)  # on the plane to rounding
True
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ...errors import GeometryError, InputError
from ...sheet.panel import Panel, PlaneCut, bound_values

_SAMPLES = 513
_RTOL = 4 * np.finfo(float).eps     # brentq's finest: the root to rounding
#: Roots closer than this (relative to the panel's u interval) to an end or to each other are one.
_MERGE = 1e-9


def heights(panel: Panel, cut: PlaneCut, u) -> np.ndarray:
    """Signed heights above the plane of the panel's lower and upper bounds at ``u``, shape (2, n)."""
    u = np.atleast_1d(np.asarray(u, float))
    alpha, beta = cut.terms(u)
    return np.stack([bound_values(panel.lower, u) * beta - alpha, bound_values(panel.upper, u) * beta - alpha])


def crossings(panel: Panel, cut: PlaneCut, size: float, plane: str, rulings_in_plane: str = "refuse") -> np.ndarray:
    """The u strictly inside the panel where the crease meets its lower or upper bound (roots and
    touching points of the bounds' heights), sorted.

    Raises GeometryError, naming ``plane``, the panel and the ruling, where a ruling lies in the
    plane (the plane contains it, or is tangent to the sheet along it) — unless
    ``rulings_in_plane="split"`` (a trim, :mod:`.trimming`: the sheet may end on a ruling)."""
    u0, u1 = panel.domain
    inside = panel.basis.breakpoints
    u = np.unique(np.r_[np.linspace(u0, u1, _SAMPLES), inside])
    h = heights(panel, cut, u)
    found = []
    for row in (0, 1):
        def f(t, row=row):
            return float(heights(panel, cut, [t])[row, 0])

        found += _roots(f, u, h[row])
    merge = _MERGE * (u1 - u0)
    roots = []
    for r in sorted(found):
        if u0 + merge < r < u1 - merge and (not roots or r - roots[-1] > merge):
            roots.append(r)
    eps = 1e-9 * size
    for r in [u0, *roots, u1] if rulings_in_plane == "refuse" else ():
        lo, hi = heights(panel, cut, [r])[:, 0]
        width = np.abs(bound_values(panel.upper, np.array([r])) - bound_values(panel.lower, np.array([r])))[0]
        length = width * np.linalg.norm(panel.patch.rulings([r])[1][0][0])
        if abs(lo) <= eps and abs(hi) <= eps and length > eps:
            raise GeometryError(
                f"{plane}: ruling u={r:.6g} of {panel.name!r} lies in the plane (the plane contains it or "
                "touches the sheet along it), so the crease would run along a ruling, not across the "
                "rulings; move or tilt the plane")
    return np.array(roots)


def _roots(f, u: np.ndarray, h: np.ndarray) -> list[float]:
    """Roots of f between the samples (u, h): sign changes refined by brentq, and zeros that a
    pair of close roots or a touching point hides between samples (found from the local minima
    of |h|)."""
    out = [float(t) for t in u[h == 0]]
    change = np.flatnonzero(h[:-1] * h[1:] < 0)
    for i in change:
        out.append(_root(f, u[i], u[i + 1]))
    a = np.abs(h)
    for i in _dips(u, h):
        s = np.sign(h[i])
        best = minimize_scalar(lambda t: s * f(t), bounds=(u[i - 1], u[i + 1]), method="bounded",
                               options={"xatol": 1e-14 * max(1.0, abs(u[i]))})
        t, g = float(best.x), float(best.fun)
        if g < 0:                    # the curve dips across and back: two roots
            out.append(_root(f, u[i - 1], t))
            out.append(_root(f, t, u[i + 1]))
        elif g <= 1e-12 * max(float(a.max()), 1e-300):
            out.append(t)            # touches zero
    return out


def _dips(u: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The samples where |h| has a local minimum, without a sign change next to it, that could
    hide roots between the samples: where the parabola through the sample and its two neighbours
    dips below :data:`_DIP` of the sample's |h|.  A smooth minimum well away from zero, a constant
    stretch (a plane parallel to a straight boundary) and rounding noise on it are no dips, so they
    are not refined one by one."""
    a = np.abs(h)
    i = np.flatnonzero((a[1:-1] <= a[:-2]) & (a[1:-1] <= a[2:]) & (a[1:-1] > 0)
                       & (h[:-2] * h[1:-1] > 0) & (h[1:-1] * h[2:] > 0)) + 1
    if not len(i):
        return i
    s = np.sign(h[i])
    y0, y1, y2 = s * h[i - 1], s * h[i], s * h[i + 1]           # > 0: |h| on the three samples
    x0, x2 = u[i - 1] - u[i], u[i + 1] - u[i]
    # the parabola y1 + b x + c x² through the three samples, and its least value
    c = ((y2 - y1) / x2 - (y0 - y1) / x0) / (x2 - x0)
    b = (y2 - y1) / x2 - c * x2
    with np.errstate(divide="ignore", invalid="ignore"):
        low = np.where(c > 0, y1 - b * b / (4 * c), y1)
    return i[low < _DIP * y1]


#: A local minimum of |h| is refined when the parabola through it dips below this fraction of it.
_DIP = 0.9


def _root(f, a: float, b: float) -> float:
    """The root of f in [a, b] by brentq, to rounding; where f evaluated at an end differs in
    sign from the sampled heights by rounding (no bracket left), the end nearer to zero."""
    fa, fb = f(a), f(b)
    if fa == 0 or fb == 0 or np.sign(fa) == np.sign(fb):
        return float(a if abs(fa) <= abs(fb) else b)
    # rtol alone cannot be met by a root at 0 (an end ruling): xtol a few ulps of the interval
    xtol = 4 * np.finfo(float).eps * max(abs(a), abs(b), b - a, 1e-300)
    root, _ = brentq(f, a, b, xtol=xtol, rtol=_RTOL, maxiter=400, full_output=True, disp=False)
    return float(root)


def split(panel: Panel, at, suffix: str) -> list[Panel]:
    """``panel`` cut at the rulings ``at`` (sorted, inside its u interval) into consecutive panels,
    named ``{name}{suffix}.1``, ``.2``, ... (the panel itself when ``at`` is empty)."""
    if not len(at):
        return [panel]
    ends = [panel.domain[0], *at, panel.domain[1]]
    return [replace(panel, span=(float(a), float(b)), name=f"{panel.name}{suffix}.{j + 1}")
            for j, (a, b) in enumerate(zip(ends[:-1], ends[1:]))]


def side(panel: Panel, cut: PlaneCut, size: float) -> str:
    """Where ``panel`` (a piece between crossings) lies: ``"near"`` (height ≤ 0), ``"beyond"``
    (≥ 0, not all in the plane), ``"cut"`` (crossed by the crease on every ruling) or ``"in"``
    (in the plane)."""
    mid = heights(panel, cut, [np.mean(panel.domain)])[:, 0]
    eps = 1e-12 * size
    if np.abs(mid).max() <= eps:
        return "in"
    if mid.min() >= -eps:
        return "beyond"
    return "near" if mid.max() <= eps else "cut"


def checked_plane(index: int, plane) -> tuple[np.ndarray, np.ndarray]:
    """The ``index``-th plane given as (origin, normal), checked, with its normal of unit length."""
    try:
        origin, normal = (np.asarray(x, dtype=float).reshape(3) for x in plane)
    except (TypeError, ValueError):
        raise InputError(f"plane {index + 1}: expected (origin, normal), two triples of numbers") from None
    if not (np.all(np.isfinite(origin)) and np.all(np.isfinite(normal))):
        raise InputError(f"plane {index + 1}: non-finite origin or normal")
    length = np.linalg.norm(normal)
    if length == 0:
        raise InputError(f"plane {index + 1}: the normal has zero length")
    return origin, normal / length


def shared_splits(panels, creases, at: dict) -> dict:
    """Panels joined by creases are parametrised by one u along them: split them all at every u
    where any of them is split, so that their pieces meet ruling to ruling."""
    index = {id(p): i for i, p in enumerate(panels)}
    parent = list(range(len(panels)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for crease in creases:
        a, b = (index[id(p)] for p in crease.panels)
        parent[root(a)] = root(b)
    pooled: dict[int, list] = {}
    for p in panels:
        pooled.setdefault(root(index[id(p)]), []).extend(at.get(id(p), ()))
    out = {}
    for p in panels:
        u0, u1 = p.domain
        merge = 1e-9 * (u1 - u0)
        us = []
        for u in sorted(pooled[root(index[id(p)])]):
            if u0 + merge < u < u1 - merge and (not us or u - us[-1] > merge):
                us.append(u)
        out[id(p)] = np.array(us)
    return out
