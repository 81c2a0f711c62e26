"""Cones kissing across planar creases, in the spirit of Ron Resch's *Yellow Cones Kissing*.

The sheet is a band of two oblique circular cones joined G1 along a shared ruling: over an S of two
circular arcs, one cone narrows upwards (apex above the joint), the other widens (apex below it),
so the band is a cone on each side of the joint.  Two tilted mirror planes (method c) turn its top
and bottom edges forward: every plane makes one crease on each cone (four planar creases, conics),
and the reflected cone flaps lean towards each other until their edges all but touch ("kiss").

In the flat pattern the rulings run straight across every crease (Fuchs–Tabachnikov): a mirror
crease is planar exactly when the rulings on its two sides are collinear in the development.

    python examples/kissing_cones.py OUT_DIR
"""

from __future__ import annotations

import sys

import numpy as np

from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.export.bundle import write_outputs
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel

RADIUS = 60.0        # mm, radius of the two arcs of the S
SWEEP = np.pi / 3    # each arc's angle
APEX = 200.0         # mm, the apices above / below the joint
HEIGHT = 120.0       # mm, the band's height (every ruling runs from z = 0 to z = HEIGHT)
TILT = 25.0          # degrees, the mirror planes' tilt (fold angle 2 * (90 - TILT) where the band faces front)
CREASES = (0.72, 0.28)   # heights of the two planes at the joint, as fractions of HEIGHT
TURN = 30.0          # degrees about z, so that the preview looks at the band's front


def _rz(degrees: float) -> np.ndarray:
    t = np.radians(degrees)
    return np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0.0, 0.0, 1.0]])


def cone_band() -> list[DevelopablePatch]:
    """The two cones of the band, sharing their ruling at the joint (the origin)."""
    turn = _rz(TURN)
    # both arcs end / start at the origin heading along +x: the S is G1 there
    left = NurbsCurve.circular_arc([0, RADIUS, 0], RADIUS, -np.pi / 2 - SWEEP, -np.pi / 2).transformed(turn)
    right = NurbsCurve.circular_arc([0, -RADIUS, 0], RADIUS, -np.pi / 2, -np.pi / 2 + SWEEP,
                                    y_axis=(0, -1, 0)).transformed(turn)
    up, down = np.array([0, 0, APEX]), np.array([0, 0, -APEX])
    narrowing = DevelopablePatch.cone(left, up, HEIGHT / APEX, name="narrowing")
    # the other cone's rulings run away from its apex below the band
    top = right.with_poles(right.poles + HEIGHT / APEX * (right.poles - down))
    widening = DevelopablePatch.ruled(right, top, name="widening")
    return [narrowing, widening]


def mirror_planes() -> list[tuple[np.ndarray, np.ndarray]]:
    """(origin, normal) of the two planes: the top edge and the bottom edge turned forward."""
    turn, t = _rz(TURN), np.radians(TILT)
    upper, lower = CREASES
    return [(np.array([0, 0, upper * HEIGHT]), turn @ [0, np.sin(t), np.cos(t)]),
            (np.array([0, 0, lower * HEIGHT]), turn @ [0, np.sin(t), -np.cos(t)])]


def build_kissing_cones() -> FoldedModel:
    sheet = FoldedModel.from_patches(cone_band(), name="kissing-cones")
    return mirror_fold(sheet, mirror_planes(), name="kissing-cones")


def main(out_dir=".") -> dict:
    model = build_kissing_cones()
    m = model.metrics()
    assert [p.kind for p in model.patches] == ["cone", "cone"], [p.kind for p in model.patches]
    assert len(model.creases) == 4, len(model.creases)
    assert m.isometry <= 1e-12 and m.developability <= 1e-12, m
    planarity = max(c["planarity"] for c in m.creases)
    assert planarity <= 1e-12, planarity
    misalignment = max(c["ruling_angle_rad"] for c in m.creases)
    assert misalignment <= 1e-12, misalignment
    report = write_outputs(model, out_dir, "kissing-cones", thickness=0.5, method="c",
                           parameters={"radius": RADIUS, "sweep_rad": SWEEP, "apex": APEX, "height": HEIGHT,
                                       "tilt_deg": TILT, "creases": list(CREASES)})
    print(f"kissing cones: {len(model.panels)} panels, {len(model.creases)} creases, isometry {m.isometry:.1e}, "
          f"developability {m.developability:.1e}, crease planarity {planarity:.1e}, "
          f"ruling misalignment {misalignment:.1e} rad")
    return report


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
