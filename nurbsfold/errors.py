"""The exception hierarchy of nurbsfold.

Every error the library raises on purpose is a :class:`NurbsfoldError`; the CLI turns any of them
into one line on stderr and exit code 2.  Each message names what is wrong and where (which
ruling, which face, which parameter).
"""

from __future__ import annotations


class NurbsfoldError(Exception):
    """Base class of every error nurbsfold raises on purpose.

    Catch it to handle any of them (the CLI prints the message and exits with code 2).

    Examples
    --------
    >>> from nurbsfold import NurbsfoldError, build_tripod
    >>> try:
    ...     build_tripod("wavy")
    ... except NurbsfoldError as exc:
    ...     print(type(exc).__name__, "-", exc)
    InputError - tripod variant 'wavy': must be one of basic, plane, straight
    """


class InputError(NurbsfoldError, ValueError):
    """A parameter or input value is malformed (NaN, zero length, wrong shape, out of range).

    Also a :class:`ValueError`, so code that catches those catches it too.

    Examples
    --------
    >>> from nurbsfold import InputError, NurbsCurve
    >>> try:
    ...     NurbsCurve.line([0, 0, 0], [float("nan"), 0, 0])
    ... except InputError as exc:
    ...     print(exc, "|", isinstance(exc, ValueError))
    poles: non-finite value at index [1, 0] | True
    """


class NotDevelopableError(NurbsfoldError):
    """A surface is not developable within the tolerance (names the worst ruling and the value).

    Examples
    --------
    >>> from nurbsfold import DevelopablePatch, NotDevelopableError, NurbsCurve
    >>> p = NurbsCurve.line([0, 0, 0], [10, 0, 0])
    >>> q = NurbsCurve.line([0, 0, 10], [0, 10, 10])             # a twisted pair of lines
    >>> try:
    ...     DevelopablePatch.ruled(p, q, name="twisted")
    ... except NotDevelopableError as exc:
    ...     print(exc)
    patch twisted is not developable: worst ruling at u=0 (ruling 0 of 201) has det[p', q', q-p] defect ... > tolerance 1e-08
    """


class GeometryError(NurbsfoldError):
    """A construction has no valid answer for the given geometry (a plane misses the sheet, a
    ruling is parallel to a mirror plane, a crease leaves its face, rulings cross, ...).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, GeometryError, NurbsCurve, mirror_fold
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> try:                                  # this plane passes above the wall
    ...     mirror_fold(sheet, [([0, 0, 100.0], [0, 0.5, 1.0])])
    ... except GeometryError as exc:
    ...     print(exc)
    plane 1 (origin [0.0, 0.0, 100.0], normal [0.0, 0.447214, 0.894427]) misses the sheet: it crosses none of its panels, so it makes no crease
    """


class SolveWarning(UserWarning):
    """A relaxation that stopped at its budget (``max_iter``) above its tolerance: the result is
    its best state, with the residual it reached (``SolveResult.converged`` is ``False``)."""


class FileFormatError(NurbsfoldError):
    """A file cannot be read as the format it claims (broken STEP, no faces, ...).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from nurbsfold import FileFormatError, read_obj
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp) / "broken.obj"
    ...     _ = path.write_text("v 0 0 0\\nv 1 0\\n")
    ...     try:
    ...         read_obj(path)
    ...     except FileFormatError as exc:
    ...         print(exc)
    /.../broken.obj: line 2: 'v' needs three finite numbers, got 'v 1 0'
    """


class ExportError(NurbsfoldError):
    """An output could not be produced or written (invalid solid, unwritable folder, ...).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from nurbsfold import ExportError, write_obj
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = (Path(tmp) / "notes").write_text("a file, not a folder")
    ...     try:
    ...         write_obj(Path(tmp) / "notes" / "mesh.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    ...     except ExportError as exc:
    ...         print(exc)
    cannot write '/.../notes/mesh.obj': ...
    """
