"""What OCCT says about faces and shapes: parameter bounds, surface data, point classification,
curvature, adjacency, edge samples, triangulations."""

from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepBuilderAPI import BRepBuilderAPI_NurbsConvert
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.BRepLProp import BRepLProp_SLProps
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepTools import BRepTools
from OCP.BRepTopAdaptor import BRepTopAdaptor_FClass2d
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Dir, gp_Pnt2d
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_IN, TopAbs_REVERSED, TopAbs_WIRE
from OCP.TopExp import TopExp
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape

from ..errors import GeometryError
from .common import _TOL, _points, _sewing, _sub_shapes, _ts, area
from .convert import face_from_surface, surface_from_occ

def uv_bounds(face) -> tuple[float, float, float, float]:
    """``(u0, u1, v0, v1)``: the parameter box of the face (BRepTools.UVBounds)."""
    return tuple(BRepTools.UVBounds_s(TopoDS.Face_s(_ts(face))))


def face_surface_data(face) -> dict:
    """The NURBS surface of a face, restricted to the face's UV box, plus trimming facts.

    Returns
    -------
    dict
        As :func:`surface_from_occ`, plus ``natural_bounds_match`` (True when the face is the
        whole UV rectangle, i.e. not trimmed by other curves: one wire and the same area as the
        untrimmed rectangle to 1e-9 relative) and ``reversed`` (face orientation is REVERSED).
    """
    f = TopoDS.Face_s(_ts(face))
    surf = BRep_Tool.Surface_s(f)
    if not isinstance(surf, Geom_BSplineSurface):
        f = TopoDS.Face_s(BRepBuilderAPI_NurbsConvert(f, True).Shape())
        surf = BRep_Tool.Surface_s(f)
    u0, u1, v0, v1 = uv_bounds(f)
    seg = surf.Copy()
    b = seg.Bounds()
    if (u0, u1, v0, v1) != tuple(b):
        seg.Segment(u0, u1, v0, v1)
    data = surface_from_occ(seg)
    rect = face_from_surface(seg)  # BRep_Tool.Surface already applies the face's location
    a_face, a_rect = area(f), area(rect)
    data["natural_bounds_match"] = bool(
        len(_sub_shapes(f, TopAbs_WIRE)) == 1
        and abs(a_face - a_rect) <= 1e-9 * max(abs(a_rect), 1e-300))
    data["reversed"] = f.Orientation() == TopAbs_REVERSED
    return data


def point_in_face(face, u: float, v: float) -> bool:
    """True if the parameter point (u, v) is strictly inside the face (BRepClass_FaceClassifier)."""
    clf = BRepClass_FaceClassifier(TopoDS.Face_s(_ts(face)), gp_Pnt2d(float(u), float(v)), _TOL)
    return clf.State() == TopAbs_IN


def gaussian_curvature(face, uv) -> np.ndarray:
    """Gaussian curvature K of the face's surface at parameter points ``uv`` (shape (m, 2))."""
    uv = np.atleast_2d(np.asarray(uv, float))
    props = BRepLProp_SLProps(BRepAdaptor_Surface(TopoDS.Face_s(_ts(face))), 2, _TOL)
    out = np.empty(len(uv))
    for i, (u, v) in enumerate(uv):
        props.SetParameters(float(u), float(v))
        if not props.IsCurvatureDefined():
            raise GeometryError(f"gaussian_curvature: curvature undefined at uv=({u}, {v})")
        out[i] = props.GaussianCurvature()
    return out


def _inner_points(face, count: int = 9) -> np.ndarray:
    """3D points of the face at UV points classified IN (grid refined until some are found)."""
    f = TopoDS.Face_s(_ts(face))
    u0, u1, v0, v1 = uv_bounds(f)
    adaptor = BRepAdaptor_Surface(f)
    for n in (count, 4 * count + 1, 16 * count + 1):
        t = (np.arange(n) + 0.5) / n
        pts = [_points(adaptor.Value(u, v)) for u in u0 + t * (u1 - u0) for v in v0 + t * (v1 - v0)
               if point_in_face(f, u, v)]
        if pts:
            return np.array(pts)
    raise GeometryError("no interior point found on a face (degenerate face?)")


