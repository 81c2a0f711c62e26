"""Property tests: over the tripod's parameters for each method and over random
developable patches, every draw either yields a model within its method's accuracy bounds with a
valid STEP, or raises a :class:`~nurbsfold.errors.NurbsfoldError` with a clear one-line message —
never another exception, never a silent wrong model.

Accuracy bounds: method (b) isometry and 2D crease gap <= 1e-9; method (c) <= 1e-10; method (a)
mesh isometry and quad planarity <= 1e-10 (resolution 4 or 6); developments strain <= 1e-9.
"Silent wrong" is checked independently of the library's own refusals: panels keep a positive
width (creases do not cross), every crease folds one way (its fold angle keeps its sign and stays
off 0), and the STEP written passes BRepCheck and reads back with the same faces.

The accuracy is measured cheaply: the strain of every panel (first fundamental forms, as
``FoldedModel.metrics`` does, on fewer samples) and the crease gaps, without OCCT's curvature
evaluation.  For random patches the strain is taken with three finite-difference steps (the
library's, 0.8% of a knot span, and 10 and 40 times finer) and the smallest kept: where a patch is
nearly singular (its directrix nearly runs along its rulings, or a cone's spherical image turns
sharply) the development's speed varies sharply and the library's step overstates the strain (up
to ~1e-5 on such draws) while the development itself is exact to rounding (checked against
scipy's adaptive quadrature while writing these tests); a finer step measures ~1e-11 there.

Runs: the default selection (``-m "not slow"``) draws a few hundred examples, derandomized (the
same draws every run); the ``slow`` suite draws several thousand at random, scaled by the
environment variable ``NURBSFOLD_SLOW_SCALE`` (default 1).  Both use the hypothesis profiles
registered here, without an example database (hypothesis still caches the constants it finds in
the sources in ``.hypothesis/``, which git ignores).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st

from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.designs.tripod import TripodParameters, build_tripod
from nurbsfold.designs.tripod_isometry import build_isometry_tripod
from nurbsfold.designs.tripod_mirror import MirrorTripodParameters, build_mirror_tripod
from nurbsfold.geometry.strain import interior_samples, metric_strain
from nurbsfold.errors import NurbsfoldError
from nurbsfold.meshes.brep import mesh_shell
from nurbsfold.sheet.model import _panel_strain

settings.register_profile(
    "nurbsfold-properties", deadline=None, database=None, derandomize=True, print_blob=True,
    phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink],   # no explain: slow
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("nurbsfold-properties-slow", settings.get_profile("nurbsfold-properties"),
                          derandomize=False)
SLOW_SCALE = float(os.environ.get("NURBSFOLD_SLOW_SCALE", "1"))


def default(n: int):
    return settings(settings.get_profile("nurbsfold-properties"), max_examples=n)


def slow(n: int):
    return settings(settings.get_profile("nurbsfold-properties-slow"), max_examples=max(1, int(n * SLOW_SCALE)))


# ------------------------------------------------------------------------------ checks
WHERE = ("'", "u=", "v=", "tripod", "parameter", "patch", "curve", "face", "plane", "leg", "crease",
         "start", "stop", "apex", "direction", "reach", "solve")


def clear_error(exc: NurbsfoldError) -> None:
    """A refusal must be one informative line that says where (a name, a ruling, a parameter)."""
    text = str(exc)
    assert text.strip() and "\n" not in text and len(text) < 600, repr(text)
    assert any(w in text for w in WHERE), repr(text)
    event(f"refused: {type(exc).__name__}: {text.split(':')[0][:40]}")


def model_accuracy(model, samples: int = 8) -> tuple[float, float]:
    """(largest panel strain, largest 2D crease gap / size), as FoldedModel.metrics measures them."""
    strain = 0.0
    for panel in model.panels:
        u, du = interior_samples(panel.basis.breakpoints, samples)
        strain = max(strain, _panel_strain(panel, u, np.linspace(0.02, 0.98, 3), du))
    size, gap = model.size, 0.0
    for crease in model.creases:
        u = np.linspace(*crease.domain, 65)
        gap = max(gap, float(np.linalg.norm(crease.points2d(u, 0) - crease.points2d(u, 1), axis=1).max()) / size)
    return strain, gap


def check_structure(model, creases: int) -> None:
    """No panel turned inside out (creases crossing), every crease folding one way."""
    assert len(model.creases) == creases
    for panel in model.panels:
        u = np.linspace(*panel.domain, 65)
        width = panel.v(u, np.ones_like(u)) - panel.v(u, np.zeros_like(u))
        assert width.min() >= -1e-9, f"{panel.name}: bounds cross ({width.min():.3g})"
    for crease in model.creases:
        rho = crease.fold_angle(np.linspace(*crease.domain, 33))
        inner = rho[np.abs(rho) > 1e-8]
        assert len(inner) and (np.all(inner > 0) or np.all(inner < 0)), f"{crease.name}: fold angle changes sign"
        assert crease.assignment == ("V" if inner[0] > 0 else "M")


def check_step(shape, path, faces: int) -> None:
    """BRepCheck accepts the shape; written and re-read it has the same number of faces."""
    assert _occ.is_valid(shape)
    _occ.write_step(shape, path)
    assert len(_occ.read_step_faces(path)) == faces


# ------------------------------------------------------------------------ tripod, method (b)
def _b_parameters():
    f = st.floats
    return st.fixed_dictionaries({
        "size": f(130, 220), "height": f(35, 100), "truncation": f(32, 62), "radius": f(70, 220),
        "leg_angle": f(18, 32), "tilt": f(0, 25), "apex_height": f(0, 35), "apex_shift": f(-15, 15),
        "angle_1": f(55, 65), "angle_2": f(55, 65)})


def check_tripod_b(variant, kw, tmp_path):
    try:
        tripod = build_tripod(variant, TripodParameters(**kw))
    except NurbsfoldError as exc:
        clear_error(exc)
        return
    event("built")
    strain, gap = model_accuracy(tripod.model)
    assert strain <= 1e-9 and gap <= 1e-9, (strain, gap, kw)
    check_structure(tripod.model, 9)
    if variant == "straight":
        assert tripod.closure <= 1e-10
    check_step(tripod.model.shell(), tmp_path / "b.step", len(tripod.model.panels))


@default(12)          # each draw builds, checks and writes a STEP read back by gmsh: the slow run has 400
@given(variant=st.sampled_from(["basic", "plane"]), kw=_b_parameters())
def test_tripod_b(tmp_path, variant, kw):
    check_tripod_b(variant, kw, tmp_path)


@default(6)
@given(kw=_b_parameters())
def test_tripod_b_straight(tmp_path, kw):
    check_tripod_b("straight", kw, tmp_path)


@pytest.mark.slow
@slow(400)
@given(variant=st.sampled_from(["basic", "plane"]), kw=_b_parameters())
def test_tripod_b_slow(tmp_path, variant, kw):
    check_tripod_b(variant, kw, tmp_path)


@pytest.mark.slow
@slow(60)
@given(kw=_b_parameters())
def test_tripod_b_straight_slow(tmp_path, kw):
    check_tripod_b("straight", kw, tmp_path)


# ------------------------------------------------------------------------ tripod, method (c)
def _c_parameters():
    f = st.floats
    return st.fixed_dictionaries({
        "size": f(120, 220), "height": f(35, 90), "truncation": f(35, 80), "radius": f(20, 80),
        "leg_angle": f(25, 85), "tilt": f(5, 75), "reach": f(0.1, 0.9)})


def check_tripod_c(kw, tmp_path):
    try:
        tripod = build_mirror_tripod("basic", MirrorTripodParameters(**kw))
    except NurbsfoldError as exc:
        clear_error(exc)
        return
    event("built")
    strain, gap = model_accuracy(tripod.model)
    assert strain <= 1e-10 and gap <= 1e-10, (strain, gap, kw)
    check_structure(tripod.model, 9)
    check_step(tripod.model.shell(), tmp_path / "c.step", len(tripod.model.panels))


@default(10)          # each draw folds, checks collisions and writes a STEP: the slow run has 400
@given(kw=_c_parameters())
def test_tripod_c(tmp_path, kw):
    check_tripod_c(kw, tmp_path)


@pytest.mark.slow
@slow(400)
@given(kw=_c_parameters())
def test_tripod_c_slow(tmp_path, kw):
    check_tripod_c(kw, tmp_path)


# ------------------------------------------------------------------------ tripod, method (a)
def _a_parameters():
    f = st.floats
    return st.fixed_dictionaries({
        "size": f(140, 180), "height": f(50, 75), "truncation": f(38, 52), "radius": f(110, 200),
        "leg_angle": f(20, 28), "tilt": f(5, 18), "apex_height": f(8, 22), "apex_shift": f(-4, 4)})


def check_tripod_a(variant, kw, resolution, guess, tmp_path):
    try:
        tri = build_isometry_tripod(variant, TripodParameters(**kw), resolution=resolution, guess=guess)
    except NurbsfoldError as exc:
        clear_error(exc)
        return
    event("built")
    assert tri.equalize.converged
    m = tri.mesh_model.metrics()
    assert m.isometry <= 1e-10 and m.planarity <= 1e-10, (m.isometry, m.planarity, kw)
    shell = tri.mesh_model.shell()             # build123d
    check_step(shell, tmp_path / "a.step", len(shell.faces()))


@default(8)
@given(variant=st.sampled_from(["basic", "plane", "straight"]), kw=_a_parameters(),
       resolution=st.sampled_from([4, 6]), guess=st.floats(0, 3))
def test_tripod_a(tmp_path, variant, kw, resolution, guess):
    check_tripod_a(variant, kw, resolution, guess, tmp_path)


@pytest.mark.slow
@slow(80)
@given(variant=st.sampled_from(["basic", "plane", "straight"]), kw=_a_parameters(),
       resolution=st.sampled_from([4, 6]), guess=st.floats(0, 3))
def test_tripod_a_slow(tmp_path, variant, kw, resolution, guess):
    check_tripod_a(variant, kw, resolution, guess, tmp_path)


# -------------------------------------------------------------------- random developable patches
coordinate = st.floats(-60, 60)
point = st.tuples(coordinate, coordinate, coordinate)


@st.composite
def space_curves(draw, rational: bool = True) -> NurbsCurve:
    """A random B-spline (or NURBS) space curve of degree 2 or 3 with up to two interior knots."""
    degree = draw(st.sampled_from([2, 3]))
    inner = sorted(draw(st.lists(st.floats(0.1, 0.9), max_size=2)))
    if len(inner) == 2 and inner[1] - inner[0] < 0.05:
        inner = inner[:1]
    poles = draw(st.lists(point, min_size=degree + 1 + len(inner), max_size=degree + 1 + len(inner)))
    weights = None
    if rational and draw(st.booleans()):
        weights = draw(st.lists(st.floats(0.5, 2.0), min_size=len(poles), max_size=len(poles)))
    return NurbsCurve(degree, [0.0] * (degree + 1) + inner + [1.0] * (degree + 1), np.array(poles), weights)


def development_strain(patch) -> float:
    """The patch's strain against its development, the smallest of three finite-difference steps
    (the library's and 10 and 40 times finer: truncation falls, rounding grows)."""
    local = patch.transformed(np.eye(3), -patch.poles.reshape(-1, 3).mean(axis=0))
    out = []
    for margin in (0.02, 0.002, 0.0005):
        u, du = interior_samples(patch.p.breakpoints, 24, margin)
        out.append(metric_strain(local.points, local.development.points, u, np.linspace(0.02, 0.98, 4), du, 0.1))
    return min(out)


def check_patch(build, tmp_path):
    try:
        patch = build()
    except NurbsfoldError as exc:
        clear_error(exc)
        return
    event(f"built: {patch.kind}")
    strain = development_strain(patch)
    assert strain <= 1e-9, (patch.kind, strain)
    # the normal of a developable patch is constant along each ruling (to what its conditioning
    # allows: next to an edge of regression X_u and X_v are nearly parallel)
    u = np.linspace(*patch.domain, 17)
    assert np.all(np.einsum("ij,ij->i", patch.normals(u, 0.1), patch.normals(u, 0.9)) > 1 - 1e-6)
    face = patch.to_face()
    check_step(face, tmp_path / "patch.step", 1)
    again = DevelopablePatch.from_face(_occ.read_step_faces(tmp_path / "patch.step")[0])
    assert np.abs(again.poles - patch.poles).max() <= 1e-9 * patch.size


def _cylinder(curve, direction):
    return lambda: DevelopablePatch.cylinder(curve, direction)


def _cone(curve, apex, reach):
    return lambda: DevelopablePatch.cone(curve, apex, reach)


def _tangent(curve, ends):
    return lambda: DevelopablePatch.tangent_developable(curve, *ends)


@st.composite
def _one_side(draw):
    """start and stop on one side of the edge of regression (0), start possibly on it."""
    sign, start, length = draw(st.sampled_from([1.0, -1.0])), draw(st.floats(0, 1.5)), draw(st.floats(1e-3, 1.5))
    return sign * start, sign * (start + length)


# two draws in three on one side of the edge of regression, the third anywhere (often refused)
ENDS = st.one_of(_one_side(), _one_side(), st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5)))


