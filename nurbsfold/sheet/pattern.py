"""The neutral data model of a flat pattern: 2D NURBS curves sorted onto drawing layers.

The 2D exporters (:mod:`nurbsfold.export.dxf`, :mod:`nurbsfold.export.svg`,
:mod:`nurbsfold.export.preview`) read only this model, so they do not depend on how the pattern
was developed.  All coordinates are in millimetres.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..geometry.nurbs import NurbsCurve

#: The drawing layers, in drawing order.
LAYERS = ("OUTLINE", "MOUNTAIN", "VALLEY", "RULINGS")
#: The layers of crease tooling (:mod:`nurbsfold.export.tooling`): perforation dashes, cut through
#: the sheet, and score lines, cut part way; drawn after :data:`LAYERS`, only when they hold curves.
TOOLING_LAYERS = ("PERFORATION", "SCORE")
ALL_LAYERS = LAYERS + TOOLING_LAYERS

# Samples per knot span used for the bounding box (a rational arc span bulges at most 90 deg).
_BOUNDS_SAMPLES_PER_SPAN = 64


@dataclass(frozen=True)
class PatternCurve:
    """One curve of a flat pattern.

    Parameters
    ----------
    curve:
        A 2D :class:`~nurbsfold.geometry.nurbs.NurbsCurve` (``dim == 2``), in mm.
    layer:
        One of :data:`ALL_LAYERS`.
    name:
        A free label, e.g. ``"crease 1"`` or ``"panel 0 boundary"``.
    fold_angle:
        For a crease (or a piece of one): ``fold_angle(u)``, its signed fold angle in radians at
        the curve's parameters ``u`` (valley > 0, see :meth:`nurbsfold.sheet.crease.Crease.fold_angle`);
        ``None`` for other curves.  Not part of equality.
    assignment:
        ``"M"`` or ``"V"`` for a crease or its tooling (a perforation or a score keeps the
        assignment of its crease), ``""`` otherwise.
    """

    curve: NurbsCurve
    layer: str
    name: str = ""
    fold_angle: object = field(default=None, compare=False, repr=False)
    assignment: str = ""

    def __post_init__(self):
        if not isinstance(self.curve, NurbsCurve):
            raise InputError(f"curve {self.name!r}: expected a NurbsCurve, got {type(self.curve).__name__}")
        if self.curve.dim != 2:
            raise InputError(f"curve {self.name!r}: expected a 2D curve, got dimension {self.curve.dim}")
        if self.layer not in ALL_LAYERS:
            raise InputError(f"curve {self.name!r}: layer must be one of {ALL_LAYERS}, got {self.layer!r}")
        if self.assignment not in ("", "M", "V"):
            raise InputError(f"curve {self.name!r}: assignment must be 'M', 'V' or '', got {self.assignment!r}")


def _dense_parameters(curve: NurbsCurve, per_span: int) -> np.ndarray:
    bp = curve.breakpoints
    steps = np.arange(per_span) / per_span
    return np.r_[(bp[:-1, None] + np.diff(bp)[:, None] * steps[None, :]).ravel(), bp[-1]]


def curve_bounds(curve: NurbsCurve) -> tuple[np.ndarray, np.ndarray]:
    """Per-coordinate minimum and maximum of ``curve``.

    Dense sampling locates each extreme; a bounded scalar minimisation between the neighbouring
    samples then refines it (to ~1e-10 of the parameter range), so the box is tight also for
    large arcs.  A degree-1 curve is the polyline through its poles: its box is theirs, exactly.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``lo`` and ``hi``, each of shape ``(dim,)``.
    """
    if curve.degree == 1:
        poles = np.asarray(curve.poles, dtype=float)
        return poles.min(axis=0), poles.max(axis=0)
    from scipy.optimize import minimize_scalar     # on first use: the CLI starts fast

    u = _dense_parameters(curve, _BOUNDS_SAMPLES_PER_SPAN)
    pts = curve(u)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    tol = 1e-10 * (u[-1] - u[0])
    for j in range(curve.dim):
        for sign, out in ((1.0, lo), (-1.0, hi)):
            i = int(np.argmin(sign * pts[:, j]))
            a, b = u[max(i - 1, 0)], u[min(i + 1, len(u) - 1)]
            res = minimize_scalar(lambda t: sign * curve([t])[0, j], bounds=(a, b),
                                  method="bounded", options={"xatol": tol})
            value = curve([res.x])[0, j]
            out[j] = min(out[j], value) if sign > 0 else max(out[j], value)
    return lo, hi


def _sampled_box(curve: NurbsCurve) -> tuple[np.ndarray, np.ndarray]:
    """The box of ``curve``'s dense samples (of its poles for a degree-1 curve: exact)."""
    pts = curve.poles if curve.degree == 1 else curve(_dense_parameters(curve, _BOUNDS_SAMPLES_PER_SPAN))
    return pts.min(axis=0), pts.max(axis=0)


