"""A smooth model as planar faces: every panel cut along its rulings, for its FOLD file.

Every panel is cut along its rulings at N parameters u (one N for all panels of a patch and
for patches joined by a crease, so that crease vertices coincide): strips from s = 0 to s = 1.  A strip
is one quad when its two rulings are coplanar (patch kind plane, cylinder, cone) and two
triangles split by the diagonal (u_i, 0)-(u_i+1, 1) otherwise, so every face is planar.  Each
vertex is one (u, s) of a panel, with its 2D position from ``Panel.points2d`` and its 3D one from
``Panel.points3d``; vertices are merged only when they coincide in 3D *and* in 2D (1e-9 of the
model size), so points that only touch in the folded state stay apart.  The default N is
adaptive: the chord sag of the panel boundary curves between rulings, κ|c'|²Δu²/8, is kept below
1e-6 of the model size (at least 16, at most 65536 rulings); the relative chord-length defect of
a boundary edge is then below about κ·size·3e-7.

The FOLD file itself is written by :mod:`nurbsfold.export.fold`.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import GeometryError, InputError
from ..geometry.polygons import newell_vectors
from .protocol import FoldData

MIN_RULINGS = 16
MAX_RULINGS = 65536
SAG = 1e-6       # chord sag between rulings, relative to the model size
MERGE = 1e-9     # vertex coincidence, relative to the model size
_COPLANAR_KINDS = ("plane", "cylinder", "cone")


def _adaptive_count(panel, tol: float) -> int:
    """Rulings needed on ``panel`` so that both boundary curves sag less than ``tol``."""
    u0, u1 = panel.domain
    bp = panel.basis.breakpoints
    u = np.unique(np.concatenate([np.linspace(a, b, 65) for a, b in zip(bp[:-1], bp[1:])]))
    worst = 0.0
    for side in ("lower", "upper"):
        _, d1, d2 = panel.edge_curve3d(side).derivatives(u, 2)
        speed = np.linalg.norm(d1, axis=1)
        bend = np.linalg.norm(np.cross(d1, d2), axis=1)          # κ |c'|³
        ok = speed > 1e-300
        if ok.any():
            worst = max(worst, float(np.max(bend[ok] / speed[ok])))  # κ |c'|²
    if worst == 0.0:
        # a planar panel between straight edges is one face: two rulings, so that a seam along
        # one of its straight edges meets the neighbour's ruling without T-junctions
        return 2 if panel.patch.kind == "plane" else MIN_RULINGS
    step = np.sqrt(8.0 * tol / worst)
    return int(min(max(np.ceil((u1 - u0) / step) + 1, MIN_RULINGS), MAX_RULINGS))


def ruling_parameters(model, rulings_per_panel: int | None = None) -> list[np.ndarray]:
    """The parameters u of the sampled rulings of every panel of ``model``.

    Parameters
    ----------
    model:
        A :class:`~nurbsfold.sheet.model.FoldedModel`.
    rulings_per_panel:
        Rulings per panel including both end rulings (>= 2); ``None`` for the adaptive count
        (see the module docstring), the largest over the panels of one patch.

    Returns
    -------
    list of numpy.ndarray
        One increasing array per panel, in ``model.panels`` order; panels of one patch, and
        patches joined by a crease, share the count.
    """
    if rulings_per_panel is not None and (int(rulings_per_panel) != rulings_per_panel
                                          or rulings_per_panel < 2):
        raise InputError(f"rulings_per_panel: expected an integer >= 2, got {rulings_per_panel!r}")
    tol = SAG * model.size
    count = {id(p.patch): int(rulings_per_panel) if rulings_per_panel else
             max(_adaptive_count(q, tol) for q in model.panels_of(p.patch)) for p in model.panels}
    # patches joined by a crease are parametrised by one u along it: give them one ruling count
    links = [(id(c.panels[0].patch), id(c.panels[1].patch)) for c in model.creases]
    changed = True
    while changed:
        changed = False
        for a, b in links:
            if count[a] != count[b]:
                count[a] = count[b] = max(count[a], count[b])
                changed = True
    return [np.linspace(*p.domain, count[id(p.patch)]) for p in model.panels]


def _merge(x3: np.ndarray, x2: np.ndarray, tol: float):
    """Raw vertex -> merged id (numbered by first occurrence) and the index of each representative."""
    pairs = cKDTree(x3).query_pairs(tol, output_type="ndarray")
    if len(pairs):
        pairs = pairs[np.linalg.norm(x2[pairs[:, 0]] - x2[pairs[:, 1]], axis=1) <= tol]
    n = len(x3)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)) \
        if len(pairs) else coo_matrix((n, n))
    count, labels = connected_components(graph, directed=False)
    first = np.full(count, n)
    np.minimum.at(first, labels, np.arange(n))
    order = np.argsort(first, kind="stable")
    new_id = np.empty(count, dtype=int)
    new_id[order] = np.arange(count)
    return new_id[labels], first[order]


def _close_t_junctions(faces: list[list[int]], v3: np.ndarray, v2: np.ndarray, tol: float) -> list[list[int]]:
    """Insert into each face's outline the vertices that lie inside one of its unshared edges, in
    3D and in 2D (within ``tol``): where panels meet along a seam sampled differently on its two
    sides (a ruling of one, a boundary curve of the other), the faces then share their edges and
    the mesh is manifold.  The inserted vertices are on the edge, so faces stay planar."""
    count: dict[tuple[int, int], int] = {}
    for poly in faces:
        for a, b in zip(poly, poly[1:] + poly[:1]):
            key = (min(a, b), max(a, b))
            count[key] = count.get(key, 0) + 1
    tree = cKDTree(v3)
    out = []
    for poly in faces:
        new = []
        for a, b in zip(poly, poly[1:] + poly[:1]):
            new.append(a)
            if count[(min(a, b), max(a, b))] > 1:
                continue
            d3, d2 = v3[b] - v3[a], v2[b] - v2[a]
            length = float(np.linalg.norm(d3))
            near = np.array(tree.query_ball_point((v3[a] + v3[b]) / 2, length / 2 + tol), dtype=int)
            near = near[(near != a) & (near != b)]
            if not len(near) or length <= tol:
                continue
            t = (v3[near] - v3[a]) @ d3 / length ** 2
            off3 = np.linalg.norm(v3[near] - v3[a] - t[:, None] * d3, axis=1)
            off2 = np.linalg.norm(v2[near] - v2[a] - t[:, None] * d2, axis=1)
            inside = (t * length > tol) & ((1 - t) * length > tol) & (off3 <= tol) & (off2 <= tol)
            new += near[inside][np.argsort(t[inside], kind="stable")].tolist()
        out.append(new)
    return out


def _float_list(a) -> list:
    return (np.asarray(a, dtype=float) + 0.0).tolist()      # + 0.0 turns -0.0 into 0.0


def _curve(c) -> dict:
    w = np.ones(len(c.poles)) if c.weights is None else c.weights
    return {"degree": int(c.degree), "knotVector": _float_list(c.knots),
            "controlPoints": _float_list(c.poles), "weights": _float_list(w)}


def fold_data(model, *, rulings_per_panel: int | None = None) -> FoldData:
    """The planar-faced mesh of ``model`` with its creases (see the module docstring).

    Parameters
    ----------
    model:
        A :class:`~nurbsfold.sheet.model.FoldedModel`.
    rulings_per_panel:
        See :func:`ruling_parameters`.

    Returns
    -------
    FoldData
        Fold angles in degrees; the creases as curves in ``nurbsfold:creases`` of both frames.

    Raises
    ------
    GeometryError
        If a crease edge does not end up between two faces (panels that do not meet).
    """
    size = model.size
    us = ruling_parameters(model, rulings_per_panel)
    offsets = np.cumsum([0] + [2 * len(u) for u in us])
    x3 = np.vstack([p.points3d(np.repeat(u, 2), np.tile([0.0, 1.0], len(u))) for p, u in zip(model.panels, us)])
    x2 = np.vstack([p.points2d(np.repeat(u, 2), np.tile([0.0, 1.0], len(u))) for p, u in zip(model.panels, us)])
    ids, reps = _merge(x3, x2, MERGE * size)
    v3, v2 = x3[reps], x2[reps]

    faces: list[list[int]] = []
    for panel, u, off in zip(model.panels, us, offsets):
        i = np.arange(len(u) - 1)
        quads = off + np.stack([2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1], axis=1)   # (u,0) (u+,0) (u+,1) (u,1)
        q2 = x2[quads]
        area = np.sum(q2[:, :, 0] * np.roll(q2[:, :, 1], -1, 1) - np.roll(q2[:, :, 0], -1, 1) * q2[:, :, 1], 1)
        quads = np.where((area < 0)[:, None], quads[:, [0, 3, 2, 1]], quads)
        if panel.patch.kind in _COPLANAR_KINDS:
            polys = quads
        else:
            polys = np.stack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], axis=1).reshape(-1, 3)
        for poly in ids[polys].tolist():
            poly = [v for k, v in enumerate(poly) if v != poly[k - 1]]
            if len(poly) >= 3:
                faces.append(poly)

    faces = _close_t_junctions(faces, v3, v2, MERGE * size)
    edge_of: dict[tuple[int, int], int] = {}
    edges, left, right = [], [], []
    for f, poly in enumerate(faces):
        for a, b in zip(poly, poly[1:] + poly[:1]):
            key = (min(a, b), max(a, b))
            if key not in edge_of:
                edge_of[key] = len(edges)
                edges.append([a, b])
                left.append(f)
                right.append(-1)
            else:
                right[edge_of[key]] = f

    assignment = ["F" if r >= 0 else "B" for r in right]
    angle = [0.0] * len(edges)
    vectors = newell_vectors(v3, faces)
    normals = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
    for e, (a, b) in enumerate(edges):
        if right[e] >= 0:
            n1, n2 = normals[left[e]], normals[right[e]]
            t = (v3[b] - v3[a]) / np.linalg.norm(v3[b] - v3[a])
            angle[e] = float(np.degrees(np.arctan2(np.dot(np.cross(n2, n1), t), np.dot(n1, n2))))

    creases2d, creases3d = [], []
    for c, crease in enumerate(model.creases):
        k = next((k for k, p in enumerate(model.panels) if p is crease.panels[0]), None)
        if k is None:
            raise GeometryError(f"crease {crease.name!r}: its panel is not in the model")
        u, side = us[k], getattr(crease, "sides", ("upper", "lower"))[0]
        verts = ids[offsets[k] + 2 * np.arange(len(u)) + (1 if side == "upper" else 0)].tolist()
        keep = [0] + [j for j in range(1, len(u)) if verts[j] != verts[j - 1]]
        verts, params = [verts[j] for j in keep], u[keep]
        along = []
        rho = np.degrees(crease.fold_angle((params[:-1] + params[1:]) / 2)) if len(params) > 1 else []
        for j, (a, b) in enumerate(zip(verts[:-1], verts[1:])):
            e = edge_of[(min(a, b), max(a, b))]
            if right[e] < 0:
                raise GeometryError(f"crease {crease.name!r}: edge {e} has only one face")
            assignment[e] = crease.assignment
            angle[e] = float(rho[j])
            along.append(e)
        entry = {"name": crease.name, "assignment": crease.assignment, "edges": along,
                 "vertices": verts, "parameters": _float_list(params)}
        creases2d.append({**entry, "curve": _curve(crease.curve2d)})
        creases3d.append({**entry, "curve": _curve(crease.curve3d)})

    return FoldData(model.name, v2, v3, faces, edges, assignment, angle,
                    pattern_extra={"nurbsfold:creases": creases2d},
                    folded_extra={"nurbsfold:creases": creases3d})
