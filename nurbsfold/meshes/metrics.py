"""Measured accuracy of a mesh model (method (a)): isometry, planarity, developability, smoothness.

Every figure is relative to the mesh size (the 3D bounding-box diagonal) unless it is an angle:

- ``isometry``: the largest |ℓ3D − ℓ2D| over the bracing edges (every edge and one diagonal per
  quad: together they fix each face's shape), i.e. how far the folded mesh is from its twin;
- ``planarity``: the largest distance between a quad's diagonals (times the sine of their angle);
- ``angle_defect``: the largest |2π − Σ angles| at an interior vertex in 3D (rad), the discrete
  Gaussian curvature: zero for a developable mesh;
- ``straightness``: the largest distance of a ruling's inner vertices from its end-to-end line;
- ``facet_fold_deg``: the largest fold across a facet edge (an interior edge that is not a crease);
- ``pleats``: how many facet edges fold against their neighbours.  The neighbours of a facet edge
  are the other facet edges of the faces on its two sides (so in a strip of quads along rulings, the
  two neighbouring rulings); folds below 1e-3 rad count as flat and do not vote.  An edge is a
  pleat when it folds (≥ 1e-3 rad), at least two neighbours fold, and strictly more than half of
  them fold the other way.  A smooth developable's folds vary smoothly from edge to edge, so where
  they change sign (an inflection, as on an S-shaped cylinder) an edge has neighbours of both signs
  and is no pleat; a pleated "developable" (the pleats the paper warns of) alternates: a valley between mountains;
- per crease: fold angle range, planarity of its polyline, 3D/2D length mismatch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..sheet.metrics import Metrics

_PLEAT_ANGLE = 1e-3       # rad: facet folds smaller than this count as flat

#: Interior edges of a mesh folding more than this (rad) are its creases, where nothing else says
#: which edges are (an OBJ file knows no creases).
CREASE_ANGLE = float(np.radians(20.0))


@dataclass
class CreaseMetrics:
    name: str
    vertices: int
    fold_angle_range_deg: tuple  # (min, max) signed fold angle over the crease edges, valley > 0
    planarity: float             # max distance to the best-fit plane / size
    length_mismatch: float       # |L3D - L2D| / L3D
    assignment: str


def fold_angles(mesh) -> np.ndarray:
    """Signed fold angle (rad) of every interior edge, in the order of ``mesh.interior_edges``:
    0 flat, positive a valley (the faces turn towards their normals' side)."""
    h = mesh.hinges
    if not len(h):
        return np.zeros(0)
    p = mesh.vertices3d
    i, j, k, l = (p[h[:, c]] for c in range(4))
    G = i - j
    A, B = np.cross(k - i, G), np.cross(l - j, G)
    g = np.linalg.norm(G, axis=1)
    phi = np.arctan2(np.einsum("ij,ij->i", np.cross(B, A), G) / g, np.einsum("ij,ij->i", A, B))
    return np.pi - np.mod(phi, 2 * np.pi)


def edge_lengths(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    return np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1)


def quad_planarity(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Distance between each quad's diagonals times the sine of their angle."""
    if not len(quads):
        return np.zeros(0)
    a, b, c, d = (points[quads[:, k]] for k in range(4))
    det = np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a))
    return np.abs(det) / (np.linalg.norm(c - a, axis=1) * np.linalg.norm(d - b, axis=1))


def angle_sums(mesh) -> np.ndarray:
    """Σ corner angles of the folded mesh's faces at every vertex (rad)."""
    p, n = mesh.vertices3d, mesh.n_vertices
    total = np.zeros(n)
    for arr in (mesh.triangles, mesh.quads):
        if not len(arr):
            continue
        s = arr.shape[1]
        for k in range(s):
            v, a, b = arr[:, k], arr[:, (k - 1) % s], arr[:, (k + 1) % s]
            e1, e2 = p[a] - p[v], p[b] - p[v]
            cos = np.einsum("ij,ij->i", e1, e2) / (np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1))
            total += np.bincount(v, np.arccos(np.clip(cos, -1, 1)), minlength=n)
    return total


def angle_defects(mesh) -> np.ndarray:
    """|2π − Σ corner angles| at every interior vertex of the folded mesh (rad)."""
    interior = np.ones(mesh.n_vertices, bool)
    interior[np.unique(mesh.boundary_edges)] = False
    return np.abs(2 * np.pi - angle_sums(mesh)[interior])


def polyline_planarity(points: np.ndarray) -> float:
    """Largest distance of the points from their best-fit (least-squares) plane."""
    if len(points) < 4:
        return 0.0
    c = points - points.mean(axis=0)
    normal = np.linalg.svd(c, full_matrices=False)[2][-1]
    return float(np.abs(c @ normal).max())


