"""Reading sheets from files: developable faces of a STEP file become a :class:`FoldedModel`."""

from __future__ import annotations

from .. import _occ
from ..errors import NurbsfoldError
from .model import FoldedModel
from ..geometry.patch import DevelopablePatch
from ..tolerances import DEFAULT, Tolerance


def read_patches(path, tolerance: Tolerance = DEFAULT) -> list[DevelopablePatch]:
    """The developable patches of the faces of a STEP file (one per face, named ``face N``).

    Raises
    ------
    FileFormatError
        The file is missing or not STEP, or has no faces.
    NotDevelopableError, InputError
        A face is not a developable degree 1×n patch (named with the file and the face).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, read_patches
    >>> from nurbsfold.export.step import write_step_surface
    >>> wall = DevelopablePatch.cylinder(NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, 1.5), [0, 0, 40.0])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = write_step_surface(FoldedModel.from_patches([wall]), Path(tmp) / "wall.step")
    ...     patches = read_patches(Path(tmp) / "wall.step")
    >>> patches, patches[0].p.is_rational                        # the exact rational arc, read back
    ([<DevelopablePatch 'face 1' cylinder, degree 1x2, 3 poles>], True)
    """
    faces = _occ.read_step_faces(path)
    patches = []
    for i, face in enumerate(faces):
        try:
            patches.append(DevelopablePatch.from_face(face, name=f"face {i + 1}", tolerance=tolerance))
        except NurbsfoldError as exc:
            raise type(exc)(f"{path}: {exc}") from None
    return patches


def read_sheet(path, tolerance: Tolerance = DEFAULT) -> FoldedModel:
    """The unfolded sheet of a STEP file's developable faces, joined along shared rulings.

    The model is named after the file; fold it with
    :func:`~nurbsfold.methods.mirror.reflection.mirror_fold` (what ``nurbsfold mirror`` does).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> from nurbsfold.export.step import write_step_surface
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, 1.5)
    >>> flap = DevelopablePatch.plane_region(NurbsCurve.line([50, 0, 0], [50, -30, 0]),
    ...                                      NurbsCurve.line([50, 0, 40], [50, -30, 40]))
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = Path(tmp.name) / "sheet.step"                  # a STEP file of two faces
    >>> _ = write_step_surface(FoldedModel.from_patches([flap, DevelopablePatch.cylinder(arc, [0, 0, 40.0])]), path)
    >>> from nurbsfold import FileFormatError, read_sheet
    >>> sheet = read_sheet(path)
    >>> sheet, len(sheet.seams), [p.kind for p in sheet.patches]      # one sheet: a seam joins them
    (<FoldedModel 'sheet': 2 panels, 0 creases>, 1, ['plane', 'cylinder'])
    >>> try:
    ...     read_sheet(Path(tmp.name) / "missing.step")
    ... except FileFormatError as exc:
    ...     print(exc)
    /.../missing.step: no such file
    >>> tmp.cleanup()
    """
    from pathlib import Path

    return FoldedModel.from_patches(read_patches(path, tolerance), name=Path(path).stem,
                                    tolerance=tolerance)
