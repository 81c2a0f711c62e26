"""How a panel's ruled surface goes on past its end rulings, where a thick sheet's offset creases
reach (:func:`nurbsfold.sheet.offset.meet`).

On each ruling u of a crease, one panel's offset meets its neighbour's offset on another ruling w
of the neighbour (the offset crease runs obliquely to the rulings, §3 of the paper): near an end
ruling, w can lie past the neighbour's end ruling, and the mitre of the crease reaches as far.  What
the panel is there:

- inside its patch's u domain, the patch itself (a panel covering part of a patch);
- past the patch's end ruling across a smooth seam, the panel on the next patch that carries on
  the sheet there (the same end ruling, the same side of the crease): the ruled surface goes on as
  the sheet does, so two creases meeting at the seam get one mitre surface there;
- past a free end ruling of the sheet, the ruled surface's first-order continuation
  p(u₁) + (u − u₁)·p′(u₁), e(u₁) + (u − u₁)·e′(u₁): it lies in the tangent plane along the end
  ruling (developable, its normal the end ruling's), and its offsets meet the neighbour's where a
  polynomial continuation of a cubic directrix can curl away from them.

Examples
--------
>>> import numpy as np
>>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
>>> wall = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 5.0])])
>>> base, ruling, normal = Continuation(wall).rulings(wall.panels[0], [np.pi / 2 + 0.1])
>>> base[0, 1:].round(9).tolist(), bool(base[0, 0] < 0)      # past the end: on the tangent at (0, 10, 0)
([10.0, 0.0], True)
>>> ruling.round(9).tolist(), normal.round(9).tolist()           # the end ruling's direction and normal
([[0.0, 0.0, 5.0]], [[0.0, 1.0, 0.0]])
"""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (n, 3) arrays (``np.cross`` without its axis handling, which
    costs twice the product on the few hundred rulings of a fit's sample)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def own_rulings(panel, u) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Base point M·p(u), ruling M·e(u), unit sheet normal N(u), M·p′(u) and M·e′(u) of ``panel``'s
    patch at ``u``, placed in 3D (N the unit (p′ + e′/2) × e, turned with the motion's orientation)."""
    (p, dp), (e, de) = panel.patch.rulings(np.atleast_1d(np.asarray(u, float)), 1)
    n = cross(dp + 0.5 * de, e)
    n *= panel.motion.orientation / np.linalg.norm(n, axis=1, keepdims=True)
    m = panel.motion.matrix
    return panel.motion(p), e @ m.T, n @ m.T, dp @ m.T, de @ m.T


class Continuation:
    """The panels of ``model`` continued past their end rulings (the module text); without a
    model every end ruling is free (tangent planes)."""

    def __init__(self, model=None):
        self.model = model
        self._next: dict = {}

    def rulings(self, panel, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Base point, ruling and unit sheet normal of ``panel`` continued, at ``u`` (any real)."""
        u = np.atleast_1d(np.asarray(u, float))
        lo, hi = panel.patch.domain
        base, ruling, normal, _, _ = own_rulings(panel, np.clip(u, lo, hi))
        for k, past in ((0, u < lo), (1, u > hi)):
            if past.any():
                base[past], ruling[past], normal[past] = self._past(panel, k, u[past])
        return base, ruling, normal

    def _past(self, panel, k: int, u):
        end = panel.patch.domain[k]
        beyond = np.abs(u - end)
        nxt = self.across(panel, k)
        if nxt is None:
            # the first-order continuation p + s·p′, e + s·e′: it stays in the tangent plane along
            # the end ruling, where p′ + v·e′ lies for every v (a developable's tangent plane is
            # constant along the ruling); a cone's rulings fan on about its apex
            base, ruling, normal, dp, de = own_rulings(panel, [end])
            s = (u - end)[:, None]
            return base + s * dp, ruling + s * de, np.repeat(normal, len(u), 0)
        other, k_other, ratio, flip, sign = nxt
        start = other.patch.domain[k_other]
        base, ruling, normal = self.rulings(other, start + (1 if k_other == 0 else -1) * ratio * beyond)
        if flip:
            base, ruling = base + ruling, -ruling
        return base, ruling, sign * normal

    def across(self, panel, k: int):
        """The panel carrying on the sheet past ``panel``'s end ruling k (0 start, 1 end) across a
        seam, as (panel, its end, the ratio of the directrix speeds, whether its rulings run the
        other way, the sign that turns its sheet normal into this one's), or None at a free end."""
        key = (id(panel), k)
        if key not in self._next and self.model is not None:
            self._next[key] = self._across(panel, k)
        return self._next.get(key)

    def leads(self, creases) -> dict:
        """Per crease (``id``), the panel its mitre is parametrised by (its rulings pair the inner
        and outer offset creases, :mod:`nurbsfold.sheet.mitre`): the crease's first panel, but
        where a crease goes on across a seam as another crease, the panel that carries on the same
        side of the sheet, so that the two creases' mitres are one surface past the seam."""
        on = {}
        for crease in creases:
            for panel in crease.panels:
                on.setdefault(id(panel), []).append(crease)

        def other(crease, panel):
            a, b = crease.panels
            return b if a is panel else a

        lead: dict = {}
        for first in creases:
            if id(first) in lead:
                continue
            lead[id(first)] = first.panels[0]
            queue = [first]
            while queue:
                crease = queue.pop()
                mine = lead[id(crease)]
                for k in (0, 1):
                    ahead, beside = self.across(mine, k), self.across(other(crease, mine), k)
                    if ahead is None or beside is None:
                        continue
                    for nxt in on.get(id(ahead[0]), []):
                        if id(nxt) not in lead and other(nxt, ahead[0]) is beside[0]:
                            lead[id(nxt)] = ahead[0]
                            queue.append(nxt)
        return lead

    def _across(self, panel, k: int):
        from .panel import reaches

        model, name = self.model, ("start", "end")[k]
        if model is None or not reaches(panel, name):
            return None
        base, ruling, normal, dp, de = own_rulings(panel, [panel.patch.domain[k]])
        s = np.linspace(0.1, 0.9, 5)
        inside = panel.points3d(np.full(5, panel.patch.domain[k]), s)       # inside the end ruling, off its creases
        tol = model.tolerance.seam * panel.patch.size
        if np.linalg.norm(inside[-1] - inside[0]) <= tol:
            return None                   # the panel ends in a point there (a crease through its corner)
        for seam in model.seams:
            for mine, theirs in (("a", "b"), ("b", "a")):
                patch, end = getattr(seam, f"patch_{mine}"), getattr(seam, f"end_{mine}")
                other_patch, other_end = getattr(seam, f"patch_{theirs}"), getattr(seam, f"end_{theirs}")
                if patch is not panel.patch or end != name or other_end not in ("start", "end"):
                    continue
                k_other = 0 if other_end == "start" else 1
                for other in model.panels_of(other_patch):
                    if other is panel or not reaches(other, other_end):
                        continue
                    u_other = other.patch.domain[k_other]
                    lo, hi = other.points3d([u_other, u_other], [0.0, 1.0])
                    t = (inside - lo) @ (hi - lo) / ((hi - lo) @ (hi - lo))
                    off = np.linalg.norm(lo + t[:, None] * (hi - lo) - inside, axis=1)
                    if off.max() > tol or t.min() < -1e-9 or t.max() > 1 + 1e-9:
                        continue
                    b2, r2, n2, dp2, de2 = own_rulings(other, [u_other])
                    if abs(n2[0] @ normal[0]) < 1 - 1e-9:
                        continue          # not the same smooth sheet (folded against it)
                    # the speeds of the rulings' midpoints (a cone's directrix may be its apex)
                    ratio = float(np.linalg.norm(dp + 0.5 * de) / np.linalg.norm(dp2 + 0.5 * de2))
                    return other, k_other, ratio, bool(r2[0] @ ruling[0] < 0), float(np.sign(n2[0] @ normal[0]))
        return None
