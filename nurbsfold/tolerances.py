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
        Relative distance below which two points are the same point (an edge shorter than this
        has shrunk to a point).
    joint:
        Relative distance within which the end rulings of two patches are one ruling, joining them
        into one sheet (:meth:`~nurbsfold.sheet.model.FoldedModel.from_patches`).
    seam:
        Relative distance within which the panels of two patches meet along a smooth seam when a
        model is measured.
    fit:
        Relative accuracy of the B-splines fitted to derived curves: a crease's flat image, a
        boundary given by a curve on a patch.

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
    joint: float = 1e-7
    seam: float = 1e-6
    fit: float = 1e-10


DEFAULT = Tolerance()
