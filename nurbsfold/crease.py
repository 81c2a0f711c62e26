"""Creases: curves shared by two panels, with their 3D and 2D images, fold angle and M/V.

The fold angle ρ(u) is the angle between the two panels' sheet normals (0 = flat), signed as the
FOLD format does: positive for a valley (the sheet bends towards its normal side, +z of the flat
pattern), negative for a mountain.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .develop import fit_curve
from .nurbs import NurbsCurve
from .panel import Panel


@dataclass(eq=False)
class Crease:
    """The crease where an edge of ``panels[0]`` meets an edge of ``panels[1]``.

    ``sides`` names which v-bound of each panel is the crease (``"upper"`` or ``"lower"``); both
    panels are parametrised by the same u along it.  A mirror crease joins two panels of one
    patch (the ``upper`` bound of the one below and the ``lower`` bound of the one above); a
    constructive crease joins an input panel to the patch generated on it.
    """

    panels: tuple[Panel, Panel]
    sides: tuple[str, str] = ("upper", "lower")
    name: str = ""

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
        """The crease in the flat pattern as a 2D B-spline (fitted to 1e-10 of the patch size)."""
        return fit_curve(self.points2d, self.patch.p, 1e-10 * self.patch.size)

    def fold_angle(self, u) -> np.ndarray:
        """Signed fold angle ρ(u) in radians (valley > 0, mountain < 0)."""
        u = np.atleast_1d(np.asarray(u, float))
        a, b = self.panels
        na, nb = a.normals(u), b.normals(u)
        rho = np.arctan2(np.linalg.norm(np.cross(na, nb), axis=1), np.einsum("ij,ij->i", na, nb))
        # direction from the crease into panel b (the v-above side), in 3D
        s_b = self._s(self.sides[1])
        inward = 1e-3 if s_b == 0.0 else 1.0 - 1e-3
        into_b = b.points3d(u, np.full(len(u), inward)) - self.points3d(u)
        valley = np.einsum("ij,ij->i", na, into_b) > 0
        return np.where(valley, rho, -rho)

    @cached_property
    def assignment(self) -> str:
        """``"V"`` (valley) or ``"M"`` (mountain), from the sign of the fold angle along it."""
        rho = self.fold_angle(np.linspace(*self.domain, 33))
        return "V" if np.sum(rho) > 0 else "M"
