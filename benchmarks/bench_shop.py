"""Shop files of the tripod (b): cutter-safe curves, crease tooling and the shop report.

Prints each figure beside its target and a baseline measured in the same run: writing the DXF
with exact splines (what every run writes).  Run: ``python benchmarks/bench_shop.py [--quick]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from nurbsfold.designs.tripod import TripodParameters, build_tripod
from nurbsfold.export.cutter_curves import cutter_drawing
from nurbsfold.export.dxf import write_dxf
from nurbsfold.export.origami_svg import write_origami_svg
from nurbsfold.export.shop import ShopOptions, shop_report
from nurbsfold.export.tooling import Tooling, apply_tooling


def _time(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(quick: bool = False) -> None:
    repeat = 1 if quick else 3
    pattern = build_tripod("straight", TripodParameters()).model.flat_pattern()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        base = _time(lambda: write_dxf(pattern, out / "s.dxf", deterministic=True), repeat)
        print(f"baseline: DXF with exact splines               {base:7.2f} s")
        rows = [
            ("DXF, biarcs within 0.01 mm", lambda: write_dxf(pattern, out / "a.dxf", curves="arcs"), 5.0),
            ("DXF, polylines within 0.01 mm", lambda: write_dxf(pattern, out / "p.dxf", curves="polyline"), 5.0),
            ("biarcs within 0.001 mm (no file)", lambda: cutter_drawing(pattern, "arcs", 0.001), 5.0),
            ("perforate every crease (3 + 1 mm)",
             lambda: apply_tooling(pattern, Tooling(mountain="perforate", valley="perforate")), 5.0),
            ("origami-simulator SVG", lambda: write_origami_svg(pattern, out / "o.svg"), 5.0),
            ("shop report", lambda: shop_report(pattern, apply_tooling(pattern, Tooling()), ShopOptions()), 5.0),
        ]
        for label, fn, target in rows:
            t = _time(fn, repeat)
            print(f"{label:46s} {t:7.2f} s   target < {target:.0f} s   ({t / base:.1f} x baseline)")
        arcs = sum(len(p.bulges) for lay, _, p in cutter_drawing(pattern, "arcs", 0.01).items
                   if lay in ("MOUNTAIN", "VALLEY"))
        print(f"arcs on the 9 creases at 0.01 mm: {arcs}")


if __name__ == "__main__":
    main("--quick" in sys.argv)