def dense_points(curve: NurbsCurve, per_span: int = _BOUNDS_SAMPLES_PER_SPAN) -> np.ndarray:
    """Points of ``curve`` at ``per_span`` uniform parameters in every knot span, shape (m, dim).

    Parameters
    ----------
    curve:
        The curve to sample.
    per_span:
        Number of intervals per non-empty knot span.

    Returns
    -------
    numpy.ndarray
        The points, including both end points.
    """
    return curve(_dense_parameters(curve, per_span))


@dataclass(frozen=True)
class FlatPattern:
    """A flat pattern: a tuple of :class:`PatternCurve` (outline, creases, rulings).

    Parameters
    ----------
    curves:
        The curves; any iterable is converted to a tuple.
    """

    curves: tuple[PatternCurve, ...]

    def __post_init__(self):
        curves = tuple(self.curves)
        for i, c in enumerate(curves):
            if not isinstance(c, PatternCurve):
                raise InputError(f"curves[{i}]: expected a PatternCurve, got {type(c).__name__}")
        object.__setattr__(self, "curves", curves)

    def bounds(self) -> tuple[float, float, float, float]:
        """Bounding box ``(xmin, ymin, xmax, ymax)`` of every curve (dense sampling, refined).

        Raises
        ------
        InputError
            If the pattern has no curves.
        """
        if not self.curves:
            raise InputError("pattern: an empty pattern has no bounds")
        if "_bounds" not in self.__dict__:          # measured once: a pattern is immutable
            self.__dict__["_bounds"] = self._measure_bounds()
        return self.__dict__["_bounds"]

    def _measure_bounds(self) -> tuple[float, float, float, float]:
        # the sampled boxes first; only the curves that reach within 1 % of the pattern's size of
        # its sampled box (far more than sampling at 64 points a span can miss) are refined
        sampled = [_sampled_box(c.curve) for c in self.curves]
        lo = np.min([b[0] for b in sampled], axis=0)
        hi = np.max([b[1] for b in sampled], axis=0)
        margin = 1e-2 * float(np.linalg.norm(hi - lo))
        boxes = [curve_bounds(c.curve) if (np.any(b[0] <= lo + margin) or np.any(b[1] >= hi - margin)) else b
                 for c, b in zip(self.curves, sampled)]
        lo = np.min([b[0] for b in boxes], axis=0)
        hi = np.max([b[1] for b in boxes], axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def by_layer(self, layer: str) -> tuple[PatternCurve, ...]:
        """The curves on ``layer`` (one of :data:`ALL_LAYERS`), in their original order.

        Raises
        ------
        InputError
            If ``layer`` is not a known layer name.
        """
        if layer not in ALL_LAYERS:
            raise InputError(f"layer: must be one of {ALL_LAYERS}, got {layer!r}")
        return tuple(c for c in self.curves if c.layer == layer)
