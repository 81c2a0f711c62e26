"""The tripod by method (b): accuracy of the three variants, the ground and the straight outline,
symmetry, non-symmetric builds, the CLI outputs re-read independently, and the errors.

Independent checks: the boundary is traced back from the flat pattern's OUTLINE curves to the
panels' 3D edges and put on the ground; the straight variant's outline is fitted by the three
lines through its hull corners here; STEP is re-read by gmsh, DXF by ezdxf, FOLD by the json+numpy
reader of ``fold_reader``.
"""

from __future__ import annotations

import itertools
import json

import ezdxf
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from fold_reader import edge_length_mismatch, read_fold
from gmsh_reader import panel_areas_gmsh, read_step_gmsh
from nurbsfold.cli import main
from nurbsfold.designs.tripod import TripodParameters, build_tripod
from nurbsfold.errors import GeometryError, InputError
from nurbsfold.export.bundle import output_paths

VARIANTS = ("basic", "plane", "straight")
SKEW = dict(angle_1=55.0, angle_2=65.0, apex_shift=5.0)
SKEW_STRAIGHT = dict(angle_1=58.0, angle_2=62.0, apex_shift=5.0)   # SKEW cannot be closed straight


def _build(variant, **kw):
    tripod = build_tripod(variant, TripodParameters(**kw))
    return tripod, tripod.model.metrics()


@pytest.fixture(scope="module")
def tripods(built):
    return {v: (built.tripod(v), built.tripod(v).model.metrics()) for v in VARIANTS}


@pytest.fixture(scope="module")
def skewed():
    return {"basic": _build("basic", **SKEW), "plane": _build("plane", **SKEW),
            "straight": _build("straight", **SKEW_STRAIGHT)}


def _check(tripod, m, label):
    model = tripod.model
    print(f"{label}: isometry {m.isometry:.2e} developability {m.developability:.2e} G1 {m.g1:.2e} "
          f"crease gap {m.crease_gap:.2e} closure {tripod.closure:.2e} radii {tripod.radii} "
          f"tilts {tripod.tilts}")
    assert m.isometry <= 1e-9 and m.developability <= 1e-9 and m.g1 <= 1e-9 and m.crease_gap <= 1e-9
    assert {p.kind for p in model.patches} == {"plane", "cylinder", "cone"}
    assert len(model.creases) == 9
    assert all(c.assignment in ("M", "V") for c in model.creases)
    assert [c["assignment"] for c in m.creases] == [c.assignment for c in model.creases]


@pytest.mark.parametrize("variant", VARIANTS)
def test_variant_accuracy(tripods, variant):
    _check(*tripods[variant], variant)


@pytest.mark.parametrize("variant", VARIANTS)
def test_non_symmetric_builds(skewed, variant):
    tripod, m = skewed[variant]
    _check(tripod, m, f"skewed {variant}")
    if variant == "straight":
        assert tripod.closure <= 1e-10
        assert np.ptp(tripod.radii) > 1e-3 * np.mean(tripod.radii)   # one radius per leg


# Its creases spread 0.3 % of the leg's width past a fixed-width leg (1.6 G1 lines): refused once
WIDE = dict(size=198.0, height=53.0, truncation=47.0, radius=217.0, leg_angle=31.0, tilt=18.0,
            apex_height=19.0, apex_shift=-7.0, angle_1=57.0, angle_2=65.0)


@pytest.mark.parametrize("variant, params", [("basic", WIDE), ("straight", {})], ids=["wide", "default"])
def test_legs_fit_their_creases(variant, params):
    """Each leg is as wide as its two creases need: both creases lie inside the leg patch, and the
    leg reaches past the outer one by a margin (0.1 G1 lines), not more."""
    tripod, m = _build(variant, **params)
    _check(tripod, m, variant)
    for k in range(3):
        leg = next(p for p in tripod.model.panels if p.name == f"leg {k + 1}")
        u = np.linspace(*leg.domain, 401)
        lower, upper = leg.v(u, np.zeros_like(u)), leg.v(u, np.ones_like(u))
        g1 = 1.0 / (upper[0] - lower[0])       # the creases start at the G1 line's ends
        print(f"leg {k + 1}: v in [{lower.min():.4f}, {upper.max():.4f}], G1 line {1 / g1:.3f} of the width")
        assert lower.min() > 0 and upper.max() < 1
        margins = np.array([lower.min(), 1 - upper.max()]) * g1    # in G1 widths
        assert np.all(margins > 0.099) and np.all(margins < 0.101)


