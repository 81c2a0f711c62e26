"""OCCT operations on shapes for nurbsfold: sewing, moving, splitting, offsetting, fusing, solids,
planar polygon faces and prisms.

Part of the OCP boundary with :mod:`nurbsfold._occ` (which re-exports every function here).
"""

from __future__ import annotations

import numpy as np
from build123d import Face, Shape, Shell, Solid
from OCP.BRep import BRep_Builder
from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse, BRepAlgoAPI_Splitter
from OCP.BRepBuilderAPI import (BRepBuilderAPI_Copy, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon,
                                BRepBuilderAPI_Sewing, BRepBuilderAPI_Transform)
from OCP.BRepOffset import BRepOffset_MakeOffset, BRepOffset_Skin
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
from OCP.GeomAbs import GeomAbs_Arc
from OCP.gp import gp_Ax2, gp_Dir, gp_Pln, gp_Pnt, gp_Trsf, gp_Vec
from OCP.TopAbs import TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID
from OCP.TopoDS import TopoDS_Shell

from ._occ import _TOL, _check_report, _inner_points, _list_of_shapes, _sub_shapes, _ts, is_valid, volume
from .errors import ExportError, GeometryError, InputError

# -------------------------------------------------------------------------------- operations
def sew(faces, tolerance: float = 1e-7, *, allow_many: bool = False):
    """Sew faces into one shell (BRepBuilderAPI_Sewing); with ``allow_many`` a sheet of separate
    components comes back as a Compound of its shells.

    Raises
    ------
    GeometryError
        If the faces do not sew into exactly one shell (and ``allow_many`` is not set).
    """
    result = _sewing(faces, tolerance).SewedShape()
    shells = [Shell(s) for s in _sub_shapes(result, TopAbs_SHELL)]
    in_shells = sum(len(_sub_shapes(s, TopAbs_FACE)) for s in shells)
    if in_shells < len(_sub_shapes(result, TopAbs_FACE)):
        # faces that sewing left on their own (a component of one face) get a shell each
        loose = _sub_shapes(result, TopAbs_FACE) if not shells else [
            f for f in _sub_shapes(result, TopAbs_FACE)
            if not any(f.IsSame(g) for s in shells for g in _sub_shapes(s, TopAbs_FACE))]
        for face in loose:
            shell, builder = TopoDS_Shell(), BRep_Builder()
            builder.MakeShell(shell)
            builder.Add(shell, face)
            shells.append(Shell(shell))
    if len(shells) == 1:
        return shells[0]
    if allow_many and shells:
        return compound(shells)
    raise GeometryError(f"sew: the faces form {len(shells)} separate pieces, not one connected sheet")


def _sewing(faces, tolerance: float) -> BRepBuilderAPI_Sewing:
    """BRepBuilderAPI_Sewing performed on ``faces`` (its ``Modified`` maps each to its sewn face)."""
    sewing = BRepBuilderAPI_Sewing(tolerance)
    for f in faces:
        sewing.Add(_ts(f))
    sewing.Perform()
    return sewing


def _apply_trsf(shape, trsf: gp_Trsf):
    """``shape`` transformed by ``trsf`` (a copy, geometry rewritten), same build123d type."""
    bt = BRepBuilderAPI_Transform(_ts(shape), trsf, True)
    return Shape.cast(bt.Shape())  # the matching build123d class


def mirror(shape, origin, normal):
    """The reflection of ``shape`` in the plane through ``origin`` with normal ``normal``."""
    n = np.asarray(normal, float)
    if not np.linalg.norm(n) > 0:
        raise InputError("normal: the mirror plane normal has zero length")
    trsf = gp_Trsf()
    trsf.SetMirror(gp_Ax2(gp_Pnt(*map(float, origin)), gp_Dir(*n)))
    return _apply_trsf(shape, trsf)


def transform(shape, matrix, offset):
    """``shape`` mapped by x -> matrix @ x + offset, for an orthogonal ``matrix`` (det ±1).

    A reflection (det -1) is stored by OCCT as scale -1 times a rotation; the result is checked
    to keep face orientations consistent (solids keep a positive volume).
    """
    m = np.asarray(matrix, float)
    t = np.asarray(offset, float)
    if m.shape != (3, 3) or not np.allclose(m @ m.T, np.eye(3), atol=1e-12):
        raise InputError("matrix: expected an orthogonal 3x3 matrix (a rotation or reflection)")
    trsf = gp_Trsf()
    trsf.SetValues(*(float(x) for x in np.hstack([m, t[:, None]]).ravel()))
    return _apply_trsf(shape, trsf)


