"""Conversions between nurbsfold's numpy B-splines and OCCT's: curves, surfaces, faces on them.

A curve goes in as anything with ``degree``, ``knots`` (full), ``poles`` and ``weights`` (a
:class:`~nurbsfold.geometry.nurbs.NurbsCurve`) and comes back as the same four values in a dict
(``NurbsCurve(**curve_from_occ(g))``), so the adapter needs none of the geometry classes above it.
"""

from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
from OCP.Geom import Geom_BSplineCurve, Geom_BSplineSurface, Geom_Curve, Geom_Surface
from OCP.Geom2d import Geom2d_BSplineCurve, Geom2d_Curve
from OCP.Geom2dConvert import Geom2dConvert
from OCP.GeomConvert import GeomConvert
from OCP.gp import gp_Pnt, gp_Pnt2d
from OCP.ShapeFix import ShapeFix_Shape
from OCP.TColgp import TColgp_Array1OfPnt, TColgp_Array1OfPnt2d, TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal, TColStd_Array2OfReal
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
from OCP.TopoDS import TopoDS_Face

from ..errors import ExportError, GeometryError, InputError
from .common import _TOL, _check_report, _points, _sub_shapes, is_valid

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


# ------------------------------------------------------------------------------------ curves
def curve_to_occ(c):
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
    for i, p in enumerate(c.poles.tolist(), start=1):
        poles.SetValue(i, pnt_t(*p))
    knots, mults = _full_to_occ(c.knots)
    if c.weights is None:
        return curve_t(poles, knots, mults, c.degree)
    return curve_t(poles, _real_array(c.weights), knots, mults, c.degree)


def curve_from_occ(geom_curve) -> dict:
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
    return {"degree": bs.Degree(), "knots": knots, "poles": poles, "weights": weights}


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
    # (the poles as Python floats once, and no weight net for a polynomial surface: a thick
    # tripod builds 63 surfaces of up to 2 x 1,000 poles, and these loops were a tenth of it)
    net, rows = TColgp_Array2OfPnt(1, nu, 1, nv), poles.tolist()
    for i, row in enumerate(rows, start=1):
        for j, (x, y, z) in enumerate(row, start=1):
            net.SetValue(i, j, gp_Pnt(x, y, z))
    ku, mu = _full_to_occ(knots_u)
    kv, mv = _full_to_occ(knots_v)
    if weights is None:
        return Geom_BSplineSurface(net, ku, kv, mu, mv, int(degree_u), int(degree_v))
    w = TColStd_Array2OfReal(1, nu, 1, nv)
    for i, row in enumerate(weights.tolist(), start=1):
        for j, x in enumerate(row, start=1):
            w.SetValue(i, j, x)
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
def face_from_surface(geom_surface, u0=None, u1=None, v0=None, v1=None) -> TopoDS_Face:
    """A face on ``geom_surface``: the whole surface or the parameter rectangle [u0,u1]x[v0,v1].

    Missing bounds default to the surface's own bounds.
    """
    b = geom_surface.Bounds()  # (U1, U2, V1, V2)
    bounds = [b[i] if x is None else float(x) for i, x in enumerate((u0, u1, v0, v1))]
    mf = BRepBuilderAPI_MakeFace(geom_surface, *bounds, _TOL)
    if not mf.IsDone():
        raise GeometryError(f"face_from_surface: OCCT could not make a face on {bounds}")
    return mf.Face()


def face_from_wire_on_surface(geom_surface, edges: list, check: bool = True, lines=None) -> TopoDS_Face:
    """A face of ``geom_surface`` bounded by a closed loop of 3D curves lying on it.

    Parameters
    ----------
    geom_surface:
        The carrier surface (``Geom_Surface``).
    edges:
        3D :class:`NurbsCurve` objects forming one closed loop, in order, end to start.
    check:
        Check the face with BRepCheck (``False`` for a face of a solid that is checked whole).
    lines:
        Per edge, ``None`` or its curve in the surface's parameters when that is a line,
        ``((u, v), (du, dv))``: the edge's parameter t at (u + t·du, v + t·dv) (an iso-line of the
        surface run with its own parameter).  Those edges get that curve as their pcurve; the
        others are projected onto the surface (ShapeFix), which for a long B-spline edge on a
        surface of many spans is the costly part of the face.

    Raises
    ------
    ExportError
        If the wire does not close or the face OCCT builds fails BRepCheck.
    """
    wire = _closed_wire(edges, "face_from_wire_on_surface")
    mf = BRepBuilderAPI_MakeFace(geom_surface, wire, True)
    if not mf.IsDone():
        raise ExportError("face_from_wire_on_surface: OCCT could not build the face on the surface")
    face = mf.Face()
    if lines is not None and any(line is not None for line in lines):
        _put_lines(face, geom_surface, [c for c, line in zip(edges, lines) if line is not None],
                   [line for line in lines if line is not None])
    return _healed(face, "face_from_wire_on_surface", check)


