"""The measured accuracy of a folded model, one type for every model.

A smooth model (:class:`~nurbsfold.sheet.model.FoldedModel`, methods (b) and (c)) and a mesh
model (:class:`~nurbsfold.meshes.model.MeshModel`, method (a)) measure different things; a
figure that does not apply to a model is ``None`` and left out of :meth:`Metrics.as_dict` (so the
JSON reports of both stay as they are).  :meth:`Metrics.worst` is the largest error figure that
applies.

Examples
--------
>>> m = Metrics(isometry=1e-12, planarity=3e-11, straightness=0.0)      # as a mesh model measures
>>> m.worst(), sorted(m.as_dict())
(3e-11, ['creases', 'isometry', 'planarity', 'straightness'])
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields


@dataclass
class Metrics:
    """Measured accuracy of a model; lengths relative to the model size, angles in radians unless
    the name says degrees.

    Every model:

    ``isometry``
        Smooth model: the largest strain between every folded panel and its flat image (first
        fundamental forms, :func:`nurbsfold.geometry.strain.ruled_strain`, evaluated on the patch
        moved near the origin to keep the gauge's rounding down, together with how far the panel's
        3D motion and 2D placement are from rigid).  Mesh model: the largest |ℓ3D − ℓ2D| over the
        bracing edges (every edge and one diagonal per quad), i.e. how far the folded mesh is from
        its planar twin.
    ``creases``
        Per crease: smooth model, a dict of its name, assignment, 3D and 2D lengths, planarity,
        ruling angle across it, ``fold_angle_range_deg`` (the smallest and largest signed fold
        angle along the crease in degrees: the angle between the two panels' sheet normals, 0
        unfolded, ±180 folded flat, valley > 0 and mountain < 0, so ``[-109.5, -70.5]`` is a
        mountain folding between 70.5 and 109.5 degrees), whether the fold angle reaches ±180°
        (``flat_folded``) and how often it changes sign along the crease
        (``fold_angle_sign_changes``; both are refused by the methods unless kept on request, see
        :mod:`nurbsfold.sheet.collisions`); mesh model, a :class:`~nurbsfold.meshes.metrics.CreaseMetrics`.

    Smooth models only (``None`` on a mesh model):

    ``crease_gap``
        The largest 2D distance between the images of a crease seen from its two panels.
    ``crease_length_mismatch``
        The largest relative 2D/3D length mismatch of a crease, |L3D − L2D| / L3D (a mismatch,
        not a length; ``crease_length`` is its former name, still readable).
    ``developability``
        The largest |K|·L² over the B-rep faces, from OCCT's surface evaluation.
    ``g1``
        The largest angle between the normals of two patches along a smooth seam.
    ``seam_gap``
        The largest 2D gap along a seam.

    Mesh models only (``None`` on a smooth model; see :mod:`nurbsfold.meshes.metrics`):

    ``planarity``
        The largest distance between a quad's diagonals (times the sine of their angle).
    ``angle_defect``
        The largest |2π − Σ angles| at an interior vertex in 3D (rad).
    ``straightness``
        The largest distance of a ruling's inner vertices from its end-to-end line.
    ``facet_fold_deg``
        The largest fold across a facet edge, degrees.
    ``pleats``
        How many facet edges fold against their neighbours.
    ``vertices``, ``faces``
        The mesh's counts.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> m = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])]).metrics()   # uses OCCT for K
    >>> m.worst() < 1e-10, m.isometry < 1e-10, m.developability < 1e-10, m.planarity
    (True, True, True, None)
    >>> crease = m.creases[0]
    >>> crease["assignment"], np.round(crease["fold_angle_range_deg"], 3).tolist()
    ('M', [-109.471, -70.529])
    >>> sorted(m.as_dict())[:3]
    ['crease_gap', 'crease_length_mismatch', 'creases']
    """

    isometry: float = 0.0
    crease_gap: float | None = None
    crease_length_mismatch: float | None = None
    developability: float | None = None
    g1: float | None = None
    seam_gap: float | None = None
    planarity: float | None = None
    angle_defect: float | None = None
    straightness: float | None = None
    facet_fold_deg: float | None = None
    pleats: int | None = None
    vertices: int | None = None
    faces: int | None = None
    creases: list = field(default_factory=list)

    #: The unitless error figures :meth:`worst` takes the largest of (those that apply).
    ERRORS = ("isometry", "crease_gap", "crease_length_mismatch", "developability", "g1", "seam_gap",
              "planarity", "straightness")

    @classmethod
    def smooth(cls) -> "Metrics":
        """All figures of a smooth model at zero (a measurement takes maxima from here)."""
        return cls(crease_gap=0.0, crease_length_mismatch=0.0, developability=0.0, g1=0.0, seam_gap=0.0)

    @property
    def crease_length(self) -> float | None:
        """The former name of :attr:`crease_length_mismatch` (a relative mismatch, not a length)."""
        return self.crease_length_mismatch

    def as_dict(self) -> dict:
        """The figures that apply, as plain data (the ``metrics`` entry of a report)."""
        return {k: v for k, v in asdict(self).items() if v is not None}

    def worst(self) -> float:
        """The largest of the error figures that apply (a one-number summary)."""
        return max(getattr(self, name) for name in self.ERRORS if getattr(self, name) is not None)

    def applies(self) -> tuple[str, ...]:
        """The names of the figures this model measured."""
        return tuple(f.name for f in fields(self) if getattr(self, f.name) is not None)
