"""Tangent developables folded along planar creases, in the spirit of Foschi's *Taijitu*.

The edge of regression is a helix-like space curve (a quintic Bézier fitted to half a turn of a
helix: no inflection, so its tangent surface does not fold back on itself).  Each sheet is a strip
of its tangent lines, beginning a little off the edge of regression; a mirror plane fitted across
the middle of the strip (method c) turns the outer half of every tangent line back, so the sheet
curls like one half of the yin-yang — and its twin, turned half a turn about the axis, is the
other half (two sheets, cut side by side from one pattern).  The tangent developable has an exact closed-form development
(the edge of regression develops to the plane curve with the same curvature), and the mirror crease
is planar, so the rulings run straight across it in the flat pattern.

    python examples/taijitu.py OUT_DIR
"""

from __future__ import annotations

import sys

import numpy as np

from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.export.bundle import write_outputs
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel

RADIUS = 40.0        # mm, radius of the helix
RISE = 40.0          # mm, its rise over half a turn
START, STOP = 0.1, 0.9   # the strip along each tangent, in units of the curve's parameter speed
CREASE = 0.45        # where the mirror plane crosses the tangents, same units


def edge_of_regression() -> NurbsCurve:
    """Half a turn of a helix, as one polynomial quintic span (u in [0, 1])."""
    t = np.linspace(0.0, 1.0, 41)
    angle = -np.pi / 2 + np.pi * t
    points = np.stack([RADIUS * np.cos(angle), RADIUS * np.sin(angle), RISE * t], axis=1)
    return NurbsCurve.interpolate(t, points, 5, knots=[0.0] * 6 + [1.0] * 6)


def tangent_strip(name: str = "yin") -> DevelopablePatch:
    return DevelopablePatch.tangent_developable(edge_of_regression(), START, STOP, name=name)


HALF_TURN = np.diag([-1.0, -1.0, 1.0])      # about the z axis: the yin-yang's point symmetry


def mirror_plane(patch: DevelopablePatch) -> tuple[np.ndarray, np.ndarray]:
    """The plane fitted (least squares) to the strip's points at CREASE along every tangent; its
    normal points to the outer end of the tangents (the side that is reflected)."""
    u = np.linspace(*patch.domain, 101)
    points = patch.points(u, np.full_like(u, (CREASE - START) / (STOP - START)))
    origin = points.mean(axis=0)
    normal = np.linalg.svd(points - origin)[2][2]
    ruling = patch.rulings([np.mean(patch.domain)])[1][0][0]
    return origin, normal * np.sign(normal @ ruling)


def build_taijitu() -> FoldedModel:
    yin = tangent_strip("yin")
    yang = yin.transformed(HALF_TURN, name="yang")
    model = FoldedModel.from_patches([yin, yang], name="taijitu")
    for patch in (yin, yang):
        model = mirror_fold(model, [mirror_plane(patch)], only=[patch.name], name="taijitu")
    return model


def main(out_dir=".") -> dict:
    model = build_taijitu()
    m = model.metrics()
    assert [p.kind for p in model.patches] == ["tangent", "tangent"], [p.kind for p in model.patches]
    assert len(model.creases) == 2
    assert m.isometry <= 1e-12 and m.developability <= 1e-12, m
    planarity = max(c["planarity"] for c in m.creases)
    assert planarity <= 1e-12, planarity
    misalignment = max(c["ruling_angle_rad"] for c in m.creases)
    assert misalignment <= 1e-12, misalignment
    report = write_outputs(model, out_dir, "taijitu", thickness=0.5, method="c",
                           parameters={"radius": RADIUS, "rise": RISE, "start": START, "stop": STOP,
                                       "crease": CREASE})
    print(f"taijitu: {len(model.panels)} panels, {len(model.creases)} creases, isometry {m.isometry:.1e}, "
          f"developability {m.developability:.1e}, crease planarity {planarity:.1e}, "
          f"ruling misalignment {misalignment:.1e} rad")
    return report


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