def _put_lines(face, geom_surface, curves, lines) -> None:
    """Give the edges of ``face`` that run along ``curves`` the 2D ``lines`` as pcurves (matched
    by their 3D curve's middle point, which the line's image on the surface must reach)."""
    from OCP.BRep import BRep_Builder
    from OCP.Geom2d import Geom2d_Line
    from OCP.gp import gp_Dir2d

    builder = BRep_Builder()
    mids = [c(np.array([0.5 * sum(c.domain)]))[0] for c in curves]
    for edge in _sub_shapes(face, TopAbs_EDGE):
        curve = BRep_Tool.Curve_s(edge, 0.0, 0.0)
        first, last = BRep_Tool.Range_s(edge)
        mid = np.array(_points(curve.Value(0.5 * (first + last))))
        for target, ((u, v), (du, dv)) in zip(mids, lines):
            if np.linalg.norm(mid - target) > 1e3 * _TOL:
                continue
            t = 0.5 * (first + last)
            on = np.array(_points(geom_surface.Value(u + t * du, v + t * dv)))
            if np.linalg.norm(on - mid) > 1e3 * _TOL:
                raise ExportError("face_from_wire_on_surface: an edge given as a line of the surface leaves it")
            builder.UpdateEdge(edge, Geom2d_Line(gp_Pnt2d(u, v), gp_Dir2d(du, dv)), face, _TOL)
            builder.Range(edge, face, first, last)
            break


def planar_face(edges: list, check: bool = True) -> TopoDS_Face:
    """The planar face bounded by a closed loop of 3D curves (:class:`NurbsCurve`, in order, end
    to start) lying in one plane (to OCCT's tolerance, 1e-7 mm); ``check``: as
    :func:`face_from_wire_on_surface`.

    Raises
    ------
    ExportError
        If the loop does not close, is not planar, or the face fails BRepCheck.
    """
    wire = _closed_wire(edges, "planar_face")
    mf = BRepBuilderAPI_MakeFace(wire, True)
    if not mf.IsDone():
        raise ExportError(f"planar_face: the loop of {len(edges)} curves does not bound a planar face "
                          f"({str(mf.Error()).split('_')[-1]})")
    return _healed(mf.Face(), "planar_face", check)


def _closed_wire(edges: list, what: str):
    mw = BRepBuilderAPI_MakeWire()
    for i, c in enumerate(edges):
        me = BRepBuilderAPI_MakeEdge(curve_to_occ(c))
        if not me.IsDone():
            raise ExportError(f"{what}: edge {i} could not be built")
        mw.Add(me.Edge())
        if not mw.IsDone():
            raise ExportError(f"{what}: edge {i} does not connect to the loop")
    wire = mw.Wire()
    if not BRep_Tool.IsClosed_s(wire):
        raise ExportError(f"{what}: the boundary curves do not form a closed loop")
    return wire


def _healed(face, what: str, check: bool = True) -> TopoDS_Face:
    # MakeFace leaves the edges without pcurves; ShapeFix_Shape (ShapeFix_Face + ShapeFix_Wire)
    # computes them and fixes the wire orientation. ShapeFix_Face alone leaves the wire reversed.
    fix = ShapeFix_Shape(face)
    fix.SetPrecision(_TOL)
    fix.Perform()
    faces = _sub_shapes(fix.Shape(), TopAbs_FACE)
    if len(faces) != 1:
        raise ExportError(f"{what}: shape healing gave {len(faces)} faces")
    fixed = faces[0]
    if check and not is_valid(fixed):
        raise ExportError(f"{what}: the face is invalid ({_check_report(fixed)})")
    return fixed
