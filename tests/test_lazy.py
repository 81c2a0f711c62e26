"""The lazy, cached model: what a model derives (faces, metrics, pattern, solids, collisions) is
computed on first use, once, and equals what a fresh computation gives; handing it out never lets
a caller change the model."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from build123d import Location

from nurbsfold import FoldedModel
from nurbsfold.sheet.panel import Panel


def _fresh(model: FoldedModel) -> FoldedModel:
    """The same model with panels that have computed nothing yet (new Panel values, same data)."""
    panels = [dataclasses.replace(p) for p in model.panels]
    mapping = {id(a): b for a, b in zip(model.panels, panels)}
    creases = [dataclasses.replace(c, panels=tuple(mapping[id(p)] for p in c.panels)) for c in model.creases]
    return FoldedModel(panels, creases, model.seams, name=model.name, tolerance=model.tolerance)


def test_a_panel_builds_its_face_once_and_hands_out_instances(wall):
    panel = wall.panels[0]
    a, b = panel.face(), panel.face()
    assert a is not b and a.wrapped.TShape() == b.wrapped.TShape()     # one OCCT face, two handles
    centre = np.array(tuple(a.center()))
    a.move(Location((100.0, 0.0, 0.0)))                               # a caller moves what it got
    np.testing.assert_allclose(tuple(a.center()), centre + [100.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(tuple(panel.face().center()), centre, atol=1e-12)
    np.testing.assert_allclose(tuple(wall.faces()[0].center()), centre, atol=1e-12)


def test_cached_metrics_equal_a_fresh_measurement_and_cannot_be_changed(wall):
    first = wall.metrics()
    first.isometry = 1.0                                              # the caller's own copy
    first.creases.clear()
    again, fresh = wall.metrics(), _fresh(wall).metrics()
    assert again.isometry < 1e-12 and len(again.creases) == len(wall.creases)
    assert again == fresh
    coarse = wall.metrics(samples=12)                                 # another sampling: measured apart
    assert {("metrics", 48), ("metrics", 12)} <= set(wall._derived) and coarse.isometry < 1e-12


def test_cached_pattern_and_shell_equal_fresh_ones(wall):
    fresh = _fresh(wall)
    a, b = wall.flat_pattern(), fresh.flat_pattern()
    assert wall.flat_pattern() is a                                   # computed once
    assert [c.layer for c in a.curves] == [c.layer for c in b.curves]
    for ca, cb in zip(a.curves, b.curves):
        u = np.linspace(*ca.curve.domain, 9)
        np.testing.assert_allclose(ca.curve(u), cb.curve(u), atol=1e-12 * wall.size)
    shell = wall.shell()
    assert shell.area == pytest.approx(fresh.shell().area, rel=1e-12)
    shell.move(Location((0.0, 0.0, 50.0)))
    assert wall.shell().center().Z == pytest.approx(fresh.shell().center().Z, abs=1e-9)


def test_a_changed_panel_is_a_new_model_with_nothing_stale(wall):
    key = wall.panels[0].name
    before = wall.metrics()
    moved = dataclasses.replace(wall.panels[0], motion=wall.panels[0].motion.then(
        type(wall.panels[0].motion)(np.eye(3), np.array([0.0, 0.0, 7.0]))))
    model = wall.replace_panel(key, moved)
    assert model.faces()[0].center().Z == pytest.approx(wall.faces()[0].center().Z + 7.0, abs=1e-9)
    assert model.faces()[1].wrapped.TShape() == wall.faces()[1].wrapped.TShape()  # unchanged panel: same face
    assert wall.metrics() == before


def test_lazy_and_computed_tripods_agree(tripod_models):
    """Every tripod variant: the model measured and developed through its caches equals the same
    model computed from scratch (fresh panels), to 1e-12 of its size."""
    for label, model in tripod_models.items():
        fresh = _fresh(model)
        lazy_m, fresh_m = model.metrics(), fresh.metrics()
        for name in ("isometry", "developability", "crease_gap", "g1", "seam_gap"):
            a, b = getattr(lazy_m, name), getattr(fresh_m, name)
            assert a == pytest.approx(b, abs=1e-12), (label, name)
        for pa, pb in zip(model.panels, fresh.panels):
            u = np.linspace(*pa.domain, 7)
            s = np.linspace(0.0, 1.0, 7)
            np.testing.assert_allclose(pa.points3d(u, s), pb.points3d(u, s), atol=1e-12 * model.size)
            assert pa.face().area == pytest.approx(pb.face().area, rel=1e-12), (label, pa.name)
        assert isinstance(model.panels[0], Panel)


def test_constructed_patches_equal_the_checked_ones(tripod_models):
    """Every patch of every tripod variant, built by the library's constructions without the checks
    that user input gets, is the patch the checked constructor makes of the same curves: same kind,
    apex and ruling direction (to 1e-12 of its size), same developability defect, same development."""
    from nurbsfold import DevelopablePatch

    for label, model in tripod_models.items():
        for patch in model.patches:
            checked = DevelopablePatch(patch.p, patch.q, name=patch.name, tolerance=patch.tolerance,
                                       regression=patch.regression)
            where = (label, patch.name)
            assert checked.kind == patch.kind, where
            for name in ("apex", "direction"):
                a, b = getattr(patch, name), getattr(checked, name)
                assert (a is None) == (b is None), where
                if a is not None:
                    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * patch.size, err_msg=str(where))
            assert patch.defect == pytest.approx(checked.defect, abs=1e-15), where
            u, v = np.meshgrid(np.linspace(*patch.domain, 9), np.linspace(0.0, 1.0, 5))
            d_a, d_b = patch.development.points(u, v), checked.development.points(u, v)
            # developments agree up to a rigid motion: compare distances to the first point
            np.testing.assert_allclose(np.linalg.norm(d_a - d_a[0, 0], axis=-1),
                                       np.linalg.norm(d_b - d_b[0, 0], axis=-1), rtol=0,
                                       atol=1e-12 * patch.size, err_msg=str(where))


def test_a_constructed_patch_must_say_its_kind():
    """The constructed path refuses a kind without what defines it (a cone's apex, a cylinder's
    direction) instead of making a patch that would fail later."""
    from nurbsfold import DevelopablePatch, InputError, NurbsCurve

    line = NurbsCurve.line([0, 0, 0], [1, 0, 0])
    with pytest.raises(InputError, match="constructed cone needs its apex"):
        DevelopablePatch.constructed(line, line.with_poles(line.poles + [0, 0, 1.0]), "cone")


def test_a_pattern_measures_its_bounds_once(wall):
    """A flat pattern is immutable: its bounding box (dense sampling refined by minimisation) is
    measured on first use and kept, equal to a fresh pattern's of the same curves."""
    from nurbsfold.sheet.pattern import FlatPattern

    pattern = wall.flat_pattern()
    first = pattern.bounds()
    assert pattern.bounds() is first
    assert FlatPattern(pattern.curves).bounds() == first
    xs = np.concatenate([c.curve(np.linspace(*c.curve.domain, 101))[:, 0] for c in pattern.curves])
    assert first[0] <= xs.min() + 1e-12 and first[2] >= xs.max() - 1e-12
