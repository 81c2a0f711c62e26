"""A bud-like model in the spirit of the paper's bud-like gallery model: creases with torsion
between cylinders, built by chained constructions of method (b), one end reflected by method (c).

A wavy cylinder ("petal") generates a second cylinder ("sepal") across a crease through two chosen
points; the sepal generates a third ("tip"); a tilted mirror plane turns over the petal's top edge.  The creases
between the cylinders are space curves (they carry torsion: no plane holds them), which only the
constructive method can make; the mirror crease is planar.

    python examples/bud.py OUT_DIR
"""

from __future__ import annotations

import sys

import numpy as np

from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.export.bundle import write_outputs
from nurbsfold.methods.constructive.chain import Step, build_chain
from nurbsfold.methods.constructive.construction import Cylinder
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel


def build_bud() -> FoldedModel:
    directrix = NurbsCurve(3, [0, 0, 0, 0, 0.5, 1, 1, 1, 1],
                           np.array([[0, 0, 0], [30, 25, 0], [70, 30, 0], [110, 10, 0], [140, -15, 0]], float))
    petal = FoldedModel.from_patches([DevelopablePatch.cylinder(directrix, [0, 0, 90.0], name="petal")])
    panels, creases = build_chain(petal.panels[0], [
        Step("sepal", "petal", Cylinder([-0.3, 0.9, 0.6], 50.0), through=((0.1, 0.75), (0.9, 0.55))),
        Step("tip", "sepal", Cylinder([0.6, 0.0, -1.0], 40.0), through=((0.1, 0.5), (0.9, 0.35))),
    ])
    chain = FoldedModel(panels, creases, name="bud")
    # the petal's top edge, above the crease, is turned over by a tilted plane (method c)
    return mirror_fold(chain, [([0.0, 0.0, 85.0], [0.0, 0.2, 1.0])], only=["petal"], name="bud")


def main(out_dir=".") -> dict:
    model = build_bud()
    m = model.metrics()
    assert m.isometry <= 1e-9 and m.developability <= 1e-9 and m.crease_gap <= 1e-9, m
    planarity = sorted(c["planarity"] for c in m.creases)
    assert planarity[-1] > 1e-4, "the constructive creases should carry torsion (be non-planar)"
    assert planarity[0] <= 1e-12, "the mirror crease is planar"
    report = write_outputs(model, out_dir, "bud", thickness=0.5, method="b + c")
    print(f"bud: {len(model.panels)} panels, {len(model.creases)} creases, isometry {m.isometry:.1e}, "
          f"crease planarity {planarity[0]:.1e} .. {planarity[-1]:.1e}")
    return report


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