@default(80)
@given(curve=space_curves(), direction=point)
def test_random_cylinders(tmp_path, curve, direction):
    check_patch(_cylinder(curve, direction), tmp_path)


@default(80)
@given(curve=space_curves(), apex=point, reach=st.floats(0.05, 1.0))
def test_random_cones(tmp_path, curve, apex, reach):
    check_patch(_cone(curve, apex, reach), tmp_path)


@default(80)
@given(curve=space_curves(rational=False), ends=ENDS)
def test_random_tangent_developables(tmp_path, curve, ends):
    check_patch(_tangent(curve, ends), tmp_path)


@pytest.mark.slow
@slow(1000)
@given(curve=space_curves(), direction=point)
def test_random_cylinders_slow(tmp_path, curve, direction):
    check_patch(_cylinder(curve, direction), tmp_path)


@pytest.mark.slow
@slow(1000)
@given(curve=space_curves(), apex=point, reach=st.floats(0.05, 1.0))
def test_random_cones_slow(tmp_path, curve, apex, reach):
    check_patch(_cone(curve, apex, reach), tmp_path)


@pytest.mark.slow
@slow(800)
@given(curve=space_curves(rational=False), ends=ENDS)
def test_random_tangent_developables_slow(tmp_path, curve, ends):
    check_patch(_tangent(curve, ends), tmp_path)
