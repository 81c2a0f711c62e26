"""A reader of crease-pattern SVGs by Origami Simulator's import rules (no nurbsfold import).

Origami Simulator takes straight segments only: ``<line>``, ``<polyline>``, ``<polygon>`` and
``<path>`` elements whose data use the commands M, L, H, V and Z (absolute or relative); any
other path command makes the element unusable (the simulator has no curves).  A segment is typed
by its stroke colour: black border, red mountain, blue valley, yellow facet (triangulation),
green cut, magenta undriven crease; any other colour is a "bad colour" and ignored.  The target
fold angle of a mountain or valley is its stroke-opacity x 180 degrees (1 when absent).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

COLOURS = {"#000000": "border", "#ff0000": "mountain", "#0000ff": "valley", "#ffff00": "facet",
           "#00ff00": "cut", "#ff00ff": "undriven"}
_TOKEN = re.compile(r"[A-Za-z]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


@dataclass
class Segment:
    kind: str
    a: np.ndarray
    b: np.ndarray
    angle_deg: float


@dataclass
class CreasePattern:
    segments: list = field(default_factory=list)
    rejected: list = field(default_factory=list)     # (reason, element tag)

    def of(self, kind: str) -> list:
        return [s for s in self.segments if s.kind == kind]


def _polyline_of_path(d: str) -> list[list[np.ndarray]] | None:
    tokens = _TOKEN.findall(d)
    runs, cur, start, cmd, i = [], None, None, None, 0
    while i < len(tokens):
        t = tokens[i]
        if t.isalpha():
            cmd = t
            i += 1
            if cmd in "Zz":
                if cur is not None:
                    cur.append(start.copy())
                    runs.append(cur)
                    cur = None
                continue
            if cmd not in "MmLlHhVv":
                return None
            continue
        last = cur[-1] if cur else (runs[-1][-1] if runs else np.zeros(2))
        rel = cmd.islower()
        if cmd in "Mm":
            p = np.array([float(tokens[i]), float(tokens[i + 1])]) + (last if rel and runs else 0)
            i += 2
            if cur is not None:
                runs.append(cur)
            cur, start = [p], p
            cmd = "l" if rel else "L"
        elif cmd in "Ll":
            p = np.array([float(tokens[i]), float(tokens[i + 1])]) + (last if rel else 0)
            i += 2
            cur.append(p)
        elif cmd in "Hh":
            x = float(tokens[i]) + (last[0] if rel else 0)
            i += 1
            cur.append(np.array([x, last[1]]))
        else:
            y = float(tokens[i]) + (last[1] if rel else 0)
            i += 1
            cur.append(np.array([last[0], y]))
    if cur is not None:
        runs.append(cur)
    return runs


def read_crease_pattern(path) -> CreasePattern:
    """The segments of an SVG by the simulator's rules; y is flipped back to point up."""
    out = CreasePattern()
    for el in ET.parse(path).getroot().iter():
        tag = el.tag.split("}")[-1]
        if tag not in ("path", "line", "polyline", "polygon"):
            continue
        stroke = (el.get("stroke") or "").lower()
        kind = COLOURS.get(stroke)
        if kind is None:
            out.rejected.append(("bad colour", tag))
            continue
        if tag == "path":
            runs = _polyline_of_path(el.get("d", ""))
            if runs is None:
                out.rejected.append(("curve command", tag))
                continue
        else:
            out.rejected.append(("not a path", tag))
            continue
        opacity = float(el.get("stroke-opacity", "1"))
        for run in runs:
            pts = np.array(run) * [1.0, -1.0]
            for a, b in zip(pts[:-1], pts[1:]):
                out.segments.append(Segment(kind, a, b, 180.0 * opacity))
    return out
