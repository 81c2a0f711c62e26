"""Where a thick sheet lies around its designed surface, and where neighbouring offset panels meet.

A developable panel X(u, v) = p(u) + v·e(u) has its sheet normal N(u) constant along each ruling,
so its offset by a distance d, X + d·N(u) = (p + d·N) + v·e, is again a ruled developable surface
with the same rulings: the same (u, v) address a point of the panel and of each of its offsets.

A sheet of thickness T placed with the fraction ``k`` (:class:`SheetOffset`) fills the region
between the offsets −k·T (its *inner* face) and (1 − k)·T (its *outer* face) of every panel.  Two
panels folded along a crease meet, at every offset d, along the curve where their two offsets at d
cut each other (the paper's creases, §3, moved off the designed surface): :func:`offset_crease`
finds it per ruling, a root of one scalar equation refined to rounding.  The thick sheet's mitre
at a crease is the ruled surface joining its inner and outer offset creases
(:mod:`nurbsfold.sheet.solid`).

On each ruling the offset crease lies at another v than the designed one: in the flat pattern
of the offset surface (whose rulings keep their lengths) the crease has moved along the ruling by
(v_d − v_0)·|e|, :func:`crease_shift`.  Two planes folded by ρ give the closed form
d·tan(ρ/2)/sin ψ, ψ the angle between crease and ruling (the offset planes meet in the bisector).

Examples
--------
>>> import numpy as np
>>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
>>> flat = DevelopablePatch.plane_region(NurbsCurve.line([0, 0, 0], [40, 0, 0]),
...                                      NurbsCurve.line([0, 30, 0], [40, 30, 0]))
>>> folded = mirror_fold(FoldedModel.from_patches([flat]), [([0, 10, 0], [0, 1, -1])])
>>> crease = folded.creases[0]                       # a 90° fold along y = 10, rulings across it
>>> shift = crease_shift(crease, 0.5)                # the offset at +0.5 mm
>>> round(shift["max_mm"], 12), round(float(np.tan(np.pi / 4) * 0.5), 12)
(0.5, 0.5)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError, InputError
from .continuation import Continuation, cross

#: The named positions of the designed surface in the sheet (fractions of the thickness from
#: the inner face): ``inner`` the designed surface is the sheet's inner face, ``outer`` its outer.
NAMED = {"inner": 0.0, "mid": 0.5, "outer": 1.0}
_ITERATIONS = 60
_FREE = Continuation()


def parse_fraction(value, what: str = "offset") -> float:
    """``inner`` / ``mid`` / ``outer`` or a number K in [0, 1] as the fraction K.

    >>> parse_fraction("mid"), parse_fraction("0.3"), parse_fraction(1)
    (0.5, 0.3, 1.0)
    >>> parse_fraction("middle")
    Traceback (most recent call last):
    ...
    nurbsfold.errors.InputError: offset: expected inner, mid, outer or a fraction K in [0, 1] of the thickness, got 'middle'
    """
    if isinstance(value, str) and value.strip().lower() in NAMED:
        return NAMED[value.strip().lower()]
    try:
        k = float(value)
    except (TypeError, ValueError):
        k = float("nan")
    if isinstance(value, bool) or not 0.0 <= k <= 1.0:
        raise InputError(f"{what}: expected inner, mid, outer or a fraction K in [0, 1] of the thickness, "
                         f"got {value!r}")
    return k


@dataclass(frozen=True)
class SheetOffset:
    """A sheet of ``thickness`` T around the designed surface.

    ``k``: the designed surface lies k·T above the sheet's inner face (0 ``inner``, 0.5 ``mid``,
    1 ``outer``; "above" is the side the sheet normal points to), so the sheet spans the offsets
    [−k·T, (1 − k)·T].  ``neutral``: the fraction of T above the inner face of the surface the
    flat pattern develops (the neutral surface, which keeps its length in folding); ``None``: the
    designed surface itself.

    >>> s = SheetOffset(1.0, "inner", neutral="mid")
    >>> s.inner, s.outer, s.reference
    (0.0, 1.0, 0.5)
    """

    thickness: float
    k: float = 0.5
    neutral: float | None = None

    def __post_init__(self):
        from .thickness import check_thickness

        check_thickness(self.thickness)
        object.__setattr__(self, "k", parse_fraction(self.k))
        if self.neutral is not None:
            object.__setattr__(self, "neutral", parse_fraction(self.neutral, "neutral"))

    @property
    def inner(self) -> float:
        """The offset of the inner face: −k·T."""
        return -self.k * self.thickness + 0.0

    @property
    def outer(self) -> float:
        """The offset of the outer face: (1 − k)·T."""
        return (1.0 - self.k) * self.thickness

    @property
    def reference(self) -> float:
        """The offset of the surface the flat pattern develops."""
        if self.neutral is None:
            return 0.0
        return (self.neutral - self.k) * self.thickness


def normals(panel, u) -> np.ndarray:
    """The sheet normal of ``panel`` on the rulings at ``u`` (taken at the patch's v = 1/2, inside
    it: also valid at u outside the panel, where an offset crease may reach)."""
    u = np.atleast_1d(np.asarray(u, float))
    n = panel.patch.normals(u, np.full(len(u), 0.5))
    return panel.motion.orientation * (n @ panel.motion.matrix.T)


def offset_rulings(panel, u, d: float, reach=None) -> tuple[np.ndarray, np.ndarray]:
    """Base point M·p(u) + d·N(u) and vector M·e(u) of the offset rulings of ``panel`` at ``u``
    (N the unit (p′ + e′/2) × e, as :func:`normals`), past the panel's end rulings as ``reach``
    continues it (a :class:`~nurbsfold.sheet.continuation.Continuation`; default: free ends)."""
    base, ruling, normal = (reach or _FREE).rulings(panel, u)
    return base + d * normal, ruling


def offset_points(panel, u, v, d: float) -> np.ndarray:
    """Points of ``panel``'s offset by ``d`` at patch parameters (u, v) (arrays of one shape)."""
    u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
    base, e = offset_rulings(panel, u.ravel(), d)
    return (base + v.reshape(-1, 1) * e).reshape(u.shape + (3,))


