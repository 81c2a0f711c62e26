"""The sheet thickened into solids: each panel built from its own geometry rather than by OCCT's
offset (the thickness rule itself is :mod:`nurbsfold.sheet.thickness`).

OCCT's ``BRepOffset_MakeOffset`` cannot offset a face with a singular edge (a cone reaching its
apex) and has crashed on whole creased shells.  A developable panel has a simple offset: its normal
N(u) is constant along each ruling, so X(u, v) + t·N(u) = (p + t·N) + v·e is again a ruled surface
with the same rulings.  The solid of one panel is bounded by the panel, its offset (p + tN and
q + tN fitted as B-splines to 1e-9 of the panel size), two ruled side faces along the panel's
lower and upper edges, and the planar quads at its end rulings (dropped where an edge has shrunk
to a point: the cone apex, the tip of a leg).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _occ
from ..geometry.fitting import fit_curve
from ..errors import ExportError
from .thickness import check_thickness
from ..geometry.nurbs import NurbsCurve, common_basis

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


def sheet_solid(model, thickness: float, *, fuse: bool = False) -> SheetSolid:
    """Thicken ``model``'s sheet into valid solids, one per panel (:func:`panel_solid`), written
    as one compound; with ``fuse=True`` they are fused into one solid where OCCT's boolean manages
    it (which takes minutes on a model like the tripod: 18 panels, 300 s here)."""
    check_thickness(thickness)
    parts = [panel_solid(panel, thickness) for panel in model.panels]
    fused = _occ.fuse(parts) if fuse else None
    if fused is not None:
        return SheetSolid(fused, "one solid", _occ.volume(fused), 1)
    compound = _occ.compound(parts)
    return SheetSolid(compound, "per-panel solids", sum(_occ.volume(p) for p in parts), len(parts),
                      parts=tuple(parts))


def _ruled_face(a: NurbsCurve, b: NurbsCurve):
    a, b = common_basis([a, b])
    weights = None if a.weights is None else np.stack([a.weights] * 2, axis=1)
    surface = _occ.surface_to_occ(np.stack([a.poles, b.poles], axis=1), weights, a.knots,
                                  np.array([0.0, 0.0, 1.0, 1.0]), a.degree, 1)
    return _occ.face_from_surface(surface)


def panel_solid(panel, thickness: float):
    """The solid of ``panel`` thickened by ``thickness`` mm on its sheet-normal side."""
    patch, motion = panel.patch, panel.motion
    size = patch.size
    tol = _FIT * size

    def folded(u, v):
        return motion(patch.points(u, v))

    def normal(u):
        return panel.normals(u)

    def offset_curve(v_of_u):
        return fit_curve(lambda u: folded(u, v_of_u(u)) + thickness * normal(u), panel.basis, tol)

    lower = lambda u: panel.v(u, np.zeros_like(u))      # noqa: E731
    upper = lambda u: panel.v(u, np.ones_like(u))       # noqa: E731
    # the offset surface: p + tN and q + tN of the whole patch, ruled (same rulings)
    off_p = fit_curve(lambda u: folded(u, np.zeros_like(u)) + thickness * normal(u), panel.basis, tol)
    off_q = fit_curve(lambda u: folded(u, np.ones_like(u)) + thickness * normal(u), panel.basis, tol)
    off_p, off_q = common_basis([off_p, off_q])
    surface = _occ.surface_to_occ(np.stack([off_p.poles, off_q.poles], axis=1), None, off_p.knots,
                                  np.array([0.0, 0.0, 1.0, 1.0]), off_p.degree, 1)
    # side faces run from the panel's edges (fitted like their offsets, so both rows of the ruled
    # side surface share one polynomial basis; sewing closes the 1e-9 gap to the exact edge)
    lo_mid, hi_mid = (fit_curve(lambda u, f=f: folded(u, f(u)), panel.basis, tol) for f in (lower, upper))
    lo_off, hi_off = offset_curve(lower), offset_curve(upper)
    u0, u1 = panel.domain
    faces = [panel.face(), _ruled_face(lo_mid, lo_off), _ruled_face(hi_mid, hi_off)]
    # end faces and the offset face's loop from the fitted curves' own end points, so that every
    # wire closes exactly (the fits' ends differ from the exact points by up to the fit tolerance)
    loop = [lo_off]
    for u_end, forward in ((u1, True), (u0, False)):
        at = np.array([u_end])
        a, b, a_off, b_off = (c(at)[0] for c in (lo_mid, hi_mid, lo_off, hi_off))
        if np.linalg.norm(b - a) > 1e-9 * size:
            bilinear = _occ.surface_to_occ(np.array([[a, b], [a_off, b_off]]), None, [0, 0, 1, 1],
                                           [0, 0, 1, 1], 1, 1)
            faces.append(_occ.face_from_surface(bilinear))
        if forward:
            loop += [NurbsCurve.line(a_off, b_off), hi_off.reversed()]
        else:
            loop.append(NurbsCurve.line(b_off, a_off))
    loop = [c for c in loop if _length(c) > 1e-9 * size]
    faces.append(_occ.face_from_wire_on_surface(surface, loop))
    try:
        return _occ.solid_from_faces(faces, tolerance=max(1e-6, 10 * tol))
    except ExportError as exc:
        raise ExportError(f"thicken panel {panel.name!r}: {exc}") from None


def _length(curve: NurbsCurve) -> float:
    pts = curve(np.linspace(*curve.domain, 9))
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
