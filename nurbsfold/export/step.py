"""STEP output: the folded sheet as a solid of given thickness, and its mid-surface shell.

Any model of the :class:`~nurbsfold.sheet.protocol.SheetModel` protocol builds its own solid
(:meth:`~nurbsfold.sheet.protocol.SheetModel.solid`): a smooth model thickens every panel from its
own ruled geometry (:mod:`nurbsfold.sheet.solid`: build123d's ``thicken`` fails on creased shells,
and OCCT's ``BRepOffset_MakeOffset`` cannot offset a cone up to its apex), a mesh model extrudes
every face into a prism (:mod:`nurbsfold.meshes.brep`).  Each solid is checked with BRepCheck; the
file is written atomically.  The solid lies on the sheet's normal side (+z of the flat pattern); a
negative thickness puts it on the other side.

Given the model's ``name``, a model whose solid is one part per panel is written as a STEP
assembly named after it, each panel a component named ``NAME/panel K (KIND)`` (K counted from 1,
KIND the patch kind) and coloured by its kind (:data:`KIND_COLOURS`), through OCCT's XCAF
document (:mod:`nurbsfold._occ.xcaf`).
"""

from __future__ import annotations

from .. import _occ
from ..sheet.solid import SheetSolid, sheet_solid
from ..sheet.thickness import check_thickness

#: Surface colour (r, g, b in [0, 1]) of a panel in the STEP assembly, by its patch kind.
KIND_COLOURS = {"plane": (0.80, 0.80, 0.80), "cylinder": (0.35, 0.55, 0.85), "cone": (0.95, 0.60, 0.25),
                "tangent": (0.40, 0.75, 0.40), "general": (0.70, 0.50, 0.80)}
_OTHER = (0.60, 0.60, 0.60)

__all__ = ["KIND_COLOURS", "SheetSolid", "check_thickness", "part_names", "sheet_solid", "write_step_solid",
           "write_step_surface"]


def part_names(model, name: str) -> list[str]:
    """The STEP names of ``model``'s panels: ``NAME/panel K (KIND)``, K from 1."""
    return [f"{name}/panel {k + 1} ({kind})" for k, kind in enumerate(model.panel_kinds)]


def write_step_solid(model, path, thickness: float, *, fuse: bool = False, name: str | None = None,
                     offset="mid") -> SheetSolid:
    """Write the thickened sheet of ``model`` to ``path`` (checked, atomic) and describe what was
    written.  A solid whose parts were checked as they were built (``SheetSolid.checked``) is not
    checked again.  With ``name``, a solid of one part per panel is written as an assembly of
    named and coloured panels (see the module text)."""
    result = model.solid(thickness, fuse=fuse, offset=offset, occ=True)
    parts = result.parts
    if name is None or parts is None or len(parts) != len(model.panel_kinds):
        _occ.write_step(result.shape, path, check=not result.checked)
        return result
    colours = [KIND_COLOURS.get(kind, _OTHER) for kind in model.panel_kinds]
    _occ.write_step_assembly(list(zip(parts, part_names(model, name), colours)), name, path,
                             check=not result.checked)
    return result


def write_step_surface(model, path, shell=None):
    """Write the folded mid-surface (one sewn shell of the model's faces) to ``path``."""
    shell = shell if shell is not None else model.shell(occ=True)
    _occ.write_step(shell, path)
    return shell
