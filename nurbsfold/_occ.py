"""The OCCT boundary of nurbsfold: the only module that imports OCP and build123d topology.

Everything geometric the rest of the library does runs on :class:`~nurbsfold.nurbs.NurbsCurve`
and numpy arrays; this module converts those to and from OCCT B-splines and wraps the handful of
OCCT algorithms the library needs (faces on surfaces, sewing, splitting, offsetting to solids,
STEP input and output, mass properties, curvature).

Conventions
-----------
* Knot vectors are *full* (clamped, every knot repeated by its multiplicity) on the numpy side and
  distinct knots + multiplicities on the OCCT side.
* A ruled sheet surface has U along the directrix (degree ``n``) and V along the straight
  rulings (degree 1, ``v`` in ``[0, 1]``).
* Shapes are returned as build123d objects (``Face``, ``Shell``, ``Solid``); functions accept
  either build123d objects or raw ``TopoDS_Shape``.
"""

from __future__ import annotations

import contextlib
import os
import tempfile

import numpy as np
from build123d import Face
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeWire,
    BRepBuilderAPI_NurbsConvert,
)
from OCP.BRepCheck import BRepCheck_Analyzer, BRepCheck_ListOfStatus, BRepCheck_NoError
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.BRepGProp import BRepGProp
from OCP.BRepLProp import BRepLProp_SLProps
from OCP.BRepTools import BRepTools
from OCP.Geom import Geom_BSplineCurve, Geom_BSplineSurface, Geom_Curve, Geom_Surface
from OCP.Geom2d import Geom2d_BSplineCurve, Geom2d_Curve
from OCP.Geom2dConvert import Geom2dConvert
from OCP.GeomConvert import GeomConvert
from OCP.GProp import GProp_GProps
from OCP.gp import gp_Pnt, gp_Pnt2d
from OCP.IFSelect import IFSelect_RetDone
from OCP.Interface import Interface_Static
from OCP.ShapeFix import ShapeFix_Shape
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Reader, STEPControl_Writer
from OCP.TColgp import TColgp_Array1OfPnt, TColgp_Array1OfPnt2d, TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal, TColStd_Array2OfReal
from OCP.TopAbs import (
    TopAbs_EDGE, TopAbs_FACE, TopAbs_IN, TopAbs_REVERSED, TopAbs_SHELL, TopAbs_SOLID, TopAbs_WIRE,
)
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Shape
from OCP.TopTools import TopTools_ListOfShape

from .export._atomic import default_file_mode
from .errors import ExportError, FileFormatError, GeometryError, InputError
from .nurbs import NurbsCurve

_TOL = 1e-7  # OCCT edge/vertex tolerance for shapes built here (mm)


def _quiet_messages() -> None:
    """Keep OCCT's translators from printing statistics on stdout (only failures get through)."""
    from OCP.Message import Message, Message_Gravity

    printers = Message.DefaultMessenger_s().Printers()
    for printer in printers:
        printer.SetTraceLevel(Message_Gravity.Message_Fail)


_quiet_messages()


# ---------------------------------------------------------------------------------- helpers
def _ts(shape) -> TopoDS_Shape:
    """The ``TopoDS_Shape`` of a build123d shape (or the shape itself)."""
    return shape.wrapped if hasattr(shape, "wrapped") else shape


def _sub_shapes(shape, kind) -> list[TopoDS_Shape]:
    """All sub-shapes of type ``kind`` (a TopAbs enum), downcast, in exploration order."""
    cast = {TopAbs_FACE: TopoDS.Face_s, TopAbs_SOLID: TopoDS.Solid_s, TopAbs_SHELL: TopoDS.Shell_s,
            TopAbs_EDGE: TopoDS.Edge_s, TopAbs_WIRE: TopoDS.Wire_s}[kind]
    out, exp = [], TopExp_Explorer(_ts(shape), kind)
    while exp.More():
        out.append(cast(exp.Current()))
        exp.Next()
    return out


def _list_of_shapes(shapes) -> TopTools_ListOfShape:
    lst = TopTools_ListOfShape()
    for s in shapes:
        lst.Append(_ts(s))
    return lst


