"""The one rule for a sheet's thickness, shared by the API and the command line."""

from __future__ import annotations

import math

from ..errors import InputError

#: What :func:`check_thickness` accepts, in words (the command line says it too).
RULE = "a non-zero number of mm (negative: the solid lies on the sheet's other side)"


def check_thickness(thickness) -> None:
    """Raise :class:`InputError` unless ``thickness`` is a non-zero finite number of mm.

    >>> check_thickness(-0.5)                  # the solid on the other side of the sheet
    >>> check_thickness(0)
    Traceback (most recent call last):
    ...
    nurbsfold.errors.InputError: thickness: must be a non-zero number of mm (negative: the solid lies on the sheet's other side), got 0
    """
    ok = isinstance(thickness, (int, float)) and not isinstance(thickness, bool)
    if not (ok and math.isfinite(thickness) and thickness != 0):
        raise InputError(f"thickness: must be {RULE}, got {thickness!r}")
