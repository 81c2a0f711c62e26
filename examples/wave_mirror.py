"""Method (c) from the command line: build the wave sheet (a STEP file, as another CAD tool would
hand it over) and fold it by two mirror planes with ``nurbsfold mirror``, writing every output.

    python examples/wave_mirror.py OUT_DIR
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wave_sheet  # noqa: E402

PLANES = ["0,0,90,0,0.8,1", "0,0,30,0,-0.5,-1"]


def main(out_dir="out") -> dict:
    out = Path(out_dir)
    step = wave_sheet.main(out)
    cmd = [sys.executable, "-m", "nurbsfold", "mirror", str(step), "-o", str(out), "--thickness", "1.5"]
    for plane in PLANES:
        cmd += ["--plane", plane]
    subprocess.run(cmd, check=True)
    report = json.loads((out / "wave.json").read_text())
    m = report["metrics"]
    assert report["model"]["creases"] == 4, report["model"]   # two planes across two faces
    assert m["isometry"] <= 1e-10 and m["developability"] <= 1e-10 and m["g1"] <= 1e-9, m
    assert all(c["planarity"] <= 1e-12 for c in m["creases"]), m["creases"]
    assert report["solid"]["volume_mm3"] > 0
    return report


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
