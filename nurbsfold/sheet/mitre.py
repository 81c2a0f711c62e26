"""The mitre of a thick sheet at a crease: the ruled surface joining the inner and the outer offset
creases (:func:`nurbsfold.sheet.offset.meet`), shared by the solids of the crease's two panels.

The mitre M(u, w) = (1 − w)·γ_in(u) + w·γ_out(u) is parametrised by the u of one of the crease's
panels, a (its *lead*): its rulings at a's end rulings lie in the planes of a's end faces (each
spanned by a's ruling and sheet normal there).  Panel b meets the offset creases at other
parameters of a (its rulings cut them elsewhere), so its part of the mitre is bounded by the
curves where the planes of b's end faces cut M, found per point of the curve as a root in u.
Both solids bound themselves by the one surface M, from either side: they touch along it, with
no gap and no overlap.

Near an end ruling the offset creases run past one of the panels: there the panel goes on as the
sheet does (:mod:`nurbsfold.sheet.continuation`: across a seam the next panel, at a free end its
tangent plane), and the offset creases are fitted with C0 knots where a panel changes so.  A
crease that goes on across a seam as another crease is mitred from the same side of the sheet
on both patches (:meth:`~nurbsfold.sheet.continuation.Continuation.leads`): each mitre ruling
lies in a normal plane of that side, so past the seam the two creases' mitres are one surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _occ
from ..errors import ExportError, GeometryError
from ..geometry.fitting import fit_curve, fit_curves
from ..geometry.nurbs import NurbsCurve, common_basis, restricted
from .offset import Meeting, Meetings, crease_sides, normals, offset_rulings, secant

_FIT = 1e-9
_DEGREE = 5


@dataclass(frozen=True)
class MitreSide:
    """One panel's part of a mitre: its inner and outer crease edges on the mitre, the mitre's
    edges at the panel's start and end rulings (inner to outer), its face, the panel on the
    crease's other side (``other``), and where the offset creases may kink as seen on this
    panel's rulings (``kinks``: u and C^k smoothness, see :func:`fit_basis`)."""

    inner: NurbsCurve
    outer: NurbsCurve
    start: NurbsCurve
    end: NurbsCurve
    face: object
    other: object = None
    kinks: tuple = ((), ())
    lead: bool = False         # inner and outer run with the panel's own u (the mitre's parameter)


def _snapped(u: np.ndarray, domain) -> np.ndarray:
    """``u`` with the values within rounding of an end of ``domain`` put on it (a mirror crease's
    panels meet their offsets on the same rulings)."""
    near = 1e-12 * (domain[1] - domain[0])
    for end in domain:
        u = np.where(np.abs(u - end) <= near, end, u)
    return u


def offset_kinks(panel) -> tuple[np.ndarray, np.ndarray]:
    """The breakpoints of ``panel`` (its end rulings too) and how smooth its offset rulings
    p + d·N are there: C^(k − m − 1) where the patch's B-splines of degree k have a knot of
    multiplicity m (the sheet normal N takes one derivative), C^0 at the end rulings (past them
    the sheet goes on by its tangent plane or across a seam, :mod:`nurbsfold.sheet.continuation`)."""
    curve = panel.basis
    bp, counts = np.unique(curve.knots, return_counts=True)
    smooth = np.r_[0, curve.degree - counts[1:-1] - 1, 0]
    return bp, np.maximum(smooth, 0)


def curve_kinks(curve: NurbsCurve) -> tuple[np.ndarray, np.ndarray]:
    """The breakpoints of ``curve`` and its smoothness there (C^(k − m), C^0 at its ends), as
    :func:`fit_basis` takes them: a basis with them holds the curve itself (a quintic's fit
    there reproduces it)."""
    bp, counts = np.unique(curve.knots, return_counts=True)
    return bp, np.r_[0, curve.degree - counts[1:-1], 0]


