"""STEP output: the folded sheet as a solid of given thickness, and its mid-surface shell.

build123d's ``thicken`` fails on creased shells (DESIGN.md 3), and OCCT's ``BRepOffset_MakeOffset``
cannot offset a cone up to its apex (and crashed on the creased tripod shell), so every panel is
thickened from its own ruled geometry (:mod:`nurbsfold.export.thick`), checked with BRepCheck, and
the panel solids are written together — or, on request, fused into one solid where OCCT's boolean
manages it.  The solid lies on the
sheet's normal side (+z of the flat pattern); a negative thickness puts it on the other side.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _occ
from ..errors import InputError
from .thick import panel_solid


@dataclass
class SheetSolid:
    """The thickened sheet: ``shape`` to write, how it was made, and its volume."""

    shape: object
    how: str          # "one solid" (the panel solids fused) or "per-panel solids"
    volume: float
    solids: int


def check_thickness(thickness) -> None:
    """Raise :class:`InputError` unless ``thickness`` is a non-zero number of mm (not NaN)."""
    if not (isinstance(thickness, (int, float)) and thickness == thickness) or thickness == 0:
        raise InputError(f"thickness: must be a non-zero number of mm, got {thickness!r}")


def sheet_solid(model, thickness: float, *, fuse: bool = False) -> SheetSolid:
    """Thicken ``model``'s sheet into valid solids, one per panel (:func:`panel_solid`), written
    as one compound; with ``fuse=True`` they are fused into one solid where OCCT's boolean manages
    it (which takes minutes on a model like the tripod: 18 panels, 300 s here)."""
    check_thickness(thickness)
    parts = [panel_solid(panel, thickness) for panel in model.panels]
    fused = _occ.fuse(parts) if fuse else None
    if fused is not None:
        return SheetSolid(fused, "one solid", _occ.volume(fused), 1)
    compound = _occ.compound(parts)
    return SheetSolid(compound, "per-panel solids", sum(_occ.volume(p) for p in parts), len(parts))


def write_step_solid(model, path, thickness: float, *, fuse: bool = False) -> SheetSolid:
    """Write the thickened sheet to ``path`` (checked, atomic) and describe what was written."""
    result = sheet_solid(model, thickness, fuse=fuse)
    _occ.write_step(result.shape, path)
    return result


def write_step_surface(model, path, shell=None):
    """Write the folded mid-surface (one sewn shell of exact B-spline faces) to ``path``."""
    shell = shell if shell is not None else model.shell()
    _occ.write_step(shell, path)
    return shell
