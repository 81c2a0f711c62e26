"""An independent SVG reader for the tests: svgelements parses the document (no nurbsfold import).

svgelements resolves the ``width``/``height`` units and the ``viewBox`` itself; at ``ppi=25.4``
one of its pixels is one millimetre (to its own unit conversion, about 5e-7), so the shapes come
back in mm, y pointing down as in every SVG viewer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from svgelements import SVG, Group, Move, Polyline, Shape


@dataclass
class SvgFile:
    """The drawing as svgelements reads it."""

    width: float          # mm
    height: float         # mm
    layers: dict          # group id -> list of shapes (svgelements Path / Polyline)


def read_svg(path) -> SvgFile:
    """Read an SVG whose top-level groups are layers of paths and polylines."""
    svg = SVG.parse(str(path), ppi=25.4)
    layers = {g.id: [s for s in g if isinstance(s, Shape)] for g in svg if isinstance(g, Group)}
    return SvgFile(float(svg.width), float(svg.height), layers)


def shape_points(shape, per_segment: int = 64) -> np.ndarray:
    """Dense points along a shape: a polyline's own points; ``per_segment`` points on every
    segment of a path (each segment sampled on its own parameter, so its ends are kept)."""
    if isinstance(shape, Polyline):
        return np.array([(p.x, p.y) for p in shape.points], dtype=float)
    t = np.linspace(0.0, 1.0, per_segment + 1)
    pieces = [np.asarray(seg.npoint(t), dtype=float)[(1 if k else 0):]
              for k, seg in enumerate(s for s in shape if not isinstance(s, Move))]
    return np.concatenate(pieces)


def shape_length(shape) -> float:
    """The shape's arc length, mm (svgelements' own integration)."""
    return float(shape.length(error=1e-12))
