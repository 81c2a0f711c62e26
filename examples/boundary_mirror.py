"""Method (c) in general position from the command line: a generalised cylinder (a cubic
directrix, rulings 100 mm long, written to STEP as another CAD tool would hand it over) folded by
a plane across every ruling (its top turned down) and a second plane nearly along the rulings,
which enters through the bottom boundary curve, crosses the first crease and leaves through the
end ruling of the turned-down part: ``nurbsfold mirror`` splits the panels where the crease meets
their bounds, and the two creases meet at a vertex of the pattern.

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
PLANES = ["0,0,80,0.25,0.35,1", "24,11.52,50,-0.3861,-0.9225,0.12"]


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
    # crease 1 in three pieces (crease 2 crosses it), crease 2 on both sides of crease 1
    assert sorted({n.split(" on ")[0] for n in names}) == ["crease 1", "crease 2"], names
    assert report["model"]["creases"] == 5, report["model"]
    assert m["isometry"] <= 1e-12 and m["crease_gap"] <= 1e-12 and m["developability"] <= 1e-10, m
    assert all(c["planarity"] <= 1e-12 for c in m["creases"]), m["creases"]
    return report


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
