"""Space curves sampled as points: curvature, torsion, inflections and the split into simpler
sub-curves (straight segments, circular arcs, conics, free-form pieces).

Curvature and torsion come from analytic derivatives when the caller has them (an exact B-rep
edge: κ = |c'×c''|/|c'|³, τ = (c'×c'')·c'''/|c'×c''|²) and from the polyline otherwise (a mesh
crease: turning angle per unit length, rotation of the discrete binormal per unit length).

An **inflection** of a space curve is where its curvature vanishes and the osculating plane flips
(the binormal turns by more than 90° between two curved samples); across a straight piece the
flip is reported at the piece's middle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .fits import circle_fit, conic_fit, extent, line_fit, unit

#: Sub-curve kinds, simplest first (a tie in coverage goes to the simpler kind).
PIECE_KINDS = ("line", "arc", "conic", "curve")
_MIN_SAMPLES = {"line": 3, "arc": 4, "conic": 6}
_MIN_VERTICES = {"line": 3, "arc": 5, "conic": 7}     # a polyline's vertices: fits that can fail


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative chord length along ``points`` (0 at the first)."""
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]


def analytic_frame(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray):
    """Curvature, torsion and unit binormal (zero where κ = 0) from derivatives c', c'', c'''."""
    b = np.cross(d1, d2)
    bn = np.linalg.norm(b, axis=1)
    speed = np.linalg.norm(d1, axis=1)
    kappa = bn / np.where(speed > 0, speed, np.inf) ** 3
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(bn > 0, np.einsum("ij,ij->i", b, d3) / bn ** 2, 0.0)
    return kappa, np.nan_to_num(tau), unit(b)


def discrete_frame(points: np.ndarray):
    """Curvature, torsion and binormal of a polyline at its vertices (ends copy their neighbour)."""
    p = np.asarray(points, float)
    n = len(p)
    kappa, tau, binormal = np.zeros(n), np.zeros(n), np.zeros((n, 3))
    if n < 3:
        return kappa, tau, binormal
    a, b = p[1:-1] - p[:-2], p[2:] - p[1:-1]
    la, lb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    cross = np.cross(a, b)
    turn = np.arctan2(np.linalg.norm(cross, axis=1), np.einsum("ij,ij->i", a, b))
    kappa[1:-1] = 2 * turn / (la + lb)
    binormal[1:-1] = unit(cross)
    if n >= 4:
        b0, b1 = binormal[1:-2], binormal[2:-1]
        ok = (np.linalg.norm(b0, axis=1) > 0) & (np.linalg.norm(b1, axis=1) > 0)
        ang = np.arctan2(np.einsum("ij,ij->i", np.cross(b0, b1), unit(b[:-1])), np.einsum("ij,ij->i", b0, b1))
        t = np.where(ok, ang / lb[:-1], 0.0)
        tau[1:-2] += t / 2
        tau[2:-1] += t / 2
    kappa[0], kappa[-1], binormal[0], binormal[-1] = kappa[1], kappa[-2], binormal[1], binormal[-2]
    return kappa, tau, binormal


@dataclass
class Inflection:
    """Where the osculating plane flips: ``point``, its arc-length ``fraction`` along the curve,
    and ``kind``: ``"zero curvature"`` or ``"across straight piece"``."""

    point: list
    fraction: float
    kind: str


def inflections(points: np.ndarray, kappa: np.ndarray, binormal: np.ndarray, curved: np.ndarray) -> list[Inflection]:
    """Inflections of a sampled curve: binormal flips between successive samples marked
    ``curved`` (a boolean mask); the other samples are straight and skipped."""
    s = arc_length(points)
    total = s[-1] if s[-1] > 0 else 1.0
    curved = np.flatnonzero(np.asarray(curved, bool) & (np.linalg.norm(binormal, axis=1) > 0))
    out = []
    for i, j in zip(curved[:-1], curved[1:]):
        if np.dot(binormal[i], binormal[j]) >= 0:
            continue
        if j == i + 1:
            # linear zero of the signed curvature between the two samples
            w = kappa[i] / (kappa[i] + kappa[j])
            pt, frac, kind = points[i] + w * (points[j] - points[i]), (s[i] + w * (s[j] - s[i])) / total, "zero curvature"
        else:
            m = (i + j) // 2
            pt, frac, kind = points[m], s[m] / total, "across straight piece"
        out.append(Inflection(np.asarray(pt, float).tolist(), float(frac), kind))
    return out


@dataclass
class Piece:
    """A sub-curve: samples ``start`` .. ``stop`` (inclusive) of the curve, its ``kind``, length
    (mm), largest fit distance (mm) and the fitted parameters (``radius``, ``centre``, ``normal``
    of an arc; ``conic`` type; ``direction`` of a line)."""

    kind: str
    start: int
    stop: int
    length: float
    error: float
    parameters: dict = field(default_factory=dict)


def _fit(kind: str, pts: np.ndarray):
    """(largest distance, parameters) of the ``kind`` fit to ``pts``."""
    if kind == "line":
        a, b = pts[0], pts[-1]
        d = b - a
        ln = np.linalg.norm(d)
        if ln == 0:
            return np.inf, {}
        d = d / ln
        r = (pts - a) - np.outer((pts - a) @ d, d)
        err = float(np.linalg.norm(r, axis=1).max())
        # the points must also run monotonically along the chord (no folding back)
        t = (pts - a) @ d
        if np.any(np.diff(t) < -1e-12 * ln):
            err = np.inf
        return err, {"direction": d.tolist()}
    if kind == "arc":
        c = circle_fit(pts)
        if not np.isfinite(c.radius) or c.radius > 1e4 * extent(pts):
            return np.inf, {}
        return c.error, {"radius": c.radius, "centre": c.centre.tolist(), "normal": c.normal.tolist()}
    c = conic_fit(pts)
    a, b, cc, d, e, f = c.coefficients
    det = np.linalg.det(np.array([[a, b / 2, d / 2], [b / 2, cc, e / 2], [d / 2, e / 2, f]]))
    if abs(det) <= 1e-6 * np.abs(c.coefficients).max() ** 3:
        return np.inf, {}          # a degenerate conic (a pair of lines) is no simpler than its lines
    return c.error, {"conic": c.kind, "normal": c.normal.tolist()}


