"""Cutter-safe curves: a flat pattern's NURBS as lines and circular arcs, or as polylines.

Many laser and CAM programs read only lines, arcs and polylines, and offset for the kerf only
along closed loops.  This module turns each curve of a :class:`~nurbsfold.sheet.pattern.FlatPattern`
into a :class:`CutterPath` — vertices with a *bulge* per segment (``tan(θ/4)`` of the arc's
signed included angle θ, 0 for a straight segment: the DXF LWPOLYLINE convention) — and joins the
outline pieces into one closed path per boundary loop.

* ``arcs``: **biarc fitting**.  Each smooth piece of the curve (between corners) is covered by pairs of circular arcs
  that leave and reach its ends with the curve's own tangents (the biarc whose two tangent
  lengths are equal), halved where a curve point lies farther
  than half the tolerance from the pair, checked at 32 points per piece.  The arcs meet with a
  common tangent (G1) inside a curve; corners of the curve (C0 knots) stay corners.
* ``polyline``: vertices at parameters whose chord error is below the tolerance
  (:func:`adaptive_parameters`).

Degree-1 curves (lines, polylines) are written as their vertices, exactly, in either mode.

The outline loops are found by joining the OUTLINE pieces end to end (ends within ``1e-6`` of
the pattern's size); outer loops run counter-clockwise and holes (loops inside an odd number of
others) clockwise, as CAM kerf offsets expect.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.geometry.nurbs import NurbsCurve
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
from ..geometry.nurbs import NurbsCurve
from ..sheet.pattern import FlatPattern

#: The ways curves can be written.
CURVE_MODES = ("spline", "arcs", "polyline")
_MAX_INTERVALS = 200_000
_SAMPLES = 32           # curve points checked per biarc
_MAX_DEPTH = 40
_MAX_ARC = np.pi / 2    # the largest included angle of one arc of a biarc
_STRAIGHT = 1e-9        # an arc of smaller bulge (sagitta / half chord) is written straight


def _chord_deviation(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distance of points ``q`` from the segments ``a``-``b`` (all shape (m, 2))."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.where(dd > 0, np.einsum("ij,ij->i", q - a, d) / np.where(dd > 0, dd, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * d - q, axis=1)


def adaptive_parameters(curve: NurbsCurve, tolerance: float = 0.01) -> np.ndarray:
    """Parameters of a polyline approximating ``curve`` with chord error below ``tolerance``.

    Every knot span starts with 4 intervals; an interval is halved while the curve point at
    its midpoint or quarter points lies farther than ``tolerance / 4`` from its chord.

    Parameters
    ----------
    curve:
        The curve.
    tolerance:
        The admissible chord error, in the units of the curve.

    Returns
    -------
    numpy.ndarray
        Increasing parameters from the start to the end of the domain.
    """
    bp = curve.breakpoints
    u = np.concatenate([np.linspace(bp[i], bp[i + 1], 5)[:-1] for i in range(len(bp) - 1)])
    lo, hi = u, np.r_[u[1:], bp[-1]]
    done = []
    limit = tolerance / 4
    while len(lo):
        fr = np.array([0.25, 0.5, 0.75])
        q = curve((lo[:, None] + fr[None, :] * (hi - lo)[:, None]).ravel()).reshape(len(lo), 3, -1)
        a, b = curve(lo), curve(hi)
        dev = np.max([_chord_deviation(a, b, q[:, j]) for j in range(3)], axis=0)
        ok = (dev <= limit) | ((hi - lo) <= 1e-12 * (bp[-1] - bp[0]))
        done.append(lo[ok])
        mid = (lo[~ok] + hi[~ok]) / 2
        lo, hi = np.r_[lo[~ok], mid], np.r_[mid, hi[~ok]]
        if sum(len(d) for d in done) + len(lo) > _MAX_INTERVALS:
            raise ValueError(f"adaptive_parameters: more than {_MAX_INTERVALS} intervals needed")
    return np.r_[np.sort(np.concatenate(done)), bp[-1]]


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


def _distance_to_path(path: CutterPath, q: np.ndarray) -> np.ndarray:
    return np.min([_arc_distances(a[None], b[None], np.array([bulge]), q[None])[0]
                   for a, b, bulge in path.segments()], axis=0)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _bulges(start, tangent, end) -> np.ndarray:
    """The bulges of the arcs leaving ``start`` along ``tangent`` through ``end`` (rows)."""
    chord = end - start
    bulge = np.tan(0.5 * np.arctan2(_cross(tangent, chord), _dot(tangent, chord)))
    return np.where(np.abs(bulge) < _STRAIGHT, 0.0, bulge)


def biarcs(p1, t1, p2, t2):
    """The biarcs with equal tangent lengths from the rows of ``p1`` (unit tangents ``t1``) to
    ``p2`` (unit tangents ``t2``): ``(joint, bulge1, bulge2, exists)``."""
    v = p2 - p1
    vv, vt, vt2 = _dot(v, v), _dot(v, t1 + t2), _dot(v, t2)
    denom = 2.0 * (1.0 - _dot(t1, t2))
    parallel = denom < 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(parallel, vv / (4.0 * vt2),
                     (-vt + np.sqrt(vt * vt + denom * vv)) / np.where(parallel, 1.0, denom))
    exists = (vv > 0) & np.isfinite(d) & (d > 0) & (~parallel | (vt2 > 0))
    d = np.where(exists, d, 0.0)
    joint = (p1 + p2 + d[:, None] * (t1 - t2)) / 2
    return joint, _bulges(p1, t1, joint), -_bulges(p2, -t2, joint), exists


def _arc_distances(a, b, bulge, q):
    """Distances of the points ``q`` (n, s, 2) from the arcs (or segments, bulge 0) ``a``-``b``."""
    chord = b - a
    length = np.linalg.norm(chord, axis=1)
    dd = np.where(length > 0, length**2, 1.0)
    t = np.clip(_dot(q - a[:, None], chord[:, None]) / dd[:, None], 0.0, 1.0)
    straight = np.linalg.norm(a[:, None] + t[..., None] * chord[:, None] - q, axis=2)
    sweep = 4.0 * np.arctan(bulge)
    half = np.abs(np.sin(sweep / 2))
    curved = bulge != 0
    r = np.where(curved, length / (2.0 * np.where(curved, half, 1.0)), 0.0)
    left = np.stack([-chord[:, 1], chord[:, 0]], axis=1) / np.where(length > 0, length, 1.0)[:, None]
    c = (a + b) / 2 + (np.sign(bulge) * r * np.cos(sweep / 2))[:, None] * left
    rel = q - c[:, None]
    a0 = np.arctan2(a[:, 1] - c[:, 1], a[:, 0] - c[:, 0])
    phi = np.arctan2(rel[..., 1], rel[..., 0]) - a0[:, None]
    phi = np.mod(np.where(sweep[:, None] > 0, phi, -phi), 2 * np.pi)
    radial = np.abs(np.linalg.norm(rel, axis=2) - r[:, None])
    ends = np.minimum(np.linalg.norm(q - a[:, None], axis=2), np.linalg.norm(q - b[:, None], axis=2))
    arc = np.where(phi <= np.abs(sweep)[:, None], radial, ends)
    return np.where(curved[:, None], arc, straight)


def _polyline_distances(q, p):
    """Distance of each point ``p`` (n, 2) from the polyline through the rows of ``q`` (n, s, 2)."""
    a, d = q[:, :-1], np.diff(q, axis=1)
    dd = _dot(d, d)
    t = np.clip(_dot(p[:, None] - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.min(np.linalg.norm(a + t[..., None] * d - p[:, None], axis=2), axis=1)


def _c0_breaks(curve: NurbsCurve) -> np.ndarray:
    bp, counts = np.unique(curve.knots, return_counts=True)
    return np.array([b for b, m in zip(bp[1:-1], counts[1:-1]) if m >= curve.degree])


def _fit_biarcs(curve: NurbsCurve, tolerance: float):
    """Biarcs over the curve's smooth pieces (between its C0 knots), intervals halved (all of one
    level at once) until they fit."""
    limit = tolerance / 2
    c0 = _c0_breaks(curve)
    bp = np.r_[curve.domain[0], c0, curve.domain[1]]       # start from the curve's smooth pieces
    lo, hi = bp[:-1].astype(float), bp[1:].astype(float)
    frac = np.linspace(0.0, 1.0, _SAMPLES + 2)[1:-1]
    accepted = []
    for _ in range(_MAX_DEPTH + 1):
        if not len(lo):
            break
        span = hi - lo
        p1, p2 = curve(lo), curve(hi)
        t1 = _unit(curve.derivatives(lo, 1)[1])
        # at a corner (C0 knot) the tangent arriving is the one of the span before it
        t2 = _unit(curve.derivatives(np.where(np.isin(hi, c0), hi - 1e-9 * span, hi), 1)[1])
        joint, b1, b2, exists = biarcs(p1, t1, p2, t2)
        q = curve((lo[:, None] + frac[None, :] * span[:, None]).ravel()).reshape(len(lo), len(frac), -1)
        dev = np.minimum(_arc_distances(p1, joint, b1, q), _arc_distances(joint, p2, b2, q)).max(axis=1)
        ok = (exists & (np.maximum(np.abs(b1), np.abs(b2)) <= np.tan(_MAX_ARC / 4))
              & (dev <= limit) & (_polyline_distances(q, joint) <= limit))
        accepted.append((lo[ok], joint[ok], p2[ok], b1[ok], b2[ok]))
        mid = (lo[~ok] + hi[~ok]) / 2
        lo, hi = np.r_[lo[~ok], mid], np.r_[mid, hi[~ok]]
    else:
        raise InputError(f"--curves arcs: no biarcs within {tolerance} mm near parameter {lo[0]:.6g}")
    if len(lo):
        raise InputError(f"--curves arcs: no biarcs within {tolerance} mm near parameter {lo[0]:.6g}")
    starts, joints, ends, b1, b2 = (np.concatenate(x) for x in zip(*accepted))
    order = np.argsort(starts)
    points = np.empty((2 * len(order) + 1, joints.shape[1]))
    points[0] = curve(bp[:1])[0]
    points[1::2], points[2::2] = joints[order], ends[order]
    bulges = np.empty(2 * len(order))
    bulges[0::2], bulges[1::2] = b1[order], b2[order]
    return points, bulges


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
