"""OCCT operations on shapes for nurbsfold: sewing, moving, splitting, offsetting, fusing, solids,
planar polygon faces and prisms.

Part of the OCP boundary with :mod:`nurbsfold._occ` (which re-exports every function here).
"""

from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse, BRepAlgoAPI_Splitter
from OCP.BRepBuilderAPI import (BRepBuilderAPI_Copy, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon,
                                BRepBuilderAPI_Transform)
from OCP.BRepOffset import BRepOffset_MakeOffset, BRepOffset_Skin
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
from OCP.GeomAbs import GeomAbs_Arc
from OCP.gp import gp_Ax2, gp_Dir, gp_Pln, gp_Pnt, gp_Trsf, gp_Vec
from OCP.TopAbs import TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID
from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Face, TopoDS_Shell, TopoDS_Solid

from ..errors import ExportError, GeometryError, InputError
from .common import _TOL, _cast, _check_report, _list_of_shapes, _sewing, _sub_shapes, _ts, is_valid, volume
from .queries import _inner_points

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
    shells = _sub_shapes(result, TopAbs_SHELL)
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
            shells.append(shell)
    if len(shells) == 1:
        return shells[0]
    if allow_many and shells:
        return compound(shells)
    raise GeometryError(f"sew: the faces form {len(shells)} separate pieces, not one connected sheet")


def instance(shape):
    """Another handle on ``shape``: the same geometry and topology (nothing is copied), its own
    location, so that moving the instance (``Located``, or build123d's ``move`` once wrapped) leaves
    ``shape`` where it is.  The library hands out instances of the shapes it caches."""
    return _cast(_ts(shape).Located(_ts(shape).Location()))


def _apply_trsf(shape, trsf: gp_Trsf):
    """``shape`` transformed by ``trsf`` (a copy, geometry rewritten), of the same TopoDS class."""
    bt = BRepBuilderAPI_Transform(_ts(shape), trsf, True)
    return _cast(bt.Shape())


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


def split_by_plane(shape, origin, normal, size: float) -> tuple[list[TopoDS_Face], list[TopoDS_Face]]:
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
        (near if d[np.argmax(np.abs(d))] < 0 else far).append(f)
    return near, far


def thicken(shell_or_face, thickness: float) -> TopoDS_Solid:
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
    return solids[0]


def fuse(solids) -> TopoDS_Solid | None:
    """The union of ``solids`` (BRepAlgoAPI_Fuse); ``None`` unless it is one valid solid."""
    solids = list(solids)
    if len(solids) == 1:
        return _cast(solids[0])
    op = BRepAlgoAPI_Fuse()
    op.SetArguments(_list_of_shapes(solids[:1]))
    op.SetTools(_list_of_shapes(solids[1:]))
    op.Build()
    if not op.IsDone():
        return None
    result = _sub_shapes(op.Shape(), TopAbs_SOLID)
    if len(result) != 1 or not is_valid(result[0]):
        return None
    return result[0]


def compound(shapes):
    """A ``TopoDS_Compound`` of ``shapes`` (BRep_Builder)."""
    out, builder = TopoDS_Compound(), BRep_Builder()
    builder.MakeCompound(out)
    for s in shapes:
        builder.Add(out, _ts(s))
    return out


def solid_from_faces(faces, tolerance: float = 1e-6) -> tuple[TopoDS_Solid, float]:
    """A closed solid from faces that bound it (sewn, oriented outwards, checked), and its volume.

    Sewing orients the faces of the closed skin consistently; the solid is turned outwards by the
    sign of its volume (the skin reversed where it is negative) rather than by ShapeFix_Solid's
    point classification (a third of the time of a thick tripod panel).

    Raises
    ------
    ExportError
        If the faces do not close into one valid solid.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid

    shells = _sub_shapes(_sewing(faces, tolerance).SewedShape(), TopAbs_SHELL)
    if len(shells) != 1:
        raise ExportError(f"solid: the faces sew into {len(shells)} shells, not one closed skin")
    shell = shells[0]
    if not BRep_Tool.IsClosed_s(shell):
        raise ExportError("solid: the sewn skin is not closed (free edges left)")
    maker = BRepBuilderAPI_MakeSolid(shell)
    if not maker.IsDone():
        raise ExportError("solid: OCCT could not make a solid of the sewn skin")
    solid = maker.Solid()
    vol = volume(solid)
    if vol < 0:                      # inside out: the same skin reversed bounds the volume -vol
        solid, vol = BRepBuilderAPI_MakeSolid(TopoDS.Shell_s(shell.Reversed())).Solid(), -vol
    if vol <= 0 or not is_valid(solid):
        report = _check_report(solid) if vol > 0 else "no positive volume"
        raise ExportError(f"solid: the closed skin is not a valid solid ({report})")
    return solid, vol


def polygon_face(points) -> TopoDS_Face:
    """The planar face bounded by the closed polygon through ``points``.

    Parameters
    ----------
    points : (k, 3) array_like
        The corners in order, k >= 3, the closing edge implied; the face normal follows the
        right-hand rule of that order.

    Returns
    -------
    TopoDS_Face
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
    return maker.Face()


def prism(face, vector) -> TopoDS_Solid:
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
    return solids[0]
