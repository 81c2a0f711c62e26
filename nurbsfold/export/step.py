"""STEP output: the folded sheet as a solid of given thickness, and its mid-surface shell.

Any model of the :class:`~nurbsfold.sheet.protocol.SheetModel` protocol builds its own solid
(:meth:`~nurbsfold.sheet.protocol.SheetModel.solid`): a smooth model thickens every panel from its
own ruled geometry (:mod:`nurbsfold.sheet.solid`: build123d's ``thicken`` fails on creased shells,
and OCCT's ``BRepOffset_MakeOffset`` cannot offset a cone up to its apex), a mesh model extrudes
every face into a prism (:mod:`nurbsfold.meshes.brep`).  Each solid is checked with BRepCheck; the
file is written atomically.  The solid lies on the sheet's normal side (+z of the flat pattern); a
negative thickness puts it on the other side.
"""

from __future__ import annotations

from .. import _occ
from ..sheet.solid import SheetSolid, check_thickness, sheet_solid

__all__ = ["SheetSolid", "check_thickness", "sheet_solid", "write_step_solid", "write_step_surface"]


def write_step_solid(model, path, thickness: float, *, fuse: bool = False) -> SheetSolid:
    """Write the thickened sheet of ``model`` to ``path`` (checked, atomic) and describe what was
    written.  A solid whose parts were checked as they were built (``SheetSolid.checked``) is not
    checked again."""
    result = model.solid(thickness, fuse=fuse)
    _occ.write_step(result.shape, path, check=not result.checked)
    return result


def write_step_surface(model, path, shell=None):
    """Write the folded mid-surface (one sewn shell of the model's faces) to ``path``."""
    shell = shell if shell is not None else model.shell()
    _occ.write_step(shell, path)
    return shell
