"""Method (b) on a face of one's own: an extruded spline made in build123d, a cone generated
across a crease given by fractions of the face's ranges, with ``nurbsfold construct``.

Writes ``spline_face.step`` (the face, as build123d exports it; ``examples/spline_face.step`` is
this file, for the README's command) and the seven outputs of the step, ``spline_cone.*``, into
the folder given on the command line (default ``out``), and checks the result: a cone, isometric to rounding.

    python examples/spline_construct.py OUT_DIR
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

#: The spline's points (mm) and the extrusion (mm): the face of the README.
SPLINE = [(0, 0, 0), (40, 25, 0), (80, -10, 0), (125, 10, 0)]
EXTRUDE = (0, 0, 40)
#: The crease through a tenth and nine tenths of the way along U, half-way up the rulings.
COMMAND = ["--fractions", "--through", "0.1,0.5", "--through", "0.9,0.5", "--apex", "-60,140,160",
           "--name", "spline_cone"]


def write_face(path: Path) -> Path:
    """The extruded spline face as a STEP file, made the way a build123d user makes it."""
    from build123d import Face, Spline, export_step

    export_step(Face.extrude(Spline(*SPLINE), EXTRUDE), str(path))
    return path


def main(out_dir="out") -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    step = write_face(out / "spline_face.step")
    subprocess.run([sys.executable, "-m", "nurbsfold", "construct", str(step), *COMMAND, "-o", str(out), "-q"],
                   check=True)
    report = json.loads((out / "spline_cone.json").read_text())
    construction, m = report["construction"], report["metrics"]
    assert construction["generated_kind"] == "cone", construction
    assert construction["isometry_error"] <= 1e-10 and m["isometry"] <= 1e-10, (construction, m)
    assert report["model"]["creases"] == 1 and m["developability"] <= 1e-10, report["model"]
    return report


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
