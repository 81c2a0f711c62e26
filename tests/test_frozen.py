"""Immutable core values: patches, panels, creases and models refuse changes; a changed panel is a
new panel, and a model with it has creases derived from it (never stale)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nurbsfold import ruling_mesh
from nurbsfold.errors import InputError
from nurbsfold.geometry.patch import PatchKind
from nurbsfold.sheet.panel import RigidMotion, Side


def _rotation(angle: float) -> RigidMotion:
    c, s = np.cos(angle), np.sin(angle)
    return RigidMotion(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([5.0, -3.0, 2.0]))


def test_mutating_a_frozen_value_raises(wall):
    panel, crease = wall.panels[0], wall.creases[0]
    with pytest.raises(AttributeError):
        panel.patch.name = "other"
    with pytest.raises(dataclasses.FrozenInstanceError):
        panel.motion = RigidMotion()
    with pytest.raises(dataclasses.FrozenInstanceError):
        crease.name = "other"
    with pytest.raises(AttributeError):
        wall.name = "other"
    with pytest.raises(AttributeError):
        wall.panels.append(panel)                          # a tuple
    mm = ruling_mesh(wall, rulings=4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        mm.name = "other"


def test_replaced_panel_gives_consistent_creases(wall):
    old_crease = wall.creases[0]
    key = old_crease.panels[0].name                         # the panel whose edge is the crease's curve
    old = wall.panel(key)
    move = _rotation(0.4)
    new = dataclasses.replace(old, motion=old.motion.then(move), name="moved")
    model = wall.replace_panel(key, new)
    assert model.panel("moved") is new and model.panel_index("moved") == wall.panel_index(key)
    crease = model.creases[0]
    assert crease.panels[0] is new and crease.panels[1] is old_crease.panels[1]
    u = np.linspace(*crease.domain, 17)
    s = 1.0 if crease.sides[0] == "upper" else 0.0
    np.testing.assert_allclose(crease.curve3d(u), new.points3d(u, np.full(len(u), s)), atol=1e-9)
    np.testing.assert_allclose(crease.curve3d(u), move(old_crease.curve3d(u)), atol=1e-9)
    assert np.abs(wall.creases[0].curve3d(u) - old_crease.curve3d(u)).max() == 0.0   # the old model as it was
    with pytest.raises(InputError, match="no panel named 'nowhere'"):
        wall.replace_panel("nowhere", new)
    with pytest.raises(InputError, match="no panel 7"):
        wall.panel(7)


def test_kinds_and_sides_are_enums(wall):
    panel = wall.panels[0]
    assert panel.patch.kind is PatchKind.CYLINDER and panel.patch.kind == "cylinder"
    assert f"{panel.patch.kind}" == "cylinder" and repr([panel.patch.kind]) == "['cylinder']"
    assert all(isinstance(s, Side) for s in wall.creases[0].sides)
    with pytest.raises(InputError, match="expected 'lower' or 'upper'"):
        dataclasses.replace(wall.creases[0], sides=("upper", "middle"))
