"""Creases: curves shared by two panels, with their 3D and 2D images, fold angle and M/V.

The fold angle ρ(u) is the angle between the two panels' sheet normals (0 = flat), signed as the
FOLD format does: positive for a valley (the sheet bends towards its normal side, +z of the flat
pattern), negative for a mountain.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..geometry.fitting import fit_curve
from ..geometry.nurbs import NurbsCurve
from ..geometry.rows import cross as _cross
from .panel import Panel, Side, as_side


@dataclass(frozen=True, eq=False)
class Crease:
    """The crease where an edge of ``panels[0]`` meets an edge of ``panels[1]``.

    ``sides`` names which v-bound of each panel is the crease (``"upper"`` or ``"lower"``); both
    panels are parametrised by the same u along it.  A mirror crease joins two panels of one
    patch (the ``upper`` bound of the one below and the ``lower`` bound of the one above); a
    constructive crease joins an input panel to the patch generated on it.  A crease is immutable
    and its curves are derived from its panels (cached on it): a model whose panel changes gets new
    creases (:meth:`~nurbsfold.sheet.model.FoldedModel.replace_panel`), never a stale one.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> crease = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])]).creases[0]
    >>> crease.name, crease.assignment, [p.name for p in crease.panels]
    ('crease 1 on patch 0', 'M', ['patch 0.1a', 'patch 0.1b'])
    >>> np.degrees(crease.fold_angle([0.0, np.pi / 4])).round(6).tolist()   # mountain: negative
    [-109.471221, -70.528779]
    >>> crease.curve3d.degree, crease.curve3d.is_rational               # a plane section: exact NURBS
    (4, True)
    >>> u = np.linspace(*crease.domain, 9)                               # one crease in the pattern,
    >>> float(np.abs(crease.points2d(u, 0) - crease.points2d(u, 1)).max()) < 1e-9   # seen from both panels
    True
    >>> round(crease.curve3d.length(), 6), round(crease.curve2d.length(), 6)
    (91.138922, 91.138922)
    """

    panels: tuple[Panel, Panel]
    sides: tuple[Side, Side] = (Side.UPPER, Side.LOWER)
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "panels", tuple(self.panels))
        object.__setattr__(self, "sides", tuple(as_side(s, f"crease {self.name!r}: side") for s in self.sides))

    @staticmethod
    def _s(side: str) -> float:
        return 1.0 if side == "upper" else 0.0

    @property
    def cut(self):
        """The v-bound of ``panels[0]`` that is this crease (a PlaneCut for mirror creases)."""
        return getattr(self.panels[0], self.sides[0])

    @property
    def patch(self):
        return self.panels[0].patch

    @property
    def domain(self):
        return self.panels[0].domain

    def points3d(self, u) -> np.ndarray:
        """Folded 3D points of the crease at parameters ``u``."""
        u = np.atleast_1d(np.asarray(u, float))
        return self.panels[0].points3d(u, np.full(len(u), self._s(self.sides[0])))

    def points2d(self, u, side: int = 0) -> np.ndarray:
        """Flat-pattern points of the crease, as placed by panel ``side`` (0 or 1)."""
        u = np.atleast_1d(np.asarray(u, float))
        return self.panels[side].points2d(u, np.full(len(u), self._s(self.sides[side])))

    @cached_property
    def curve3d(self) -> NurbsCurve:
        """The folded crease as an exact NURBS (the panel's edge curve moved with the panel)."""
        m = self.panels[0].motion
        return self.panels[0].edge_curve3d(self.sides[0]).transformed(m.matrix, m.offset)

    @cached_property
    def curve2d(self) -> NurbsCurve:
        """The crease in the flat pattern as a 2D B-spline (fitted to the patch tolerance's ``fit``,
        1e-10 of the patch size by default)."""
        return fit_curve(self.points2d, self.panels[0].basis, self.patch.tolerance.fit * self.patch.size,
                         pointwise=True)

    def fold_angle(self, u) -> np.ndarray:
        """Signed fold angle ρ(u) in radians (valley > 0, mountain < 0).

        |ρ| is the angle between the panels' sheet normals; the sign is that of −(n_a × n_b)·T
        with T the crease tangent oriented so that panel a lies on its left in the flat pattern
        (a valley bends the sheet towards its normal side) — robust also where a panel narrows to
        nothing along the crease.
        """
        u = np.atleast_1d(np.asarray(u, float))
        a, b = self.panels
        na, nb = a.normals(u), b.normals(u)
        cross = _cross(na, nb)
        rho = np.arctan2(np.linalg.norm(cross, axis=1), np.einsum("ij,ij->i", na, nb))
        sign = -np.sign(np.einsum("ij,ij->i", cross, self._tangent(u)))
        # folded flat (ρ = π) the normals are opposite and the side has no sign: keep π, not 0
        return np.where(sign == 0, 1.0, sign) * self._a_side * rho

    def _tangent(self, u: np.ndarray) -> np.ndarray:
        """The crease's 3D tangent direction at ``u`` (central differences of its points)."""
        u0, u1 = self.domain
        h = 1e-6 * (u1 - u0)
        lo, hi = np.clip(u - h, u0, u1), np.clip(u + h, u0, u1)
        both = self.points3d(np.r_[hi, lo])            # one evaluation for both sides
        return both[:len(u)] - both[len(u):]

    def oriented(self, a_side: float) -> "Crease":
        """This crease, told which side of its 2D tangent panel a lies on (+1 left, −1 right, as
        :attr:`_a_side` measures it) by the construction that made it, which knows already."""
        self.__dict__["_a_side"] = float(a_side)
        return self

    @cached_property
    def _a_side(self) -> float:
        """+1 if panel a lies to the left of the crease's 2D tangent (as u grows), else −1."""
        u0, u1 = self.domain
        u = np.linspace(u0, u1, 9)[1:-1]
        n = len(u)
        ends = self.points2d(np.r_[u + 1e-6 * (u1 - u0), u - 1e-6 * (u1 - u0), u])
        t2 = ends[:n] - ends[n:2 * n]
        inner = self.panels[0].points2d(u, np.full(n, 0.5)) - ends[2 * n:]
        return float(np.sign(np.sum(t2[:, 0] * inner[:, 1] - t2[:, 1] * inner[:, 0])))

    def ruling_angle(self, u) -> np.ndarray:
        """Angle (rad) between the flat-pattern rulings of the two panels at ``u``: zero along a
        planar crease, where the rulings run straight across it (Fuchs–Tabachnikov)."""
        u = np.atleast_1d(np.asarray(u, float))
        d = [p.points2d(u, np.ones_like(u)) - p.points2d(u, np.zeros_like(u)) for p in self.panels]
        cross = d[0][:, 0] * d[1][:, 1] - d[0][:, 1] * d[1][:, 0]
        angle = np.abs(np.arctan2(cross, np.sum(d[0] * d[1], axis=1)))
        # where a panel narrows to a point (a crease ending on another) its ruling has no direction
        tiny = 1e-9 * self.patch.size
        return np.where(np.minimum(*(np.linalg.norm(x, axis=1) for x in d)) > tiny, angle, 0.0)

    @cached_property
    def assignment(self) -> str:
        """``"V"`` (valley) or ``"M"`` (mountain), from the sign of the fold angle along it."""
        rho = self.fold_angle(np.linspace(*self.domain, 33))
        return "V" if np.sum(rho) > 0 else "M"
