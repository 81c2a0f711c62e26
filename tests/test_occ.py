"""Tests of the OCCT boundary module :mod:`nurbsfold._occ`.

Every STEP check reads the file back with gmsh (its own OCCT), never with the writer's OCP.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
import build123d as bd
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
from OCP.gp import gp_Pln, gp_Pnt
from OCP.TopoDS import TopoDS_Face, TopoDS_Solid

from gmsh_reader import read_step_gmsh
from nurbsfold import _occ
from nurbsfold.errors import ExportError, FileFormatError, GeometryError
from nurbsfold.geometry.nurbs import NurbsCurve

R, THETA, H = 2.0, 1.2, 3.0
LINE_V = [0.0, 0.0, 1.0, 1.0]  # knots of the straight (V) direction


def _ruled(curve: NurbsCurve, shift) -> tuple:
    """Poles/weights/knots of the ruled surface between ``curve`` and ``curve + shift``."""
    poles = np.stack([curve.poles, curve.poles + np.asarray(shift, float)], axis=1)
    weights = None if curve.weights is None else np.stack([curve.weights] * 2, axis=1)
    return poles, weights, curve.knots, LINE_V, curve.degree, 1


def _cylinder_face(r=R, a0=0.0, a1=THETA, h=H):
    arc = NurbsCurve.circular_arc([0, 0, 0], r, a0, a1)
    return _occ.face_from_surface(_occ.surface_to_occ(*_ruled(arc, [0, 0, h])))


def _polygon_face(points):
    return bd.Face(bd.Wire.make_polygon([tuple(map(float, p)) for p in points], close=True))


def _creased_shell():
    """Two 10 x 10 squares sharing the edge x=0, folded by 45 degrees (dihedral angle 135)."""
    a = _polygon_face([(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0)])
    s = 10 / np.sqrt(2)
    b = _polygon_face([(0, 0, 0), (0, 10, 0), (-s, 10, s), (-s, 0, s)])
    return _occ.sew([a, b])


# ------------------------------------------------------------------------------- curves
CURVES = {
    "arc": NurbsCurve.circular_arc([1, 2, 3], 2.5, 0.3, 4.0),
    "cubic": NurbsCurve(3, [0, 0, 0, 0, 0.3, 0.3, 0.7, 1, 1, 1, 1],
                        np.random.default_rng(1).normal(size=(7, 3))),
    "rational2d": NurbsCurve(2, [0, 0, 0, 0.5, 1, 1, 1], np.random.default_rng(2).normal(size=(4, 2)),
                             [1.0, 0.6, 1.7, 1.0]),
}


@pytest.mark.parametrize("name", CURVES)
def test_curve_round_trip_and_evaluation(name):
    c = CURVES[name]
    g = _occ.curve_to_occ(c)
    back = NurbsCurve(**_occ.curve_from_occ(g))
    assert back.degree == c.degree
    np.testing.assert_array_equal(back.knots, c.knots)
    np.testing.assert_allclose(back.poles, c.poles, rtol=0, atol=1e-15)
    assert (back.weights is None) == (c.weights is None)
    u = np.linspace(*c.domain, 201)
    pts, d1 = c.derivatives(u, 1)
    occ_pts, occ_d1 = [], []
    for x in u:
        occ_pts.append(_occ.common._points(g.Value(float(x))))
        occ_d1.append(_occ.common._points(g.DN(float(x), 1)))
    scale = np.abs(c.poles).max()
    np.testing.assert_allclose(occ_pts, pts, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(occ_d1, d1, rtol=0, atol=1e-12 * np.abs(d1).max())


def test_curve_from_non_bspline_occ_curve():
    from OCP.GC import GC_MakeArcOfCircle
    arc = GC_MakeArcOfCircle(gp_Pnt(1, 0, 0), gp_Pnt(0, 1, 0), gp_Pnt(-1, 0, 0)).Value()
    c = NurbsCurve(**_occ.curve_from_occ(arc))
    pts = c(np.linspace(*c.domain, 50))
    np.testing.assert_allclose(np.linalg.norm(pts, axis=1), 1.0, atol=1e-12)


# ----------------------------------------------------------------------------- surfaces
def test_surface_round_trip_against_occt_value():
    rng = np.random.default_rng(3)
    knots_u = [0, 0, 0, 0, 0.4, 1, 1, 1, 1]
    poles = rng.normal(size=(5, 2, 3))
    weights = rng.uniform(0.5, 2.0, size=(5, 2))
    for w in (None, weights):
        s = _occ.surface_to_occ(poles, w, knots_u, LINE_V, 3, 1)
        d = _occ.surface_from_occ(s)
        assert (d["degree_u"], d["degree_v"]) == (3, 1)
        np.testing.assert_array_equal(d["knots_u"], knots_u)
        np.testing.assert_array_equal(d["knots_v"], LINE_V)
        np.testing.assert_allclose(d["poles"], poles, atol=1e-15)
        assert (d["weights"] is None) == (w is None)
        s2 = _occ.surface_to_occ(d["poles"], d["weights"], d["knots_u"], d["knots_v"], 3, 1)
        for u in np.linspace(0, 1, 13):
            for v in np.linspace(0, 1, 5):
                p = np.array(_occ.common._points(s.Value(u, v)))
                # independent evaluation: a ruling is the segment between the two edge curves
                edge = [NurbsCurve(3, knots_u, poles[:, j], None if w is None else w[:, j])
                        for j in (0, 1)]
                if w is None:
                    expect = (1 - v) * edge[0]([u])[0] + v * edge[1]([u])[0]
                    np.testing.assert_allclose(p, expect, atol=1e-12)
                np.testing.assert_allclose(_occ.common._points(s2.Value(u, v)), p, atol=1e-14)


def test_face_surface_data_and_trimming():
    face = _cylinder_face()
    d = _occ.face_surface_data(face)
    assert d["natural_bounds_match"] and not d["reversed"]
    assert (d["degree_u"], d["degree_v"]) == (2, 1)
    plane = _occ.surface_to_occ(np.array([[[0, 0, 0], [0, 10, 0]], [[10, 0, 0], [10, 10, 0]]], float),
                                None, LINE_V, LINE_V, 1, 1)
    loop = [(1, 1, 0), (8, 1, 0), (1, 8, 0)]
    tri = _occ.face_from_wire_on_surface(
        plane, [NurbsCurve.line(loop[i], loop[(i + 1) % 3]) for i in range(3)])
    assert _occ.is_valid(tri) and _occ.area(tri) == pytest.approx(24.5, rel=1e-12)
    assert not _occ.face_surface_data(tri)["natural_bounds_match"]
    # a planar build123d face (Geom_Plane) is converted to NURBS; a reversed copy is reported
    sq = _polygon_face([(0, 0, 0), (4, 0, 0), (4, 3, 0), (0, 3, 0)])
    d = _occ.face_surface_data(sq)
    assert d["natural_bounds_match"]
    corners = d["poles"].reshape(-1, 3)
    np.testing.assert_allclose(np.sort(corners[:, 0]), [0, 0, 4, 4], atol=1e-12)
    assert _occ.face_surface_data(bd.Face(sq.wrapped.Reversed()))["reversed"]


def test_face_from_curved_loop_on_cylinder():
    arc = NurbsCurve.circular_arc([0, 0, 0], R, 0, THETA)
    surf = _occ.surface_to_occ(*_ruled(arc, [0, 0, H]))
    a0, a1, z0, z1 = 0.2, 1.0, 0.5, 2.5
    lo = NurbsCurve.circular_arc([0, 0, z0], R, a0, a1)
    hi = NurbsCurve.circular_arc([0, 0, z1], R, a0, a1).reversed()
    loop = [lo, NurbsCurve.line(lo([a1])[0], hi([a0])[0]), hi, NurbsCurve.line(hi([a1])[0], lo([a0])[0])]
    face = _occ.face_from_wire_on_surface(surf, loop)
    assert _occ.area(face) == pytest.approx(R * (a1 - a0) * (z1 - z0), rel=1e-9)
    with pytest.raises(ExportError):
        _occ.face_from_wire_on_surface(surf, loop[:3])  # open loop


def test_face_on_surface_takes_iso_lines_as_given():
    """Edges along the surface's lines v = const, run with its u, get those lines as their
    pcurves (no projection): the same face, area to 1e-12 of the projected one, valid."""
    from OCP.BRep import BRep_Tool
    from OCP.Geom2d import Geom2d_Line
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from nurbsfold.geometry.nurbs import restricted

    arc = NurbsCurve.circular_arc([0, 0, 0], R, 0, THETA)
    surf = _occ.surface_to_occ(*_ruled(arc, [0, 0, H]))
    a0, a1, z0, z1 = 0.2, 1.0, 0.5, 2.5
    lo = restricted(arc, (a0, a1)).transformed(np.eye(3), [0, 0, z0])         # the line v = z0 / H
    hi = restricted(arc, (a0, a1)).transformed(np.eye(3), [0, 0, z1]).reversed()
    loop = [lo, NurbsCurve.line(lo([a1])[0], hi([a0])[0]), hi, NurbsCurve.line(hi([a1])[0], lo([a0])[0])]
    lines = [((0.0, z0 / H), (1.0, 0.0)), None, ((a0 + a1, z1 / H), (-1.0, 0.0)), None]
    given = _occ.face_from_wire_on_surface(surf, loop, lines=lines)
    projected = _occ.face_from_wire_on_surface(surf, loop)
    assert _occ.is_valid(given) and _occ.area(given) == pytest.approx(_occ.area(projected), rel=1e-12)
    face = getattr(given, "wrapped", given)
    kinds = []
    exp = TopExp_Explorer(face, TopAbs_EDGE)
    while exp.More():
        edge = TopoDS.Edge_s(exp.Current())
        kinds.append(isinstance(BRep_Tool.CurveOnSurface_s(edge, TopoDS.Face_s(face), 0.0, 0.0), Geom2d_Line))
        exp.Next()
    assert sorted(kinds) == [False, False, True, True]
    with pytest.raises(ExportError, match="line of the surface"):
        _occ.face_from_wire_on_surface(surf, loop, lines=[((0.0, z1 / H), (1.0, 0.0)), None, None, None])


def test_curvature_bounds_and_classifier():
    cyl = _cylinder_face()
    u0, u1, v0, v1 = _occ.uv_bounds(cyl)
    assert (u0, u1, v0, v1) == pytest.approx((0, THETA, 0, 1))
    np.testing.assert_allclose(_occ.gaussian_curvature(cyl, [[0.3, 0.5], [1.1, 0.9]]), 0, atol=1e-12)
    sphere = bd.Solid.make_sphere(2.0).faces()[0]
    uv = np.array([[0.3, 0.2], [2.0, -0.7]])
    np.testing.assert_allclose(_occ.gaussian_curvature(sphere, uv), 0.25, rtol=1e-9)
    assert _occ.point_in_face(cyl, 0.6, 0.5) and not _occ.point_in_face(cyl, 1.5, 0.5)


# ---------------------------------------------------------------------------- thicken
@pytest.mark.parametrize("t", [1.0, -1.0])
def test_thicken_cylinder_patch_closed_form(t):
    face = _cylinder_face()
    assert _occ.area(face) == pytest.approx(R * THETA * H, rel=1e-9)
    solid = _occ.thicken(face, t)
    assert isinstance(solid, TopoDS_Solid) and _occ.is_valid(solid)
    # the face normal of this patch points outwards (du x dv = radial): +t grows the radius
    expect = THETA * H * abs((R + t) ** 2 - R ** 2) / 2
    assert _occ.volume(solid) == pytest.approx(expect, rel=1e-8)
    assert _occ.area(face) == pytest.approx(R * THETA * H, rel=1e-9)  # input untouched


def test_thicken_creased_shell_is_valid_with_closed_form_volume():
    shell = _creased_shell()
    a = _occ.area(shell)
    assert a == pytest.approx(200.0, rel=1e-12)
    for t in (1.0, -1.0):
        solid = _occ.thicken(shell, t)
        assert _occ.is_valid(solid)
        # concave side: the two slabs overlap in a wedge of L t^2 tan(22.5 deg);
        # convex side: an arc join adds a sector of L t^2 (pi/4) / 2
        wedge = 10 * t * t * (-np.tan(np.pi / 8) if t > 0 else np.pi / 8)
        assert _occ.volume(solid) == pytest.approx(a * abs(t) + wedge, rel=1e-9)


def test_thicken_creased_shell_with_bspline_face():
    u = np.linspace(0, 1, 20)
    cur = NurbsCurve.interpolate(u, np.c_[3 * u, np.sin(2 * u), 0 * u], 3)
    curved = _occ.face_from_surface(_occ.surface_to_occ(*_ruled(cur, [0, 0, H])))
    p0, tan = (x[0] for x in cur.derivatives([1.0], 1))
    tan /= np.linalg.norm(tan)
    d = np.cos(0.5) * tan + np.sin(0.5) * np.cross(tan, [0, 0, 1])
    flat = _polygon_face([p0, p0 + 4 * d, p0 + 4 * d + [0, 0, H], p0 + [0, 0, H]])
    shell = _occ.sew([curved, flat])
    assert len(_occ.faces_of(shell)) == 2
    for t in (0.3, -0.3):
        solid = _occ.thicken(shell, t)
        assert _occ.is_valid(solid)
        # the crease changes the volume by at most H t^2 (angle 0.5 rad, plus curvature)
        assert abs(_occ.volume(solid) - _occ.area(shell) * abs(t)) < H * t * t


def test_fuse_two_boxes():
    a = bd.Solid.make_box(2, 1, 1)
    b = bd.Solid.make_box(1, 2, 1)
    fused = _occ.fuse([a, b])
    assert fused is not None and _occ.volume(fused) == pytest.approx(3.0, rel=1e-12)
    far = bd.Solid.make_box(1, 1, 1).translate((5, 0, 0))
    assert _occ.fuse([a, far]) is None


# ------------------------------------------------------------------------------- STEP
def test_step_round_trip_with_gmsh(tmp_path):
    solid = _occ.thicken(_cylinder_face(), 1.0)
    path = tmp_path / "solid.step"
    _occ.write_step(solid, path)
    got = read_step_gmsh(path)
    assert got["n_solids"] == 1
    assert got["volumes"][0] == pytest.approx(_occ.volume(solid), rel=1e-6)
    assert sum(got["areas"]) == pytest.approx(_occ.area(solid), rel=1e-6)
    shell = _creased_shell()
    path2 = tmp_path / "sheet.step"
    _occ.write_step(shell, path2)
    got = read_step_gmsh(path2)
    assert (got["n_solids"], got["n_faces"]) == (0, 2)
    assert sum(got["areas"]) == pytest.approx(200.0, rel=1e-6)
    faces = _occ.read_step_faces(path2)
    assert len(faces) == 2 and sum(map(_occ.area, faces)) == pytest.approx(200.0, rel=1e-9)
    assert sorted(os.listdir(tmp_path)) == ["sheet.step", "solid.step"]  # no temp files left


def test_write_step_refuses_invalid_shape(tmp_path):
    bowtie = BRepBuilderAPI_MakePolygon(gp_Pnt(0, 0, 0), gp_Pnt(1, 1, 0), gp_Pnt(1, 0, 0),
                                        gp_Pnt(0, 1, 0), True).Wire()
    face = BRepBuilderAPI_MakeFace(gp_Pln(), bowtie, True).Face()
    assert not _occ.is_valid(face)
    with pytest.raises(ExportError, match="invalid"):
        _occ.write_step(face, tmp_path / "bad.step")
    with pytest.raises(ExportError, match="does not exist"):
        _occ.write_step(_cylinder_face(), tmp_path / "nofolder" / "x.step")
    assert os.listdir(tmp_path) == []


def test_read_step_faces_errors(tmp_path):
    with pytest.raises(FileFormatError, match="no such file"):
        _occ.read_step_faces(tmp_path / "missing.step")
    garbage = tmp_path / "garbage.step"
    garbage.write_bytes(b"ISO-10303-21;\nthis is not step\x00\xff")
    with pytest.raises(FileFormatError):
        _occ.read_step_faces(garbage)
    box = tmp_path / "box.step"
    _occ.write_step(bd.Solid.make_box(1, 1, 1), box)
    with pytest.raises(FileFormatError, match=r"contains 1 solid\(s\); nurbsfold folds sheets"):
        _occ.read_step_faces(box)
    edge_only = tmp_path / "edge.step"
    _occ.write_step(bd.Edge.make_line((0, 0, 0), (1, 0, 0)), edge_only)
    with pytest.raises(FileFormatError, match="no faces|no transferable"):
        _occ.read_step_faces(edge_only)


# --------------------------------------------------------------------- transforms, split
def test_mirror_and_transform():
    face = _cylinder_face()
    m = _occ.mirror(face, [1, 0, 0], [1, 0, 0])
    assert isinstance(m, TopoDS_Face) and _occ.is_valid(m)
    assert _occ.area(m) == pytest.approx(_occ.area(face), rel=1e-12)
    # the surface point (R, 0, 0) at u=0, v=0 maps to (2 - R, 0, 0) in the plane x = 1
    from OCP.BRepAdaptor import BRepAdaptor_Surface

    image = BRepAdaptor_Surface(m).Value(0.0, 0.0)
    np.testing.assert_allclose(_occ.common._points(image), [2 - R, 0, 0], atol=1e-12)
    solid = _occ.thicken(_creased_shell(), 1.0)
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    for matrix in (rot, np.diag([-1.0, 1, 1]), -rot):
        out = _occ.transform(solid, matrix, [1, 2, 3])
        assert isinstance(out, TopoDS_Solid) and _occ.is_valid(out)
        assert _occ.volume(out) == pytest.approx(_occ.volume(solid), rel=1e-12)  # positive
        vertex = np.array(tuple(bd.Vector(_occ.to_build123d(solid).vertices()[0])))
        image = matrix @ vertex + [1, 2, 3]
        assert min(np.linalg.norm(np.array(tuple(bd.Vector(v))) - image)
                   for v in _occ.to_build123d(out).vertices()) < 1e-9
    m_solid = _occ.mirror(solid, [0, 0, 0], [0, 0, 1])
    assert _occ.is_valid(m_solid) and _occ.volume(m_solid) == pytest.approx(_occ.volume(solid))


def test_split_square_by_plane():
    square = _polygon_face([(0, 0, 0), (4, 0, 0), (4, 4, 0), (0, 4, 0)])
    near, far = _occ.split_by_plane(square, [2, 2, 0], [1, 0, 0], 100)
    assert len(near) == len(far) == 1
    assert _occ.area(near[0]) == pytest.approx(8.0, rel=1e-12)
    assert _occ.area(far[0]) == pytest.approx(8.0, rel=1e-12)
    assert _occ.to_build123d(near[0]).bounding_box().max.X == pytest.approx(2.0)
    assert _occ.to_build123d(far[0]).bounding_box().min.X == pytest.approx(2.0)


def test_split_curved_face_by_plane():
    near, far = _occ.split_by_plane(_cylinder_face(), [0, 0, 0], [np.sin(0.6), -np.cos(0.6), 0], 10)
    assert [_occ.area(f) for f in near] == pytest.approx([R * 0.6 * H])  # angles above 0.6
    assert [_occ.area(f) for f in far] == pytest.approx([R * 0.6 * H])
    assert _occ.to_build123d(near[0]).bounding_box().max.X < R * np.cos(0.6) + 1e-6  # bbox gap ~1e-7


# --------------------------------------------------------------------------- OCP guard
def test_build123d_and_cadquery_share_one_ocp():
    cq = pytest.importorskip("cadquery")
    import OCP
    from cadquery.occ_impl.shapes import Face as CqFace
    from OCP.IVtkOCC import IVtkOCC_Shape  # noqa: F401  (the VTK wheel of cadquery-ocp won)
    b_face = _cylinder_face()
    b_face = _occ.to_build123d(b_face)
    c_face = CqFace(b_face.wrapped)
    assert c_face.Area() == pytest.approx(_occ.area(b_face))
    back = bd.Face(c_face.wrapped)
    assert back.wrapped.IsSame(b_face.wrapped)
    assert type(c_face.wrapped).__module__ == type(b_face.wrapped).__module__
    # one OCP package: both libraries hold the very same extension classes
    import build123d.topology.shape_core as b_core
    import cadquery.occ_impl.shapes as cq_shapes
    from OCP.TopoDS import TopoDS_Shape
    assert b_core.TopoDS_Shape is TopoDS_Shape and cq_shapes.TopoDS_Shape is TopoDS_Shape
    site = os.path.dirname(os.path.dirname(OCP.__file__))
    assert os.path.dirname(os.path.dirname(bd.__file__)) == site
    assert os.path.dirname(os.path.dirname(cq.__file__)) == site


def test_sew_separate_components():
    from nurbsfold import DevelopablePatch, NurbsCurve

    a = DevelopablePatch.ruled(NurbsCurve.line([0, 0, 0], [1, 0, 0]), NurbsCurve.line([0, 1, 0], [1, 1, 0]))
    b = a.transformed(np.eye(3), [5.0, 0, 0])
    with pytest.raises(GeometryError, match="2 separate pieces"):
        _occ.sew([a.to_face(), b.to_face()])
    both = _occ.sew([a.to_face(), b.to_face()], allow_many=True)
    assert _occ.area(both) == pytest.approx(2.0, rel=1e-12)