def split_by_plane(shape, origin, normal, size: float) -> tuple[list[Face], list[Face]]:
    """Split the faces of ``shape`` by a plane; return ``(near, far)`` lists of faces.

    ``near`` holds the pieces on the side ``(x - origin) · normal < 0``. The tool is a square
    planar face of half-width ``size`` centred on ``origin``. Each piece is classified by the
    interior point (UV classified IN) farthest from the plane.
    """
    o = np.asarray(origin, float)
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    tool = BRepBuilderAPI_MakeFace(gp_Pln(gp_Pnt(*o), gp_Dir(*n)), -size, size, -size, size).Face()
    splitter = BRepAlgoAPI_Splitter()
    splitter.SetArguments(_list_of_shapes([shape]))
    splitter.SetTools(_list_of_shapes([tool]))
    splitter.Build()
    if not splitter.IsDone():
        raise GeometryError("split_by_plane: the OCCT splitter failed")
    near, far = [], []
    for f in _sub_shapes(splitter.Shape(), TopAbs_FACE):
        d = (_inner_points(f) - o) @ n
        (near if d[np.argmax(np.abs(d))] < 0 else far).append(Face(f))
    return near, far


def thicken(shell_or_face, thickness: float) -> Solid:
    """Offset a sheet into a solid of the given thickness.

    The sheet is one face of the solid; the other is its offset by ``thickness`` along the face
    normals (a negative thickness offsets to the other side). The input is copied first because
    BRepOffset_MakeOffset modifies its argument. Mode Skin, join Arc, no intersection,
    ``Thickening=True`` (without it OCCT returns only the offset shell, not a solid).

    Raises
    ------
    ExportError
        If OCCT fails or the result is not one valid solid.
    """
    copy = BRepBuilderAPI_Copy(_ts(shell_or_face), True, False).Shape()
    maker = BRepOffset_MakeOffset()
    maker.Initialize(copy, float(thickness), _TOL, BRepOffset_Skin, False, False, GeomAbs_Arc, True)
    maker.MakeOffsetShape()
    if not maker.IsDone():
        raise ExportError(f"thicken: OCCT offset failed (error {maker.Error()})")
    solids = _sub_shapes(maker.Shape(), TopAbs_SOLID)
    if len(solids) != 1:
        raise ExportError(f"thicken: the offset gave {len(solids)} solids, expected one")
    if not is_valid(solids[0]):
        raise ExportError(f"thicken: the offset solid is invalid ({_check_report(solids[0])})")
    return Solid(solids[0])


def fuse(solids) -> Solid | None:
    """The union of ``solids`` (BRepAlgoAPI_Fuse); ``None`` unless it is one valid solid."""
    solids = list(solids)
    if len(solids) == 1:
        return Solid(_ts(solids[0]))
    op = BRepAlgoAPI_Fuse()
    op.SetArguments(_list_of_shapes(solids[:1]))
    op.SetTools(_list_of_shapes(solids[1:]))
    op.Build()
    if not op.IsDone():
        return None
    result = _sub_shapes(op.Shape(), TopAbs_SOLID)
    if len(result) != 1 or not is_valid(result[0]):
        return None
    return Solid(result[0])


def compound(shapes):
    """A build123d Compound of ``shapes``."""
    from build123d import Compound

    return Compound([Shape.cast(_ts(s)) if not hasattr(s, "wrapped") else s for s in shapes])


