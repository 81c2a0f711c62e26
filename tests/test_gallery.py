"""The gallery examples (kissing cones, taijitu), checked independently of their own asserts.

Each model is built with the example's build function and written with ``write_outputs``; the
files are read back by programs that are not nurbsfold (ezdxf, gmsh, the json+numpy FOLD reader),
and the creases are checked here with geometry of their own: a least-squares plane through dense
crease points, and the flat-pattern ruling directions on both sides of every crease.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from fold_reader import read_fold
from gmsh_reader import read_step_gmsh
from nurbsfold.export.bundle import write_outputs

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
GALLERY = {"kissing-cones": ("kissing_cones", "build_kissing_cones"), "taijitu": ("taijitu", "build_taijitu")}


def _build(name: str):
    module, function = GALLERY[name]
    spec = importlib.util.spec_from_file_location(f"gallery_{module}", EXAMPLES / f"{module}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return getattr(mod, function)()


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """name -> (model, output folder)."""
    out = {}
    for name in GALLERY:
        model = _build(name)
        folder = tmp_path_factory.mktemp(name)
        write_outputs(model, folder, name, thickness=0.5, method="c", outputs="step,dxf,fold,json")   # what is read
        out[name] = model, folder
    return out


@pytest.mark.parametrize("name", GALLERY)
def test_dxf_audits_clean_with_a_spline_per_crease(written, name):
    model, folder = written[name]
    doc = ezdxf.readfile(folder / f"{name}.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes, (auditor.errors, auditor.fixes)
    folds = [e for e in doc.modelspace() if e.dxf.layer in ("MOUNTAIN", "VALLEY")]
    assert len(model.creases) >= 1
    assert len(folds) == len(model.creases) and all(e.dxftype() == "SPLINE" for e in folds)


@pytest.mark.parametrize("name", GALLERY)
def test_step_solid_reads_back_in_gmsh(written, name):
    model, folder = written[name]
    solid = read_step_gmsh(folder / f"{name}.step")
    assert solid["n_solids"] >= 1 and min(solid["volumes"]) > 0, solid["volumes"]


@pytest.mark.parametrize("name", GALLERY)
def test_fold_edges_equal_in_both_frames(written, name):
    _, folder = written[name]
    fold = read_fold(folder / f"{name}.fold")
    v2, v3, edges = fold.vertices2d, fold.vertices3d, fold.edges
    size = np.linalg.norm(np.ptp(v3, axis=0))
    l2 = np.linalg.norm(v2[edges[:, 0]] - v2[edges[:, 1]], axis=1)
    l3 = np.linalg.norm(v3[edges[:, 0]] - v3[edges[:, 1]], axis=1)
    print(f"{name}: {len(edges)} edges, max |l2 - l3| / size {np.abs(l2 - l3).max() / size:.1e}")
    assert np.abs(l2 - l3).max() <= 1e-6 * size


def _size(model) -> float:
    pts = np.concatenate([p.points3d(*np.meshgrid(np.linspace(*p.domain, 65), np.linspace(0, 1, 9),
                                                  indexing="ij")).reshape(-1, 3) for p in model.panels])
    return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))


@pytest.mark.parametrize("name", GALLERY)
def test_every_crease_lies_in_a_plane(written, name):
    model, _ = written[name]
    size = _size(model)
    for crease in model.creases:
        pts = crease.points3d(np.linspace(*crease.domain, 1001))
        centred = pts - pts.mean(axis=0)
        normal = np.linalg.svd(centred, full_matrices=False)[2][2]
        off = float(np.abs(centred @ normal).max()) / size
        print(f"{name}: {crease.name}: out of plane {off:.1e} of the size")
        assert off <= 1e-12


@pytest.mark.parametrize("name", GALLERY)
def test_flat_rulings_collinear_across_every_crease(written, name):
    """Both panels of a crease develop the same ruling at one u onto one straight line: the
    directions agree and the crease point of one panel lies on the other panel's ruling line."""
    model, _ = written[name]
    size = _size(model)
    for crease in model.creases:
        u = np.linspace(*crease.domain, 65)
        ends = [(p.points2d(u, np.zeros_like(u)), p.points2d(u, np.ones_like(u))) for p in crease.panels]
        (a0, a1), (b0, b1) = ends
        da = (a1 - a0) / np.linalg.norm(a1 - a0, axis=1, keepdims=True)
        db = (b1 - b0) / np.linalg.norm(b1 - b0, axis=1, keepdims=True)
        turn = np.abs(da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0])
        assert np.all(np.sum(da * db, axis=1) > 0)
        # the far end of panel b, seen from panel a's ruling line: its distance off that line
        off = np.abs(da[:, 0] * (b1 - a0)[:, 1] - da[:, 1] * (b1 - a0)[:, 0]) / size
        print(f"{name}: {crease.name}: direction {turn.max():.1e} rad, off-line {off.max():.1e}")
        assert turn.max() <= 1e-12 and off.max() <= 1e-12


def test_separate_sheets_do_not_overlap_in_the_pattern():
    """The taijitu's two sheets are separate components: laid side by side, never overlapping."""
    model = _build("taijitu")
    boxes = {}
    for panel in model.panels:
        u = np.linspace(*panel.domain, 65)
        pts = np.vstack([panel.points2d(u, np.zeros_like(u)), panel.points2d(u, np.ones_like(u))])
        lo, hi = boxes.get(panel.patch.name, (np.full(2, np.inf), np.full(2, -np.inf)))
        boxes[panel.patch.name] = (np.minimum(lo, pts.min(0)), np.maximum(hi, pts.max(0)))
    (lo_a, hi_a), (lo_b, hi_b) = boxes.values()
    assert hi_a[0] < lo_b[0] or hi_b[0] < lo_a[0]
