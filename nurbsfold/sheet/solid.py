"""The sheet thickened into solids: each panel built from its own geometry rather than by OCCT's
offset (the thickness rule itself is :mod:`nurbsfold.sheet.thickness`, where the sheet lies
around the designed surface :class:`nurbsfold.sheet.offset.SheetOffset`).

OCCT's ``BRepOffset_MakeOffset`` cannot offset a face with a singular edge (a cone reaching its
apex) and has crashed on whole creased shells.  A developable panel has a simple offset: its normal
N(u) is constant along each ruling, so X(u, v) + d·N(u) = (p + d·N) + v·e is again a ruled surface
with the same rulings (:mod:`nurbsfold.sheet.offset`).  The solid of one panel lies between its
offsets at the sheet's inner and outer faces: on each, the ruled surface joining the panel's two
edges there (fitted as B-splines to 1e-9 of the panel size on one basis, as functions of the
panel's u, so that the surface's rulings are the offset's own), built on its whole parameter
rectangle.  Its sides: at a crease, the crease's mitre (:mod:`nurbsfold.sheet.mitre`), shared with the panel on
the other side; at a free edge, the ruled surface along the sheet normal between the edge's inner
and outer offsets; at the end rulings, the planar faces spanned by the ruling and the normal there
(shared with the next panel across a smooth seam).  A crease whose panels' offsets do not meet
(tangent or folded flat on some ruling) is left unmitred, alone: its two panels get side faces
along the normal there (``SheetSolid.not_mitred`` says which crease and ruling).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import _occ
from ..errors import ExportError, GeometryError
from ..geometry.fitting import fit_curves
from ..geometry.nurbs import NurbsCurve, common_basis
from .continuation import Continuation, own_rulings
from .mitre import MitreSide, fit_basis, mitre, offset_kinks
from .offset import Meeting, Meetings, SheetOffset, check_creases

_FIT = 1e-9


@dataclass
class SheetSolid:
    """The thickened sheet: ``shape`` to write, how it was made, and its volume."""

    shape: object
    how: str          # "one solid" (the panel solids fused), "per-panel solids", "per-face prisms"
    volume: float
    solids: int
    checked: bool = False      # every part passed BRepCheck as it was built (no need to check again)
    parts: tuple | None = None  # the panel solids, one per panel, when they were not fused
    not_mitred: str = ""       # why some creases are not mitred ("" where all are, or there are none)
    unmitred: tuple = ()       # the names of the creases not mitred

    def handed_out(self, *, occ: bool = False) -> "SheetSolid":
        """A copy holding instances of the shapes (moving them leaves these alone), as build123d
        objects, or as raw OCCT shapes with ``occ=True`` (what the exporters use)."""
        hand = _occ.instance if occ else (lambda s: _occ.to_build123d(_occ.instance(s)))
        parts = None if self.parts is None else tuple(hand(p) for p in self.parts)
        return dataclasses.replace(self, shape=hand(self.shape), parts=parts)


def sheet_solid(model, thickness: float, *, fuse: bool = False, offset="mid") -> SheetSolid:
    """Thicken ``model``'s sheet into valid solids, one per panel (:func:`panel_solid`), written
    as one compound; with ``fuse=True`` they are fused into one solid where OCCT's boolean manages
    it (which takes minutes on a model like the tripod: 18 panels, 300 s here).

    ``offset`` (``inner``, ``mid``, ``outer`` or a fraction K of the thickness, or a
    :class:`SheetOffset`) places the sheet around the designed surface: between its offsets −K·T
    and (1 − K)·T, mitred at the creases."""
    sheet = offset if isinstance(offset, SheetOffset) else SheetOffset(thickness, offset)
    check_creases(model)
    reach, known = Continuation(model), Meetings()        # the roots found, shared by every fit
    creases, refused = list(model.creases), {}
    while True:
        # a crease whose panels' offsets do not meet (tangent or folded flat on some ruling) is not
        # mitred: its two panels get side faces along the normal there, and the report says which
        # crease and ruling (``not_mitred``); the other creases are mitred as before
        try:
            domains = solid_domains(model, sheet, creases, reach, known=known)
            mitres: dict[tuple[int, str], MitreSide] = {}
            leads = reach.leads(creases)
            for crease in creases:
                try:
                    sides = mitre(crease, sheet.inner, sheet.outer, domains, reach, leads[id(crease)], known=known)
                except GeometryError as exc:
                    raise _Refused(crease) from exc
                for panel, side, m in zip(crease.panels, crease.sides, sides):
                    mitres[(id(panel), str(side))] = m
            break
        except _Refused as exc:
            refused[exc.crease.name] = str(exc.__cause__)
            creases.remove(exc.crease)
    not_mitred = "; ".join(refused.values())
    how = "per-panel solids" + (f", not mitred ({not_mitred})" if not_mitred else "")
    built = [panel_solid(panel, sheet, {s: mitres.get((id(panel), s)) for s in ("lower", "upper")},
                         domain=domains.get(id(panel)), reach=reach, known=known)
             for panel in model.panels]
    parts = [part for part, _ in built]
    fused = _occ.fuse(parts) if fuse else None
    if fused is not None:
        return SheetSolid(fused, how.replace("per-panel solids", "one solid"), _occ.volume(fused), 1,
                          not_mitred=not_mitred, unmitred=tuple(refused))
    compound = _occ.compound(parts)
    # each part passed BRepCheck as a solid (``_occ.solid_from_faces``): the writer need not check again
    return SheetSolid(compound, how, sum(v for _, v in built), len(parts), checked=True,
                      parts=tuple(parts), not_mitred=not_mitred, unmitred=tuple(refused))


class _Refused(Exception):
    """A crease that cannot be mitred (its GeometryError is the cause)."""

    def __init__(self, crease):
        super().__init__(crease.name)
        self.crease = crease


def solid_domains(model, sheet: SheetOffset, creases=None, reach=None, samples: int = 129, *, known=None) -> dict:
    """The u intervals of the panels whose edges' offsets cross (``id(panel)`` -> (u0, u1)).

    Where a panel narrows to a point between a crease and another edge (the tip of a leg), the
    crease's offset crosses the other edge on one of the sheet's faces before the tip: the panel's
    solid ends at the ruling where they meet (a secant root of v_upper − v_lower = 0 on the worse
    face), the rest of the tip being mitred away by its neighbours' solids.  ``creases``: the
    creases mitred (default: all of ``model``'s); ``reach``: how the panels go on past their end
    rulings (:class:`~nurbsfold.sheet.continuation.Continuation`); ``known``: the
    :class:`~nurbsfold.sheet.offset.Meetings` to share the roots found with."""
    from .offset import secant

    other = {}
    for crease in model.creases if creases is None else creases:
        a, b = crease.panels
        other[(id(a), str(crease.sides[0]))] = b, crease
        other[(id(b), str(crease.sides[1]))] = a, crease
    out = {}
    for panel in model.panels:
        lo, hi = other.get((id(panel), "lower")), other.get((id(panel), "upper"))
        if lo is None and hi is None:
            continue
        u0, u1 = panel.domain
        for d in (sheet.inner, sheet.outer):
            def edge(u, neighbour, s, d=d):
                if neighbour is None:
                    return panel.v(u, np.full(len(u), s))
                try:
                    return Meeting(panel, neighbour[0], d, what=f"crease {neighbour[1].name!r}", reach=reach,
                                   known=known).meet(u).v
                except GeometryError as exc:
                    raise _Refused(neighbour[1]) from exc

            def width(u, idx=None):
                return edge(u, hi, 1.0) - edge(u, lo, 0.0)

            u = np.linspace(u0, u1, samples)
            w = width(u)
            if np.all(w > 0):
                continue
            keep = np.flatnonzero(w > 0)
            if not len(keep):
                raise ExportError(f"thicken panel {panel.name!r}: its edges' offsets at {d:g} cross all along it "
                                  "(the sheet is thicker than the panel is wide)")
            i, j = keep[0], keep[-1]
            if i > 0:
                u0 = max(u0, float(secant(width, u[i - 1:i], u[i:i + 1], 1e-15 * (u1 - u0))[0]))
            if j < samples - 1:
                u1 = min(u1, float(secant(width, u[j:j + 1], u[j + 1:j + 2], 1e-15 * (u1 - u0))[0]))
        if (u0, u1) != panel.domain:
            out[id(panel)] = (u0, u1)
    return out


def _ruled_face(a: NurbsCurve, b: NurbsCurve):
    """The face of the ruled surface joining ``a`` and ``b`` (on one basis), over its whole
    parameter rectangle: its rulings join a(u) and b(u)."""
    a, b = common_basis([a, b])
    weights = None if a.weights is None else np.stack([a.weights] * 2, axis=1)
    surface = _occ.surface_to_occ(np.stack([a.poles, b.poles], axis=1), weights, a.knots,
                                  np.array([0.0, 0.0, 1.0, 1.0]), a.degree, 1)
    return _occ.face_from_surface(surface)


def panel_edges(panel, sheet, mitres: dict | None = None, *, domain=None, reach=None, known=None) -> dict:
    """The edges of ``panel``'s solid along its two sides, each on the sheet's inner and outer
    offsets, as the panel's u grows: ``{"lower": (inner, outer), "upper": (inner, outer)}``.

    At a free side the side's offsets along the sheet normal; at a crease (``mitres[side]`` a
    :class:`MitreSide`) where the panel's offset rulings meet the neighbour's offsets
    (:func:`~nurbsfold.sheet.offset.meet`, the neighbour continued past its end rulings as
    ``reach`` says; the mitre's own edges where they run with the panel's u, reproduced).  All four are fitted at once on one basis (the panel's kinks and those its
    neighbours' map onto it, :func:`~nurbsfold.sheet.mitre.fit_basis`), so that each offset face
    is the ruled surface of two of them with the same poles' knots: its rulings are the panel's
    offset rulings."""
    mitres = mitres or {}
    u0, u1 = domain if domain is not None else panel.domain
    levels = (sheet.inner, sheet.outer)
    kinks = [offset_kinks(panel)] + [m.kinks for m in mitres.values() if m is not None]
    crossing = {(side, d): Meeting(panel, m.other, d, what=f"panel {panel.name!r} {side} crease", reach=reach,
                                   known=known)
                for side, m in mitres.items() if m is not None and not m.lead for d in levels}
    basis = fit_basis(u0, u1, np.concatenate([k[0] for k in kinks]), np.concatenate([k[1] for k in kinks]))

    def rows(u):
        base, ruling, normal, _, _ = own_rulings(panel, u)      # one evaluation for every free edge
        out = []
        for side, s in (("lower", 0.0), ("upper", 1.0)):
            m = mitres.get(side)
            if m is None:
                edge = base + panel.v(u, np.full(len(u), s))[:, None] * ruling
                out += [edge + d * normal for d in levels]
            elif m.lead:                        # the mitre's own edges: the basis holds them
                out += [m.inner(u), m.outer(u)]
            else:
                out += [crossing[(side, d)](u) for d in levels]
        return out

    lower_in, lower_out, upper_in, upper_out = fit_curves(rows, basis, _FIT * panel.patch.size, degree=5)
    return {"lower": (lower_in, lower_out), "upper": (upper_in, upper_out)}


def panel_solid(panel, sheet, mitres: dict | None = None, *, domain=None, reach=None, known=None):
    """The solid of ``panel`` between the offsets ``sheet.inner`` and ``sheet.outer`` (a
    :class:`SheetOffset`, or a thickness in mm: the sheet on the normal side of the panel), bounded
    at its creases by their mitres (``mitres``: ``"lower"`` / ``"upper"`` -> :class:`MitreSide`),
    between the end rulings of ``domain`` (default: the panel's); ``reach``: how the panels go on
    past their end rulings (:class:`~nurbsfold.sheet.continuation.Continuation`).  Returns the
    solid (checked by BRepCheck) and its volume.

    Each face is built on its own surface's parameter rectangle (no trimming curves to project)
    but for the mitre of a crease's second panel and the planar end faces: the offset faces are
    the ruled surfaces of the panel's edges (:func:`panel_edges`), a free side the ruled surface
    of its inner and outer edges (its rulings along the sheet normal)."""
    if not isinstance(sheet, SheetOffset):
        sheet = SheetOffset(sheet, "inner")
    mitres = mitres or {}
    size = panel.patch.size
    edges = panel_edges(panel, sheet, mitres, domain=domain, reach=reach, known=known)
    faces = []
    for k in (0, 1):
        lower, upper = _pinched(edges["lower"][k], edges["upper"][k], 10 * _FIT * size)
        faces.append(_ruled_face(lower, upper))
    for side in ("lower", "upper"):
        m = mitres.get(side)
        faces.append(m.face if m is not None else _ruled_face(*edges[side]))
    for k in (0, 1):
        face = _end_face(panel, edges, k, mitres)
        if face is not None:
            faces.append(face)
    try:
        return _occ.solid_from_faces(faces, tolerance=max(1e-6, 10 * _FIT * size))
    except ExportError as exc:
        raise ExportError(f"thicken panel {panel.name!r}: {exc}") from None


def _pinched(a: NurbsCurve, b: NurbsCurve, tol: float) -> tuple[NurbsCurve, NurbsCurve]:
    """``a`` and ``b`` with the ends where they meet to ``tol`` (the tip of a panel) put on one
    point, their middle: the ruled surface between them ends in a point there (a degenerate edge)."""
    pa, pb = a.poles.copy(), b.poles.copy()
    for i in (0, -1):
        if np.linalg.norm(pa[i] - pb[i]) <= tol:
            pa[i] = pb[i] = (pa[i] + pb[i]) / 2
    return a.with_poles(pa), b.with_poles(pb)


def _end(curve: NurbsCurve, k: int) -> np.ndarray:
    return curve(np.array([curve.domain[k]]))[0]


def _end_face(panel, edges, k: int, mitres):
    """The planar face at the panel's start (k = 0) or end ruling: between the inner and outer
    offset rulings, closed by each side's edge there (a mitre's, or along the normal)."""
    (lo_in, lo_out), (hi_in, hi_out) = edges["lower"], edges["upper"]
    a, b, a_off, b_off = (_end(c, k) for c in (lo_in, hi_in, lo_out, hi_out))

    def side_edge(side, x_in, x_out):
        m = mitres.get(side)
        if m is None:
            return NurbsCurve.line(x_in, x_out)
        return m.start if k == 0 else m.end

    loop = [NurbsCurve.line(a, b), side_edge("upper", b, b_off), NurbsCurve.line(b_off, a_off),
            side_edge("lower", a, a_off).reversed()]
    loop = [c for c in loop if _length(c) > 1e-9 * panel.patch.size]
    if len(loop) < 3 and all(_length(c) <= 1e-9 * panel.patch.size for c in loop[:1]):
        return None
    try:
        return _occ.planar_face(loop, check=False)
    except ExportError as exc:
        raise ExportError(f"thicken panel {panel.name!r}, its {'start' if k == 0 else 'end'} ruling: {exc}") from None


def _length(curve: NurbsCurve) -> float:
    pts = curve(np.linspace(*curve.domain, 9))
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
