"""STEP output: the folded sheet as a solid of given thickness, and its mid-surface shell.

build123d's ``thicken`` fails on creased shells (DESIGN.md 3), and OCCT's ``BRepOffset_MakeOffset``
cannot offset a cone up to its apex (and crashed on the creased tripod shell), so every panel is
thickened from its own ruled geometry (:mod:`nurbsfold.export.thick`), checked with BRepCheck, and
the panel solids are written together — or, on request, fused into one solid where OCCT's boolean
manages it.  The solid lies on the
sheet's normal side (+z of the flat pattern); a negative thickness puts it on the other side.

Given the model's ``name``, the solids are written as a STEP assembly named after it, each panel a
component named ``NAME/panel K (KIND)`` (K counted from 1, KIND the patch kind) and coloured by
its kind (:data:`KIND_COLOURS`), through OCCT's XCAF document (:mod:`nurbsfold._occ_xcaf`).
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _occ
from ..errors import InputError
from .thick import panel_solid

#: Surface colour (r, g, b in [0, 1]) of a panel in the STEP assembly, by its patch kind.
KIND_COLOURS = {"plane": (0.80, 0.80, 0.80), "cylinder": (0.35, 0.55, 0.85), "cone": (0.95, 0.60, 0.25),
                "tangent": (0.40, 0.75, 0.40), "general": (0.70, 0.50, 0.80)}
_OTHER = (0.60, 0.60, 0.60)


@dataclass
class SheetSolid:
    """The thickened sheet: ``shape`` to write, how it was made, and its volume."""

    shape: object
    how: str          # "one solid" (the panel solids fused) or "per-panel solids"
    volume: float
    solids: int
    parts: list = None   # the panel solids (None when fused)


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
    return SheetSolid(compound, "per-panel solids", sum(_occ.volume(p) for p in parts), len(parts), parts)


def part_names(model, name: str) -> list[str]:
    """The STEP names of ``model``'s panels: ``NAME/panel K (KIND)``, K from 1."""
    return [f"{name}/panel {k + 1} ({panel.patch.kind})" for k, panel in enumerate(model.panels)]


def write_step_solid(model, path, thickness: float, *, fuse: bool = False, name: str | None = None) -> SheetSolid:
    """Write the thickened sheet to ``path`` (checked, atomic) and describe what was written;
    with ``name``, as an assembly of named and coloured panels (see the module text)."""
    from .. import _occ_xcaf

    result = sheet_solid(model, thickness, fuse=fuse)
    if name is None:
        _occ.write_step(result.shape, path)
    elif result.parts is None:
        _occ_xcaf.write_step_assembly([(result.shape, name, _OTHER)], name, path)
    else:
        colours = [KIND_COLOURS.get(p.patch.kind, _OTHER) for p in model.panels]
        _occ_xcaf.write_step_assembly(list(zip(result.parts, part_names(model, name), colours)), name, path)
    return result


def write_step_surface(model, path, shell=None):
    """Write the folded mid-surface (one sewn shell of exact B-spline faces) to ``path``."""
    shell = shell if shell is not None else model.shell()
    _occ.write_step(shell, path)
    return shell
