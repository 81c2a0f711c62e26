"""Collisions: where a folded sheet passes through itself.

A sheet folded along curved creases may pass through itself in two ways, and both are checked:

* **Along a crease**, the fold angle ρ(u) reaches ±180° (the sheet folds flat onto itself) or
  changes sign (through 180° the two panels swap sides, and one passes through the other; through
  0 mountain and valley swap).  :func:`fold_defects` measures it per crease from the exact panel
  normals.
* **Away from creases**, two panels cross: neighbours around a crease whose reflected rulings reach
  back into the kept part, or panels far apart on the sheet.  :func:`collisions` finds them in two
  phases: a broad phase on the panels' bounding boxes, then a narrow phase on triangle meshes
  sampled from the exact panels (every ruling straight, the directrix sampled so that each mesh
  segment turns by at most ``turn`` degrees), where an edge of one panel's mesh crossing a
  triangle of the other is a collision.  The narrow phase tests only the triangles whose boxes
  meet, found from each mesh's grid of cells as a box hierarchy
  (:mod:`nurbsfold.geometry.grid_boxes`), so that neighbours, whose boxes always overlap, cost
  the cells along what they share rather than every triangle against every other.  Panels that
  share a crease, a seam or a corner touch there by design: the triangles of both panels that
  touch the shared boundary are not tested against each other (a band one mesh row wide on each
  side), everything else is.

The meshes stand in for the exact surfaces to within their chord error (about
``size · turn² / 8`` of a curved panel's directrix, well below 1e-3 of the size at the default
4°): crossings deeper than that are found, touching contacts (a crossing of depth zero) are not.

Examples
--------
A cylinder wall folded by a plane nearly perpendicular to its rulings: the reflected part comes
back onto the wall, and its rulings cross it.

>>> import numpy as np
>>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
>>> wave = NurbsCurve.interpolate([0, 1, 2, 3], [[0, 0, 0], [40, 25, 0], [80, -10, 0], [125, 10, 0]])
>>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(wave, [0, 0, 40.0])])
>>> folded = mirror_fold(sheet, [([0, 0, 25], [0.2, 0, 1])], flat_folds="keep", check_collisions=False)
>>> d = fold_defects(folded.creases[0])
>>> d.sign_changes > 0, round(d.largest_deg, 1)
(True, 179.9)
>>> gentle = mirror_fold(sheet, [([0, 0, 25], [0.0, 0.6, 1])], check_collisions=False)
>>> collisions(gentle)
[]
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from itertools import chain

import numpy as np

from ..geometry.rows import cross as _cross

FLAT_FOLD = 1e-8            # rad: a fold angle this close to 0 or 180 deg has no reliable sign


@dataclass(frozen=True)
class FoldDefects:
    """What the fold angle of one crease does along it (radians, valley > 0).

    ``largest`` is max |ρ|, ``span_deg`` (min ρ, max ρ) in degrees; ``folds_flat`` says it reaches 180° (to ``1e-8`` rad) somewhere,
    ``flat_inside`` that it does so inside the crease, not only at one of its two ends (where the
    sheet's edge ruling comes to lie on the sheet: a touch along the boundary, not a crossing);
    ``sign_changes`` counts the changes of sign between neighbouring samples (ignoring samples
    within 1e-8 rad of 0 or 180°, where the sign is not defined); ``where`` is the first such
    pair of parameters u, or ``None``; ``through_flat`` says whether that first change passes
    through 180° (the panels swap sides: one passes through the other) rather than through 0
    (mountain and valley swap).
    """

    largest: float
    span_deg: tuple[float, float]
    folds_flat: bool
    flat_inside: bool
    sign_changes: int
    where: tuple[float, float] | None
    through_flat: bool

    @property
    def largest_deg(self) -> float:
        return float(np.degrees(self.largest))

    @property
    def sound(self) -> bool:
        """Neither flat-folded inside the crease nor changing sign."""
        return not self.flat_inside and self.sign_changes == 0


def fold_defects(crease, u=257) -> FoldDefects:
    """Measure how the fold angle of ``crease`` behaves along it (see :class:`FoldDefects`), at
    ``u`` (parameters along the crease, or their number, uniform over its domain)."""
    u = np.linspace(*crease.domain, u) if np.ndim(u) == 0 else np.asarray(u, float)
    rho = crease.fold_angle(u)
    margin = np.minimum(np.abs(rho), np.pi - np.abs(rho))
    ok = np.flatnonzero(margin > FLAT_FOLD)
    flips = np.flatnonzero(np.sign(rho[ok][1:]) != np.sign(rho[ok][:-1]))
    where, through_flat = None, False
    if len(flips):
        i, j = ok[flips[0]], ok[flips[0] + 1]
        where = (float(u[i]), float(u[j]))
        through_flat = bool(abs(rho[i]) + abs(rho[j]) >= np.pi)
    flat = np.pi - np.abs(rho) <= FLAT_FOLD
    span = (float(np.degrees(rho.min())), float(np.degrees(rho.max())))
    return FoldDefects(float(np.abs(rho).max()), span, bool(flat.any()), bool(flat[1:-1].any()), int(len(flips)),
                       where, through_flat)


# ------------------------------------------------------------------------------- panel meshes
def panel_mesh(panel, turn: float = 4.0, rows: int = 16, max_columns: int = 512):
    """Triangle mesh of ``panel`` on a (columns × ``rows``) grid of its coordinates (u, s):
    rulings are straight, so rows only set the band width; columns are uniform in u, as many as
    keep each segment of the panel's two v-edges turning by at most ``turn`` degrees (at least 16,
    at most ``max_columns``).  Returns (vertices, triangles, boundary segments as vertex pairs)."""
    u0, u1 = panel.domain
    fine = np.linspace(u0, u1, 513)
    worst = 0.0
    edges = panel.points3d(np.r_[fine, fine], np.r_[np.zeros(len(fine)), np.ones(len(fine))])
    chords = np.diff(edges.reshape(2, len(fine), 3), axis=1)       # s = 0 and s = 1, in one evaluation
    lengths = np.linalg.norm(chords, axis=2)
    longest = float(lengths.sum(axis=1).max())
    for chord, length in zip(chords, lengths):
        if length.sum() <= 1e-9 * longest:
            continue            # an edge shrunk to a point (a fan's centre, a cone's apex): its
            #                     rounding has no direction to turn (it asked for the most columns)
        keep = length > 1e-12 * max(float(length.sum()), 1e-300)
        c = chord[keep] / length[keep, None]
        if len(c) > 1:
            cos = np.clip(np.einsum("ij,ij->i", c[1:], c[:-1]), -1.0, 1.0)
            worst = max(worst, float(np.arccos(cos).max()))
    columns = int(np.clip(np.ceil(np.degrees(worst) * 512 / max(turn, 1e-9)) + 1, 16, max_columns))
    u = np.linspace(u0, u1, columns)
    uu, ss = np.meshgrid(u, np.linspace(0.0, 1.0, rows), indexing="ij")
    # the grid's vertices and, for the chord error of the two curved edges, their exact midpoints
    # (against the chords' midpoints), in one evaluation
    mid = (u[1:] + u[:-1]) / 2
    both = panel.points3d(np.r_[uu.ravel(), mid, mid], np.r_[ss.ravel(), np.zeros(len(mid)), np.ones(len(mid))])
    vertices, exact = both[:uu.size], both[uu.size:].reshape(2, len(mid), 3)
    sag = 0.0
    for side, j in ((0, 0), (1, rows - 1)):
        chord = vertices.reshape(columns, rows, 3)[:, j]
        sag = max(sag, float(np.linalg.norm(exact[side] - (chord[1:] + chord[:-1]) / 2, axis=1).max()))
    return vertices, _grid_triangles(columns, rows), _grid_boundary_pairs(columns, rows), sag


@lru_cache(maxsize=64)
def _grid_triangles(nu: int, ns: int) -> np.ndarray:
    """The triangles of a (nu × ns) grid, two a cell (the same for every mesh of that grid:
    made once, read-only)."""
    i, j = np.meshgrid(np.arange(nu - 1), np.arange(ns - 1), indexing="ij")
    a = (i * ns + j).ravel()
    b, c, d = a + ns, a + ns + 1, a + 1
    out = np.concatenate([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)])
    out.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _grid_boundary_pairs(nu: int, ns: int) -> np.ndarray:
    """The boundary segments of a (nu × ns) grid as vertex pairs (made once, read-only)."""
    idx = np.arange(nu * ns).reshape(nu, ns)
    loop = np.concatenate([idx[:, 0], idx[-1, 1:], idx[-2::-1, -1], idx[0, -2:0:-1], idx[:1, 0]])
    out = np.stack([loop[:-1], loop[1:]], axis=1)
    out.setflags(write=False)
    return out


# ---------------------------------------------------------------------------------- collisions
@dataclass(frozen=True)
class Collision:
    """Panels ``a`` and ``b`` (indices into the model's panels, a < b) cross near ``point``."""

    a: int
    b: int
    point: tuple[float, float, float]


def collisions(model, turn: float = 4.0, rows: int = 16) -> list[Collision]:
    """The pairs of panels of ``model`` that pass through each other away from what they share
    (one :class:`Collision` per pair, sorted), by the two phases described in the module: the
    broad phase and the triangle pairs whose boxes meet for all pairs of panels at once, then,
    pair by pair, what is left of the narrow phase."""
    from ..geometry.grid_boxes import GridBoxes, meeting_triangles_of

    size = model.size
    meshes = [panel_mesh(p, turn, rows) for p in model.panels]
    boxes = [GridBoxes(m[0], len(m[0]) // rows, rows) for m in meshes]
    outlines = [_Outline(m[0][m[2]]) for m in meshes]
    pad = 1e-9 * size
    # broad phase: the pairs of panels whose boxes meet
    lo, hi = (np.array([b.levels[-1][k].reshape(3) for b in boxes]) for k in (0, 1))
    apart = ((lo[:, None] > hi[None] + pad) | (lo[None] > hi[:, None] + pad)).any(axis=2)
    i, j = np.nonzero(np.triu(~apart, 1))
    pairs = np.stack([i, j], axis=1)
    pair, ta, tb = meeting_triangles_of(boxes, pairs)
    # the triangles of all meshes, as vertex indices into all their vertices
    first = np.r_[0, np.cumsum([len(m[0]) for m in meshes])[:-1]]
    vertices = np.concatenate([m[0] for m in meshes])
    triangles = np.concatenate([m[1] + f for m, f in zip(meshes, first)])
    start = np.r_[0, np.cumsum([len(m[1]) for m in meshes])[:-1]]
    tri_a = vertices[triangles[start[pairs[pair, 0]] + ta]]
    tri_b = vertices[triangles[start[pairs[pair, 1]] + tb]]
    keep = np.flatnonzero(_planes_cut(tri_a, tri_b) & _planes_cut(tri_b, tri_a))
    out = []
    # the triangle pairs left, grouped by pair of panels (in the order of the pairs)
    groups = np.split(keep, np.flatnonzero(np.diff(pair[keep])) + 1) if len(keep) else []
    for g in groups:
        a, b = pairs[pair[g[0]]]
        point = _crossing(meshes[a], meshes[b], ta[g], tb[g], size, (outlines[a], outlines[b]))
        if point is not None:
            out.append(Collision(int(a), int(b), tuple(float(x) for x in point)))
    return out


def _crossing(mesh_a, mesh_b, ia, ib, size: float, outlines):
    """A point where the two panel meshes cross (outside the band along what they share), or None,
    of the pairs of triangles ``ia``, ``ib`` whose boxes meet and whose planes cut each other,
    less the pairs of which both triangles touch the shared boundary."""
    va, ta, ba, sag_a = mesh_a
    vb, tb, bb, sag_b = mesh_b
    # the band along what the panels share, on the boundary vertices of the triangles left
    out_a, out_b = outlines
    near_a = _touches(va, np.intersect1d(ba, ta[ia]), out_b, 1e-6 * size + 2 * sag_b)
    near_b = _touches(vb, np.intersect1d(bb, tb[ib]), out_a, 1e-6 * size + 2 * sag_a)
    keep = ~(near_a[ta[ia]].any(axis=1) & near_b[tb[ib]].any(axis=1))
    tri_a, tri_b = va[ta[ia[keep]]], vb[tb[ib[keep]]]
    if not len(tri_a):
        return None
    hit = _edges_cross(tri_a, tri_b, size)
    return hit if hit is not None else _edges_cross(tri_b, tri_a, size)


def _planes_cut(tri_a: np.ndarray, tri_b: np.ndarray) -> np.ndarray:
    """Whether the plane of each triangle of ``tri_b`` has vertices of the paired triangle of
    ``tri_a`` strictly on both sides (else the two cannot cross)."""
    normal = _cross(tri_b[:, 1] - tri_b[:, 0], tri_b[:, 2] - tri_b[:, 0])
    d = np.einsum("ikj,ij->ik", tri_a - tri_b[:, :1], normal)
    return (d.max(axis=1) > 0) & (d.min(axis=1) < 0)


class _Outline:
    """A panel mesh's boundary segments (k, 2, 3) with a search tree of their midpoints, built on
    first use and kept for every pair the panel is checked against."""

    def __init__(self, segments: np.ndarray):
        self.segments = segments

    @cached_property
    def tree(self):
        from scipy.spatial import cKDTree

        return cKDTree(self.segments.mean(axis=1))

    @cached_property
    def half_length(self) -> float:
        """Half the longest segment."""
        return float(np.linalg.norm(self.segments[:, 1] - self.segments[:, 0], axis=1).max()) / 2


def _touches(vertices: np.ndarray, candidates: np.ndarray, outline: _Outline, tol: float) -> np.ndarray:
    """Mask over ``vertices``: which of ``candidates`` lie within ``tol`` of the other panel's
    boundary segments (its :class:`_Outline`)."""
    mask = np.zeros(len(vertices), bool)
    segments = outline.segments
    if not len(candidates) or not len(segments):
        return mask
    reach = outline.half_length + tol
    pts = vertices[candidates]
    lists = outline.tree.query_ball_point(pts, reach)
    counts = np.fromiter(map(len, lists), int, len(lists))
    rows = np.repeat(np.arange(len(pts)), counts)
    if not len(rows):
        return mask
    cols = np.fromiter(chain.from_iterable(lists), int, len(rows))     # the lists joined, in order
    a, b = segments[cols, 0], segments[cols, 1]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", pts[rows] - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
    dist = np.linalg.norm(pts[rows] - (a + t[:, None] * d), axis=1)
    mask[candidates[np.unique(rows[dist <= tol])]] = True
    return mask


def _edges_cross(tri_a: np.ndarray, tri_b: np.ndarray, size: float):
    """The first point where an edge of a triangle of ``tri_a`` properly crosses the paired
    triangle of ``tri_b`` (both (k, 3, 3)), by signed volumes; touching is not crossing."""
    eps = 1e-12 * size ** 3
    p0, p1, p2 = tri_b[:, 0], tri_b[:, 1], tri_b[:, 2]
    normal = _cross(p1 - p0, p2 - p0)
    for k in range(3):
        a, b = tri_a[:, k], tri_a[:, (k + 1) % 3]
        da = np.einsum("ij,ij->i", a - p0, normal)
        db = np.einsum("ij,ij->i", b - p0, normal)
        scale = np.linalg.norm(normal, axis=1) * size
        straddles = (da * db < 0) & (np.abs(da) > 1e-12 * scale) & (np.abs(db) > 1e-12 * scale)
        if not straddles.any():
            continue
        idx = np.flatnonzero(straddles)
        ab = b[idx] - a[idx]
        vols = [np.einsum("ij,ij->i", ab, _cross(q - a[idx], r - a[idx]))
                for q, r in ((p0[idx], p1[idx]), (p1[idx], p2[idx]), (p2[idx], p0[idx]))]
        vols = np.stack(vols, axis=1)
        inside = np.all(vols > eps, axis=1) | np.all(vols < -eps, axis=1)
        if inside.any():
            m = idx[np.argmax(inside)]
            t = da[m] / (da[m] - db[m])
            return a[m] + t * (b[m] - a[m])
    return None