@dataclass(frozen=True)
class OffsetCrease:
    """Where the rulings at ``u`` of one panel's offset meet the other panel's offset: the points,
    the v of the first panel there, and the (u, v) of the other panel."""

    u: np.ndarray
    v: np.ndarray
    u_other: np.ndarray
    v_other: np.ndarray
    points: np.ndarray
    slope: np.ndarray | None = None     # d(residual)/du_other at the roots (a later start's step)


def meet(panel, other, d: float, u, hint=None, *, what: str = "crease", reach=None, slope=None) -> OffsetCrease:
    """Where the offset by ``d`` of ``panel``'s rulings at ``u`` cut ``other``'s offset by ``d``.

    A ruling line L(v) = a + v·r of the one meets the ruled surface b(w) + t·f(w) of the other
    where det[a − b(w), r, f(w)] = 0 (the line and the other's ruling at w are coplanar): a
    scalar root in w, found by the secant method from ``hint`` (default: the same u, where the
    designed crease joins the two panels) and iterated until it stops changing (with ``slope``,
    the residual's derivative near the hint, its first step is Newton's: one evaluation fewer);
    v and t then solve the 3 × 2 linear system a + v·r = b + t·f.  Past their end rulings the panels go on as
    ``reach`` continues them (:mod:`nurbsfold.sheet.continuation`; default: free ends).

    Raises
    ------
    GeometryError
        If the root does not converge or the lines do not meet to 1e-9 of the panel size (the
        panels tangent along the crease, or folded flat: their offsets are parallel there).
    """
    u = np.atleast_1d(np.asarray(u, float))
    a, r = offset_rulings(panel, u, d, reach)
    size = panel.patch.size

    def residual(w, idx=slice(None)):
        b, f = offset_rulings(other, w, d, reach)
        ai, ri = a[idx], r[idx]
        return np.einsum("ij,ij->i", cross(ai - b, ri), f) / (np.linalg.norm(ri, axis=1) * np.linalg.norm(f, axis=1))

    span = float(np.subtract(*other.patch.domain[::-1]))
    w0 = u.copy() if hint is None else np.asarray(hint, float).copy()
    g0, start = None, w0 + 1e-7 * span
    if slope is not None:
        g0 = residual(w0)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = w0 - g0 / slope
        start = np.where(np.isfinite(newton) & (newton != w0), newton, start)
    w1, slopes = secant(residual, w0, start, 1e-15 * span, 1e-15 * size, g0=g0, slopes=True)
    b, f = offset_rulings(other, w1, d, reach)
    system = np.stack([r, -f], axis=2)                               # (n, 3, 2)
    rhs = (b - a)[..., None]
    vt = np.linalg.solve(np.einsum("nki,nkj->nij", system, system), np.einsum("nki,nkj->nij", system, rhs))[..., 0]
    pa = a + vt[:, :1] * r
    pb = b + vt[:, 1:] * f
    gap = np.linalg.norm(pa - pb, axis=1)
    if not np.all(np.isfinite(gap)) or gap.max() > 1e-9 * size:
        i = int(np.argmax(np.where(np.isfinite(gap), gap, np.inf)))
        raise GeometryError(f"{what}: the offsets by {d:g} of panels {panel.name!r} and {other.name!r} do not meet "
                            f"on the ruling u={u[i]:.6g} (left {gap[i]:.3g} apart): the panels are tangent or "
                            "folded flat there")
    return OffsetCrease(u, vt[:, 0], w1, vt[:, 1], (pa + pb) / 2, slopes)