def _straightness(mm) -> float:
    worst = 0.0
    p = mm.mesh.vertices3d
    for _, r in mm.rulings:
        if len(r) < 3:
            continue
        a, b = p[r[0]], p[r[-1]]
        t = (b - a) / np.linalg.norm(b - a)
        d = p[r[1:-1]] - a
        worst = max(worst, float(np.linalg.norm(d - np.outer(d @ t, t), axis=1).max()))
    return worst


def _pleats(mm, angles: np.ndarray, crease: np.ndarray) -> int:
    """Facet edges folding against most of their (folding) neighbours: see the module docstring."""
    m = mm.mesh
    n = m.n_vertices
    key = np.sort(m.interior_edges, axis=1) @ np.array([n, 1])
    faces = m.interior_edge_faces
    facet = (~crease) & (mm.face_panel[faces[:, 0]] == mm.face_panel[faces[:, 1]])
    sign = np.where(facet & (np.abs(angles) > _PLEAT_ANGLE), np.sign(angles), 0).astype(np.int64)
    opposite = np.zeros(len(angles), np.int64)
    voters = np.zeros(len(angles), np.int64)
    for arr in (m.triangles, m.quads):
        if not len(arr):
            continue
        s = arr.shape[1]
        # every face's edges as interior-edge indices (-1 on the boundary)
        lo, hi = np.minimum(arr, np.roll(arr, -1, axis=1)), np.maximum(arr, np.roll(arr, -1, axis=1))
        k = lo * n + hi
        idx = np.minimum(np.searchsorted(key, k), len(key) - 1)
        idx = np.where(key[idx] == k, idx, -1) if len(key) else np.full(k.shape, -1)
        for a in range(s):
            for b in range(s):
                if a == b:
                    continue
                e, f = idx[:, a], idx[:, b]
                ok = (e >= 0) & (f >= 0)
                e, f = e[ok], f[ok]
                vote = (sign[e] != 0) & (sign[f] != 0)
                voters += np.bincount(e[vote], minlength=len(angles))
                opposite += np.bincount(e[vote & (sign[e] != sign[f])], minlength=len(angles))
    return int(np.sum((sign != 0) & (voters >= 2) & (2 * opposite > voters)))


def measure(mm) -> Metrics:
    """The :class:`~nurbsfold.sheet.metrics.Metrics` (its mesh figures) of a :class:`~nurbsfold.meshes.model.MeshModel`.

    The same as ``mm.metrics()``.

    Examples
    --------
    >>> from nurbsfold import build_isometry_tripod, measure
    >>> mm = build_isometry_tripod("plane", resolution=4).mesh_model     # method (a), solved
    >>> m = measure(mm)
    >>> m.isometry < 1e-10, m.planarity < 1e-10, len(m.creases), m == mm.metrics()
    (True, True, 9, True)
    """
    m = mm.mesh
    size = m.size
    e = m.bracing_edges
    out = Metrics(vertices=m.n_vertices, faces=len(m.faces))
    if m.vertices2d is not None:
        out.isometry = float(np.abs(edge_lengths(m.vertices3d, e) - edge_lengths(m.vertices2d, e)).max() / size)
    out.planarity = float(quad_planarity(m.vertices3d, m.quads).max(initial=0.0) / size)
    out.angle_defect = float(angle_defects(m).max(initial=0.0))
    out.straightness = _straightness(mm) / size
    angles = fold_angles(m)
    n = m.n_vertices
    ie = np.sort(m.interior_edges, axis=1)
    ce = mm.crease_edges
    crease = np.isin(ie[:, 0] * n + ie[:, 1], ce[:, 0] * n + ce[:, 1])
    facet = np.abs(angles[~crease])
    out.facet_fold_deg = float(np.degrees(facet.max(initial=0.0)))
    out.pleats = _pleats(mm, angles, crease)
    key = ie[:, 0] * n + ie[:, 1]
    for name, line in zip(mm.crease_names, mm.creases):
        pairs = np.sort(np.stack([line[:-1], line[1:]], 1), axis=1)
        idx = np.searchsorted(key, pairs[:, 0] * n + pairs[:, 1])
        idx = idx[(idx < len(key)) & (key[np.minimum(idx, len(key) - 1)] == pairs[:, 0] * n + pairs[:, 1])]
        a = np.degrees(angles[idx]) if len(idx) else np.zeros(1)
        l3 = edge_lengths(m.vertices3d, pairs).sum()
        l2 = edge_lengths(m.vertices2d, pairs).sum() if m.vertices2d is not None else l3
        out.creases.append(CreaseMetrics(name, len(line), (float(a.min()), float(a.max())),
                                        polyline_planarity(m.vertices3d[line]) / size,
                                        float(abs(l3 - l2) / l3), "V" if np.median(a) > 0 else "M"))
    return out
