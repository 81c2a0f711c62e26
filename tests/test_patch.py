"""DevelopablePatch: kind detection, apex/direction recovery, developability refusal, OCCT round trips."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.GeomLProp import GeomLProp_SLProps

from conftest import (circular_cone, circular_cylinder, cubic_cylinder, cubic_directrix, general_patch,
                      plane_patch, rotation, skew_cone, tangent_patch)
from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.geometry.develop import develop
from nurbsfold.errors import InputError, NotDevelopableError


# ----------------------------------------------------------------------------- kinds
@pytest.mark.parametrize("build, kind", [
    (plane_patch, "plane"),
    (circular_cylinder, "cylinder"),
    (cubic_cylinder, "cylinder"),
    (circular_cone, "cone"),
    (skew_cone, "cone"),
    (tangent_patch, "tangent"),
    (general_patch, "general"),
])
def test_kind_detection(build, kind):
    patch = build()
    assert patch.kind == kind
    assert (patch.apex is not None) == (kind == "cone")
    assert (patch.direction is not None) == (kind == "cylinder")
    assert patch.defect <= 1e-12


def test_cylinder_direction_recovered():
    d = np.array([1.0, 2.0, 5.0])
    patch = cubic_cylinder()
    np.testing.assert_allclose(patch.direction, d / np.linalg.norm(d), rtol=0, atol=1e-12)
    # moved and rotated, the direction follows the rotation
    q = rotation(3)
    moved = patch.transformed(q, [5, -2, 1])
    assert moved.kind == "cylinder"
    np.testing.assert_allclose(moved.direction, q @ d / np.linalg.norm(d), rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cone_apex_recovered_after_rotation_and_scaling(seed):
    apex = np.array([1.0, -2.0, 3.0]) * (seed + 1)
    directrix = cubic_directrix().transformed((seed + 0.5) * rotation(seed), [4, 5, 6])
    patch = DevelopablePatch.cone(directrix, apex, reach=0.3 + 0.3 * seed)
    assert patch.kind == "cone"
    assert np.linalg.norm(patch.apex - apex) <= 1e-9 * patch.size
    # every ruling line passes through the recovered apex
    (p,), (e,) = patch.rulings(np.linspace(0, 1, 50))
    miss = np.linalg.norm(np.cross(patch.apex - p, e), axis=1) / np.linalg.norm(e, axis=1)
    assert miss.max() <= 1e-9 * patch.size


def test_circular_cone_apex_and_transform():
    patch = circular_cone()
    np.testing.assert_allclose(patch.apex, [0, 0, 8.0], rtol=0, atol=1e-12)
    q = rotation(7)
    moved = patch.transformed(q, [1, 1, 1])
    np.testing.assert_allclose(moved.apex, q @ [0, 0, 8.0] + 1, rtol=0, atol=1e-11)


def test_tangent_developable_is_tangent_to_its_curve():
    patch = tangent_patch(start=0.0, stop=1.0)
    curve = patch._regression[0]
    u = np.linspace(*curve.domain, 33)
    # v = 0 is the curve itself, the rulings are its tangents
    np.testing.assert_allclose(patch.points(u, 0 * u), curve(u), atol=1e-13)
    (_,), (e,) = patch.rulings(u)
    np.testing.assert_allclose(e, curve.derivatives(u, 1)[1], atol=1e-12)


def test_general_patch_still_develops_through_the_ode():
    patch = general_patch()
    dev = patch.development
    assert dev.method == "ode"
    assert dev.isometry_error() <= 1e-10


# ---------------------------------------------------------------------- refusals
def test_hyperbolic_paraboloid_is_refused_naming_the_worst_ruling():
    # rulings between two skew lines; det[p', q', e] = -2 on every ruling, |e| smallest at u = 0.5
    p = NurbsCurve.line([0, 0, 0], [1, 0, 0])
    q = NurbsCurve.line([0, 1, -1], [1, 1, 1])
    with pytest.raises(NotDevelopableError) as info:
        DevelopablePatch.ruled(p, q, name="hypar")
    msg = str(info.value)
    assert "hypar" in msg
    assert "u=0.5 " in msg
    # defect = |det| / (|e| max(|p'|, |q'|)²) = 2 / (1 · 5)
    assert "defect 0.4 " in msg
    assert "tolerance 1e-08" in msg


def test_nearly_developable_within_tolerance_is_accepted():
    p = NurbsCurve.line([0, 0, 0], [1, 0, 0])
    q = NurbsCurve.line([0, 1, 0], [1, 1, 1e-10])
    patch = DevelopablePatch.ruled(p, q)
    assert 0 < patch.defect <= 1e-8


def test_zero_length_ruling_is_an_input_error():
    p = NurbsCurve.line([0, 0, 0], [1, 0, 0])
    with pytest.raises(InputError, match=r"u=0 has zero length"):
        DevelopablePatch.ruled(p, NurbsCurve.line([0, 0, 0], [1, 1, 0]))
    with pytest.raises(InputError, match="zero-length"):
        DevelopablePatch.cylinder(p, [0, 0, 0])


@pytest.mark.parametrize("call, match", [
    (lambda: DevelopablePatch.cone(cubic_directrix(), [0, 0, 1], reach=0.0), "reach"),
    (lambda: DevelopablePatch.cone(cubic_directrix(), [0, np.nan, 1]), "apex"),
    (lambda: DevelopablePatch.cylinder(cubic_directrix(), [0, 1]), "direction"),
    (lambda: DevelopablePatch.tangent_developable(NurbsCurve.line([0, 0, 0], [1, 1, 1])), "degree"),
    (lambda: DevelopablePatch.tangent_developable(cubic_directrix()), "inflection"),
    (lambda: DevelopablePatch.tangent_developable(
        NurbsCurve.circular_arc([0, 0, 0], 1.0, 0, 1)), "polynomial"),
    (lambda: DevelopablePatch.ruled(NurbsCurve.line([0, 0], [1, 0]), NurbsCurve.line([0, 1], [1, 1])), "3D"),
])
def test_bad_constructor_input(call, match):
    with pytest.raises(InputError, match=match):
        call()


def test_plane_region_refuses_non_coplanar_curves():
    with pytest.raises(NotDevelopableError, match="coplanar"):
        DevelopablePatch.plane_region(circular_cylinder().p, circular_cylinder().q)
    assert DevelopablePatch.plane_region(plane_patch().p, plane_patch().q).kind == "plane"


# ------------------------------------------------------------------ OCCT round trips
def _occ_points(surface, u, v):
    return np.array([_occ.common._points(surface.Value(float(a), float(b))) for a, b in zip(u, v)])


@pytest.mark.parametrize("build", [circular_cylinder, skew_cone, tangent_patch])
def test_from_face_round_trip(build):
    patch = build()
    back = DevelopablePatch.from_face(patch.to_face())
    assert back.kind == (patch.kind if patch.kind != "tangent" else "general")
    rng = np.random.default_rng(0)
    u = rng.uniform(*patch.domain, 200)
    v = rng.uniform(0, 1, 200)
    np.testing.assert_allclose(back.points(u, v), patch.points(u, v), rtol=0, atol=1e-13 * patch.size)
    # and OCCT's own evaluation of the face's surface agrees
    surface = _occ.surface_to_occ(patch.poles, None if patch.p.weights is None
                                  else np.stack([patch.p.weights] * 2, 1),
                                  patch.p.knots, [0, 0, 1, 1], patch.p.degree, 1)
    np.testing.assert_allclose(_occ_points(surface, u, v), patch.points(u, v), rtol=0,
                               atol=1e-13 * patch.size)


@pytest.mark.parametrize("build", [circular_cylinder, skew_cone])
def test_from_face_of_a_transposed_surface(build):
    # the same surface with the straight direction in U (degree 1 in U, as GeomFill may give)
    patch = build()
    weights = None if patch.p.weights is None else np.stack([patch.p.weights] * 2, 0)
    surface = _occ.surface_to_occ(patch.poles.transpose(1, 0, 2), weights, [0, 0, 1, 1],
                                  patch.p.knots, 1, patch.p.degree)
    back = DevelopablePatch.from_face(_occ.face_from_surface(surface))
    assert back.kind == patch.kind
    assert back.p.degree == patch.p.degree
    u = np.linspace(*patch.domain, 41)
    for v in (0.0, 0.3, 1.0):
        np.testing.assert_allclose(back.points(u, np.full_like(u, v)), patch.points(u, np.full_like(u, v)),
                                   rtol=0, atol=1e-13 * patch.size)
        np.testing.assert_allclose(_occ_points(surface, np.full_like(u, v), u),
                                   patch.points(u, np.full_like(u, v)), rtol=0, atol=1e-13 * patch.size)


def test_from_face_refuses_a_bicubic_surface():
    rng = np.random.default_rng(4)
    xx, yy = np.meshgrid(np.arange(4.0), np.arange(4.0), indexing="ij")
    poles = np.stack([xx, yy, rng.normal(size=(4, 4))], -1)
    surface = _occ.surface_to_occ(poles, None, [0] * 4 + [1] * 4, [0] * 4 + [1] * 4, 3, 3)
    with pytest.raises(NotDevelopableError, match=r"degree \(3, 3\)"):
        DevelopablePatch.from_face(_occ.face_from_surface(surface), name="bicubic")


def test_from_face_refuses_unequal_weights_across_the_rulings():
    patch = circular_cylinder()
    w = np.stack([patch.p.weights, patch.p.weights * np.linspace(1, 1.5, len(patch.p.weights))], 1)
    surface = _occ.surface_to_occ(patch.poles, w, patch.p.knots, [0, 0, 1, 1], 2, 1)
    with pytest.raises(NotDevelopableError, match="weights"):
        DevelopablePatch.from_face(_occ.face_from_surface(surface))


# ------------------------------------------------------------------------ evaluation
def test_points_and_normals_are_vectorised():
    patch = skew_cone()
    uu, vv = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0, 1, 3), indexing="ij")
    pts = patch.points(uu, vv)
    assert pts.shape == (7, 3, 3)
    assert patch.normals(uu, vv).shape == (7, 3, 3)
    assert patch.normals(np.linspace(0, 1, 5)).shape == (5, 3)
    # elementwise agreement with scalar evaluation
    for i, j in [(0, 0), (3, 1), (6, 2)]:
        np.testing.assert_array_equal(pts[i, j], patch.points([uu[i, j]], [vv[i, j]])[0])
    _, _, grid = patch.grid(7, 3)
    np.testing.assert_allclose(grid, pts, atol=1e-14)


@pytest.mark.parametrize("build", [circular_cylinder, cubic_cylinder, circular_cone, skew_cone,
                                   tangent_patch])
def test_normals_match_occt_and_are_constant_along_rulings(build):
    patch = build()
    weights = None if patch.p.weights is None else np.stack([patch.p.weights] * 2, 1)
    surface = _occ.surface_to_occ(patch.poles, weights, patch.p.knots, [0, 0, 1, 1], patch.p.degree, 1)
    u = np.linspace(*patch.domain, 23)[1:-1]
    for v in (0.1, 0.5, 0.9):
        ours = patch.normals(u, np.full_like(u, v))
        occ = []
        for x in u:
            props = GeomLProp_SLProps(surface, float(x), float(v), 1, 1e-12)
            assert props.IsNormalDefined()
            n = props.Normal()
            occ.append([n.X(), n.Y(), n.Z()])
        np.testing.assert_allclose(ours, occ, rtol=0, atol=1e-11)
        # developable: the tangent plane does not turn along a ruling
        np.testing.assert_allclose(ours, patch.normals(u, np.zeros_like(u) + 0.5), rtol=0, atol=1e-9)


def test_cylinder_normals_closed_form():
    patch = circular_cylinder()
    u = np.linspace(*patch.domain, 31)
    pts = patch.points(u, np.full_like(u, 0.4))
    radial = pts * [1, 1, 0] / np.linalg.norm(pts[:, :2], axis=1)[:, None]
    # X_u (counter-clockwise tangent) × X_v (+z) points outwards
    np.testing.assert_allclose(patch.normals(u), radial, rtol=0, atol=1e-14)


def test_ode_path_on_the_tangent_developable_agrees_with_its_closed_form():
    patch = tangent_patch()
    assert develop(patch).method == "tangent"
    assert develop(patch, "ode").isometry_error() <= 1e-10


def test_trimmed_face_is_refused():
    """A disc cut out of a plane is not a patch bounded by its parameter rectangle."""
    import build123d as bd

    disc = bd.Circle(10.0).faces()[0]
    with pytest.raises(InputError, match="trimmed"):
        DevelopablePatch.from_face(disc)