class Meeting:
    """:func:`meet` of ``panel``'s offset rulings with ``other``'s offset by ``d``, as a function of
    u alone (points, for a fit): each call starts its roots from the neighbour's rulings found
    on the nearest rulings before, and the residual's slope there (both interpolated), a step
    or two from the root instead of four.  ``known``: a :class:`Meetings` whose roots of the
    same panels and offset, found by others, seed the first call."""

    def __init__(self, panel, other, d: float, *, what: str = "crease", reach=None, known=None):
        self.panel, self.other, self.d, self.what, self.reach = panel, other, d, what, reach
        self._roots = (known if known is not None else Meetings()).roots(panel, other, d)

    def __call__(self, u) -> np.ndarray:
        return self.meet(u).points

    def meet(self, u) -> OffsetCrease:
        """The :class:`OffsetCrease` at ``u`` (its roots remembered for the next calls)."""
        u = np.atleast_1d(np.asarray(u, float))
        known_u, known_w, known_s = self._roots
        hint = slope = None
        if len(known_u) > 1:
            hint, slope = np.interp(u, known_u, known_w), np.interp(u, known_u, known_s)
        found = meet(self.panel, self.other, self.d, u, hint, what=self.what, reach=self.reach, slope=slope)
        merged = np.r_[known_u, u]
        order = np.argsort(merged, kind="stable")
        self._roots[:] = merged[order], np.r_[known_w, found.u_other][order], np.r_[known_s, found.slope][order]
        return found


class Meetings:
    """The roots :class:`Meeting` found, per two panels and offset (shared by the Meetings of one
    thick sheet: a fit's first samples start next to the roots another fit found)."""

    def __init__(self):
        self._by = {}

    def roots(self, panel, other, d: float) -> list:
        """The (u, u_other, slope) arrays known for ``panel`` meeting ``other`` at ``d``, sorted by
        u (a list that the Meetings update in place)."""
        return self._by.setdefault((id(panel), id(other), float(d)), [np.zeros(0)] * 3)


