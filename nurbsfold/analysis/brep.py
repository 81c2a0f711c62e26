"""Analysis of B-rep faces (a STEP file, a FoldedModel): patches per face, creases along the edges
two faces share with a fold angle, smooth seams along the others.

Every shared edge is sampled (``4 · options.samples + 1`` points, uniform in its parameter) with
its 3D derivatives and its points on both faces' pcurves; the faces' normals there give the fold
angle, signed relative to the faces' orientation (valley > 0: the sheet bends towards the normal
side; in a sewn shell the orientation is consistent but may be the opposite of the sheet's
intended "up", which swaps M and V).  Edges folding less than ``options.crease_angle`` are
smooth seams (their largest normal jump is the G1 error).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .creases import CreaseReport, CreaseSamples, crease_report, kinked
from ..geometry.graph import chains
from .fits import unit
from .options import AnalysisOptions
from .surfaces import FaceData, PatchReport, analyze_faces, ruling_direction


@dataclass
class EdgeData:
    faces: tuple                 # (a, b) indices
    samples: dict                # nurbsfold._occ.edge_samples
    fold: np.ndarray             # signed, rad
    mismatch: np.ndarray         # Fuchs–Tabachnikov, rad (NaN where undefined)


@dataclass
class BrepResult:
    patches: list[PatchReport]
    creases: list[CreaseReport]
    seams: dict
    faces: list                  # the sewn faces
    face_data: list[FaceData]
    warnings: list[str]


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))


def _edge_data(occ, edge, owners, faces, datas, reports, count) -> EdgeData:
    a, b = owners
    s = occ.edge_samples(edge, [faces[a], faces[b]], count)
    t = unit(s["d1"])
    props = [occ.face_properties(faces[k], uv) for k, uv in zip((a, b), s["uv"])]
    na, nb = props[0]["normals"], props[1]["normals"]
    cross = np.cross(na, nb)
    ta = t * s["forward"][0]
    fold = -np.sign(np.einsum("ij,ij->i", cross, ta)) * _angle(na, nb)
    theta = []
    for k, pr, fw in zip((a, b), props, s["forward"]):
        r = ruling_direction(datas[k], pr, reports[k].size)
        inward = np.cross(pr["normals"], t * fw)          # into face k (it lies left of t·fw)
        side = np.einsum("ij,ij->i", r, inward)
        r = r * np.where(side < 0, -1.0, 1.0)[:, None]
        th = _angle(unit(r), t)
        th[~(np.abs(side) > 1e-9)] = np.nan              # undefined, or the ruling runs along the crease
        theta.append(th)
    mismatch = np.abs(theta[0] + theta[1] - np.pi)
    return EdgeData((a, b), s, np.nan_to_num(fold), mismatch)


def analyze_brep(faces, names, options: AnalysisOptions, declared=None) -> BrepResult:
    """Patches, creases and seams of B-rep faces (see the module docstring)."""
    from .surfaces import occt

    occ = occt()

    reports, datas = analyze_faces(faces, names, options, declared)
    size = max(float(np.linalg.norm(np.ptp(np.vstack([d.props["points"] for d in datas]), axis=0))),
               max(r.size for r in reports))
    sewn, edges = occ.face_adjacency(faces, 1e-5 * size)
    datas = [FaceData(f, d.ruled, d.kind, d.props) for f, d in zip(sewn, datas)]
    warnings = []
    crease_edges: list[EdgeData] = []
    g1, seams = 0.0, 0
    count = 4 * int(options.samples) + 1
    boundary = []
    for edge, owners in edges:
        if len(owners) == 1:
            boundary.append(occ.edge_samples(edge, [], 2)["points"])
            continue
        if len(set(owners)) == 1:
            continue                                     # the seam of a closed face
        if len(owners) > 2:
            warnings.append(f"an edge is shared by {len(owners)} faces ({', '.join(names[k] for k in owners)}): "
                            "non-manifold, not analysed")
            continue
        data = _edge_data(occ, edge, owners, sewn, datas, reports, count)
        if np.abs(data.fold).max() <= options.crease_angle:
            seams += 1
            g1 = max(g1, float(np.abs(data.fold).max()))
        else:
            crease_edges.append(data)
    creases = [crease_report(s, k, options) for k, s in enumerate(_chain(crease_edges, size, np.vstack(boundary) if boundary else np.zeros((0, 3))))]
    return BrepResult(reports, creases, {"count": seams, "g1_rad": g1}, sewn, datas, warnings)


def _chain(edges: list[EdgeData], size: float, boundary: np.ndarray) -> list[CreaseSamples]:
    """Crease edges joined end to end into crease sample chains: where exactly two meet, inside
    the sheet (not at a boundary point) and without a sharp kink."""
    if not edges:
        return []
    ends = np.array([[e.samples["points"][0], e.samples["points"][-1]] for e in edges]).reshape(-1, 3)
    tol = 1e-6 * size
    pairs = cKDTree(ends).query_pairs(tol, output_type="ndarray")
    n = len(ends)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])) if len(pairs) else ([], ([], [])),
                       shape=(n, n))
    node = connected_components(graph, directed=False)[1]
    stop = set()
    if len(boundary):
        near = cKDTree(boundary).query(ends, distance_upper_bound=tol)[0]
        stop |= set(node[np.isfinite(near)].tolist())
    away = np.array([[e.samples["d1"][0], -e.samples["d1"][-1]] for e in edges]).reshape(-1, 3)
    stop |= kinked(node, away)
    out = []
    for path in chains(node.reshape(-1, 2), stop):
        pts, d1, d2, d3, fold, mis, part = [], [], [], [], [], [], []
        pairs_of = []
        for k, (e, rev) in enumerate(path):
            s, data = edges[e].samples, edges[e]
            sl = slice(None, None, -1) if rev else slice(None)
            sign = -1.0 if rev else 1.0
            keep = slice(None) if k == len(path) - 1 else slice(None, -1)   # each junction once,
            pts.append(s["points"][sl][keep])                                 # with the part it starts
            d1.append(sign * s["d1"][sl][keep])
            d2.append(s["d2"][sl][keep])
            d3.append(sign * s["d3"][sl][keep])
            fold.append(data.fold[sl][keep])
            mis.append(data.mismatch[sl][keep])
            part.append(np.full(len(pts[-1]), k))
            pairs_of.append(list(data.faces))
        out.append(CreaseSamples(np.vstack(pts), np.concatenate(fold), np.concatenate(mis), np.concatenate(part),
                                 pairs_of, np.vstack(d1), np.vstack(d2), np.vstack(d3)))
    return out