@pytest.mark.parametrize("params", [SKEW, dict(leg_angle=45.0)], ids=["skew-55-65", "leg-angle-45"])
def test_straight_solver_closes_or_says_so(params):
    """Either the boundary closes (within the bounds) or the build says it cannot (both measured:
    'cannot be closed', residuals 0.019 and 0.49, since the bounded solve of e323ac8)."""
    try:
        tripod, m = _build("straight", **params)
    except GeometryError as exc:
        assert "cannot be closed" in str(exc)
        return
    _check(tripod, m, f"straight {params}")
    assert tripod.closure <= 1e-10


@pytest.mark.parametrize("variant", VARIANTS)
def test_symmetric_default_has_equal_legs(tripods, variant):
    tripod = tripods[variant][0]
    assert np.ptp(tripod.radii) <= 1e-9 * np.mean(tripod.radii)
    assert np.ptp(tripod.tilts) <= 1e-9 * max(1.0, np.abs(tripod.tilts).max())


# ------------------------------------------------------------------------- the boundary
def _outline(model):
    """Non-degenerate OUTLINE curves: (2D curve, 3D points of the panel edge it was drawn from)."""
    size = model.size
    panels = {p.name: p for p in model.panels}
    out, degenerate = [], []
    for pc in model.flat_pattern().by_layer("OUTLINE"):
        t = np.linspace(*pc.curve.domain, 401)
        pts = pc.curve(t)
        if np.linalg.norm(np.diff(pts, axis=0), axis=1).sum() <= 1e-9 * size:
            degenerate.append(pc.name)
            continue
        name, end, kind = pc.name.rsplit(" ", 2)
        panel = panels[name]
        if kind == "ruling":
            u = np.full(401, panel.domain[0 if end == "start" else 1])
            edge = panel.points3d(u, np.linspace(0, 1, 401))
        else:
            u = np.linspace(*panel.domain, 401)
            edge = panel.points3d(u, np.full(401, 0.0 if end == "lower" else 1.0))
        out.append((pts, edge))
    return out, degenerate


@pytest.mark.parametrize("variant", ["plane", "straight", "c-plane"])
def test_boundary_lies_on_the_ground(tripods, built, variant):
    """(b): legs cut at the ground, apices on it; (c) plane: the sheet trimmed by the ground plane,
    an exact plane section (1e-12 of the size), every outline curve as long in 3D as in 2D."""
    if variant == "c-plane":
        model = built.mirror_tripod("plane").model
    else:
        model = tripods[variant][0].model
    outline, degenerate = _outline(model)
    height = max(np.abs(edge[:, 2]).max() for _, edge in outline) / model.size
    print(f"{variant}: {len(outline)} outline curves, max |z| {height:.2e}; degenerate: {degenerate}")
    if variant == "c-plane":
        assert height <= 1e-12 and not degenerate
        for pts, edge in outline:           # the boundary is developed isometrically
            l2, l3 = (np.linalg.norm(np.diff(x, axis=0), axis=1).sum() for x in (pts, edge))
            assert l2 == pytest.approx(l3, rel=1e-5)
        return
    assert len(outline) == (9 if variant == "plane" else 6)   # leg ends (plane) + cone end rulings
    assert height <= 1e-9


def _triangle(points):
    hull = points[ConvexHull(points).vertices]

    def area(tri):
        (a, b, c) = tri
        return 0.5 * abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])

    return max(itertools.combinations(hull, 3), key=area), area


def test_straight_outline_is_a_triangle(tripods):
    tripod = tripods["straight"][0]
    outline, _ = _outline(tripod.model)
    points = np.concatenate([pts for pts, _ in outline])
    corners, area = _triangle(points)
    size = np.linalg.norm(np.ptp(points, axis=0))
    dist = np.full(len(points), np.inf)
    for a, b in itertools.combinations(corners, 2):
        n = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
        dist = np.minimum(dist, np.abs((points - a) @ n))
    perimeter = sum(np.linalg.norm(a - b) for a, b in itertools.combinations(corners, 2))
    drawn = sum(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum() for pts, _ in outline)
    print(f"straight: outline off its three lines {dist.max() / size:.2e}, perimeter "
          f"{abs(drawn - perimeter) / perimeter:.2e}, closure {tripod.closure:.2e}")
    assert dist.max() <= 1e-9 * size
    assert drawn == pytest.approx(perimeter, rel=1e-9)      # the three lines are covered, once
    assert tripod.closure <= 1e-10


def test_no_zero_length_outline_curves(tripods):
    assert _outline(tripods["plane"][0].model)[1] == []


# ---------------------------------------------------------------------------- the CLI
@pytest.fixture(scope="module")
def cli_out(built):
    return built.tripod_run("b", "straight")