def secant(g, x0: np.ndarray, x1: np.ndarray, step: float, small: float = 0.0, *, g0=None, slopes: bool = False):
    """Roots of the vectorised scalar function ``g`` by the secant method from ``x0``, ``x1``: each
    entry iterated until its step falls below ``step`` or |g| below ``small`` (then it is left
    alone: once at rounding the secant's quotient is noise), ``g`` evaluated only where entries
    still move, the iterate with the smallest |g| kept (``g0``: g(x0), when known).  With
    ``slopes``, also the last secant quotients taken over steps well above ``step`` (g's slope
    near the roots, nan where there was none).

    >>> secant(lambda x, idx=None: x ** 2 - 2, np.array([1.0]), np.array([2.0]), 1e-15).round(15).tolist()
    [1.414213562373095]
    """
    x0, x1 = np.array(x0, float), np.array(x1, float)
    g0, g1 = (g(x0) if g0 is None else np.array(g0, float)), g(x1)
    better = np.abs(g0) < np.abs(g1)
    best, g_best = np.where(better, x0, x1), np.where(better, np.abs(g0), np.abs(g1))
    wide = 1e4 * step
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(np.abs(x1 - x0) > wide, (g1 - g0) / (x1 - x0), np.nan)
    live = np.ones(len(x1), bool)
    for _ in range(_ITERATIONS):
        dg = g1 - g0
        live &= (dg != 0) & (np.abs(x1 - x0) > step) & (np.abs(g1) > small)
        if not live.any():
            break
        idx = np.flatnonzero(live)
        dx = x1[idx] - x0[idx]
        slope[idx] = np.where(np.abs(dx) > wide, dg[idx] / dx, slope[idx])
        delta = g1[idx] * (x1[idx] - x0[idx]) / dg[idx]
        x0[idx], g0[idx] = x1[idx], g1[idx]
        x1[idx] = x1[idx] - delta
        g1[idx] = g(x1[idx], idx)
        better = np.abs(g1) < g_best
        best, g_best = np.where(better, x1, best), np.where(better, np.abs(g1), g_best)
    return (best, slope) if slopes else best


def crease_sides(crease):
    """The crease's two panels and the s (0 lower, 1 upper) of each at the crease."""
    a, b = crease.panels
    return (a, 1.0 if crease.sides[0] == "upper" else 0.0), (b, 1.0 if crease.sides[1] == "upper" else 0.0)


def crease_shift(crease, d: float, samples: int = 97, reach=None) -> dict:
    """How far the crease moves along the rulings of each of its panels from the designed surface
    to their offsets by ``d``: max and mean of |v_d − v_0|·|e| over ``samples`` rulings per
    panel, mm (in the flat pattern of the offset surface, where rulings keep their length);
    ``reach``: how the panels go on past their end rulings (:func:`meet`)."""
    (pa, sa), (pb, sb) = crease_sides(crease)
    out = {"name": crease.name, "offset_mm": float(d)}
    moved = []
    for key, (panel, s), other in (("a", (pa, sa), pb), ("b", (pb, sb), pa)):
        u = np.linspace(*panel.domain, samples)
        found = meet(panel, other, d, u, what=f"crease {crease.name!r}", reach=reach)
        v0 = panel.v(u, np.full(len(u), s))
        length = np.linalg.norm(panel.patch.rulings(u)[1][0], axis=1)
        shift = np.abs(found.v - v0) * length
        moved.append(shift)
        out[f"panel_{key}"] = {"name": panel.name, "max_mm": float(shift.max()), "mean_mm": float(shift.mean())}
    both = np.concatenate(moved)
    out["max_mm"], out["mean_mm"] = float(both.max()), float(both.mean())
    return out


def crease_shifts(model, sheet: SheetOffset, skip=()) -> list[dict]:
    """Per crease of ``model`` (but those named in ``skip``), how far it moves along the rulings
    on the inner and the outer face of ``sheet`` (and on its reference surface, when that is not
    the designed one): max and mean in mm (:func:`crease_shift`, the panels continued past their
    end rulings as the sheet goes on, :class:`~nurbsfold.sheet.continuation.Continuation`)."""
    out = []
    reach = Continuation(model)
    for crease in model.creases:
        if crease.name in skip:
            continue
        entry = {"name": crease.name}
        faces = [("inner", sheet.inner), ("outer", sheet.outer)]
        if sheet.reference:
            faces.append(("reference", sheet.reference))
        for key, d in faces:
            if d == 0:
                entry[key] = {"max_mm": 0.0, "mean_mm": 0.0}
                continue
            shift = crease_shift(crease, d, reach=reach)
            entry[key] = {"max_mm": shift["max_mm"], "mean_mm": shift["mean_mm"]}
        out.append(entry)
    return out


def check_creases(model) -> None:
    """Refuse a model whose creases do not run along the whole edge of both their panels (the
    thick sheet mitres a crease between the two panels' end rulings)."""
    for crease in model.creases:
        for panel in crease.panels:
            if not np.allclose(panel.domain, crease.domain, rtol=0, atol=1e-12 * (1 + abs(panel.domain[1]))):
                raise InputError(f"crease {crease.name!r}: covers u in {crease.domain} of panel {panel.name!r}, "
                                 f"whose edge runs over {panel.domain}: split the panel where the crease ends")
