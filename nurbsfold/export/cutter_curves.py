"""Cutter-safe curves: a flat pattern's NURBS as lines and circular arcs, or as polylines.

Many laser and CAM programs read only lines, arcs and polylines, and offset for the kerf only
along closed loops.  This module turns each curve of a :class:`~nurbsfold.pattern.FlatPattern`
into a :class:`CutterPath` — vertices with a *bulge* per segment (``tan(θ/4)`` of the arc's
signed included angle θ, 0 for a straight segment: the DXF LWPOLYLINE convention) — and joins the
outline pieces into one closed path per boundary loop.

* ``arcs``: **biarc fitting**.  Each knot span of the curve is covered by pairs of circular arcs
  that leave and reach its ends with the curve's own tangents (the biarc of equal tangent
  lengths; Bolton 1975, as in common CAM practice), halved where a curve point lies farther
  than half the tolerance from the pair, checked at 32 points per piece.  The arcs meet with a
  common tangent (G1) inside a curve; corners of the curve (C0 knots) stay corners.
* ``polyline``: vertices at parameters whose chord error is below the tolerance
  (:func:`nurbsfold.export.svg.adaptive_parameters`).

Degree-1 curves (lines, polylines) are written as their vertices, exactly, in either mode.

The outline loops are found by joining the OUTLINE pieces end to end (ends within ``1e-6`` of
the pattern's size); outer loops run counter-clockwise and holes (loops inside an odd number of
others) clockwise, as CAM kerf offsets expect.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.nurbs import NurbsCurve
>>> arc3 = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
>>> quarter = NurbsCurve(arc3.degree, arc3.knots, arc3.poles[:, :2], arc3.weights)
>>> path = curve_path(quarter, "arcs", 0.01)
>>> float(np.abs(path.points[-1] - [0.0, 10.0]).max()) < 1e-12, len(path.bulges) >= 2
(True, True)
>>> round(float(path.deviation(quarter)), 6) <= 0.005
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..nurbs import NurbsCurve
from ..pattern import FlatPattern
from .svg import adaptive_parameters

#: The ways curves can be written.
CURVE_MODES = ("spline", "arcs", "polyline")
_SAMPLES = 32           # curve points checked per biarc
_MAX_DEPTH = 40
_MAX_ARC = np.pi / 2    # the largest included angle of one arc of a biarc
_STRAIGHT = 1e-9        # an arc of smaller bulge (sagitta / half chord) is written straight


@dataclass(frozen=True)
class CutterPath:
    """Vertices ``points`` (m, 2) and the ``bulges`` of the segments between them (m − 1 of them;
    m of them when ``closed``, the last segment returning to the first vertex)."""

    points: np.ndarray
    bulges: np.ndarray
    closed: bool = False

    def reversed(self) -> "CutterPath":
        if self.closed:
            pts = np.r_[self.points[:1], self.points[1:][::-1]]
            return CutterPath(pts, -self.bulges[::-1], True)
        return CutterPath(self.points[::-1], -self.bulges[::-1], False)

    def segments(self):
        """``(start, end, bulge)`` of every segment."""
        pts = np.r_[self.points, self.points[:1]] if self.closed else self.points
        return [(pts[i], pts[i + 1], float(b)) for i, b in enumerate(self.bulges)]

    def sample(self, per_arc: int = 64) -> np.ndarray:
        """Points along the path (arcs sampled uniformly in angle), for areas and drawings."""
        out = [self.points[:1]]
        for a, b, bulge in self.segments():
            if bulge == 0.0:
                out.append(b[None])
                continue
            c, r, a0, sweep = arc_geometry(a, b, bulge)
            t = a0 + sweep * np.linspace(0, 1, per_arc + 1)[1:]
            out.append(c + r * np.stack([np.cos(t), np.sin(t)], axis=1))
        return np.concatenate(out)

    def deviation(self, curve: NurbsCurve, samples: int = 4000) -> float:
        """Largest distance of ``samples`` points of ``curve`` from the path."""
        pts = curve(np.linspace(*curve.domain, samples))
        return float(np.max(_distance_to_path(self, pts)))


def arc_geometry(a, b, bulge: float):
    """Centre, radius, start angle and signed sweep of the arc from ``a`` to ``b`` with ``bulge``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    chord = b - a
    length = float(np.hypot(*chord))
    sweep = 4.0 * np.arctan(bulge)
    r = length / (2.0 * abs(np.sin(sweep / 2)))
    left = np.array([-chord[1], chord[0]]) / length
    c = (a + b) / 2 + np.sign(bulge) * left * r * np.cos(sweep / 2)
    return c, r, float(np.arctan2(*(a - c)[::-1])), float(sweep)


def _distance_to_segment(a, b, q):
    d = b - a
    dd = float(d @ d)
    t = np.clip(((q - a) @ d) / dd, 0.0, 1.0) if dd > 0 else np.zeros(len(q))
    return np.linalg.norm(a + t[:, None] * d - q, axis=1)


