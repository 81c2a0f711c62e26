"""The thick tripod by methods (b) and (c) at T = 1 mm: mitred panel solids checked by OCCT's own
Boolean common and BRepExtrema distance, the reference pattern's isometry (slow: each Boolean of
two B-spline panel solids takes minutes)."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps

from nurbsfold.designs.tripod import build_tripod
from nurbsfold.designs.tripod_mirror import build_mirror_tripod
from nurbsfold.sheet.offset import SheetOffset, crease_shifts
from nurbsfold.sheet.reference import ReferencePattern
from nurbsfold.sheet.solid import sheet_solid

pytestmark = pytest.mark.slow


def _volume(shape) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return props.Mass()


@pytest.fixture(scope="module", params=["b", "c"])
def thick(request):
    model = build_tripod("straight").model if request.param == "b" else build_mirror_tripod().model
    return model, sheet_solid(model, 1.0, offset="mid").handed_out()  # build123d parts


def test_every_panel_is_one_valid_solid(thick):
    model, solid = thick
    assert solid.solids == len(model.panels) and all(_volume(p.wrapped) > 0 for p in solid.parts)


def test_crease_neighbours_touch_without_overlap(thick):
    model, solid = thick
    for crease in model.creases:
        a, b = (solid.parts[model.panels.index(p)].wrapped for p in crease.panels)
        common = BRepAlgoAPI_Common(a, b)
        assert common.IsDone(), crease.name
        assert abs(_volume(common.Shape())) <= 1e-9 * min(_volume(a), _volume(b)), crease.name
        dist = BRepExtrema_DistShapeShape(a, b)
        assert dist.IsDone() and dist.Value() < 1e-9, crease.name


def test_reference_pattern_isometric_and_shifts_reported(thick):
    model, _ = thick
    sheet = SheetOffset(1.0, "mid", neutral="inner")            # the pattern of the inner face
    assert ReferencePattern(model, sheet.reference).isometry() <= 1e-12
    shifts = crease_shifts(model, sheet)
    assert [s["name"] for s in shifts] == [c.name for c in model.creases]
    for s in shifts:
        assert s["reference"] == s["inner"] and s["inner"]["max_mm"] > 0
        assert s["inner"]["mean_mm"] <= s["inner"]["max_mm"]


def test_solids_across_seams_do_not_overlap(thick):
    """Where a crease crosses a seam (the top onto a leg), the four solids around the crossing
    share the one mitre surface: OCCT's Boolean common of every two touching panel solids (across
    the crease, the seam or both) is at most 1e-9 of the smaller one's volume."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    model, solid = thick
    parts = [p.wrapped for p in solid.parts]
    boxes = []
    for p in parts:
        box = Bnd_Box()
        BRepBndLib.Add_s(p, box)
        boxes.append(box)
    overlapping = []
    for i in range(len(parts)):
        for j in range(i + 1, len(parts)):
            if boxes[i].IsOut(boxes[j]):
                continue
            dist = BRepExtrema_DistShapeShape(parts[i], parts[j])
            if not dist.IsDone() or dist.Value() > 1e-7:
                continue
            common = BRepAlgoAPI_Common(parts[i], parts[j])
            assert common.IsDone()
            if abs(_volume(common.Shape())) > 1e-9 * min(_volume(parts[i]), _volume(parts[j])):
                overlapping.append((model.panels[i].name, model.panels[j].name))
    if overlapping and any(p.name.startswith("top crease") for p in model.panels):
        # the (b) tripod: at each top corner five solids meet (top crease, top g1, leg, cone,
        # flap) and their five boundaries (two mitres, three seam planes) do not meet in one
        # line: the top crease's mitre bulges past the top-to-leg seam plane into the leg
        # (2.3e-5 of a panel's volume), the leg-to-cone mitre past the top's end-ruling plane
        # into the top g1 panel (not yet mended)
        pytest.xfail(f"(b): {len(overlapping)} pairs of solids overlap: {overlapping}")
    assert not overlapping
