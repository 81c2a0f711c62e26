"""The tripod by mirror reflection (method c): exact folding of a preliminary surface, in its
basic and plane variants (the plane variant trimmed by the ground), the outputs re-read
independently (gmsh: solids, surface areas; ezdxf: the outline's area; FOLD: 2D/3D edge lengths)."""

from __future__ import annotations

import json

import ezdxf
import numpy as np
import pytest

from fold_reader import edge_length_mismatch, read_fold
from gmsh_reader import panel_areas_gmsh, read_step_gmsh
from nurbsfold.cli import main
from nurbsfold.designs.tripod_mirror import MirrorTripodParameters, build_mirror_tripod
from nurbsfold.errors import GeometryError, InputError
from test_cli_methods import _outline_area

VARIANTS = ("basic", "plane")


@pytest.fixture(scope="module", params=VARIANTS)
def tripod(request, built):
    return built.mirror_tripod(request.param)


@pytest.fixture(scope="module")
def metrics(tripod):
    return tripod.model.metrics()


def test_accuracy(tripod, metrics):
    # the method is exact but for floating point: the folded tripod measures what its unfolded
    # preliminary sheet measures (4e-13), within the bound
    sheet = tripod.sheet.metrics()
    assert metrics.isometry <= 1e-12 and abs(metrics.isometry - sheet.isometry) <= 1e-13
    assert metrics.developability <= 1e-12 and metrics.g1 <= 1e-12 and metrics.seam_gap <= 1e-12
    assert metrics.crease_gap <= 1e-12 and metrics.crease_length_mismatch <= 1e-10


def test_nine_planar_creases_mountain(tripod, metrics):
    # the plane variant's leg creases run on over the planar feet: one piece per patch they cross
    assert len(tripod.model.creases) == (9 if tripod.variant == "basic" else 15)
    assert len({c.name.split(" on ")[0] for c in tripod.model.creases}) == 3
    assert all(c["planarity"] <= 1e-12 for c in metrics.creases)
    # the straight segments on the flat top and the curves on the legs, all mountains seen from above
    assert {c["assignment"] for c in metrics.creases} == {"M"}
    top = [c for c in metrics.creases if " top " in c["name"]]
    assert len(top) == 3
    # fold angle 2γ with cos γ = |n_top · n_plane| = sin(tilt)
    gamma = np.arccos(np.sin(np.radians(tripod.parameters.tilt)))
    for c in top:
        assert np.allclose(np.abs(c["fold_angle_range_deg"]), np.degrees(2 * gamma), atol=1e-9)


def test_rulings_straight_across_creases_in_the_pattern(tripod):
    """Fuchs–Tabachnikov: a planar crease has the rulings of its two sides collinear in 2D."""
    for crease in tripod.model.creases:
        u = np.linspace(*crease.domain, 21)[1:-1]
        dirs = []
        for panel in crease.panels:
            d = panel.points2d(u, np.ones_like(u)) - panel.points2d(u, np.zeros_like(u))
            dirs.append(d / np.linalg.norm(d, axis=1, keepdims=True))
        cross = dirs[0][:, 0] * dirs[1][:, 1] - dirs[0][:, 1] * dirs[1][:, 0]
        assert np.abs(cross).max() <= 1e-12, crease.name


def test_folding_moves_panels_rigidly(tripod):
    """Each folded panel is its preliminary panel moved by a rotation or a reflection."""
    sheet = {p.patch: p for p in tripod.sheet.panels}
    for panel in tripod.model.panels:
        u = np.linspace(*panel.domain, 7)
        uu, ss = np.meshgrid(u, [0.1, 0.5, 0.9], indexing="ij")
        x = panel.points3d(uu, ss).reshape(-1, 3)
        y = panel.patch.points(uu, panel.v(uu, ss)).reshape(-1, 3)      # before folding
        dx = np.linalg.norm(x[:, None] - x[None], axis=-1)
        dy = np.linalg.norm(y[:, None] - y[None], axis=-1)
        assert np.abs(dx - dy).max() <= 1e-12 * tripod.model.size
        assert panel.patch in sheet            # the patches are those of the preliminary sheet


def test_flat_pattern_is_the_sheet_development(tripod):
    """The pattern of the folded tripod is the development of the unfolded sheet, unchanged."""
    for panel in tripod.model.panels:
        original = next(p for p in tripod.sheet.panels if p.patch is panel.patch)
        u = np.linspace(*panel.domain, 9)
        v = panel.v(u, np.full(len(u), 0.5))
        a = panel.placement(panel.patch.development.points(u, v))
        b = original.placement(original.patch.development.points(u, v))
        assert np.abs(a - b).max() == 0.0