def _full_to_occ(knots: np.ndarray) -> tuple[TColStd_Array1OfReal, TColStd_Array1OfInteger]:
    """Full knot vector -> OCCT distinct knots and multiplicities."""
    distinct, mults = np.unique(np.asarray(knots, float), return_counts=True)
    m_arr = TColStd_Array1OfInteger(1, len(distinct))
    for i, m in enumerate(mults, start=1):
        m_arr.SetValue(i, int(m))
    return _real_array(distinct), m_arr


def _real_array(values) -> TColStd_Array1OfReal:
    arr = TColStd_Array1OfReal(1, len(values))
    for i, w in enumerate(values, start=1):
        arr.SetValue(i, float(w))
    return arr


def _knot_sequence(getter, length: int) -> np.ndarray:
    """A full knot vector read by an OCCT ``*KnotSequence`` method."""
    arr = TColStd_Array1OfReal(1, length)
    getter(arr)
    return np.array([arr.Value(i) for i in range(1, length + 1)])


def _points(pnt) -> list[float]:
    """Coordinates of a gp_Pnt / gp_Pnt2d."""
    return [pnt.X(), pnt.Y()] + ([pnt.Z()] if hasattr(pnt, "Z") else [])


# ------------------------------------------------------------------------------------ curves
def curve_to_occ(c: NurbsCurve):
    """Convert a :class:`NurbsCurve` to an OCCT B-spline curve.

    Parameters
    ----------
    c:
        A curve of dimension 3 or 2.

    Returns
    -------
    Geom_BSplineCurve or Geom2d_BSplineCurve
        The same curve (same parametrisation) in OCCT form.
    """
    if c.dim not in (2, 3):
        raise InputError(f"curve_to_occ: only 2D and 3D curves convert to OCCT, got dim {c.dim}")
    arr_t, pnt_t, curve_t = ((TColgp_Array1OfPnt, gp_Pnt, Geom_BSplineCurve) if c.dim == 3
                             else (TColgp_Array1OfPnt2d, gp_Pnt2d, Geom2d_BSplineCurve))
    poles = arr_t(1, len(c.poles))
    for i, p in enumerate(c.poles, start=1):
        poles.SetValue(i, pnt_t(*map(float, p)))
    knots, mults = _full_to_occ(c.knots)
    if c.weights is None:
        return curve_t(poles, knots, mults, c.degree)
    return curve_t(poles, _real_array(c.weights), knots, mults, c.degree)


def curve_from_occ(geom_curve) -> NurbsCurve:
    """Convert an OCCT curve (2D or 3D) to a :class:`NurbsCurve`.

    B-spline curves are read directly (periodic ones are unrolled on a copy); any other
    ``Geom_Curve`` / ``Geom2d_Curve`` is first converted with GeomConvert / Geom2dConvert.
    """
    if isinstance(geom_curve, (Geom_BSplineCurve, Geom2d_BSplineCurve)):
        bs = geom_curve
    elif isinstance(geom_curve, Geom_Curve):
        bs = GeomConvert.CurveToBSplineCurve_s(geom_curve)
    elif isinstance(geom_curve, Geom2d_Curve):
        bs = Geom2dConvert.CurveToBSplineCurve_s(geom_curve)
    else:
        raise InputError(f"curve_from_occ: not an OCCT curve: {type(geom_curve).__name__}")
    if bs.IsPeriodic():
        first, last = bs.FirstParameter(), bs.LastParameter()
        bs = bs.Copy()
        bs.SetNotPeriodic()
        bs.Segment(first, last)   # SetNotPeriodic leaves the knot vector unclamped
    poles = np.array([_points(bs.Pole(i)) for i in range(1, bs.NbPoles() + 1)])
    weights = (np.array([bs.Weight(i) for i in range(1, bs.NbPoles() + 1)])
               if bs.IsRational() else None)
    knots = _knot_sequence(bs.KnotSequence, bs.NbPoles() + bs.Degree() + 1)
    return NurbsCurve(bs.Degree(), knots, poles, weights)