def fit_basis(lo: float, hi: float, u, smooth) -> NurbsCurve:
    """A quintic basis over [lo, hi] with a knot at every ``u`` inside, as smooth as ``smooth``
    says (C^k: multiplicity 5 − k, at least 1; none closer than 1e-9 of the interval to another,
    the roughest kept): there an offset crease or edge may turn, where a panel goes on past its
    end ruling (:mod:`nurbsfold.sheet.continuation`) or a directrix is only as smooth as its
    knots, so that the fit need not chase a kink (a fit with simple knots at a C0 point refines
    its spans many times over: 3.5 s instead of 0.45 s for a leg crease of the (b) tripod), and
    is no rougher than the curve elsewhere (a C0 knot where the curve is C^4 only adds poles)."""
    u, smooth = np.asarray(u, float), np.asarray(smooth, int)
    inside = (u > lo) & (u < hi)
    order = np.argsort(u[inside], kind="stable")
    u, smooth = u[inside][order], smooth[inside][order]
    knots, mult = [lo], [_DEGREE + 1]
    for b, k in list(zip(u, smooth)) + [(hi, -1)]:
        m = _DEGREE + 1 if k < 0 else int(np.clip(_DEGREE - k, 1, _DEGREE))
        if b - knots[-1] > 1e-9 * (hi - lo):
            knots.append(b)
            mult.append(m)
        elif k < 0:
            knots[-1], mult[-1] = hi, m
        else:
            mult[-1] = max(mult[-1], m)
    knots = np.repeat(knots, mult)
    return NurbsCurve(_DEGREE, knots, np.zeros((len(knots) - _DEGREE - 1, 3)))


def _ruled_surface(a: NurbsCurve, b: NurbsCurve):
    a, b = common_basis([a, b])
    weights = None if a.weights is None else np.stack([a.weights] * 2, axis=1)
    return _occ.surface_to_occ(np.stack([a.poles, b.poles], axis=1), weights, a.knots,
                               np.array([0.0, 0.0, 1.0, 1.0]), a.degree, 1), (a, b)


def mitre(crease, inner: float, outer: float, domains: dict | None = None, reach=None,
          lead=None, *, known=None) -> tuple[MitreSide, MitreSide]:
    """The mitre of ``crease`` between the offsets ``inner`` and ``outer``: the part of it that
    bounds each of the crease's two panels (:class:`MitreSide`, panels in the crease's order),
    between the panels' end rulings, or those of ``domains`` (``id(panel)`` -> (u0, u1): a panel
    cut short where its two creases' offsets cross, :func:`nurbsfold.sheet.solid.solid_domains`).
    Where the mitre reaches past an end ruling of a panel, the panel goes on as ``reach``
    continues it (:class:`~nurbsfold.sheet.continuation.Continuation`); ``lead``: the panel of the
    crease whose rulings parametrise the mitre (default: its first, see
    :meth:`~nurbsfold.sheet.continuation.Continuation.leads`); ``known``: the
    :class:`~nurbsfold.sheet.offset.Meetings` whose roots start its fits."""
    domains = domains or {}
    known = Meetings() if known is None else known
    (pa, _), (pb, _) = crease_sides(crease)
    if lead is pb:
        side_b, side_a = _mitre(pb, pa, crease, inner, outer, domains, reach, known)
        return side_a, side_b
    return _mitre(pa, pb, crease, inner, outer, domains, reach, known)


