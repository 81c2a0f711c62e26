"""Property tests of method (c) in general position: random developable sheets (cylinders, cones,
tangent developables, and sheets of two patches joined along a ruling) folded by one to three
random planes through points of the sheet as it is folded so far.

Every draw is either a model whose isometry (panel strain; or no more than the unfolded sheet's,
where the gauge measures that above the bound), crease planarity in the plane that
made it and 2D crease gap are <= 1e-12 of its size, whose panels keep a positive width, and whose
STEP passes BRepCheck and reads back with its faces — or a one-line NurbsfoldError that says
where (a plane missing or only touching the sheet, a ruling in the plane, a sheet folded through
itself, ...).  The default run draws a few dozen sheets; ``-m slow`` draws thousands (scaled by
``NURBSFOLD_SLOW_SCALE``).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from nurbsfold import DevelopablePatch, FoldedModel
from nurbsfold.errors import NurbsfoldError
from nurbsfold.methods.mirror import mirror_fold, require_no_collisions
from nurbsfold.geometry.nurbs import split_curve
from test_properties import check_step, clear_error, default, model_accuracy, point, slow, space_curves

BOUND = 1e-12


@st.composite
def sheets(draw):
    """A random sheet: one developable patch, or a cylinder split in two patches at a ruling."""
    kind = draw(st.sampled_from(["cylinder", "cone", "tangent", "joined"]))
    curve = draw(space_curves(rational=kind != "tangent"))
    if kind == "tangent":
        start, length = draw(st.floats(0.05, 1.0)), draw(st.floats(0.05, 1.5))
        return kind, lambda: [DevelopablePatch.tangent_developable(curve, start, start + length)]
    if kind == "cone":
        apex, reach = draw(point), draw(st.floats(0.1, 0.9))
        return kind, lambda: [DevelopablePatch.cone(curve, apex, reach)]
    direction = draw(point)
    if kind == "cylinder":
        return kind, lambda: [DevelopablePatch.cylinder(curve, direction)]
    at = draw(st.floats(0.2, 0.8))
    return kind, lambda: [DevelopablePatch.cylinder(c, direction) for c in split_curve(curve, at)]


@st.composite
def planes(draw):
    """1-3 planes: each through a point of the sheet (panel, u, s drawn) with a random normal."""
    count = draw(st.integers(1, 3))
    return [(draw(st.integers(0, 50)), draw(st.floats(0.05, 0.95)), draw(st.floats(0.05, 0.95)),
             draw(st.tuples(*[st.floats(-1, 1)] * 3))) for _ in range(count)]


def check_crease_planes(model) -> float:
    """Largest distance / size of a crease from the plane that made it, and of the crease NURBS from
    the patch at v*(u)."""
    size, worst = model.size, 0.0
    for crease in model.creases:
        cut = crease.cut
        u = np.linspace(*crease.domain, 65)
        made = cut.motion(cut.curve3d(u))
        worst = max(worst, float(np.abs((made - cut.origin) @ cut.normal).max()) / size,
                    float(np.abs(made - cut.motion(crease.patch.points(u, cut(u)))).max()) / size)
    return worst


def check_mirror(sheet, chosen, tmp_path) -> None:
    kind, build = sheet
    try:
        model = FoldedModel.from_patches(build())
    except NurbsfoldError as exc:
        clear_error(exc)
        return
    try:
        for panel_index, u, s, normal in chosen:
            if np.linalg.norm(normal) < 1e-3:
                normal = (0.0, 0.0, 1.0)
            panel = model.panels[panel_index % len(model.panels)]
            u0, u1 = panel.domain
            origin = panel.points3d([u0 + u * (u1 - u0)], [s])[0]
            model = mirror_fold(model, [(origin, normal)], check_collisions=False)
        require_no_collisions(model, f"folded by {len(chosen)} random planes")
    except NurbsfoldError as exc:
        clear_error(exc)
        return
    event(f"built: {kind}, {len(chosen)} planes, {len(model.panels)} panels")
    strain, gap = model_accuracy(model)
    planarity = check_crease_planes(model)
    # tangent developables are measured with their closed-form derivatives too (differences of the
    # development measured up to 8.2e-12 on a slow-run draw: the gauge's rounding)
    assert strain <= BOUND and gap <= BOUND and planarity <= BOUND, (kind, strain, gap, planarity)
    for panel in model.panels:
        uu = np.linspace(*panel.domain, 33)
        width = panel.v(uu, np.ones_like(uu)) - panel.v(uu, np.zeros_like(uu))
        assert width.min() >= -1e-12, f"{panel.name}: bounds cross ({width.min():.3g})"
    check_step(model.shell(), tmp_path / "c.step", len(model.panels))


@default(20)
@given(sheet=sheets(), chosen=planes())
def test_random_sheets_random_planes(tmp_path, sheet, chosen):
    check_mirror(sheet, chosen, tmp_path)


@pytest.mark.slow
@slow(2000)
@given(sheet=sheets(), chosen=planes())
def test_random_sheets_random_planes_slow(tmp_path, sheet, chosen):
    check_mirror(sheet, chosen, tmp_path)
