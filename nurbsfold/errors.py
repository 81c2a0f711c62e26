"""The exception hierarchy of nurbsfold.

Every error the library raises on purpose is a :class:`NurbsfoldError`; the CLI turns any of them
into one line on stderr and exit code 2.  Each message names what is wrong and where (which
ruling, which face, which parameter).
"""

from __future__ import annotations


class NurbsfoldError(Exception):
    """Base class of every error nurbsfold raises on purpose."""


class InputError(NurbsfoldError, ValueError):
    """A parameter or input value is malformed (NaN, zero length, wrong shape, out of range)."""


class NotDevelopableError(NurbsfoldError):
    """A surface is not developable within the tolerance (names the worst ruling and the value)."""


class GeometryError(NurbsfoldError):
    """A construction has no valid answer for the given geometry (a plane misses the sheet, a
    ruling is parallel to a mirror plane, a crease leaves its face, rulings cross, ...)."""


class FileFormatError(NurbsfoldError):
    """A file cannot be read as the format it claims (broken STEP, no faces, ...)."""


class ExportError(NurbsfoldError):
    """An output could not be produced or written (invalid solid, unwritable folder, ...)."""
