"""The thresholds of an analysis, in one immutable object (all relative or in radians)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from ..errors import InputError
from ..meshes.metrics import CREASE_ANGLE


@dataclass(frozen=True)
class AnalysisOptions:
    """Thresholds of :func:`nurbsfold.analysis.analyze`.

    Attributes
    ----------
    developable:
        Largest |K|·L² (L: the patch's size) of a developable patch.
    plausible:
        Largest |K|·L² for which a developable digital twin is still plausible (the surface is
        warped, but little: it can be approximated by developables).
    kind:
        Largest fit residual of a plane / cylinder / cone: the sine of the normals' deviation and
        distances relative to the patch size.
    flat:
        Mesh edges folding less than this (rad) join coplanar faces into one planar piece.
    crease_angle:
        Edges folding more than this (rad) are creases (B-rep edges, and mesh edges that carry no
        M/V assignment).
    planar:
        Largest distance of a crease from its best plane, relative to its length, of a planar crease.
    curve:
        Largest distance of a crease sample from a fitted line / arc / conic, relative to the
        crease's length.
    aligned:
        Largest Fuchs–Tabachnikov mismatch (rad) of rulings aligned across a crease.
    samples:
        Parameter samples per direction on a B-rep face (and per B-rep crease edge: 4x + 1).
    """

    developable: float = 1e-6
    plausible: float = 1e-2
    kind: float = 1e-7
    flat: float = 1e-6
    crease_angle: float = 1e-3
    planar: float = 1e-7
    curve: float = 1e-9
    aligned: float = 1e-6
    samples: int = 15

    def __post_init__(self):
        for name, value in asdict(self).items():
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"analysis option {name}: must be a positive number, got {value!r}")
        if int(self.samples) != self.samples or self.samples < 3:
            raise InputError(f"analysis option samples: must be an integer >= 3, got {self.samples!r}")

    def with_(self, **changes) -> "AnalysisOptions":
        return replace(self, **changes)


#: Exact B-rep input (STEP, FoldedModel): OCCT evaluates the surfaces to rounding.
EXACT = AnalysisOptions()

#: Mesh input (OBJ, FOLD, MeshModel): planar facets, vertices on the surface, solver residuals.
MESH = AnalysisOptions(developable=1e-2, plausible=1e-1, kind=5e-3, flat=1e-6, crease_angle=CREASE_ANGLE,
                       planar=1e-4, curve=1e-4, aligned=1e-2)
