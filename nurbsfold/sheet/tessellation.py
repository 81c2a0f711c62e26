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

from itertools import chain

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
    if rulings_per_panel:
        count = {id(p.patch): int(rulings_per_panel) for p in model.panels}
    else:                                   # each panel's count once, the largest per patch
        count = {}
        for p in model.panels:
            count[id(p.patch)] = max(count.get(id(p.patch), 0), _adaptive_count(p, tol))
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
    """Raw vertex -> merged id (numbered by first occurrence) and the index of each representative.

    Vertices within ``tol`` of each other in 3D and in 2D are merged, transitively; points equal
    in both are merged first (the ends of the rulings through a cone's apex or a panel's corner:
    hundreds of them, whose pairs would otherwise dominate the work)."""
    distinct, inverse = np.unique(np.hstack([x3, x2]), axis=0, return_inverse=True)
    d3, d2 = distinct[:, :3], distinct[:, 3:]
    pairs = cKDTree(d3).query_pairs(tol, output_type="ndarray")
    if len(pairs):
        pairs = pairs[np.linalg.norm(d2[pairs[:, 0]] - d2[pairs[:, 1]], axis=1) <= tol]
    m = len(distinct)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(m, m)) \
        if len(pairs) else coo_matrix((m, m))
    count, labels = connected_components(graph, directed=False)
    labels = labels[np.ravel(inverse)]
    n = len(x3)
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
    a, b, _ = _half_edges(faces)
    keys = np.minimum(a, b) * len(v3) + np.maximum(a, b)
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    lone = np.flatnonzero(counts[inverse.ravel()] == 1)
    d3, d2 = v3[b[lone]] - v3[a[lone]], v2[b[lone]] - v2[a[lone]]
    length = np.linalg.norm(d3, axis=1)
    near_all = cKDTree(v3).query_ball_point((v3[a[lone]] + v3[b[lone]]) / 2, length / 2 + tol) \
        if len(lone) else []
    inserted: dict[int, list[int]] = {}          # half-edge -> the vertices inside it, in order
    for h, i0, i1, e3, e2, ell, near in zip(lone, a[lone], b[lone], d3, d2, length, near_all):
        near = np.array(near, dtype=int)
        near = near[(near != i0) & (near != i1)]
        if not len(near) or ell <= tol:
            continue
        t = (v3[near] - v3[i0]) @ e3 / ell ** 2
        off3 = np.linalg.norm(v3[near] - v3[i0] - t[:, None] * e3, axis=1)
        off2 = np.linalg.norm(v2[near] - v2[i0] - t[:, None] * e2, axis=1)
        inside = (t * ell > tol) & ((1 - t) * ell > tol) & (off3 <= tol) & (off2 <= tol)
        if inside.any():
            inserted[int(h)] = near[inside][np.argsort(t[inside], kind="stable")].tolist()
    if not inserted:
        return [list(p) for p in faces]
    out, h = [], 0
    for poly in faces:
        new = []
        for v in poly:
            new.append(v)
            new += inserted.get(h, [])
            h += 1
        out.append(new)
    return out


def _half_edges(faces: list[list[int]]):
    """Every face's edges in order as arrays: (from vertex, to vertex, face)."""
    lengths = np.array([len(p) for p in faces], dtype=int)
    a = np.fromiter(chain.from_iterable(faces), dtype=int, count=int(lengths.sum()))
    starts = np.r_[0, np.cumsum(lengths)[:-1]]
    nxt = np.arange(len(a)) + 1
    nxt[starts + lengths - 1] = starts                   # the last vertex of a face closes it
    return a, a[nxt], np.repeat(np.arange(len(faces)), lengths)


def face_edges(faces: list[list[int]], vertices: int):
    """The edges of polygons ``faces`` (vertex ids below ``vertices``), numbered by their first
    appearance going round the faces in order, vectorised: ``(edges (E, 2) as first traversed,
    left face (the first), right face (the last other one, -1 on the boundary), edge_index)``,
    ``edge_index(a, b)`` giving the ids of the edges between the vertex arrays a and b (-1 where
    none)."""
    a, b, face = _half_edges(faces)
    keys = np.minimum(a, b) * vertices + np.maximum(a, b)
    unique, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty(len(order), dtype=int)
    rank[order] = np.arange(len(order))
    edge = rank[inverse.ravel()]
    last = np.full(len(order), -1)
    np.maximum.at(last, edge, np.arange(len(a)))
    head = first[order]
    edges = np.stack([a[head], b[head]], axis=1)
    left = face[head]
    tail = last                                           # the edge's last half-edge
    right = np.where(tail != head, face[tail], -1)

    def edge_index(u, v):
        u, v = np.asarray(u, dtype=int), np.asarray(v, dtype=int)
        k = np.minimum(u, v) * vertices + np.maximum(u, v)
        at = np.clip(np.searchsorted(unique, k), 0, max(len(unique) - 1, 0))
        found = unique[at] == k if len(unique) else np.zeros(len(k), bool)
        return np.where(found, rank[at], -1)

    return edges, left, right, edge_index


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
    edges, left, right, edge_index = face_edges(faces, len(v3))
    assignment = np.where(right >= 0, "F", "B").astype(object)
    angle = np.zeros(len(edges))
    vectors = newell_vectors(v3, faces)
    normals = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
    inner = np.flatnonzero(right >= 0)
    n1, n2 = normals[left[inner]], normals[right[inner]]
    t = v3[edges[inner, 1]] - v3[edges[inner, 0]]
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    angle[inner] = np.degrees(np.arctan2(np.einsum("ij,ij->i", np.cross(n2, n1), t),
                                         np.einsum("ij,ij->i", n1, n2)))

    creases2d, creases3d = [], []
    for c, crease in enumerate(model.creases):
        k = next((k for k, p in enumerate(model.panels) if p is crease.panels[0]), None)
        if k is None:
            raise GeometryError(f"crease {crease.name!r}: its panel is not in the model")
        u, side = us[k], getattr(crease, "sides", ("upper", "lower"))[0]
        verts = ids[offsets[k] + 2 * np.arange(len(u)) + (1 if side == "upper" else 0)].tolist()
        keep = [0] + [j for j in range(1, len(u)) if verts[j] != verts[j - 1]]
        verts, params = [verts[j] for j in keep], u[keep]
        along = edge_index(verts[:-1], verts[1:])
        if len(along):
            if (along < 0).any() or (right[along] < 0).any():
                j = int(np.argmax((along < 0) | (right[np.maximum(along, 0)] < 0)))
                raise GeometryError(f"crease {crease.name!r}: its edge from vertex {verts[j]} to "
                                    f"{verts[j + 1]} has {'no face' if along[j] < 0 else 'only one face'}")
            assignment[along] = crease.assignment
            angle[along] = np.degrees(crease.fold_angle((params[:-1] + params[1:]) / 2))
        along = along.tolist()
        entry = {"name": crease.name, "assignment": crease.assignment, "edges": along,
                 "vertices": verts, "parameters": _float_list(params)}
        creases2d.append({**entry, "curve": _curve(crease.curve2d)})
        creases3d.append({**entry, "curve": _curve(crease.curve3d)})

    return FoldData(model.name, v2, v3, faces, edges.tolist(), assignment.tolist(), angle.tolist(),
                    pattern_extra={"nurbsfold:creases": creases2d},
                    folded_extra={"nurbsfold:creases": creases3d})
