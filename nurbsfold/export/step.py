"""STEP output: the folded sheet as a solid of given thickness, and its mid-surface shell.

build123d's ``thicken`` fails on creased shells (DESIGN.md 3); :func:`nurbsfold._occ.thicken`
offsets with ``BRepOffset_MakeOffset`` (skin mode, arc joins) and checks the result with BRepCheck
before anything is written.  The whole sewn shell is thickened into one solid where OCCT manages
it; otherwise every panel is thickened on its own and the solids fused where OCCT can, else
written as a compound of per-panel solids.  The solid lies on the sheet's normal side (+z of the
flat pattern); a negative thickness puts it on the other side.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _occ
from ..errors import ExportError, InputError


@dataclass
class SheetSolid:
    """The thickened sheet: ``shape`` to write, how it was made, and its volume."""

    shape: object
    how: str          # "one solid", "fused panels" or "per-panel solids"
    volume: float
    solids: int


def sheet_solid(model, thickness: float, shell=None) -> SheetSolid:
    """Thicken ``model``'s sheet (its sewn ``shell`` when given) into a valid solid."""
    if not (isinstance(thickness, (int, float)) and thickness == thickness) or thickness == 0:
        raise InputError(f"thickness: must be a non-zero number of mm, got {thickness!r}")
    shell = shell if shell is not None else model.shell()
    try:
        solid = _occ.thicken(shell, thickness)
        return SheetSolid(solid, "one solid", _occ.volume(solid), 1)
    except ExportError:
        pass
    parts = []
    for panel, face in zip(model.panels, model.faces()):
        try:
            parts.append(_occ.thicken(face, thickness))
        except ExportError as exc:
            raise ExportError(f"thicken: panel {panel.name!r}: {exc}") from None
    fused = _occ.fuse(parts)
    if fused is not None:
        return SheetSolid(fused, "fused panels", _occ.volume(fused), 1)
    compound = _occ.compound(parts)
    return SheetSolid(compound, "per-panel solids", sum(_occ.volume(p) for p in parts), len(parts))


def write_step_solid(model, path, thickness: float, shell=None) -> SheetSolid:
    """Write the thickened sheet to ``path`` (checked, atomic) and describe what was written."""
    result = sheet_solid(model, thickness, shell)
    _occ.write_step(result.shape, path)
    return result


def write_step_surface(model, path, shell=None):
    """Write the folded mid-surface (one sewn shell of exact B-spline faces) to ``path``."""
    shell = shell if shell is not None else model.shell()
    _occ.write_step(shell, path)
    return shell