@pytest.mark.parametrize("variant, reason", [("straight", "planar preliminary surface")])
def test_impossible_variants_refused(tmp_path, capsys, variant, reason):
    """The API raises; the CLI says it in one line, exit 2, no files (in-process: a real process's
    refusal is ``test_cli.test_missing_and_broken_input``)."""
    with pytest.raises(GeometryError, match=reason):
        build_mirror_tripod(variant)
    out = tmp_path / "out"
    capsys.readouterr()
    code = main(["tripod", "--method", "c", "--variant", variant, "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and reason in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("overrides, message", [
    ({"reach": 1.5}, "reach"), ({"tilt": 95.0}, "tilt"), ({"truncation": 300.0}, "truncation"),
    ({"truncation": 200.0, "size": 600.0, "height": 30.0, "radius": 10.0}, "reaches the ground"),
    ({"height": 5.0}, "more than the height"),
])
def test_bad_parameters(overrides, message):
    with pytest.raises((InputError, GeometryError), match=message):
        build_mirror_tripod("basic", MirrorTripodParameters.with_overrides(overrides))


def test_legs_planar_extensions_g1(tripod):
    """Every leg goes on as a planar extension, G1 with its cylinder along the arc's last ruling,
    and so do the reflected parts: the normals of the two panels meeting there, each from its own
    patch and motion, agree to 1e-12 rad."""
    model = tripod.model
    feet = [p for p in model.panels if "foot" in p.name]
    assert feet and all(p.patch.kind == "plane" for p in feet)
    checked = {1.0: 0, -1.0: 0}
    for foot in feet:
        u = foot.patch.domain[0]
        if foot.domain[0] != u:
            continue                        # a piece split off below the G1 ruling
        for arc in model.panels:
            if arc.patch.kind != "cylinder" or arc.domain[1] != u or arc.motion.orientation != foot.motion.orientation:
                continue
            s = np.linspace(0.1, 0.9, 9)
            a, b = arc.points3d(np.full(9, u), s), foot.points3d(np.full(9, u), s)
            if np.abs(a - b).max() > 1e-9 * model.size:
                continue                    # not the panel on the other side of this ruling
            na, nb = arc.normals(np.full(9, u), s), foot.normals(np.full(9, u), s)
            angle = np.arctan2(np.linalg.norm(np.cross(na, nb), axis=1), np.einsum("ij,ij->i", na, nb))
            assert angle.max() <= 1e-12, (arc.name, foot.name)
            checked[foot.motion.orientation] += 1
    print(tripod.variant, "G1 joints checked (kept, reflected):", checked)
    assert checked[1.0] >= 3 and (tripod.variant == "basic" or checked[-1.0] >= 6)


def test_plane_variant_refused_above_its_limit():
    """The refusal names height/size and its limit; the limit is right: a top just below it
    builds, one just above it is refused."""
    par = MirrorTripodParameters.defaults("plane")
    with pytest.raises(GeometryError, match=r"height/size below ([0-9.]+)") as info:
        build_mirror_tripod("plane", par, height=30.0)
    message = str(info.value)
    limit = float(message.split("height/size below ")[1].split(" ")[0])
    depth = float(message.split("comes up to ")[1].split(" mm")[0])
    assert len(message.splitlines()) == 1 and "got height/size = 0.1875" in message
    assert limit == pytest.approx(depth / par.size, rel=1e-3)
    build_mirror_tripod("plane", par, height=depth - 0.2)
    with pytest.raises(GeometryError, match="height/size below"):
        build_mirror_tripod("plane", par, height=depth + 0.2)


@pytest.fixture(scope="module", params=VARIANTS)
def cli_out(request, built):
    return request.param, built.tripod_run("c", request.param)


def test_cli_outputs(cli_out, built):
    variant, out = cli_out
    name = f"tripod-c-{variant}"
    model = built.mirror_tripod(variant).model
    report = json.loads((out / f"{name}.json").read_text())
    assert len(report["files"]) == 7 and all((out / f).exists() for f in report["files"])
    solid = read_step_gmsh(str(out / f"{name}.step"))
    assert solid["n_solids"] >= 1 and min(solid["volumes"]) > 0
    doc = ezdxf.readfile(out / f"{name}.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    creases = [e for e in doc.modelspace() if e.dxf.layer in ("MOUNTAIN", "VALLEY")]
    assert len(creases) == len(model.creases) == len(report["metrics"]["creases"])
    # the folded shell's area (gmsh, on the STEP's surfaces) is the flat outline's (ezdxf)
    area = sum(panel_areas_gmsh(out / f"{name}-surface.step", model.panels))
    flat = _outline_area(doc)
    print(f"{name}: shell area {area:.9g}, DXF outline area {flat:.9g}, rel {abs(area - flat) / flat:.1e}")
    assert area == pytest.approx(flat, rel=1e-8)
    fold = read_fold(out / f"{name}.fold")
    mismatch = edge_length_mismatch(fold)
    print(f"FOLD: {len(fold.edges)} edges, |l2 - l3| / size {mismatch:.2e}")
    assert mismatch <= 1e-6
