"""One model protocol, one export pipeline: the smooth tripod (method (b)) and the mesh tripod
(method (a)) are both :class:`~nurbsfold.sheet.protocol.SheetModel` and go through the same
writer functions of :func:`nurbsfold.export.bundle.write_outputs`, each output re-read."""

from __future__ import annotations

import json

import ezdxf
import pytest

from nurbsfold.designs.tripod import build_tripod
from nurbsfold.designs.tripod_isometry import build_isometry_tripod
from nurbsfold.export import bundle
from nurbsfold.sheet.metrics import Metrics
from nurbsfold.sheet.protocol import FoldData, Preview, SheetModel

WRITERS = ("write_step_solid", "write_step_surface", "write_dxf", "write_svg", "write_fold", "write_preview",
           "write_report")


@pytest.fixture(scope="module")
def models(built):
    return {"smooth": built.tripod("plane").model,
            "mesh": build_isometry_tripod("plane", resolution=4).mesh_model}


def test_both_tripods_are_models(models):
    for model in models.values():
        assert isinstance(model, SheetModel)
        assert isinstance(model.metrics(), Metrics) and isinstance(model.preview(), Preview)
        data = model.fold_data()
        assert isinstance(data, FoldData) and len(data.edges) == len(data.assignment) == len(data.angles)
    assert models["smooth"].exact and not models["mesh"].exact
    smooth, mesh = models["smooth"].metrics(), models["mesh"].metrics()
    assert smooth.planarity is None and mesh.crease_gap is None          # figures that do not apply
    assert smooth.worst() == max(smooth.isometry, smooth.crease_gap, smooth.crease_length_mismatch,
                                 smooth.developability, smooth.g1, smooth.seam_gap)
    assert mesh.worst() == max(mesh.isometry, mesh.planarity, mesh.straightness)


def test_same_writers_for_both(models, tmp_path, monkeypatch):
    calls = {name: [] for name in WRITERS}
    for name in WRITERS:
        original = getattr(bundle, name)

        def spy(*args, _name=name, _original=original, **kw):
            calls[_name].append(args[0] if _name.startswith(("write_step", "write_fold")) else None)
            return _original(*args, **kw)

        monkeypatch.setattr(bundle, name, spy)
    reports = {kind: bundle.write_outputs(model, tmp_path / kind, f"tripod-{kind}", thickness=1.0)
               for kind, model in models.items()}
    for name in WRITERS:
        assert len(calls[name]) == 2, name                            # once for each model
    for name in ("write_step_solid", "write_step_surface", "write_fold"):
        assert calls[name] == [models["smooth"], models["mesh"]], name  # the model itself, as it is
    for kind, model in models.items():
        folder = tmp_path / kind
        assert sorted(p.name for p in folder.iterdir()) == sorted(f"tripod-{kind}{s}" for s in bundle.OUTPUTS)
        fold = json.loads((folder / f"tripod-{kind}.fold").read_text())
        assert len(fold["edges_vertices"]) == len(fold["edges_assignment"]) and fold["file_frames"]
        assert sum(a in "MV" for a in fold["edges_assignment"]) >= len(models[kind].creases)
        layers = {e.dxf.layer for e in ezdxf.readfile(folder / f"tripod-{kind}.dxf").modelspace()}
        assert {"OUTLINE", "MOUNTAIN"} <= layers or {"OUTLINE", "VALLEY"} <= layers
        on_disk = json.loads((folder / f"tripod-{kind}.json").read_text())
        assert on_disk["metrics"]["isometry"] == pytest.approx(reports[kind]["metrics"]["isometry"])
        assert on_disk["solid"]["volume_mm3"] > 0
    assert "model" in reports["smooth"] and "mesh" in reports["mesh"]