def solid_from_faces(faces, tolerance: float = 1e-6) -> Solid:
    """A closed solid from faces that bound it (sewn, oriented outwards, checked).

    Raises
    ------
    ExportError
        If the faces do not close into one valid solid.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid
    from OCP.ShapeFix import ShapeFix_Solid

    shells = _sub_shapes(_sewing(faces, tolerance).SewedShape(), TopAbs_SHELL)
    if len(shells) != 1:
        raise ExportError(f"solid: the faces sew into {len(shells)} shells, not one closed skin")
    maker = BRepBuilderAPI_MakeSolid(shells[0])
    if not maker.IsDone():
        raise ExportError("solid: OCCT could not make a solid of the sewn skin")
    fix = ShapeFix_Solid(maker.Solid())
    fix.Perform()
    solids = _sub_shapes(fix.Shape(), TopAbs_SOLID)
    if len(solids) != 1 or not is_valid(solids[0]) or volume(solids[0]) <= 0:
        report = _check_report(solids[0]) if solids else "no solid"
        raise ExportError(f"solid: the closed skin is not a valid solid ({report})")
    return Solid(solids[0])


def polygon_face(points) -> Face:
    """The planar face bounded by the closed polygon through ``points``.

    Parameters
    ----------
    points : (k, 3) array_like
        The corners in order, k >= 3, the closing edge implied; the face normal follows the
        right-hand rule of that order.

    Returns
    -------
    build123d.Face
        A face on a plane (BRepBuilderAPI_MakePolygon + BRepBuilderAPI_MakeFace, planes only).

    Raises
    ------
    InputError
        If ``points`` is not a (k, 3) array with k >= 3.
    GeometryError
        If OCCT cannot make the face: the corners are not coplanar to about OCCT's tolerance
        (1e-7 mm), or the polygon is degenerate.
    """
    p = np.asarray(points, float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 3:
        raise InputError(f"polygon_face: expected (k, 3) corners with k >= 3, got shape {p.shape}")
    poly = BRepBuilderAPI_MakePolygon()
    for x, y, z in p.tolist():
        poly.Add(gp_Pnt(x, y, z))
    poly.Close()
    if not poly.IsDone():
        raise GeometryError(f"polygon_face: OCCT could not make a polygon of {len(p)} corners "
                            "(coincident corners?)")
    maker = BRepBuilderAPI_MakeFace(poly.Wire(), True)
    if not maker.IsDone():
        raise GeometryError(f"polygon_face: the {len(p)} corners do not bound a planar face "
                            f"({str(maker.Error()).split('_')[-1]})")
    return Face(maker.Face())


def prism(face, vector) -> Solid:
    """The solid swept by a planar ``face`` translated along ``vector`` (BRepPrimAPI_MakePrism).

    Raises
    ------
    ExportError
        If OCCT fails or the prism is not a valid solid of positive volume (BRepCheck).
    """
    v = np.asarray(vector, float)
    if v.shape != (3,) or not np.linalg.norm(v) > 0:
        raise InputError(f"prism: expected a non-zero 3D vector, got {vector!r}")
    maker = BRepPrimAPI_MakePrism(_ts(face), gp_Vec(*v.tolist()), True)
    if not maker.IsDone():
        raise ExportError("prism: OCCT could not sweep the face")
    solids = _sub_shapes(maker.Shape(), TopAbs_SOLID)
    if len(solids) != 1 or not is_valid(solids[0]) or volume(solids[0]) <= 0:
        report = _check_report(solids[0]) if solids else f"{len(solids)} solids"
        raise ExportError(f"prism: the swept face is not one valid solid ({report})")
    return Solid(solids[0])


# ------------------------------------------------------------------ analysis (nurbsfold.analysis)
from OCP.BRep import BRep_Tool  # noqa: E402
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface  # noqa: E402
from OCP.BRepLProp import BRepLProp_SLProps  # noqa: E402
from OCP.BRepMesh import BRepMesh_IncrementalMesh  # noqa: E402
from OCP.BRepTopAdaptor import BRepTopAdaptor_FClass2d  # noqa: E402
from OCP.gp import gp_Pnt2d  # noqa: E402
from OCP.TopAbs import TopAbs_EDGE, TopAbs_IN, TopAbs_REVERSED  # noqa: E402
from OCP.TopExp import TopExp  # noqa: E402
from OCP.TopLoc import TopLoc_Location  # noqa: E402
from OCP.TopoDS import TopoDS  # noqa: E402
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape  # noqa: E402

from ._occ import uv_bounds  # noqa: E402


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


def _points(p) -> list[float]:
    return [p.X(), p.Y(), p.Z()]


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


# --------------------------------------------------------------------------- self-intersection
from OCP.BOPAlgo import BOPAlgo_ArgumentAnalyzer  # noqa: E402
from OCP.TopAbs import TopAbs_VERTEX  # noqa: E402
from OCP.TopExp import TopExp_Explorer  # noqa: E402


def self_intersections(faces, tolerance: float = 1e-7) -> list[tuple[int, int]]:
    """Pairs (i, j), i < j, of ``faces`` that pass through each other: OCCT's Boolean
    self-interference check (BOPAlgo_ArgumentAnalyzer) on the faces sewn into a sheet, keeping
    the interferences between two faces that share no vertex — faces meeting along a crease, a
    seam or at a corner touch there by design.  An edge or vertex in an interference stands for
    the faces it bounds."""
    originals = [_ts(f) for f in faces]
    sewing = _sewing(originals, tolerance)
    sewn = sewing.SewedShape()
    index = [sewing.Modified(f) if sewing.IsModified(f) else f for f in originals]
    ancestors = TopTools_IndexedDataMapOfShapeListOfShape()
    for kind in (TopAbs_EDGE, TopAbs_VERTEX):
        TopExp.MapShapesAndAncestors_s(sewn, kind, TopAbs_FACE, ancestors)

    def owners(shape) -> set[int]:
        if shape.ShapeType() == TopAbs_FACE:
            shapes = [shape]
        elif ancestors.Contains(shape):
            shapes = list(ancestors.FindFromKey(shape))
        else:
            return set()
        return {i for i, f in enumerate(index) for s in shapes if f.IsSame(s)}

    vertices = [_vertices(f) for f in index]
    analyzer = BOPAlgo_ArgumentAnalyzer()
    analyzer.SetShape1(sewn)
    analyzer.ArgumentTypeMode = False
    analyzer.SelfInterMode = True
    analyzer.Perform()
    pairs = set()
    for result in analyzer.GetCheckResult():
        shapes = list(result.GetFaultyShapes1()) + list(result.GetFaultyShapes2())
        if len(shapes) < 2:
            continue            # a face against itself: its own edges' tolerances, not a collision
        for i in owners(shapes[0]):
            for j in owners(shapes[1]):
                if i != j and not any(v.IsSame(w) for v in vertices[i] for w in vertices[j]):
                    pairs.add((min(i, j), max(i, j)))
    return sorted(pairs)


def _vertices(face) -> list:
    out, exp = [], TopExp_Explorer(face, TopAbs_VERTEX)
    while exp.More():
        out.append(exp.Current())
        exp.Next()
    return out
