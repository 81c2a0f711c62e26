"""Tolerances, in one immutable object passed explicitly where it matters.

All tolerances are *relative* (unitless): lengths are divided by the size of the patch or model
they belong to, so a model in metres and the same model in millimetres behave the same.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerance:
    """Relative tolerances used by checks and constructions.

    Attributes
    ----------
    developable:
        Largest accepted developability defect det[p', q', q - p] / (|p'| |q'| |q - p|) on any
        ruling (a sine: 0 for a developable ruled surface).
    kind:
        Relative deviation below which a patch is classified as plane / cylinder / cone.
    parallel:
        Sine of the angle below which a ruling counts as parallel to a plane.
    geometric:
        Relative distance below which two points are the same point.

    ``DEFAULT_TOLERANCE`` (``Tolerance()``) is used wherever none is given.

    Examples
    --------
    >>> from nurbsfold import DEFAULT_TOLERANCE, DevelopablePatch, NurbsCurve, Tolerance
    >>> DEFAULT_TOLERANCE.developable, DEFAULT_TOLERANCE == Tolerance()
    (1e-08, True)
    >>> p = NurbsCurve.polynomial(2, [[0, 0, 0], [5, 1e-7, 0], [10, 0, 0]])   # all but straight
    >>> q = NurbsCurve.polynomial(2, [[0, 0, 5], [5, 0, 5], [10, 0, 5]])
    >>> loose = Tolerance(developable=1e-6)                   # accept a slightly warped patch
    >>> patch = DevelopablePatch.ruled(p, q, tolerance=loose)
    >>> patch.kind, 1e-8 < patch.defect < 1e-6
    ('general', True)
    """

    developable: float = 1e-8
    kind: float = 1e-9
    parallel: float = 1e-9
    geometric: float = 1e-9


DEFAULT = Tolerance()