def _mitre(pa, pb, crease, inner, outer, domains, reach, known) -> tuple[MitreSide, MitreSide]:
    size = max(pa.patch.size, pb.patch.size)
    tol = _FIT * size
    what = f"crease {crease.name!r}"
    ua, ub = domains.get(id(pa), pa.domain), np.array(domains.get(id(pb), pb.domain))
    # b's end rulings in a's parameter, on the inner and outer offsets
    ends = {d: _snapped(Meeting(pb, pa, d, what=what, reach=reach, known=known).meet(ub).u_other, ua)
            for d in (inner, outer)}
    lo = min(ua[0], *(e[0] for e in ends.values()))
    hi = max(ua[1], *(e[1] for e in ends.values()))
    # the offset creases are as smooth as both panels: a's kinks and b's, mapped onto the other's rulings
    kinks_a = _mapped_kinks(pb, pa, inner, outer, what, reach, known)
    kinks_b = _mapped_kinks(pa, pb, inner, outer, what, reach, known)
    ends_u = np.concatenate([list(ua)] + list(ends.values()))
    kinks_a = (np.r_[kinks_a[0], ends_u], np.r_[kinks_a[1], np.zeros(len(ends_u), int)])
    own = offset_kinks(pa)
    basis = fit_basis(lo, hi, np.r_[own[0], kinks_a[0]], np.r_[own[1], kinks_a[1]])
    curves = fit_curves([Meeting(pa, pb, d, what=what, reach=reach, known=known) for d in (inner, outer)], basis, tol,
                        degree=_DEGREE)
    surface, (g_in, g_out) = _ruled_surface(*curves)

    def on_mitre(u, w):
        return (1 - w)[:, None] * g_in(u) + w[:, None] * g_out(u)

    # panel a: the mitre between a's own end rulings, whose mitre rulings lie in a's end planes
    # (the mitre's parameter lines there: its face is the parameter rectangle)
    try:
        face_a = _occ.face_from_surface(surface, ua[0], ua[1], 0.0, 1.0)
    except GeometryError as exc:
        raise ExportError(f"{what}: the mitre of panel {pa.name!r}: {exc}") from None
    crease_a = [restricted(g, ua) if ua != g.domain else g for g in (g_in, g_out)]
    side_a = MitreSide(*crease_a, *[NurbsCurve.line(g_in(ua[k:k + 1])[0], g_out(ua[k:k + 1])[0]) for k in (0, 1)],
                       face_a, pb, curve_kinks(crease_a[0]), lead=True)
    # panel b: bounded on the mitre by the planes of its end faces
    edges = []
    for k in (0, 1):
        base, ruling = offset_rulings(pb, ub[k:k + 1], inner)
        n = np.cross(ruling[0], normals(pb, ub[k:k + 1])[0])
        n /= np.linalg.norm(n)
        guess = (ends[inner][k], ends[outer][k])
        edges.append(_plane_cut(on_mitre, base[0], n, guess, tol, what, curve_kinks(g_in)))
    pieces = []
    for g, d in ((g_in, inner), (g_out, outer)):
        span = (float(ends[d][0]), float(ends[d][1]))
        if not span[0] < span[1]:
            raise ExportError(f"{what}: its offset at {d:g} runs backwards along panel {pb.name!r}")
        span = _on_knots(span, g)
        pieces.append(restricted(g, span) if span != g.domain else g)
    side_b = _side(surface, pieces, edges, what, pb, pa, kinks_b)
    return side_a, side_b


def _on_knots(span, curve: NurbsCurve) -> tuple[float, float]:
    """``span`` with each end that lies within 1e-9 of ``curve``'s domain from one of its
    breakpoints put on it: the same root found twice (a panel's end ruling met as a kink and as
    an end) differs in its last bits, and :func:`fit_basis` kept one of the two as a knot, so
    that a piece cut at the other would hold a span of 1e-16 (which OCCT refuses).

    >>> c = NurbsCurve(1, [0, 0, 0.5, 1, 1], np.zeros((3, 3)))
    >>> _on_knots((0.5 + 2e-16, 1.0), c)
    (0.5, 1.0)
    """
    bp = np.unique(curve.knots)
    near = 1e-9 * (curve.domain[1] - curve.domain[0])
    out = []
    for end in span:
        i = int(np.argmin(np.abs(bp - end)))
        out.append(float(bp[i]) if abs(bp[i] - end) <= near else float(end))
    return out[0], out[1]


