"""Trimming a folded sheet by a plane: the part beyond the plane cut away, exactly.

Method (c) slices with planes to reflect; the same slice, with the part beyond the plane dropped
instead of reflected, lays a boundary in a plane (the paper, section 2 (c): the tripod's boundary in
the ground plane).  Each panel is split where the plane meets its bounds (the exact roots of
:mod:`.slicing`); a piece beyond the plane is dropped, a piece on the near side is kept, and a
piece the plane crosses on every ruling keeps its near part, bounded by the plane section
v*(u) = α(u)/β(u) (:class:`~nurbsfold.sheet.panel.PlaneCut`): the new boundary lies in the plane
to rounding.  Unlike a crease, a trim may run along a ruling (a leg whose rulings are horizontal
ends on the ground along one): the panel is split there.  Creases reaching past the plane are cut
with their panels.

Examples
--------
A cylinder wall standing on its ruling ends, trimmed by an oblique plane: what is left lies on
the near side, its new edge in the plane.

>>> import numpy as np
>>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
>>> wall = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])], name="wall")
>>> n = np.array([0.3, 0.0, 1.0]) / np.linalg.norm([0.3, 0.0, 1.0])
>>> cut = trim(wall, [0, 0, 30.0], n)
>>> cut, [type(p.upper).__name__ for p in cut.panels]
(<FoldedModel 'wall': 1 panel, 0 creases>, ['PlaneCut'])
>>> panel = cut.panels[0]
>>> u = np.linspace(*panel.domain, 7)
>>> bool(np.abs((panel.points3d(u, np.ones(7)) - [0, 0, 30.0]) @ n).max() < 1e-13)
True
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...errors import GeometryError
from ...sheet.crease import Crease
from ...sheet.model import FoldedModel
from ...sheet.panel import PlaneCut, bound_values
from .slicing import checked_plane, crossings, heights, shared_splits, side, split


def _may_cross(panel, origin, normal, size: float) -> bool:
    """False where the plane clearly misses ``panel``: all poles of its moved patch strictly on one
    side (a NURBS patch with positive weights lies in the convex hull of its poles, and the panel
    within its patch where its v-bounds stay in [0, 1])."""
    patch = panel.patch
    u = np.linspace(*panel.domain, 65)
    v = np.concatenate([bound_values(panel.lower, u), bound_values(panel.upper, u)])
    weights = patch.p.weights
    if v.min() < -1e-12 or v.max() > 1.0 + 1e-12 or (weights is not None and np.min(weights) <= 0):
        return True
    h = (panel.motion(np.vstack([patch.p.poles, patch.q.poles])) - origin) @ normal
    margin = 1e-9 * size
    return not (h.max() < -margin or h.min() > margin)


def trim(model: FoldedModel, origin, normal, *, name: str | None = None,
         what: str = "the trimming plane") -> FoldedModel:
    """``model`` without its part beyond the plane (origin, normal): the side ``normal`` points to.

    Raises
    ------
    GeometryError
        When the plane misses the sheet (nothing to trim) or takes all of it, when a piece lies
        in the plane, and when a crease would end up with one side only (it lies in the plane).
        ``what`` names the plane in the messages.
    """
    origin, normal = checked_plane(0, (origin, normal))
    size = model.size
    panels, creases = list(model.panels), list(model.creases)
    at = {id(p): crossings(p, PlaneCut(p.patch, origin, normal, p.motion), size, what, rulings_in_plane="split")
          for p in panels if _may_cross(p, origin, normal, size)}
    at = shared_splits(panels, creases, at)     # panels left out above: no split of their own
    out, succ, removed = [], {}, False
    pieces = {}
    for panel in panels:
        parts = split(panel, at[id(panel)], ".t")
        pieces[id(panel)] = parts
        kept = []
        for piece in parts:
            cut = PlaneCut(piece.patch, origin, normal, piece.motion, span=piece.domain)
            where = side(piece, cut, size)
            if where == "in":
                raise GeometryError(f"{what}: {piece.name!r} lies in the plane; move the plane")
            if where == "near":
                kept.append((piece, piece, piece))
                continue
            removed = True
            if where == "beyond":
                kept.append((piece, None, None))
                continue
            creased = set(piece.creased)
            if heights(piece, cut, [np.mean(piece.domain)])[0, 0] < 0:     # the lower bound is near
                kept.append((piece, replace(piece, upper=cut, creased=tuple(sorted(creased & {"lower"}))), None))
            else:
                kept.append((piece, None, replace(piece, lower=cut, creased=tuple(sorted(creased & {"upper"})))))
        survivors = sum(1 for _, lower, upper in kept if lower is not None or upper is not None)
        for piece, lower, upper in kept:
            same = lower is upper
            if survivors == 1:               # one piece left: it keeps its panel's name
                lower = lower and replace(lower, name=panel.name)
                upper = lower if same else upper and replace(upper, name=panel.name)
            succ[(id(piece), "lower")], succ[(id(piece), "upper")] = lower, upper
            if lower is not None or upper is not None:
                out.append(lower if lower is not None else upper)
    if not removed:
        raise GeometryError(f"{what} misses the sheet: every panel lies on its near side, nothing to trim")
    if not out:
        raise GeometryError(f"{what} takes the whole sheet: every panel lies beyond it")
    kept_creases = []
    for crease in creases:
        for x, y in zip(*(pieces[id(p)] for p in crease.panels)):
            a, b = succ[(id(x), crease.sides[0])], succ[(id(y), crease.sides[1])]
            if (a is None) != (b is None):
                raise GeometryError(f"{what}: {crease.name!r} lies in the plane near u={x.domain[0]:.6g} "
                                    "(one side of it is trimmed away, the other kept); move the plane")
            if a is not None:
                kept_creases.append(Crease((a, b), crease.sides, name=crease.name))
    return FoldedModel(out, kept_creases, model.seams, name=name or model.name, tolerance=model.tolerance)
