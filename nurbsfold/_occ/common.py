"""What every part of the OCCT adapter shares: the tolerance of shapes built here, quiet
translators, sub-shapes, sewing, validity, area and volume."""

from __future__ import annotations

from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
from OCP.BRepCheck import BRepCheck_Analyzer, BRepCheck_ListOfStatus, BRepCheck_NoError
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_COMPOUND, TopAbs_EDGE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID, TopAbs_WIRE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Shape
from OCP.TopTools import TopTools_ListOfShape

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


#: The downcast of a generic ``TopoDS_Shape`` to its own class, by shape type.
_DOWNCAST = {TopAbs_FACE: TopoDS.Face_s, TopAbs_SOLID: TopoDS.Solid_s, TopAbs_SHELL: TopoDS.Shell_s,
             TopAbs_EDGE: TopoDS.Edge_s, TopAbs_WIRE: TopoDS.Wire_s, TopAbs_COMPOUND: TopoDS.Compound_s}


def _cast(shape):
    """``shape`` downcast to its own TopoDS class (``TopoDS_Face``, ``TopoDS_Solid``, ...), which
    OCCT's algorithms need and generic results (``BRepBuilderAPI_Transform.Shape()``) do not have."""
    shape = _ts(shape)
    cast = _DOWNCAST.get(shape.ShapeType())
    return cast(shape) if cast is not None else shape


def to_build123d(shape):
    """``shape`` (an OCCT ``TopoDS_Shape``) as the matching build123d object (``Face``, ``Shell``,
    ``Solid``, ``Compound``), for what the library hands to its users.

    The adapter itself works on raw OCCT shapes, so that reading, building and writing models never
    imports build123d (a second or more of start-up, most of it scikit-learn, which build123d's
    STL reader imports); it is imported here, on the first object a user asks for.  A build123d
    object is returned as it is."""
    if hasattr(shape, "wrapped"):
        return shape
    from build123d import Shape

    return Shape.cast(shape)


def _sub_shapes(shape, kind) -> list[TopoDS_Shape]:
    """All sub-shapes of type ``kind`` (a TopAbs enum), downcast, in exploration order."""
    cast = _DOWNCAST[kind]
    out, exp = [], TopExp_Explorer(_ts(shape), kind)
    while exp.More():
        out.append(cast(exp.Current()))
        exp.Next()
    return out


def faces_of(shape) -> list:
    """The faces of ``shape`` (``TopoDS_Face``), in exploration order."""
    return _sub_shapes(shape, TopAbs_FACE)


def _list_of_shapes(shapes) -> TopTools_ListOfShape:
    lst = TopTools_ListOfShape()
    for s in shapes:
        lst.Append(_ts(s))
    return lst


def _points(pnt) -> list[float]:
    """Coordinates of a gp_Pnt / gp_Pnt2d."""
    return [pnt.X(), pnt.Y()] + ([pnt.Z()] if hasattr(pnt, "Z") else [])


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


def _sewing(faces, tolerance: float) -> BRepBuilderAPI_Sewing:
    """BRepBuilderAPI_Sewing performed on ``faces`` (its ``Modified`` maps each to its sewn face)."""
    sewing = BRepBuilderAPI_Sewing(tolerance)
    for f in faces:
        sewing.Add(_ts(f))
    sewing.Perform()
    return sewing