def _distance_to_arc(a, b, bulge, q):
    if bulge == 0.0:
        return _distance_to_segment(a, b, q)
    c, r, a0, sweep = arc_geometry(a, b, bulge)
    rel = q - c
    phi = np.arctan2(rel[:, 1], rel[:, 0]) - a0
    phi = np.mod(phi if sweep > 0 else -phi, 2 * np.pi)
    inside = phi <= abs(sweep)
    radial = np.abs(np.linalg.norm(rel, axis=1) - r)
    ends = np.minimum(np.linalg.norm(q - a, axis=1), np.linalg.norm(q - b, axis=1))
    return np.where(inside, radial, ends)


def _distance_to_path(path: CutterPath, q: np.ndarray) -> np.ndarray:
    return np.min([_distance_to_arc(a, b, bulge, q) for a, b, bulge in path.segments()], axis=0)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _bulge(start, tangent, end) -> float:
    """The bulge of the arc leaving ``start`` along ``tangent`` through ``end``."""
    chord = end - start
    theta = 2.0 * np.arctan2(tangent[0] * chord[1] - tangent[1] * chord[0], tangent @ chord)
    bulge = float(np.tan(theta / 4))
    return 0.0 if abs(bulge) < _STRAIGHT else bulge


def biarc(p1, t1, p2, t2):
    """The biarc from ``p1`` (unit tangent ``t1``) to ``p2`` (unit tangent ``t2``) with equal
    tangent lengths: ``(joint, bulge1, bulge2)``, or ``None`` where none exists."""
    v = p2 - p1
    vv = float(v @ v)
    if vv == 0.0:
        return None
    t = t1 + t2
    denom = 2.0 * (1.0 - float(t1 @ t2))
    vt = float(v @ t)
    if denom < 1e-12:
        if v @ t2 <= 0:
            return None
        d = vv / (4.0 * float(v @ t2))
    else:
        d = (-vt + np.sqrt(vt * vt + denom * vv)) / denom
    if not d > 0:
        return None
    joint = (p1 + p2 + d * (t1 - t2)) / 2
    b1 = _bulge(p1, t1, joint)
    b2 = -_bulge(p2, -t2, joint)
    return joint, b1, b2


def _c0_breaks(curve: NurbsCurve) -> set:
    bp, counts = np.unique(curve.knots, return_counts=True)
    return {float(b) for b, m in zip(bp[1:-1], counts[1:-1]) if m >= curve.degree}


def _tangent(curve, u, side, c0, span):
    at = u - 1e-9 * span if side < 0 and float(u) in c0 else u
    return _unit(curve.derivatives([at], 1)[1][0])


def _fit_biarcs(curve: NurbsCurve, tolerance: float):
    limit = tolerance / 2
    c0 = _c0_breaks(curve)
    bp = curve.breakpoints
    points, bulges = [curve([bp[0]])[0]], []
    stack = [(float(a), float(b), 0) for a, b in zip(bp[:-1], bp[1:])][::-1]
    while stack:
        ua, ub, depth = stack.pop()
        span = ub - ua
        p1, p2 = points[-1], curve([ub])[0]
        t1, t2 = _tangent(curve, ua, +1, c0, span), _tangent(curve, ub, -1, c0, span)
        fit = biarc(p1, t1, p2, t2)
        ok = False
        if fit is not None:
            joint, b1, b2 = fit
            if max(abs(b1), abs(b2)) <= np.tan(_MAX_ARC / 4):
                q = curve(np.linspace(ua, ub, _SAMPLES + 2)[1:-1])
                dev = np.minimum(_distance_to_arc(p1, joint, b1, q), _distance_to_arc(joint, p2, b2, q))
                back = _distance_to_segment_set(q, joint)
                ok = float(dev.max()) <= limit and back <= limit
        if ok:
            points += [joint, p2]
            bulges += [b1, b2]
        elif depth >= _MAX_DEPTH:
            raise InputError(f"--curves arcs: no biarcs within {tolerance} mm near parameter {ua:.6g}")
        else:
            mid = (ua + ub) / 2
            stack += [(mid, ub, depth + 1), (ua, mid, depth + 1)]
    return np.array(points), np.array(bulges)


def _distance_to_segment_set(q: np.ndarray, p: np.ndarray) -> float:
    """Distance of the point ``p`` from the polyline through ``q`` (the biarc's joint from the curve)."""
    a, d = q[:-1], np.diff(q, axis=0)
    dd = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + t[:, None] * d - p, axis=1)))


