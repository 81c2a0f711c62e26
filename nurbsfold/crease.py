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
from .panel import Panel, PlaneCut


@dataclass(eq=False)
class Crease:
    """The crease between ``panels[0]`` (its ``upper`` bound) and ``panels[1]`` (its ``lower``).

    Attributes
    ----------
    cut:
        The :class:`~nurbsfold.panel.PlaneCut` that defines the crease on the patch.
    panels:
        (panel on the v-below side, panel on the v-above side).
    """

    cut: PlaneCut
    panels: tuple[Panel, Panel]
    name: str = ""

    @property
    def patch(self):
        return self.cut.patch

    @property
    def domain(self):
        return self.patch.domain

    def points3d(self, u) -> np.ndarray:
        """Folded 3D points of the crease at patch parameters ``u``."""
        u = np.atleast_1d(np.asarray(u, float))
        return self.panels[0].motion(self.patch.points(u, self.cut(u)))

    def points2d(self, u, side: int = 0) -> np.ndarray:
        """Flat-pattern points of the crease, as placed by panel ``side`` (0 or 1)."""
        u = np.atleast_1d(np.asarray(u, float))
        return self.panels[side].placement(self.patch.development.points(u, self.cut(u)))

    @cached_property
    def curve3d(self) -> NurbsCurve:
        """The folded crease as an exact NURBS (the planar-cut curve moved with its panel)."""
        m = self.panels[0].motion
        return self.cut.curve3d.transformed(m.matrix, m.offset)

    @cached_property
    def curve2d(self) -> NurbsCurve:
        """The crease in the flat pattern as a 2D B-spline (fitted to 1e-10 of the patch size)."""
        return fit_curve(self.points2d, self.patch.p.breakpoints, 1e-10 * self.patch.size)

    def fold_angle(self, u) -> np.ndarray:
        """Signed fold angle ρ(u) in radians (valley > 0, mountain < 0)."""
        u = np.atleast_1d(np.asarray(u, float))
        a, b = self.panels
        na, nb = a.normals(u), b.normals(u)
        rho = np.arccos(np.clip(np.einsum("ij,ij->i", na, nb), -1.0, 1.0))
        # direction from the crease into panel b (the v-above side), in 3D
        v = self.cut(u)
        eps = 1e-3 * (b.v(u, np.ones_like(u)) - v)
        into_b = b.motion(self.patch.points(u, v + eps)) - a.motion(self.patch.points(u, v))
        valley = np.einsum("ij,ij->i", na, into_b) > 0
        return np.where(valley, rho, -rho)

    @cached_property
    def assignment(self) -> str:
        """``"V"`` (valley) or ``"M"`` (mountain), from the sign of the fold angle along it."""
        rho = self.fold_angle(np.linspace(*self.domain, 33))
        return "V" if np.sum(rho) > 0 else "M"
