"""Reading sheets from files: developable faces of a STEP file become a :class:`FoldedModel`."""

from __future__ import annotations

from . import _occ
from .errors import NurbsfoldError
from .model import FoldedModel
from .patch import DevelopablePatch
from .tolerances import DEFAULT, Tolerance


def read_patches(path, tolerance: Tolerance = DEFAULT) -> list[DevelopablePatch]:
    """The developable patches of the faces of a STEP file (one per face, named ``face N``)."""
    faces = _occ.read_step_faces(path)
    patches = []
    for i, face in enumerate(faces):
        try:
            patches.append(DevelopablePatch.from_face(face, name=f"face {i + 1}", tolerance=tolerance))
        except NurbsfoldError as exc:
            raise type(exc)(f"{path}: {exc}") from None
    return patches


def read_sheet(path, tolerance: Tolerance = DEFAULT) -> FoldedModel:
    """The unfolded sheet of a STEP file's developable faces, joined along shared rulings."""
    from pathlib import Path

    return FoldedModel.from_patches(read_patches(path, tolerance), name=Path(path).stem,
                                    tolerance=tolerance)
