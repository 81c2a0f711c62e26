"""Method (c) in general position from the command line: a generalised cylinder (a cubic
directrix, rulings 100 mm long, written to STEP as another CAD tool would hand it over) folded by
a plane across every ruling (its top turned down) and a second plane nearly along the rulings,
which meets the wall in two separate creases: an arch that enters and leaves through the bottom
boundary curve, and one from the bottom boundary to the end ruling.  ``nurbsfold mirror`` splits
the panels at the rulings where the creases meet the boundary (and the first crease with them).

    python examples/boundary_mirror.py OUT_DIR
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from nurbsfold import DevelopablePatch, NurbsCurve, _occ

RULING = 100.0   # mm
PLANES = ["0,0,80,0.25,0.35,1", "18,10.71,40,-0.118,-0.993,0.2"]


def wall() -> DevelopablePatch:
    """The generalised cylinder over a cubic Bézier directrix in the ground plane."""
    directrix = NurbsCurve(3, [0, 0, 0, 0, 1, 1, 1, 1], np.array([[0, 0, 0], [40, 40, 0], [80, -40, 0], [120, 0, 0.0]]))
    return DevelopablePatch.cylinder(directrix, [0, 0, RULING], name="wall")


def write_sheet(out_dir) -> Path:
    """The sheet as ``OUT_DIR/sheet/wall.step`` (apart from the outputs, which take its name)."""
    out = Path(out_dir) / "sheet"
    out.mkdir(parents=True, exist_ok=True)
    path = out / "wall.step"
    _occ.write_step(wall().to_face(), path)
    return path


def main(out_dir="out") -> dict:
    out = Path(out_dir)
    step = write_sheet(out)
    cmd = [sys.executable, "-m", "nurbsfold", "mirror", str(step), "-o", str(out)]
    for plane in PLANES:
        cmd += ["--plane", plane]
    subprocess.run(cmd, check=True)
    report = json.loads((out / "wall.json").read_text())
    m = report["metrics"]
    names = [c["name"] for c in m["creases"]]
    # crease 1 split at the three rulings where the two separate creases of plane 2 meet the boundary
    assert sorted(n.split(" on ")[0] for n in names) == ["crease 1"] * 4 + ["crease 2.1", "crease 2.2"], names
    assert report["model"]["panels"] == 10, report["model"]
    assert m["isometry"] <= 1e-12 and m["crease_gap"] <= 1e-12 and m["developability"] <= 1e-10, m
    assert all(c["planarity"] <= 1e-12 for c in m["creases"]), m["creases"]
    return report


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
