"""The shop options of the 2D files and the report a shop quotes a job by.

:class:`ShopOptions` gathers what :func:`nurbsfold.export.bundle.write_outputs` needs to write
cutter-ready files: the profile (:mod:`~nurbsfold.export.profiles`), the curve mode and
tolerance (:mod:`~nurbsfold.export.cutter_curves`), the DXF version, and the crease tooling
(:mod:`~nurbsfold.export.tooling`).  :func:`shop_report` measures the flat pattern: its size,
sheet area, cut length, crease lengths per mountain / valley / score, perforation count and the
fold-angle range of every crease.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.geometry.nurbs import NurbsCurve
>>> from nurbsfold.sheet.pattern import FlatPattern, PatternCurve
>>> square = NurbsCurve(1, [0, 0, 1, 2, 3, 4, 4], [[0, 0], [40, 0], [40, 30], [0, 30], [0, 0]])
>>> crease = NurbsCurve.line([20.0, 0.0], [20.0, 30.0])
>>> pattern = FlatPattern((PatternCurve(square, "OUTLINE"),
...                        PatternCurve(crease, "VALLEY", "crease 1", lambda u: np.full(len(u), 1.0))))
>>> options = ShopOptions(tooling=Tooling(valley="perforate", cut=4.0, bridge=1.0))
>>> r = shop_report(pattern, options.tooled(pattern), options)
>>> r["flat_size_mm"], r["sheet_area_mm2"], r["perforations"], r["cut_length_mm"]
([40.0, 30.0], 1200.0, 6, 164.0)
>>> {k: round(v, 9) for k, v in r["crease_length_mm"].items()}, r["creases"][0]["fold_angle_deg"]
({'M': 0.0, 'V': 30.0, 'score': 0.0}, [57.29578, 57.29578])
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..sheet.pattern import FlatPattern
from .cutter_curves import cutter_drawing
from .dxf import R12_UNIT_COMMENT, check_options
from .profiles import load_profile
from .tooling import Tooled, Tooling, apply_tooling

_AREA_TOLERANCE = 1e-5      # mm, chord error of the outline polygons the area is taken from


@dataclass(frozen=True)
class ShopOptions:
    """How the 2D files are written for a shop.

    Parameters
    ----------
    profile:
        A built-in profile name, a TOML file or a :class:`~nurbsfold.export.profiles.Profile`.
    curves:
        ``"spline"``, ``"arcs"`` or ``"polyline"``.
    tolerance:
        Largest distance of the exact curves from arcs or polylines, mm.
    dxf_version:
        ``"R2010"`` or ``"R12"``.
    tooling:
        The crease tooling.
    """

    profile: object = "default"
    curves: str = "spline"
    tolerance: float = 0.01
    dxf_version: str = "R2010"
    tooling: Tooling = field(default_factory=Tooling)

    def __post_init__(self):
        check_options(self.curves, self.tolerance, self.dxf_version)
        object.__setattr__(self, "profile", load_profile(self.profile))

    def dxf_options(self) -> dict:
        """Keyword arguments of :func:`nurbsfold.export.dxf.write_dxf`."""
        return {"profile": self.profile, "curves": self.curves, "tolerance": self.tolerance,
                "version": self.dxf_version}

    def tooled(self, pattern: FlatPattern) -> Tooled:
        return apply_tooling(pattern, self.tooling)

    def as_dict(self) -> dict:
        return {"profile": self.profile.name, "curves": self.curves, "tolerance_mm": self.tolerance,
                "dxf_version": self.dxf_version, "tooling": self.tooling.as_dict()}


def _length(items) -> float:
    return float(sum(c.curve.length() for c in items))


def sheet_area(pattern: FlatPattern) -> float:
    """The area of the sheet: outer outline loops minus holes (polygons within 1e-5 mm)."""
    drawing = cutter_drawing(FlatPattern(pattern.by_layer("OUTLINE")), "polyline", _AREA_TOLERANCE)
    total = 0.0
    for _, path in drawing.by_layer("OUTLINE"):
        if path.closed:
            x, y = path.points[:, 0], path.points[:, 1]
            total += 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return total


def fold_angle_range(item, samples: int = 257) -> list[float] | None:
    """``[min, max]`` of |fold angle| along a crease, degrees (None without fold angles)."""
    if item.fold_angle is None:
        return None
    rho = np.abs(item.fold_angle(np.linspace(*item.curve.domain, samples)))
    return [round(float(np.degrees(rho.min())), 5), round(float(np.degrees(rho.max())), 5)]


def shop_report(pattern: FlatPattern, tooled: Tooled, options: ShopOptions) -> dict:
    """The ``shop`` entry of a report (lengths in mm, areas in mm²; the module text lists it)."""
    xmin, ymin, xmax, ymax = pattern.bounds()
    sides = [tooled.front] + ([tooled.back] if tooled.back is not None else [])
    scores = [c for p in sides for c in p.by_layer("SCORE")]
    dashes = tooled.front.by_layer("PERFORATION")
    creases = {"M": 0.0, "V": 0.0}
    per_crease = []
    tools = {c["crease"]: c for c in tooled.creases}
    for layer in ("MOUNTAIN", "VALLEY"):
        for item in pattern.by_layer(layer):
            assignment = item.assignment or layer[0]
            length = item.curve.length()
            creases[assignment] += length
            entry = {"crease": item.name, "assignment": assignment, "length_mm": length,
                     "fold_angle_deg": fold_angle_range(item)}
            if item.name in tools:
                entry.update({k: v for k, v in tools[item.name].items() if k not in entry})
            per_crease.append(entry)
    report = {
        "units": "mm",
        "flat_size_mm": [xmax - xmin, ymax - ymin],
        "bounding_box_area_mm2": (xmax - xmin) * (ymax - ymin),
        "sheet_area_mm2": sheet_area(pattern),
        "cut_length_mm": _length(pattern.by_layer("OUTLINE")) + _length(dashes),
        "outline_length_mm": _length(pattern.by_layer("OUTLINE")),
        "crease_length_mm": {"M": creases["M"], "V": creases["V"], "score": _length(scores)},
        "perforations": len(dashes),
        "perforation_cut_length_mm": _length(dashes),
        "creases": per_crease,
        **options.as_dict(),
    }
    if options.dxf_version == "R12":
        report["dxf_unit_note"] = R12_UNIT_COMMENT
    return report