def curve_path(curve: NurbsCurve, mode: str, tolerance: float) -> CutterPath:
    """``curve`` as a :class:`CutterPath` by ``mode`` ``"arcs"`` or ``"polyline"``, every curve
    point within ``tolerance`` (mm) of it."""
    if mode not in ("arcs", "polyline"):
        raise InputError(f"--curves: a cutter path is 'arcs' or 'polyline', got {mode!r}")
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"--tolerance: must be a positive number of mm, got {tolerance!r}")
    if curve.degree == 1:
        pts = np.asarray(curve.poles, float)
        return CutterPath(pts, np.zeros(len(pts) - 1))
    if mode == "polyline":
        pts = curve(adaptive_parameters(curve, tolerance))
        return CutterPath(pts, np.zeros(len(pts) - 1))
    pts, bulges = _fit_biarcs(curve, tolerance)
    return CutterPath(pts, bulges)


def _join(paths: list[CutterPath], tol: float) -> list[CutterPath]:
    """Chain open paths end to end into closed loops (and open chains where they do not close)."""
    todo = list(paths)
    out = []
    while todo:
        chain = todo.pop(0)
        pts, bulges = list(chain.points), list(chain.bulges)
        while np.linalg.norm(pts[-1] - pts[0]) > tol or len(pts) < 3:
            end = pts[-1]
            match = None
            for k, p in enumerate(todo):
                if np.linalg.norm(p.points[0] - end) <= tol:
                    match = (k, p)
                    break
                if np.linalg.norm(p.points[-1] - end) <= tol:
                    match = (k, p.reversed())
                    break
            if match is None:
                break
            todo.pop(match[0])
            pts += list(match[1].points[1:])
            bulges += list(match[1].bulges)
        if len(pts) >= 3 and np.linalg.norm(pts[-1] - pts[0]) <= tol:
            out.append(CutterPath(np.array(pts[:-1]), np.array(bulges), True))
        else:
            out.append(CutterPath(np.array(pts), np.array(bulges), False))
    return out


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _inside(point, poly) -> bool:
    x, y = point
    xs, ys = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(xs, -1), np.roll(ys, -1)
    crosses = (ys > y) != (yn > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = xs + (y - ys) * (xn - xs) / (yn - ys)
    return bool(np.sum(crosses & (x < xi)) % 2)


def outline_loops(paths: list[CutterPath], size: float) -> list[CutterPath]:
    """The outline pieces joined into loops; outer loops counter-clockwise, holes clockwise."""
    loops = _join(paths, 1e-6 * max(size, 1.0))
    polys = [p.sample(16) for p in loops]
    out = []
    for i, loop in enumerate(loops):
        if not loop.closed:
            out.append(loop)
            continue
        depth = sum(_inside(loop.points[0], polys[j]) for j in range(len(loops)) if j != i and loops[j].closed)
        ccw = _signed_area(polys[i]) > 0
        out.append(loop if ccw == (depth % 2 == 0) else loop.reversed())
    return out


@dataclass(frozen=True)
class CutterDrawing:
    """A pattern as cutter paths: ``(layer, name, path)`` triples, outline loops first."""

    items: tuple
    mode: str
    tolerance: float

    def by_layer(self, layer: str):
        return [(name, path) for lay, name, path in self.items if lay == layer]


def cutter_drawing(pattern: FlatPattern, mode: str, tolerance: float) -> CutterDrawing:
    """Every curve of ``pattern`` as a cutter path (``mode`` ``"arcs"`` or ``"polyline"``), the
    OUTLINE pieces joined into one closed path per boundary loop (named ``outline loop K``)."""
    outline = [curve_path(c.curve, mode, tolerance) for c in pattern.by_layer("OUTLINE")]
    items = []
    if outline:
        xmin, ymin, xmax, ymax = pattern.bounds()
        loops = outline_loops(outline, max(xmax - xmin, ymax - ymin))
        items += [("OUTLINE", f"outline loop {k + 1}", p) for k, p in enumerate(loops)]
    items += [(c.layer, c.name, curve_path(c.curve, mode, tolerance))
              for c in pattern.curves if c.layer != "OUTLINE"]
    return CutterDrawing(tuple(items), mode, tolerance)


def _arc_box(a, b, bulge):
    pts = [a, b]
    if bulge != 0.0:
        c, r, a0, sweep = arc_geometry(a, b, bulge)
        lo, hi = (a0, a0 + sweep) if sweep > 0 else (a0 + sweep, a0)
        for k in range(int(np.floor(lo / (np.pi / 2))), int(np.ceil(hi / (np.pi / 2))) + 1):
            t = k * np.pi / 2
            if lo < t < hi:
                pts.append(c + r * np.array([np.cos(t), np.sin(t)]))
    return np.array(pts)


def path_bounds(paths) -> tuple[float, float, float, float]:
    """The exact box ``(xmin, ymin, xmax, ymax)`` of cutter paths (arcs' extreme points included)."""
    pts = np.concatenate([_arc_box(a, b, bulge) for p in paths for a, b, bulge in p.segments()]
                         + [p.points for p in paths])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])
