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
    """

    developable: float = 1e-8
    kind: float = 1e-9
    parallel: float = 1e-9
    geometric: float = 1e-9


DEFAULT = Tolerance()