def _mapped_kinks(panel, other, inner, outer, what, reach, known) -> tuple[np.ndarray, np.ndarray]:
    """``panel``'s kinks (:func:`offset_kinks`) where its rulings there meet ``other``'s offsets
    at ``inner`` and ``outer``: u of ``other`` and smoothness (none where a ruling there does not
    meet the other's offset: the fit then refines on its own)."""
    u, smooth = offset_kinks(panel)
    out_u, out_s = [], []
    for d in (inner, outer):
        try:
            out_u.append(Meeting(panel, other, d, what=what, reach=reach, known=known).meet(u).u_other)
            out_s.append(smooth)
        except GeometryError:
            continue
    return (np.concatenate(out_u), np.concatenate(out_s)) if out_u else (np.zeros(0), np.zeros(0, int))


def _plane_cut(on_mitre, origin, normal, guess, tol, what, kinks=((), ())) -> NurbsCurve:
    """The curve w -> M(u(w), w), w in [0, 1], where the plane (origin, normal) cuts the mitre;
    ``kinks``: the mitre's breakpoints in u and its smoothness there (:func:`curve_kinks`).

    The cut is as smooth as the mitre where it crosses them (a C0 line of the mitre, where a
    panel goes on past its end ruling, puts a corner in it): its fit gets a knot where the plane
    cuts the mitre's line there (:func:`_crossings`), rather than halving its spans until they
    hold the corner (54 spans for a plane cut of the (c) tripod, where 2 to 6 do)."""

    def roots(w):
        u0 = (1 - w) * guess[0] + w * guess[1]

        def g(u, idx=slice(None)):
            return (on_mitre(u, w[idx]) - origin) @ normal

        u1 = secant(g, u0, u0 + 1e-7 * (1 + np.abs(u0)), 1e-15 * (1 + np.abs(u0).max()))
        g1 = g(u1)
        if np.abs(g1).max() > 1e-9 * (1 + np.abs(origin).max()):
            raise ExportError(f"{what}: an end plane of its panel does not cut its mitre")
        return u1

    def points(w):
        return on_mitre(roots(w), w)

    return fit_curve(points, _crossings(on_mitre, origin, normal, *kinks), tol, degree=_DEGREE)


def _crossings(on_mitre, origin, normal, u, smooth):
    """The basis of a fit over w in [0, 1] with a knot where the plane (origin, normal) cuts the
    mitre's lines u = const at the breakpoints ``u`` (as smooth there as ``smooth`` says), or
    [0, 1] without any.  The mitre is linear along w, M(u, w) = (1 − w)·M(u, 0) + w·M(u, 1): the
    plane meets its line at u where w = (origin − M(u, 0))·n / ((M(u, 1) − M(u, 0))·n)."""
    u, smooth = np.asarray(u, float), np.asarray(smooth, int)
    if not len(u):
        return np.array([0.0, 1.0])
    a, b = on_mitre(u, np.zeros(len(u))), on_mitre(u, np.ones(len(u)))
    with np.errstate(divide="ignore", invalid="ignore"):
        w = ((origin - a) @ normal) / ((b - a) @ normal)
    inside = np.isfinite(w) & (w > 1e-9) & (w < 1 - 1e-9)
    if not inside.any():
        return np.array([0.0, 1.0])
    return fit_basis(0.0, 1.0, w[inside], smooth[inside])


def _side(surface, crease_edges, end_edges, what, panel, other, kinks) -> MitreSide:
    inner, outer = crease_edges
    start, end = end_edges
    # the crease edges are the mitre's lines w = 0 and w = 1, run with its u (the outer reversed):
    # given as such, OCCT need not project them (most of the face's time)
    u0, u1 = outer.domain
    loop = [(c, line) for c, line in ((inner, ((0.0, 0.0), (1.0, 0.0))), (end, None),
                                      (outer.reversed(), ((u0 + u1, 1.0), (-1.0, 0.0))), (start.reversed(), None))
            if _length(c) > 1e-12]
    try:
        face = _occ.face_from_wire_on_surface(surface, [c for c, _ in loop], check=False,
                                              lines=[line for _, line in loop])
    except ExportError as exc:
        raise ExportError(f"{what}: the mitre of panel {panel.name!r}: {exc}") from None
    return MitreSide(inner, outer, start, end, face, other, kinks)


def _length(curve: NurbsCurve) -> float:
    pts = curve(np.linspace(*curve.domain, 9))
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