def polyline_deviation(points: np.ndarray) -> np.ndarray:
    """Distance of every vertex from the chord of its two neighbours (0 at the ends)."""
    p = np.asarray(points, float)
    out = np.zeros(len(p))
    if len(p) >= 3:
        chord = p[2:] - p[:-2]
        cn = np.linalg.norm(chord, axis=1)
        out[1:-1] = np.linalg.norm(np.cross(p[1:-1] - p[:-2], chord), axis=1) / np.where(cn > 0, cn, np.inf)
    return out


def _reach(kind: str, pts: np.ndarray, i: int, stop: int, tol: float, minimum: dict) -> int:
    """The last index j <= stop such that samples i..j fit ``kind`` within ``tol`` (exponential
    search then bisection; i + min - 1 when even the shortest piece fails, i.e. no piece)."""
    lo = i + minimum[kind] - 1
    if lo > stop or _fit(kind, pts[i:lo + 1])[0] > tol:
        return i
    step, hi = 1, lo
    while hi < stop:
        cand = min(stop, lo + step)
        if _fit(kind, pts[i:cand + 1])[0] <= tol:
            hi, lo, step = cand, cand, step * 2
        else:
            hi = cand
            break
    if _fit(kind, pts[i:hi + 1])[0] <= tol:
        return hi
    good, bad = lo, hi
    while bad - good > 1:
        mid = (good + bad) // 2
        if _fit(kind, pts[i:mid + 1])[0] <= tol:
            good = mid
        else:
            bad = mid
    return good


def split_into_pieces(points: np.ndarray, breaks=(), tol: float = 1e-9, min_length: float = 0.05,
                polyline: bool = False) -> list[Piece]:
    """Split a sampled curve into lines, circular arcs, conics and free-form pieces.

    Parameters
    ----------
    points : (n, 3) array
    breaks : sample indices where the curve must be cut (ends of B-rep edges, patch changes).
    tol : largest fit distance, relative to the curve's length.
    min_length : shortest simple piece, relative to the curve's length (shorter fits are free-form).
    polyline : the samples are a mesh polyline (its vertices are all there is): a single edge
        counts as a straight piece when it is at least ``min_length`` long.
    """
    p = np.asarray(points, float)
    n = len(p)
    s = arc_length(p)
    total = s[-1]
    if n < 2 or total == 0:
        return []
    abs_tol, min_len = tol * total, min_length * total
    cuts = sorted({0, n - 1, *[int(b) for b in breaks if 0 < b < n - 1]})
    pieces: list[Piece] = []

    def emit(kind, i, j, err=0.0, params=None):
        if kind == "curve" and pieces and pieces[-1].kind == "curve" and pieces[-1].stop == i:
            last = pieces[-1]
            last.stop, last.length = j, float(s[j] - s[last.start])
            return
        pieces.append(Piece(kind, i, j, float(s[j] - s[i]), float(err), params or {}))

    def simple_at(i, stop, lo):
        """The best simple piece starting at i (in the part lo..stop): (kind, j) or None."""
        best = None
        for kind in ("line", "arc", "conic"):
            j = _reach(kind, p, i, stop, abs_tol, _MIN_VERTICES if polyline else _MIN_SAMPLES)
            if j > i and s[j] - s[i] >= min_len and (best is None or j > best[1]):
                best = (kind, j)
        if best is None and polyline and s[i + 1] - s[i] >= min_len:
            # a single mesh edge is a straight piece when it is all of its part, or at least
            # twice as long as the edges beside it
            h = np.diff(s)
            near = [h[k] for k in (i - 1, i + 1) if lo <= k < stop]
            if (i, i + 1) == (lo, stop) or (near and h[i] >= 2 * max(near)):
                best = ("line", i + 1)
        return best

    for a, b in zip(cuts[:-1], cuts[1:]):
        i = a
        while i < b:
            best = simple_at(i, b, a)
            if best is not None:
                kind, j = best
                err, params = _fit(kind, p[i:j + 1]) if j - i >= 2 or kind != "line" else (0.0, {
                    "direction": unit(p[j] - p[i]).tolist()})
                emit(kind, i, j, err, params)
                i = j
                continue
            j = i + 1
            while j < b and simple_at(j, b, a) is None:
                j += 1
            emit("curve", i, j)
            i = j
    for pc in pieces:
        if pc.kind == "curve":
            pc.error = 0.0
            pc.parameters = {"planarity": float(_planarity(p[pc.start:pc.stop + 1]))}
    return pieces


def _planarity(pts: np.ndarray) -> float:
    if len(pts) < 4:
        return 0.0
    c = pts - pts.mean(axis=0)
    return float(np.abs(c @ np.linalg.svd(c, full_matrices=False)[2][-1]).max())


def straightness(points: np.ndarray) -> float:
    """Largest distance of the points from their best line (mm)."""
    return line_fit(points)[2] if len(points) > 2 else 0.0