NAME = "tripod-b-straight"


def test_cli_outputs(cli_out, tripods):
    tripod = tripods["straight"][0]
    paths = output_paths(cli_out, NAME)
    assert len(paths) == 7 and all(p.stat().st_size > 0 for p in paths)
    report = json.loads((cli_out / f"{NAME}.json").read_text())
    # the CLI built the same tripod as the fixture (so its panels describe the file's faces)
    assert np.allclose(report["parameters"]["solved_radii_mm"], tripod.radii, rtol=1e-12, atol=0)
    solid = read_step_gmsh(cli_out / f"{NAME}.step")
    assert solid["n_solids"] >= 1 and min(solid["volumes"]) > 0
    areas = panel_areas_gmsh(cli_out / f"{NAME}-surface.step", tripod.model.panels)
    corners, area = _triangle(np.concatenate([pts for pts, _ in _outline(tripod.model)[0]]))
    print(f"CLI straight: shell area {sum(areas)!r}, flat triangle {area(corners)!r}, "
          f"rel {abs(sum(areas) - area(corners)) / area(corners):.2e}")
    assert sum(areas) == pytest.approx(area(corners), rel=1e-9)


def test_cli_dxf_and_fold(cli_out):
    doc = ezdxf.readfile(cli_out / f"{NAME}.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    folds = [e for e in doc.modelspace() if e.dxf.layer in ("MOUNTAIN", "VALLEY")]
    assert len(folds) == 9 and all(e.dxftype() == "SPLINE" for e in folds)
    fold = read_fold(cli_out / f"{NAME}.fold")
    mismatch = edge_length_mismatch(fold)
    print(f"FOLD: {len(fold.edges)} edges, |l2 - l3| / size {mismatch:.2e}")
    assert mismatch <= 1e-6


# ------------------------------------------------------------------------------ errors
ERRORS = [  # (variant, overrides, API exception, message, CLI --set arguments)
    ("straight", {"nosuch": 1.0}, InputError, "unknown", ["nosuch=1"]),
    ("basic", {"truncation": 200.0}, GeometryError, "past the middle", ["truncation=200"]),
    ("basic", {"leg_angle": 120.0}, InputError, "leg_angle", ["leg_angle=120"]),
    ("basic", {"radius": 1000.0, "leg_angle": 90.0}, GeometryError, "more than the height",
     ["radius=1000", "leg_angle=90"]),
    ("straight", {"leg_angle": 90.0}, GeometryError, "cannot be closed", ["leg_angle=90"]),
    ("straight", {"height": 150.0}, GeometryError, "cannot be closed", ["height=150"]),
]


@pytest.mark.parametrize("variant, overrides, exc, message, _", ERRORS, ids=lambda x: str(x))
def test_api_errors(variant, overrides, exc, message, _):
    with pytest.raises(exc, match=message):
        build_tripod(variant, TripodParameters.with_overrides(overrides))


def test_api_bad_variant_and_value():
    with pytest.raises(InputError, match="nosuch"):
        build_tripod("nosuch")
    with pytest.raises(InputError, match="finite number"):
        TripodParameters(size="abc")


def _cli_fails(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    code = main(["tripod", *args, "-o", str(out), "-q"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and message in err and "Traceback" not in err, err
    assert not out.exists()


@pytest.mark.parametrize("variant, _o, _e, message, sets", ERRORS, ids=lambda x: str(x))
def test_cli_errors(tmp_path, capsys, variant, _o, _e, message, sets):
    _cli_fails(tmp_path, capsys, ["--variant", variant] + [a for s in sets for a in ("--set", s)], message)


def test_cli_non_numeric_value(tmp_path, capsys):
    _cli_fails(tmp_path, capsys, ["--set", "size=abc"], "is not a number")


def test_cli_unknown_variant(tmp_path, capsys):
    """argparse refuses it: exit 2, one error line, no files."""
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as info:
        main(["tripod", "--variant", "nosuch", "-o", str(out)])
    err = capsys.readouterr().err
    assert info.value.code == 2
    assert len(err.strip().splitlines()) == 1 and "invalid choice: 'nosuch'" in err
    assert not out.exists()


def test_warm_start_gives_the_same_straight_tripod(tripods):
    """Seeding the closure solve with a previous solution changes nothing but the time."""
    first = tripods["straight"][0]
    again = build_tripod("straight", first.parameters, start=first)
    assert np.abs(again.radii - first.radii).max() <= 1e-9 * first.parameters.size
    assert np.abs(again.tilts - first.tilts).max() <= 1e-9 and again.closure <= 1e-10