def face_info(face) -> dict:
    """What a face's surface is: ``type`` (``plane``, ``cylinder``, ``cone``, ``sphere``, ``torus``,
    ``bspline``, ``bezier``, ``revolution``, ``extrusion``, ``offset``, ``other``), ``degree_u``,
    ``degree_v``, ``poles_u``, ``poles_v`` (``None`` unless B-spline/Bézier), ``uv_bounds`` and
    ``reversed`` (face orientation REVERSED)."""
    f = TopoDS.Face_s(_ts(face))
    adaptor = BRepAdaptor_Surface(f)
    kind = str(adaptor.GetType()).split("_")[-1].replace("Surface", "").lower()
    kind = {"ofrevolution": "revolution", "ofextrusion": "extrusion",
            "offset": "offset", "othersurface": "other"}.get(kind, kind)
    out = {"type": kind, "degree_u": None, "degree_v": None, "poles_u": None, "poles_v": None,
           "uv_bounds": uv_bounds(f), "reversed": f.Orientation() == TopAbs_REVERSED}
    if kind in ("bspline", "bezier"):
        s = adaptor.BSpline() if kind == "bspline" else adaptor.Bezier()
        out.update(degree_u=s.UDegree(), degree_v=s.VDegree(), poles_u=s.NbUPoles(), poles_v=s.NbVPoles())
    elif kind == "extrusion":
        out.update(extrusion=_dir(adaptor.Direction()))
    return out


def _dir(d) -> list[float]:
    return [d.X(), d.Y(), d.Z()]


def face_inside(face, uv) -> np.ndarray:
    """Whether each parameter point ``uv`` (m, 2) is inside the face (BRepTopAdaptor_FClass2d)."""
    f = TopoDS.Face_s(_ts(face))
    clf = BRepTopAdaptor_FClass2d(f, 1e-9)
    return np.array([clf.Perform(gp_Pnt2d(float(u), float(v))) == TopAbs_IN for u, v in np.asarray(uv, float)],
                    dtype=bool)


def face_properties(face, uv) -> dict:
    """Differential geometry of a face at parameter points ``uv`` (m, 2), from OCCT's evaluation.

    Returns arrays ``points``, ``normals`` (unit, oriented as the face: flipped on a REVERSED
    face), ``du``, ``dv`` (first derivatives), ``gaussian``, ``kmax``, ``kmin`` (principal
    curvatures, in the face's orientation), ``dmax``, ``dmin`` (their unit directions; NaN where
    the point is umbilic, e.g. everywhere on a plane) and ``defined`` (normal and curvature
    defined there).
    """
    f = TopoDS.Face_s(_ts(face))
    uv = np.atleast_2d(np.asarray(uv, float))
    m = len(uv)
    sign = -1.0 if f.Orientation() == TopAbs_REVERSED else 1.0
    props = BRepLProp_SLProps(BRepAdaptor_Surface(f), 2, _TOL)
    out = {k: np.full((m, 3), np.nan) for k in ("points", "normals", "du", "dv", "dmax", "dmin")}
    out.update({k: np.full(m, np.nan) for k in ("gaussian", "kmax", "kmin")})
    defined = np.zeros(m, bool)
    from OCP.gp import gp_Dir

    dmax, dmin = gp_Dir(), gp_Dir()
    for i, (u, v) in enumerate(uv):
        props.SetParameters(float(u), float(v))
        out["points"][i] = _points(props.Value())
        out["du"][i] = _points(props.D1U())
        out["dv"][i] = _points(props.D1V())
        if not (props.IsNormalDefined() and props.IsCurvatureDefined()):
            continue
        defined[i] = True
        out["normals"][i] = sign * np.array(_dir(props.Normal()))
        out["gaussian"][i] = props.GaussianCurvature()
        k1, k2 = props.MaxCurvature(), props.MinCurvature()
        out["kmax"][i], out["kmin"][i] = (k1, k2) if sign > 0 else (-k2, -k1)
        if not props.IsUmbilic():
            props.CurvatureDirections(dmax, dmin)
            a, b = _dir(dmax), _dir(dmin)
            out["dmax"][i], out["dmin"][i] = (a, b) if sign > 0 else (b, a)
    out["defined"] = defined
    return out


