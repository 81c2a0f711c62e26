"""The SVG that Origami Simulator imports: polylines in its colours, fold angles as opacity.

Origami Simulator (Ghassaei et al., the web simulator folders use to check a crease pattern)
reads straight segments only and sorts them by stroke colour: black border, red mountain, blue
valley, yellow facet (a hinge that stays flat, here the rulings: they are the lines along which
a developable panel bends), green cut, magenta undriven crease.  The target fold angle of a crease
segment is its ``stroke-opacity`` times 180°.  Here:

* every outline loop is one closed path (``M ... L ... Z``), black;
* every crease is a polyline within ``tolerance`` of the exact crease, with a vertex wherever
  its fold angle has changed by 0.5° since the last, split into pieces over which |ρ| varies by
  at most 1°; each piece is one path, red or blue by the sign of its fold angle, with
  ``stroke-opacity`` = the middle of its |ρ| range / 180° (so within 0.5° of the crease at
  every point of the piece);
* every ruling is a yellow segment.

Each path carries its own ``stroke`` and ``stroke-opacity`` (the simulator does not read styles
inherited from groups); the document is in mm like :mod:`nurbsfold.export.svg`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ExportError
from ..sheet.pattern import FlatPattern
from ..atomic import atomic_write
from .cutter_curves import adaptive_parameters, cutter_drawing, path_bounds
from .svg import _fmt, _xy

#: Origami Simulator's colours by role.
COLOURS = {"border": "#000000", "mountain": "#ff0000", "valley": "#0000ff", "facet": "#ffff00",
           "cut": "#00ff00", "undriven": "#ff00ff"}
_STEP = np.radians(0.5)     # largest change of the fold angle between two vertices
_PIECE = np.radians(1.0)    # largest spread of |fold angle| over one piece


def crease_parameters(curve, fold_angle, tolerance: float) -> np.ndarray:
    """Parameters of the crease polyline: chord error below ``tolerance``, and no more than
    0.5° of fold-angle change between neighbours (intervals halved until so)."""
    u = adaptive_parameters(curve, tolerance)
    for _ in range(40):
        rho = fold_angle(u)
        bad = np.abs(np.diff(rho)) > _STEP
        if not bad.any():
            return u
        u = np.sort(np.r_[u, (u[:-1][bad] + u[1:][bad]) / 2])
    raise ExportError("origami-simulator SVG: a crease's fold angle jumps (no 0.5° sampling found)")


def crease_pieces(u: np.ndarray, rho: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges ``(i, j)`` (vertices i..j) over which |ρ| spreads by at most 1° and ρ keeps
    its sign."""
    pieces, start = [], 0
    a = np.abs(rho)
    for j in range(1, len(u)):
        window = a[start : j + 1]
        flips = np.sign(rho[j]) != np.sign(rho[start]) and rho[j] != 0 and rho[start] != 0
        if window.max() - window.min() > _PIECE or flips:
            pieces.append((start, j - 1 if j - 1 > start else j))
            start = pieces[-1][1]
    if start < len(u) - 1:
        pieces.append((start, len(u) - 1))
    return pieces


def _path(points, colour: str, opacity: float | None = None, closed: bool = False, title: str = "") -> str:
    d = f"M {_xy(points[0])} " + " ".join(f"L {_xy(p)}" for p in points[1:]) + (" Z" if closed else "")
    op = f' stroke-opacity="{opacity:.4f}"' if opacity is not None else ""
    inner = f"<title>{title}</title>" if title else ""
    return f'    <path d="{d}" fill="none" stroke="{colour}"{op} stroke-width="0.25">{inner}</path>'


def origami_svg_text(pattern: FlatPattern, *, tolerance: float = 0.01) -> str:
    """The Origami Simulator SVG of ``pattern`` (its creases must carry their fold angles)."""
    border = cutter_drawing(FlatPattern(pattern.by_layer("OUTLINE")), "polyline", tolerance)
    loops = [p for _, p in border.by_layer("OUTLINE")]
    xmin, ymin, xmax, ymax = path_bounds(loops)
    w, h = xmax - xmin, ymax - ymin
    lines = ['<?xml version="1.0" encoding="UTF-8" standalone="no"?>',
             '<svg xmlns="http://www.w3.org/2000/svg" version="1.1" '
             f'width="{_fmt(w)}mm" height="{_fmt(h)}mm" viewBox="{_fmt(xmin)} {_fmt(-ymax)} {_fmt(w)} {_fmt(h)}">',
             '  <g id="border">']
    lines += [_path(np.r_[p.points] if p.closed else p.points, COLOURS["border"], closed=p.closed)
              for p in loops]
    lines += ["  </g>", '  <g id="creases">']
    for item in (*pattern.by_layer("MOUNTAIN"), *pattern.by_layer("VALLEY")):
        if item.fold_angle is None:
            raise ExportError(f"origami-simulator SVG: crease {item.name!r} has no fold angle")
        u = crease_parameters(item.curve, item.fold_angle, tolerance)
        rho, pts = item.fold_angle(u), item.curve(u)
        for i, j in crease_pieces(u, rho):
            a = np.abs(rho[i : j + 1])
            mean = np.mean(rho[i : j + 1])
            colour = COLOURS["valley"] if mean > 0 else COLOURS["mountain"]
            lines.append(_path(pts[i : j + 1], colour, (a.max() + a.min()) / 2 / np.pi, title=item.name))
    lines += ["  </g>", '  <g id="facets">']
    for item in pattern.by_layer("RULINGS"):
        lines.append(_path(item.curve(np.array(item.curve.domain)), COLOURS["facet"]))
    lines += ["  </g>", "</svg>"]
    return "\n".join(lines) + "\n"


def write_origami_svg(pattern: FlatPattern, path, *, tolerance: float = 0.01) -> Path:
    """Write :func:`origami_svg_text` of ``pattern`` to ``path``, atomically."""
    text = origami_svg_text(pattern, tolerance=tolerance)
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)
