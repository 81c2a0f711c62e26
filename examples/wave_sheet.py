"""A developable sheet to fold: a wavy generalised cylinder continued, G1, by a flat panel.

Writes ``wave.step`` (two B-spline faces sharing a ruling, as another CAD tool would hand them
over) into the folder given on the command line (default: the current folder), and checks that
nurbsfold reads it back as a cylinder and a plane joined smoothly.

    python examples/wave_sheet.py OUT_DIR
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from nurbsfold import DevelopablePatch, NurbsCurve, _occ
from nurbsfold.sheet.io import read_sheet

HEIGHT = 120.0   # mm, length of the rulings
FLAT = 60.0      # mm, width of the flat continuation


def wave_patches() -> list[DevelopablePatch]:
    """The wavy cylinder and the flat panel that continues it tangentially."""
    poles = np.array([[0, 0, 0], [40, 35, 0], [90, -30, 0], [140, 30, 0], [180, -10, 0], [210, 0, 0]], float)
    knots = [0, 0, 0, 0, 1 / 3, 2 / 3, 1, 1, 1, 1]
    directrix = NurbsCurve(3, knots, poles)
    wave = DevelopablePatch.cylinder(directrix, [0, 0, HEIGHT], name="wave")
    end, tangent = directrix.derivatives([1.0], 1)
    t = tangent[0] / np.linalg.norm(tangent[0])
    edge = NurbsCurve.line(end[0], end[0] + FLAT * t)
    flat = DevelopablePatch.ruled(edge, edge.with_poles(edge.poles + [0, 0, HEIGHT]), name="flat")
    return [wave, flat]


def write_sheet(out_dir) -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "wave.step"
    shell = _occ.sew([p.to_face() for p in wave_patches()])
    _occ.write_step(shell, path)
    return path


def main(out_dir=".") -> Path:
    path = write_sheet(out_dir)
    sheet = read_sheet(path)
    kinds = sorted(p.kind for p in sheet.patches)
    assert kinds == ["cylinder", "plane"], kinds
    assert len(sheet.seams) == 1, "the two faces must share their ruling"
    m = sheet.metrics()
    assert m.isometry <= 1e-10 and m.developability <= 1e-10 and m.g1 <= 1e-9, m
    print(f"wrote {path}: {kinds}, isometry {m.isometry:.1e}, G1 {m.g1:.1e} rad")
    return path


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