# ---------------------------------------------------------------------------------- surfaces
def surface_to_occ(poles, weights, knots_u, knots_v, degree_u: int, degree_v: int) -> Geom_BSplineSurface:
    """Build an OCCT B-spline surface from numpy data.

    Parameters
    ----------
    poles:
        Control net, shape ``(nu, nv, 3)``.
    weights:
        Positive weights ``(nu, nv)`` or ``None`` (non-rational).
    knots_u, knots_v:
        Full clamped knot vectors (lengths ``nu + degree_u + 1`` and ``nv + degree_v + 1``).
    degree_u, degree_v:
        Degrees in U (along the directrix) and V (along the rulings, usually 1).
    """
    poles = np.asarray(poles, float)
    if poles.ndim != 3 or poles.shape[2] != 3:
        raise InputError(f"poles: expected shape (nu, nv, 3), got {poles.shape}")
    nu, nv, _ = poles.shape
    if weights is not None:
        weights = np.asarray(weights, float)
        if weights.shape != (nu, nv) or np.any(weights <= 0):
            raise InputError(f"weights: expected positive weights of shape {(nu, nv)}")
    for name, kn, n, d in (("knots_u", knots_u, nu, degree_u), ("knots_v", knots_v, nv, degree_v)):
        if len(kn) != n + d + 1:
            raise InputError(f"{name}: expected {n + d + 1} knots, got {len(kn)}")
    net, w = TColgp_Array2OfPnt(1, nu, 1, nv), TColStd_Array2OfReal(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            net.SetValue(i + 1, j + 1, gp_Pnt(*poles[i, j]))
            w.SetValue(i + 1, j + 1, 1.0 if weights is None else float(weights[i, j]))
    ku, mu = _full_to_occ(knots_u)
    kv, mv = _full_to_occ(knots_v)
    if weights is None:
        return Geom_BSplineSurface(net, ku, kv, mu, mv, int(degree_u), int(degree_v))
    return Geom_BSplineSurface(net, w, ku, kv, mu, mv, int(degree_u), int(degree_v))


def surface_from_occ(geom_surface) -> dict:
    """Read an OCCT surface as a dict ``poles, weights, knots_u, knots_v, degree_u, degree_v``.

    Non-B-spline surfaces are converted with ``GeomConvert.SurfaceToBSplineSurface_s``;
    ``weights`` is ``None`` for a non-rational surface.
    """
    if not isinstance(geom_surface, Geom_BSplineSurface):
        if not isinstance(geom_surface, Geom_Surface):
            raise InputError(f"surface_from_occ: not an OCCT surface: {type(geom_surface).__name__}")
        geom_surface = GeomConvert.SurfaceToBSplineSurface_s(geom_surface)
    s = geom_surface
    if s.IsUPeriodic() or s.IsVPeriodic():
        bounds = s.Bounds()
        s = s.Copy()
        s.SetUNotPeriodic()
        s.SetVNotPeriodic()
        s.Segment(*bounds)        # SetNotPeriodic leaves the knot vectors unclamped
    nu, nv = s.NbUPoles(), s.NbVPoles()
    poles = np.array([[_points(s.Pole(i, j)) for j in range(1, nv + 1)] for i in range(1, nu + 1)])
    weights = None
    if s.IsURational() or s.IsVRational():
        weights = np.array([[s.Weight(i, j) for j in range(1, nv + 1)] for i in range(1, nu + 1)])
    return dict(poles=poles, weights=weights,
                knots_u=_knot_sequence(s.UKnotSequence, nu + s.UDegree() + 1),
                knots_v=_knot_sequence(s.VKnotSequence, nv + s.VDegree() + 1),
                degree_u=s.UDegree(), degree_v=s.VDegree())


# ------------------------------------------------------------------------------------- faces
def face_from_surface(geom_surface, u0=None, u1=None, v0=None, v1=None) -> Face:
    """A face on ``geom_surface``: the whole surface or the parameter rectangle [u0,u1]x[v0,v1].

    Missing bounds default to the surface's own bounds.
    """
    b = geom_surface.Bounds()  # (U1, U2, V1, V2)
    bounds = [b[i] if x is None else float(x) for i, x in enumerate((u0, u1, v0, v1))]
    mf = BRepBuilderAPI_MakeFace(geom_surface, *bounds, _TOL)
    if not mf.IsDone():
        raise GeometryError(f"face_from_surface: OCCT could not make a face on {bounds}")
    return Face(mf.Face())


def face_from_wire_on_surface(geom_surface, edges: list[NurbsCurve]) -> Face:
    """A face of ``geom_surface`` bounded by a closed loop of 3D curves lying on it.

    Parameters
    ----------
    geom_surface:
        The carrier surface (``Geom_Surface``).
    edges:
        3D :class:`NurbsCurve` objects forming one closed loop, in order, end to start.

    Raises
    ------
    ExportError
        If the wire does not close or the face OCCT builds fails BRepCheck.
    """
    mw = BRepBuilderAPI_MakeWire()
    for i, c in enumerate(edges):
        me = BRepBuilderAPI_MakeEdge(curve_to_occ(c))
        if not me.IsDone():
            raise ExportError(f"face_from_wire_on_surface: edge {i} could not be built")
        mw.Add(me.Edge())
        if not mw.IsDone():
            raise ExportError(f"face_from_wire_on_surface: edge {i} does not connect to the loop")
    wire = mw.Wire()
    if not BRep_Tool.IsClosed_s(wire):
        raise ExportError("face_from_wire_on_surface: the boundary curves do not form a closed loop")
    mf = BRepBuilderAPI_MakeFace(geom_surface, wire, True)
    if not mf.IsDone():
        raise ExportError("face_from_wire_on_surface: OCCT could not build the face on the surface")
    # MakeFace leaves the edges without pcurves; ShapeFix_Shape (ShapeFix_Face + ShapeFix_Wire)
    # computes them and fixes the wire orientation. ShapeFix_Face alone leaves the wire reversed.
    fix = ShapeFix_Shape(mf.Face())
    fix.SetPrecision(_TOL)
    fix.Perform()
    faces = _sub_shapes(fix.Shape(), TopAbs_FACE)
    if len(faces) != 1:
        raise ExportError(f"face_from_wire_on_surface: shape healing gave {len(faces)} faces")
    fixed = faces[0]
    if not is_valid(fixed):
        raise ExportError(f"face_from_wire_on_surface: the face is invalid ({_check_report(fixed)})")
    return Face(fixed)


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


# ------------------------------------------------------------------------- mass and validity
def _check_report(shape) -> str:
    """A short description of what BRepCheck rejects in ``shape``."""
    shape = _ts(shape)
    analyzer = BRepCheck_Analyzer(shape)
    bad = []
    for kind in (TopAbs_SOLID, TopAbs_SHELL, TopAbs_FACE, TopAbs_EDGE):
        for i, sub in enumerate(_sub_shapes(shape, kind)):
            res = analyzer.Result(sub)
            if res is None:
                continue
            statuses: BRepCheck_ListOfStatus = res.Status()
            names = [str(s).split(".")[-1] for s in statuses if s != BRepCheck_NoError]
            if names:
                bad.append(f"{str(kind).split('_')[-1].lower()} {i}: {', '.join(names)}")
    return "; ".join(bad[:5]) or "BRepCheck_Analyzer reports the shape invalid"


def is_valid(shape) -> bool:
    """True if BRepCheck_Analyzer accepts the shape."""
    return bool(BRepCheck_Analyzer(_ts(shape)).IsValid())


def area(shape) -> float:
    """Total surface area (BRepGProp.SurfaceProperties)."""
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(_ts(shape), props)
    return props.Mass()


def volume(shape) -> float:
    """Volume (BRepGProp.VolumeProperties)."""
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(_ts(shape), props)
    return props.Mass()


# -------------------------------------------------------------------------------------- STEP
@contextlib.contextmanager
def _failure_messages():
    """Collect OCCT's failure messages (the STEP parser's syntax errors, which it would print on
    stdout) into the yielded list, filled when the block ends: one cleaned line per message."""
    from OCP.Message import Message, Message_Gravity, Message_PrinterOStream

    messages: list[str] = []
    try:
        fd, log = tempfile.mkstemp(prefix="nurbsfold-occt-", suffix=".log")
        os.close(fd)
    except OSError:                 # no temporary folder: OCCT prints as it always does
        yield messages
        return
    messenger = Message.DefaultMessenger_s()
    saved = list(messenger.Printers())
    printer = Message_PrinterOStream(log, False)
    printer.SetTraceLevel(Message_Gravity.Message_Fail)
    for other in saved:
        messenger.RemovePrinter(other)
    messenger.AddPrinter(printer)
    try:
        yield messages
    finally:
        messenger.RemovePrinter(printer)
        del printer                 # closes (and flushes) the log file
        for other in saved:
            messenger.AddPrinter(other)
        try:
            with open(log, encoding="utf-8", errors="replace") as fh:
                text = fh.read()
            os.remove(log)
        except OSError:
            text = ""
        for line in text.splitlines():
            line = line.replace("****", "").replace("ERR StepFile :", "").replace("Undefined Parsing:", "")
            if line.strip():
                messages.append(" ".join(line.split()))


def read_step_faces(path) -> list[Face]:
    """All faces of a STEP file, as build123d Faces.

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable or broken, has no faces, or contains solids.
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        raise FileFormatError(f"{path}: is a folder, not a STEP file")
    if not os.path.isfile(path):
        raise FileFormatError(f"{path}: no such file")
    reader = STEPControl_Reader()
    with _failure_messages() as messages:
        status = reader.ReadFile(path)
    if status != IFSelect_RetDone:
        detail = f" ({messages[0]})" if messages else ""
        raise FileFormatError(f"{path}: not a readable STEP file{detail}")
    if reader.TransferRoots() == 0:
        raise FileFormatError(f"{path}: the STEP file holds no transferable geometry")
    shape = reader.OneShape()
    solids = _sub_shapes(shape, TopAbs_SOLID)
    if solids:
        raise FileFormatError(f"{path}: contains {len(solids)} solid(s); nurbsfold folds sheets: "
                              "export the faces/shell only")
    faces = _sub_shapes(shape, TopAbs_FACE)
    if not faces:
        raise FileFormatError(f"{path}: contains no faces")
    return [Face(f) for f in faces]


def write_step(shape, path, *, check: bool = True) -> None:
    """Write ``shape`` to a STEP file (units mm), atomically.

    The shape is checked with BRepCheck first (unless ``check=False``); it is written to a
    temporary file in the target folder and moved into place, so a failure leaves no file.

    Raises
    ------
    ExportError
        If the shape is invalid, the folder does not exist, or OCCT fails to write.
    """
    path = os.fspath(path)
    shape = _ts(shape)
    if check and not is_valid(shape):
        raise ExportError(f"{path}: refusing to write an invalid shape ({_check_report(shape)})")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ExportError(f"{path}: the folder {folder} does not exist")
    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    if writer.Transfer(shape, STEPControl_AsIs) != IFSelect_RetDone:
        raise ExportError(f"{path}: OCCT could not translate the shape to STEP")
    write_step_atomically(writer, path)


def write_step_atomically(writer, path, postprocess=None) -> None:
    """Let an OCCT STEP ``writer`` (translated already) write to a temporary file in the folder
    of ``path`` and move it into place; a failure leaves no file (:class:`ExportError`).
    ``postprocess(text) -> text`` rewrites the file's text before it is moved."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ExportError(f"{path}: the folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(suffix=".step.tmp", dir=folder)
    os.close(fd)
    try:
        if writer.Write(tmp) != IFSelect_RetDone:
            raise ExportError(f"{path}: OCCT failed to write the STEP file")
        if postprocess is not None:
            with open(tmp, encoding="latin-1") as fh:
                text = postprocess(fh.read())
            with open(tmp, "w", encoding="latin-1", newline="") as fh:
                fh.write(text)
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


# ------------------------------------------------------------------------------ operations
from ._occ_ops import (  # noqa: E402  (re-exported: one import for the OCP boundary)
    compound, fuse, mirror, polygon_face, prism, self_intersections, sew, solid_from_faces, split_by_plane,
    thicken, transform,
)

__all__ = ["curve_to_occ", "curve_from_occ", "surface_to_occ", "surface_from_occ", "face_from_surface",
           "face_from_wire_on_surface", "uv_bounds", "face_surface_data", "point_in_face",
           "gaussian_curvature", "is_valid", "area", "volume", "read_step_faces", "write_step",
           "compound", "fuse", "mirror", "polygon_face", "prism", "sew", "solid_from_faces",
           "split_by_plane", "thicken", "transform", "self_intersections"]