def face_adjacency(faces, tolerance: float) -> tuple[list, list[tuple[object, list[int]]]]:
    """Sew ``faces`` (tolerance in mm) and say which edges they share.

    Returns
    -------
    faces : list
        The sewn faces, in the order of the input (TopoDS_Face).
    edges : list of (TopoDS_Edge, list of int)
        Every edge of the sewn faces with the indices of the faces it bounds (one index: a
        boundary edge; two: a shared edge; the same index twice: the seam of a closed face).
        Degenerate edges (a cone's apex) are left out.
    """
    src = [TopoDS.Face_s(_ts(f)) for f in faces]
    sewing = _sewing(src, float(tolerance))
    sewn = []
    for f in src:
        g = sewing.Modified(f) if sewing.IsModified(f) else f
        found = _sub_shapes(g, TopAbs_FACE)
        sewn.append(found[0] if found else f)
    m = TopTools_IndexedDataMapOfShapeListOfShape()
    for f in sewn:
        TopExp.MapShapesAndAncestors_s(f, TopAbs_EDGE, TopAbs_FACE, m)
    edges = []
    for i in range(1, m.Extent() + 1):
        e = TopoDS.Edge_s(m.FindKey(i))
        if BRep_Tool.Degenerated_s(e):
            continue
        owners = [k for k, f in enumerate(sewn) for g in _sub_shapes(f, TopAbs_EDGE) if g.IsSame(e)]
        edges.append((e, owners))
    return sewn, edges


def edge_samples(edge, faces, count: int) -> dict:
    """``count`` samples along an edge, uniform in its parameter.

    Returns ``points``, ``d1``, ``d2``, ``d3`` (derivatives of the edge's 3D curve), and per face of
    ``faces`` (the faces the edge bounds) ``uv`` (its points on the face's pcurve) and
    ``forward`` (+1 if the face's wire runs along the edge's direction, else -1: the face lies on
    the left of that direction seen from the face's normal side).
    """
    e = TopoDS.Edge_s(_ts(edge))
    curve = BRepAdaptor_Curve(e)
    t = np.linspace(curve.FirstParameter(), curve.LastParameter(), int(count))
    pts, d1, d2, d3 = (np.empty((len(t), 3)) for _ in range(4))
    from OCP.gp import gp_Pnt as _P, gp_Vec as _V

    p, v1, v2, v3 = _P(), _V(), _V(), _V()
    for i, x in enumerate(t):
        curve.D3(float(x), p, v1, v2, v3)
        pts[i], d1[i], d2[i], d3[i] = _points(p), _points(v1), _points(v2), _points(v3)
    uvs, forward = [], []
    for face in faces:
        f = TopoDS.Face_s(_ts(face))
        oriented = next((g for g in _sub_shapes(f, TopAbs_EDGE) if g.IsSame(e)), e)
        c2 = BRepAdaptor_Curve2d(oriented, f)
        uvs.append(np.array([[c2.Value(float(x)).X(), c2.Value(float(x)).Y()] for x in t]))
        # the explorer composes the face's orientation into the edge's: material lies on the left
        forward.append(-1.0 if oriented.Orientation() == TopAbs_REVERSED else 1.0)
    return {"parameters": t, "points": pts, "d1": d1, "d2": d2, "d3": d3, "uv": uvs, "forward": forward}


def triangulate(face, deflection: float, relative: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """OCCT's triangulation of a face (BRepMesh; linear ``deflection`` in mm, or relative to the
    edges' sizes): vertices (n, 3), triangles (m, 3) oriented as the face, and the vertices'
    parameters (n, 2)."""
    f = TopoDS.Face_s(_ts(face))
    BRepMesh_IncrementalMesh(f, float(deflection), bool(relative), 0.5, False)
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(f, loc)
    if tri is None:
        return np.zeros((0, 3)), np.zeros((0, 3), int), np.zeros((0, 2))
    trsf = loc.Transformation()
    n = tri.NbNodes()
    verts = np.array([_points(tri.Node(i).Transformed(trsf)) for i in range(1, n + 1)])
    uv = np.array([[tri.UVNode(i).X(), tri.UVNode(i).Y()] for i in range(1, n + 1)]) if tri.HasUVNodes() \
        else np.zeros((0, 2))
    tris = np.array([tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)], int) - 1
    if f.Orientation() == TopAbs_REVERSED:
        tris = tris[:, ::-1]
    return verts, tris, uv
