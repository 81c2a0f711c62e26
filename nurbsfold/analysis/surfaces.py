"""Patches of a surface: their kind, rulings, Gaussian curvature and warped regions.

A patch is one B-rep face here (and a mesh region in :mod:`nurbsfold.analysis.meshes`).  Each is
sampled on a grid of parameter points inside the face; OCCT gives points, normals, Gaussian and
principal curvatures.  Then:

- **developability**: max |K|·L² with L the patch's size; above ``options.developable`` the patch
  is *non-developable* and the samples above it form its warped region (where, how large, how
  much); up to ``options.plausible`` a developable twin is still plausible;
- **kind** of a developable patch, from its normals (:func:`classify`): *plane* (all parallel),
  *cylinder* (all perpendicular to one direction), *cone* (all tangent planes through one point,
  least squares), *tangent* developable (consecutive rulings meet along a curve they are tangent
  to), else *general* developable;
- **rulings**: on a B-spline face of degree 1 in one direction, its straight parameter lines;
  otherwise the directions of zero principal curvature, traced across the face.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import GeometryError
from .fits import common_direction, common_point, extent, plane_fit, ruling_regression, unit
from .options import AnalysisOptions

KINDS = ("plane", "cylinder", "cone", "tangent", "general", "non-developable")


@dataclass
class WarpedRegion:
    """Where a patch is not developable: the samples with |K|·L² above the threshold."""

    centroid: list
    box: list                 # [[xmin, ymin, zmin], [xmax, ymax, zmax]]
    fraction: float           # of the patch's samples (about its area fraction)
    max_kl2: float
    worst_point: list
    worst_parameter: list | None = None   # (u, v) on a B-rep face
    worst_vertex: int | None = None       # on a mesh


@dataclass
class PatchReport:
    """One patch: a B-rep face or a mesh region.

    ``fit_error`` is the residual of the kind's own fit (plane: largest normal deviation (sine)
    or distance / size; cylinder: max |n·d|; cone: max distance of a tangent plane from the apex /
    size; 0 for tangent, general and non-developable).  ``rulings`` are segments [[x0, y0, z0],
    [x1, y1, z1]] drawn across the patch.  ``max_kl2`` is max |K|·L² (L = ``size``).
    ``parameters`` (B-rep faces of degree 1×n) holds the ranges ``u`` and ``v`` of the patch
    parameters a crease point of ``nurbsfold construct`` is given in.
    """

    index: int
    name: str
    kind: str
    developable: bool
    fit_error: float
    size: float
    area: float
    centroid: list
    max_abs_k: float
    max_kl2: float
    worst_point: list
    surface: str
    faces: list = field(default_factory=list)
    normal: list | None = None
    direction: list | None = None
    apex: list | None = None
    rulings: list = field(default_factory=list)
    ruling_source: str = ""
    warped: list = field(default_factory=list)
    declared_kind: str | None = None
    angle_defect: float | None = None
    parameters: dict | None = None


def patch_parameters(face) -> dict | None:
    """The (u, v) ranges of a B-rep face as :meth:`DevelopablePatch.from_face` parametrises it
    (what ``construct``'s crease points are given in: u along the curved direction, v in [0, 1]
    along the rulings), or None when the face is not a degree 1×n patch."""
    from ..errors import NurbsfoldError
    from ..geometry.patch import DevelopablePatch

    try:
        patch = DevelopablePatch.from_face(face)
    except NurbsfoldError:
        return None
    return {"u": [float(x) for x in patch.domain], "v": [0.0, 1.0]}


def classify(points: np.ndarray, normals: np.ndarray, size: float, tol: float, rulings=None) -> dict:
    """The kind of a developable patch from sampled points and unit normals.

    Parameters
    ----------
    points, normals : (m, 3) arrays
        Samples of the patch (for a mesh: face centroids and face normals).
    size : float
        The patch's size (distances are relative to it).
    tol : float
        Largest residual of each fit (sine / relative distance).
    rulings : (points, directions) ordered along the patch, optional
        Enables the tangent-developable test.

    Returns
    -------
    dict
        ``kind``, ``fit_error`` and ``normal`` (plane), ``direction`` (cylinder) or ``apex`` (cone).
    """
    p, n = np.asarray(points, float), unit(np.asarray(normals, float))
    size = max(size, 1e-300)
    mean = unit(n.sum(axis=0))
    dev = float(np.linalg.norm(np.cross(n, mean), axis=1).max()) if len(n) else 0.0
    _, pn, dist = plane_fit(p)
    plane_err = max(dev, dist / size)
    if plane_err <= tol or len(n) < 2:
        return {"kind": "plane", "fit_error": plane_err, "normal": mean.tolist()}
    d, cyl_err = common_direction(n)
    d = d * np.sign(d[int(np.argmax(np.abs(d)))])       # reproducible: largest component positive
    apex, cone_miss = common_point(p, n)
    far = not np.all(np.isfinite(apex)) or np.linalg.norm(apex - p.mean(axis=0)) > 1e3 * size
    cone_err = np.inf if far else cone_miss / size
    # a cylinder is a cone with its apex at infinity: when both fit, the closer fit wins
    if cyl_err <= tol and cyl_err <= cone_err:
        return {"kind": "cylinder", "fit_error": cyl_err, "direction": d.tolist()}
    if cone_err <= tol:
        return {"kind": "cone", "fit_error": cone_err, "apex": apex.tolist()}
    if rulings is not None and _is_tangent(*rulings, size):
        return {"kind": "tangent", "fit_error": 0.0}
    best = min((cyl_err, "cylinder"), (cone_err, "cone"))
    return {"kind": "general", "fit_error": 0.0, "nearest": {"kind": best[1], "residual": float(best[0])}}


def _is_tangent(points, directions, size) -> bool:
    """Consecutive rulings meet on a curve (not one point) that they are tangent to."""
    if len(points) < 5:
        return False
    r = ruling_regression(points, directions)
    ok = np.all(np.isfinite(r), axis=1) & (np.linalg.norm(r - np.mean(points, axis=0), axis=1) < 1e3 * size)
    if ok.sum() < 4 or extent(r[ok]) <= 1e-6 * size:
        return False
    chord = unit(np.diff(r, axis=0))
    d = unit(np.asarray(directions, float))[1:-1]
    good = ok[:-1] & ok[1:]
    sine = np.linalg.norm(np.cross(chord, d), axis=1)
    return bool(good.sum() >= 3 and np.mean(sine[good] < 0.05) >= 0.8)


def warped_region(points: np.ndarray, kl2: np.ndarray, threshold: float, params=None, vertices=None):
    """The :class:`WarpedRegion` of the samples whose |K|·L² is above ``threshold`` (or None)."""
    bad = np.flatnonzero(kl2 > threshold)
    if not len(bad):
        return None
    w = int(bad[np.argmax(kl2[bad])])
    pts = points[bad]
    return WarpedRegion(pts.mean(axis=0).tolist(), [pts.min(axis=0).tolist(), pts.max(axis=0).tolist()],
                        float(len(bad) / len(kl2)), float(kl2[w]), points[w].tolist(),
                        None if params is None else np.asarray(params[w], float).tolist(),
                        None if vertices is None else int(vertices[w]))


# ------------------------------------------------------------------------------ B-rep faces
def occt():
    """The OCCT adapter (:mod:`nurbsfold._occ`), loaded on first use."""
    from .. import _occ

    return _occ


@dataclass
class FaceData:
    """What the crease analysis and the picture need of an analysed B-rep face."""

    face: object
    ruled: str | None           # "u" / "v": the straight parameter direction, else None
    kind: str
    props: dict                 # the face samples (see nurbsfold._occ.face_properties)


def _surface_label(info: dict) -> str:
    if info["degree_u"] is not None:
        return f"{info['type']} degree {info['degree_u']}x{info['degree_v']}, {info['poles_u']}x{info['poles_v']} poles"
    return {"extrusion": "surface of extrusion", "revolution": "surface of revolution"}.get(info["type"], info["type"])


def _ruled_direction(info: dict) -> str | None:
    if info["degree_v"] == 1 and info["poles_v"] == 2:
        return "v"
    if info["degree_u"] == 1 and info["poles_u"] == 2:
        return "u"
    return None


def _grid(bounds, n: int) -> np.ndarray:
    u0, u1, v0, v1 = bounds
    t = (np.arange(n) + 0.5) / n
    uu, vv = np.meshgrid(u0 + t * (u1 - u0), v0 + t * (v1 - v0), indexing="ij")
    return np.stack([uu.ravel(), vv.ravel()], axis=1)


def ruling_direction(face_data: FaceData, props: dict, size: float) -> np.ndarray:
    """Unit ruling directions at the samples ``props`` of a face (NaN on planes, at locally flat
    points, where the face is not developable and where the direction is undefined)."""
    m = len(props["points"])
    if face_data.kind in ("plane", "non-developable"):
        return np.full((m, 3), np.nan)
    kmin, kmax = np.abs(props["kmin"]), np.abs(props["kmax"])
    if face_data.ruled is not None:
        d = unit(props["dv"] if face_data.ruled == "v" else props["du"])
    else:       # the principal direction whose curvature vanishes
        d = np.where((kmin <= kmax)[:, None], props["dmin"], props["dmax"])
        d[np.minimum(kmin, kmax) * size > 1e-3] = np.nan
    # where the face is locally flat every direction is a ruling: nothing to compare there
    d[~(np.maximum(kmin, kmax) * size > 1e-6)] = np.nan
    return d


def _face_rulings(occ, face, data: FaceData, bounds, size: float, count: int = 7) -> list:
    """Ruling segments across a face: its straight parameter lines clipped to the face, or lines
    traced along the zero-curvature direction from sample points."""
    u0, u1, v0, v1 = bounds
    t = (np.arange(count) + 0.5) / count
    s = np.linspace(0.0, 1.0, 41)
    segments = []
    if data.ruled is not None:
        for x in t:
            if data.ruled == "v":
                uv = np.stack([np.full_like(s, u0 + x * (u1 - u0)), v0 + s * (v1 - v0)], axis=1)
            else:
                uv = np.stack([u0 + s * (u1 - u0), np.full_like(s, v0 + x * (v1 - v0))], axis=1)
            inside = np.flatnonzero(occ.face_inside(face, uv))
            if len(inside) >= 2:
                pts = occ.face_properties(face, uv[[inside[0], inside[-1]]])["points"]
                segments.append(pts.tolist())
        return segments
    props = data.props
    ok = np.flatnonzero(np.all(np.isfinite(ruling_direction(data, props, size)), axis=1))
    for i in ok[np.linspace(0, len(ok) - 1, min(count, len(ok))).astype(int)] if len(ok) else []:
        ends = []
        for sign in (1.0, -1.0):
            uv = np.array(props["uv"][i], float)
            d0 = sign * ruling_direction(data, occ.face_properties(face, uv[None]), size)[0]
            step = 0.02 * size
            last = props["points"][i]
            for _ in range(60):
                pr = occ.face_properties(face, uv[None])
                jac = np.stack([pr["du"][0], pr["dv"][0]], axis=1)
                duv = np.linalg.lstsq(jac, step * d0, rcond=None)[0]
                nxt = uv + duv
                if not occ.face_inside(face, nxt[None])[0]:
                    break
                uv = nxt
                last = occ.face_properties(face, uv[None])["points"][0]
            ends.append(np.asarray(last).tolist())
        segments.append(ends)
    return segments


def analyze_faces(faces, names, options: AnalysisOptions, declared=None) -> tuple[list[PatchReport], list[FaceData]]:
    """Analyse B-rep faces one by one (see the module docstring)."""
    occ = occt()
    from .. import _occ

    reports, datas = [], []
    n = int(options.samples)
    for i, face in enumerate(faces):
        info = occ.face_info(face)
        uv = _grid(info["uv_bounds"], n)
        uv = uv[occ.face_inside(face, uv)]
        # a grid misses most of a thin trimmed face: add the nodes of OCCT's triangulation,
        # which cover the trimmed region (boundary included)
        nodes = occ.triangulate(face, 0.02, relative=True)[2]
        if len(nodes):
            nodes = nodes[np.linspace(0, len(nodes) - 1, min(len(nodes), n * n)).astype(int)]
            uv = np.vstack([uv, nodes])
        props = occ.face_properties(face, uv)
        ok = props["defined"]
        props = {k: (v[ok] if isinstance(v, np.ndarray) and len(v) == len(ok) else v) for k, v in props.items()}
        props["uv"] = uv[ok]
        pts, nrm, k = props["points"], props["normals"], props["gaussian"]
        name = names[i]
        if len(pts) < 3:
            raise GeometryError(f"{name}: too few points inside the face to analyse it (degenerate face?)")
        size = max(extent(pts), 1e-300)
        kl2 = np.abs(k) * size ** 2
        w = int(np.argmax(kl2))
        ruled = _ruled_direction(info)
        region = warped_region(pts, kl2, options.developable, params=props["uv"])
        developable = region is None
        if developable:
            rul = None
            if ruled is not None:
                order = np.argsort(props["uv"][:, 0 if ruled == "v" else 1], kind="stable")
                rul = (pts[order], (props["dv"] if ruled == "v" else props["du"])[order])
                rul = _one_per_line(rul, props["uv"][order][:, 0 if ruled == "v" else 1])
            fit = classify(pts, nrm, size, options.kind, rul)
        else:
            fit = {"kind": "non-developable", "fit_error": 0.0}
        data = FaceData(face, ruled, fit["kind"], props)
        rulings = _face_rulings(occ, face, data, info["uv_bounds"], size) if developable and fit["kind"] != "plane" else []
        source = ("straight parameter lines (degree 1 in " + ruled + ")") if ruled else \
            ("principal directions of zero curvature" if rulings else "")
        reports.append(PatchReport(
            index=i, name=name, kind=fit["kind"], developable=developable, fit_error=float(fit["fit_error"]),
            size=size, area=float(_occ.area(face)), centroid=pts.mean(axis=0).tolist(),
            max_abs_k=float(np.abs(k).max()), max_kl2=float(kl2[w]), worst_point=pts[w].tolist(),
            surface=_surface_label(info), faces=[i], normal=fit.get("normal"), direction=fit.get("direction"),
            apex=fit.get("apex"), rulings=rulings, ruling_source=source,
            warped=[region] if region is not None else [],
            declared_kind=None if declared is None else declared[i],
            parameters=patch_parameters(face) if developable else None))
        datas.append(data)
    return reports, datas


def _one_per_line(rulings, param):
    """One ruling sample per distinct straight parameter line (the grid repeats each)."""
    pts, dirs = rulings
    _, first = np.unique(np.round(param, 12), return_index=True)
    first = np.sort(first)
    return pts[first], dirs[first]
