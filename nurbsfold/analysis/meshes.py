"""Analysis of a folded mesh (OBJ, FOLD, MeshModel): regions by kind, creases as polylines.

1. **Creases** are the edges assigned M/V (a FOLD file), the model's crease polylines (a
   MeshModel), or else the edges folding more than ``options.crease_angle``.
2. **Developability**: the angle defect of every interior vertex over a third (a quarter) of its
   triangles' (quads') area estimates K; |K|·L² above ``options.developable`` (L: the size of the
   vertex's crease-bounded component) marks the faces around it *non-developable*, grouped into
   connected warped regions.
3. **Regions**: faces joined across edges folding less than ``options.flat`` form planar pieces;
   a piece of two or more faces is a *plane*, unless it is a strip between two lines of bent
   edges (two rulings) no larger than four times a neighbouring piece.  The remaining single facets grow into regions
   from the largest facet down, across non-crease edges, as long as one model fits them all
   within ``options.kind``: a *cylinder* (face normals perpendicular to one direction) or a
   *cone* (face planes through one point, least squares); of the two growths the larger wins, the
   closer fit on a tie.  Facets left over are *general* developable regions (or a plane, alone).
4. **Rulings** of a curved region are its bent edges (its discrete rulings); the Fuchs–Tabachnikov
   check at a crease vertex uses the region's model (its direction, the line to its apex) or the
   most bent edge there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import GeometryError
from ..meshes.metrics import angle_sums, fold_angles
from .creases import CreaseSamples, crease_report, kinked
from ..geometry.graph import chains
from .fits import common_direction, common_point, extent, unit
from .options import AnalysisOptions
from .surfaces import PatchReport, WarpedRegion, classify


@dataclass
class MeshResult:
    patches: list
    creases: list
    region: np.ndarray           # (F,) region index of every face
    bent: np.ndarray             # interior-edge indices of the discrete rulings
    crease: np.ndarray           # (E_interior,) bool
    warnings: list
    lines: list                  # the vertex polyline of every crease report


def face_geometry(mesh):
    """Unit normals (Newell), areas and centroids of every face, in face order."""
    f_count = len(mesh.faces)
    normals, areas, centroids = np.zeros((f_count, 3)), np.zeros(f_count), np.zeros((f_count, 3))
    p = mesh.vertices3d
    for arr, ids in ((mesh.triangles, mesh.triangle_ids), (mesh.quads, mesh.quad_ids)):
        if not len(arr):
            continue
        q = p[arr]
        n = np.cross(q, np.roll(q, -1, axis=1)).sum(axis=1) / 2
        areas[ids] = np.linalg.norm(n, axis=1)
        normals[ids] = unit(n)
        centroids[ids] = q.mean(axis=1)
    return normals, areas, centroids


def vertex_curvature(mesh, areas):
    """Angle defect (rad) and Gaussian curvature estimate at every vertex (NaN on the boundary)."""
    n = mesh.n_vertices
    area = np.zeros(n)
    for arr, ids in ((mesh.triangles, mesh.triangle_ids), (mesh.quads, mesh.quad_ids)):
        if len(arr):
            area += np.bincount(arr.ravel(), np.repeat(areas[ids] / arr.shape[1], arr.shape[1]), minlength=n)
    defect = 2 * np.pi - angle_sums(mesh)
    defect[np.unique(mesh.boundary_edges)] = np.nan
    return defect, defect / np.where(area > 0, area, np.inf)


def _labels(count: int, pairs: np.ndarray) -> np.ndarray:
    pairs = np.asarray(pairs, int).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(count, count))
    return connected_components(graph, directed=False)[1]


def _edge_lookup(mesh, pairs: np.ndarray) -> np.ndarray:
    """Interior-edge index of each vertex pair (-1 where it is not an interior edge)."""
    n = mesh.n_vertices
    ie = mesh.interior_edges
    keys = ie[:, 0] * n + ie[:, 1]
    order = np.argsort(keys)
    want = np.min(pairs, axis=1) * n + np.max(pairs, axis=1)
    if not len(keys):
        return np.full(len(want), -1)
    pos = np.minimum(np.searchsorted(keys[order], want), len(keys) - 1)
    idx = order[pos]
    return np.where(keys[idx] == want, idx, -1)


class _Grower:
    """Greedy region growth of planar pieces (nodes: a normal and a point each) under a cylinder or
    a cone model."""

    def __init__(self, normals, points, adjacency, size, tol):
        self.n, self.c, self.adj, self.size, self.tol = normals, points, adjacency, size, tol

    def fit(self, model, nodes):
        nrm = self.n[nodes]
        if model == "cylinder":
            if len(nodes) <= 2:
                return 0.0, unit(np.cross(nrm[0], nrm[-1]))
            return common_direction(nrm)[::-1]
        apex, miss = common_point(self.c[nodes], nrm)
        if not np.isfinite(miss):
            return (0.0 if len(nodes) <= 3 else np.inf), None
        if np.linalg.norm(apex - self.c[nodes].mean(axis=0)) > 1e3 * self.size:
            return np.inf, None
        return miss / self.size, apex

    def grow(self, seed, model, free):
        region, seen, queue = [seed], {seed}, [seed]
        while queue:
            f = queue.pop(0)
            for g in self.adj[f]:
                if g in seen or not free[g]:
                    continue
                seen.add(g)
                if self.fit(model, region + [g])[0] <= self.tol:
                    region.append(g)
                    queue.append(g)
        return region


def _on_two_lines(p0: np.ndarray, p1: np.ndarray, tol: float) -> bool:
    """Whether the segments (p0, p1) all lie on at most two lines (the long sides of a strip)."""
    left = np.ones(len(p0), bool)
    for _ in range(2):
        if not left.any():
            return True
        length = np.where(left, np.linalg.norm(p1 - p0, axis=1), -1.0)
        i = int(np.argmax(length))
        a, d = p0[i], unit(p1[i] - p0[i])

        def dist(x):
            r = x - a
            return np.linalg.norm(r - np.outer(r @ d, d), axis=1)

        left &= ~((dist(p0) <= tol) & (dist(p1) <= tol))
    return not left.any()


def analyze_mesh(mesh, options: AnalysisOptions, *, crease_pairs=None, crease_lines=None, crease_names=None,
                 declared=None) -> MeshResult:
    """Regions and creases of a folded :class:`~nurbsfold.meshes.fold_mesh.FoldMesh` (see the module docstring).

    ``crease_pairs`` (k, 2) vertex pairs or ``crease_lines`` (vertex polylines, named by
    ``crease_names``) give the creases; without either, edges folding more than
    ``options.crease_angle`` are creases.  ``declared`` (F,) names each face's intended kind.
    """
    ie, ief = mesh.interior_edges, mesh.interior_edge_faces
    ang = fold_angles(mesh)
    f_count = len(mesh.faces)
    warnings: list[str] = []
    if crease_lines is not None:
        lines = [np.asarray(c, int) for c in crease_lines]
        pairs = np.concatenate([np.stack([c[:-1], c[1:]], 1) for c in lines if len(c) > 1]) if lines else np.zeros((0, 2), int)
        crease_pairs = pairs
    if crease_pairs is not None:
        idx = _edge_lookup(mesh, np.asarray(crease_pairs, int).reshape(-1, 2))
        crease = np.zeros(len(ie), bool)
        crease[idx[idx >= 0]] = True
    else:
        crease = np.abs(ang) > options.crease_angle
    normals, areas, centroids = face_geometry(mesh)
    comp = _labels(f_count, ief[~crease])
    comp_size = np.zeros(comp.max() + 1)
    for c in range(len(comp_size)):
        comp_size[c] = extent(centroids[comp == c]) if np.sum(comp == c) > 1 else np.sqrt(areas[comp == c].sum())
    defect, kv = vertex_curvature(mesh, areas)
    face_kl2 = np.zeros(f_count)
    for f, face in enumerate(mesh.faces):
        k = kv[list(face)]
        face_kl2[f] = np.nanmax(np.abs(k), initial=0.0) * comp_size[comp[f]] ** 2
    warped = face_kl2 > options.developable
    flat = (~crease) & (np.abs(ang) <= options.flat) & ~warped[ief[:, 0]] & ~warped[ief[:, 1]]
    group = _labels(f_count, ief[flat])
    g_count = group.max() + 1
    g_area = np.bincount(group, areas, minlength=g_count)
    g_normal = unit(np.stack([np.bincount(group, areas * normals[:, k], minlength=g_count) for k in range(3)], 1))
    g_point = np.stack([np.bincount(group, areas * centroids[:, k], minlength=g_count) for k in range(3)], 1) \
        / np.where(g_area > 0, g_area, 1.0)[:, None]
    order = np.argsort(group, kind="stable")
    g_faces = np.split(order, np.cumsum(np.bincount(group, minlength=g_count))[:-1])
    region = np.full(f_count, -1)
    regions: list[dict] = []

    def new_region(faces, kind, fit):
        region[faces] = len(regions)
        regions.append({"faces": np.sort(np.asarray(faces, int)), "kind": kind, **fit})

    # non-developable regions: connected warped faces
    smooth = ief[~crease]
    wlab = _labels(f_count, smooth[warped[smooth[:, 0]] & warped[smooth[:, 1]]])
    for lab in np.unique(wlab[warped]):
        new_region(np.flatnonzero(warped & (wlab == lab)), "non-developable", {"fit_error": 0.0})
    # planar pieces between bent edges: a plane, unless it is one strip between two rulings
    ga, gb = group[smooth[:, 0]], group[smooth[:, 1]]
    between = (ga != gb) & ~warped[smooth[:, 0]] & ~warped[smooth[:, 1]]
    bent_edges = np.flatnonzero(~crease)[between]
    p = mesh.vertices3d
    tol_line = 1e-4 * max(mesh.size, 1e-300)
    free = np.zeros(g_count, bool)
    neighbour_area = np.zeros(g_count)
    np.maximum.at(neighbour_area, ga[between], g_area[gb[between]])
    np.maximum.at(neighbour_area, gb[between], g_area[ga[between]])
    for g in range(g_count):
        faces = g_faces[g]
        if warped[faces].any():
            continue
        if len(faces) == 1:
            free[g] = True
            continue
        # a strip between two rulings (split into several faces) belongs to the curved region
        # around it, unless it is much larger than its neighbours (a plane patch beside strips)
        mine = bent_edges[(ga[between] == g) | (gb[between] == g)]
        e = ie[mine]
        if len(e) and _on_two_lines(p[e[:, 0]], p[e[:, 1]], tol_line) and g_area[g] < 4 * neighbour_area[g]:
            free[g] = True
            continue
        fit = classify(centroids[faces], normals[faces], extent(p[np.unique(np.concatenate(
            [mesh.faces[f] for f in faces]))]), options.kind)
        new_region(faces, "plane", {"fit_error": fit["fit_error"], "normal": g_normal[g].tolist()})
    adjacency = [set() for _ in range(g_count)]
    for a, b in zip(ga[between].tolist(), gb[between].tolist()):
        adjacency[a].add(b)
        adjacency[b].add(a)
    adjacency = [sorted(x) for x in adjacency]
    grower = _Grower(g_normal, g_point, adjacency, max(mesh.size, 1e-300), options.kind)
    for seed in np.argsort(-g_area, kind="stable"):
        if not free[seed]:
            continue
        best = None
        for model, least in (("cylinder", 3), ("cone", 4)):
            nodes = grower.grow(int(seed), model, free)
            if len(nodes) < least:
                continue
            err, param = grower.fit(model, nodes)
            score = (float(g_area[nodes].sum()), -err / options.kind)
            if best is None or score > best[0]:
                best = (score, model, nodes, err, param)
        if best is not None:
            _, model, nodes, err, param = best
            key = "direction" if model == "cylinder" else "apex"
            if model == "cylinder":
                param = param * np.sign(param[int(np.argmax(np.abs(param)))])
            new_region(np.concatenate([g_faces[g] for g in nodes]), model,
                       {"fit_error": float(err), key: np.asarray(param).tolist()})
            free[nodes] = False
    left = region < 0
    if left.any():
        llab = _labels(f_count, smooth[left[smooth[:, 0]] & left[smooth[:, 1]]])
        for lab in np.unique(llab[left]):
            faces = np.flatnonzero(left & (llab == lab))
            size = extent(centroids[faces]) if len(faces) > 1 else np.sqrt(areas[faces].sum())
            fit = classify(centroids[faces], normals[faces], size, options.kind)
            if len(np.unique(group[faces])) < 3 and fit["kind"] != "plane":
                fit = {"kind": "general", "fit_error": 0.0}
            new_region(faces, fit.pop("kind"), fit)
    bent = np.flatnonzero((~crease) & (np.abs(ang) > options.flat) & (region[ief[:, 0]] == region[ief[:, 1]]))
    patches = [_region_report(k, r, mesh, normals, areas, centroids, kv, defect, comp_size, comp, bent, region,
                              options, declared) for k, r in enumerate(regions)]
    creases, lines = _mesh_creases(mesh, options, crease, ang, region, regions, bent, centroids, crease_lines,
                                   crease_names)
    return MeshResult(patches, creases, region, bent, crease, warnings, lines)


def _region_report(k, r, mesh, normals, areas, centroids, kv, defect, comp_size, comp, bent, region, options,
                   declared) -> PatchReport:
    faces = r["faces"]
    verts = np.unique(np.concatenate([mesh.faces[f] for f in faces]))
    pts = mesh.vertices3d[verts]
    size = max(extent(pts), 1e-300)
    kk = np.abs(kv[verts])
    kl2 = np.nan_to_num(kk) * comp_size[comp[faces[0]]] ** 2
    w = int(np.argmax(kl2)) if len(kl2) else 0
    warped = []
    if r["kind"] == "non-developable":
        bad = kl2 > options.developable
        bp = pts[bad] if bad.any() else pts
        warped.append(WarpedRegion(bp.mean(axis=0).tolist(), [bp.min(axis=0).tolist(), bp.max(axis=0).tolist()],
                                   float(np.mean(bad)), float(kl2[w]),
                                   pts[w].tolist(), worst_vertex=int(verts[w])))
    own = bent[region[mesh.interior_edge_faces[bent, 0]] == k]
    pick = own[np.linspace(0, len(own) - 1, min(9, len(own))).astype(int)] if len(own) else own
    rulings = [mesh.vertices3d[mesh.interior_edges[e]].tolist() for e in pick] if r["kind"] != "plane" else []
    dec = None
    if declared is not None:
        kinds, counts = np.unique(np.asarray(declared, dtype=object)[faces].astype(str), return_counts=True)
        dec = str(kinds[np.argmax(counts)])
    d = defect[verts]
    return PatchReport(
        index=k, name=f"region {k + 1}", kind=r["kind"], developable=r["kind"] != "non-developable",
        fit_error=float(r.get("fit_error", 0.0)), size=size, area=float(areas[faces].sum()),
        centroid=(centroids[faces] * areas[faces, None]).sum(axis=0).__truediv__(max(areas[faces].sum(), 1e-300)).tolist(),
        max_abs_k=float(np.nanmax(kk, initial=0.0)), max_kl2=float(kl2[w]) if len(kl2) else 0.0,
        worst_point=pts[w].tolist(), surface=f"mesh region, {len(faces)} faces", faces=faces.tolist(),
        normal=r.get("normal"), direction=r.get("direction"), apex=r.get("apex"), rulings=rulings,
        ruling_source="bent mesh edges (discrete rulings)" if rulings else "", warped=warped, declared_kind=dec,
        angle_defect=float(np.nanmax(np.abs(d), initial=0.0)))


def _mesh_creases(mesh, options, crease, ang, region, regions, bent, centroids, lines, names):
    ie, ief, hinges = mesh.interior_edges, mesh.interior_edge_faces, mesh.hinges
    p = mesh.vertices3d
    if lines is None:
        ce = np.flatnonzero(crease)
        e = ie[ce]
        away = np.stack([p[e[:, 1]] - p[e[:, 0]], p[e[:, 0]] - p[e[:, 1]]], 1)
        stop = set(np.unique(mesh.boundary_edges).tolist()) | kinked(e, away)
        paths = chains(e, stop)
        lines = []
        for path in paths:
            verts = [int(ie[ce[path[0][0]]][1 if path[0][1] else 0])]
            for e, rev in path:
                a, b = ie[ce[e]]
                verts.append(int(a if rev else b))
            lines.append(np.array(verts))
        names = [f"crease {k + 1}" for k in range(len(lines))]
    incident: dict[int, list[tuple[int, int]]] = {}
    for e, rg in zip(bent.tolist(), region[ief[bent, 0]].tolist()):
        for v in ie[e]:
            incident.setdefault(int(v), []).append((e, rg))
    out, used = [], []
    for k, (line, name) in enumerate(zip(lines, names or [None] * len(lines))):
        line = np.asarray(line, int)
        if len(line) < 2:
            continue
        idx = _edge_lookup(mesh, np.stack([line[:-1], line[1:]], 1))
        if np.any(idx < 0):
            j = int(np.flatnonzero(idx < 0)[0])
            raise GeometryError(f"crease {name or k + 1}: vertices {line[j]} and {line[j + 1]} are not joined by an "
                                "interior mesh edge")
        forward = hinges[idx, 0] == line[:-1]
        left = np.where(forward, ief[idx, 0], ief[idx, 1])
        right = np.where(forward, ief[idx, 1], ief[idx, 0])
        pair = np.stack([region[left], region[right]], 1)
        change = np.r_[True, np.any(pair[1:] != pair[:-1], axis=1)]
        part_of_edge = np.cumsum(change) - 1
        parts = [pair[i].tolist() for i in np.flatnonzero(change)]
        fold_e = ang[idx]
        fold_v = np.r_[fold_e[:1], (fold_e[:-1] + fold_e[1:]) / 2, fold_e[-1:]]
        part_v = np.r_[part_of_edge, part_of_edge[-1:]]
        pts = p[line]
        t = unit(np.gradient(pts, axis=0))
        mismatch = np.full(len(line), np.nan)
        for i, v in enumerate(line.tolist()):
            e = min(i, len(idx) - 1)
            thetas = []
            for face in (left[e], right[e]):
                r = _ruling_at(v, face, region, regions, incident, ie, ang, p)
                if r is None:
                    break
                w = centroids[face] - p[v]
                w = w - np.dot(w, t[i]) * t[i]
                side = np.dot(unit(r), unit(w))
                if not abs(side) > 1e-9:
                    break
                r = r if side > 0 else -r
                thetas.append(np.arctan2(np.linalg.norm(np.cross(r, t[i])), np.dot(r, t[i])))
            if len(thetas) == 2:
                mismatch[i] = abs(thetas[0] + thetas[1] - np.pi)
        samples = CreaseSamples(pts, fold_v, mismatch, part_v, parts, name=name or "")
        out.append(crease_report(samples, len(out), options))
        used.append(line)
    return out, used


def _ruling_at(v, face, region, regions, incident, ie, ang, p):
    """The ruling direction at vertex v on the side of ``face`` (None where undefined)."""
    r = regions[region[face]]
    if r["kind"] == "cylinder":
        return np.asarray(r["direction"], float)
    if r["kind"] == "cone":
        d = np.asarray(r["apex"], float) - p[v]
        return d if np.linalg.norm(d) > 0 else None
    if r["kind"] in ("plane", "non-developable"):
        return None
    own = [e for e, rg in incident.get(int(v), []) if rg == region[face]]
    if not own:
        return None
    e = max(own, key=lambda x: abs(ang[x]))
    a, b = ie[e]
    return p[b] - p[a] if a == v else p[a] - p[b]
