"""The tripod's parameter sets — method (b)'s :class:`TripodParameters` and method (c)'s
:class:`MirrorTripodParameters` — with their units, help texts and per-variant defaults.

A light module (no geometry imported): the command line reads the defaults and help texts from
here to build its ``--help`` without loading the designs (:mod:`nurbsfold.designs.tripod`,
:mod:`nurbsfold.designs.tripod_mirror`), which re-export both classes.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from ..errors import InputError
from .parameters import DesignParameters


@dataclass(frozen=True)
class TripodParameters(DesignParameters):
    """Parameters of the tripod, with defaults that give a pleasing model.

    ``radius`` and ``tilt`` are starting values that the ``straight`` variant solves for.

    Examples
    --------
    >>> from nurbsfold import InputError, TripodParameters, build_tripod
    >>> par = TripodParameters(height=50.0)                 # the defaults, one changed
    >>> par.height, par.UNITS["height"], par.as_dict()["truncation"]
    (50.0, 'mm', 45.0)
    >>> tri = build_tripod("basic", par)
    >>> tri.parameters is par, len(tri.model.panels), len(tri.model.creases)
    (True, 18, 9)
    >>> try:
    ...     TripodParameters.with_overrides({"heigth": 50.0})
    ... except InputError as exc:
    ...     print(exc)
    tripod parameter 'heigth': unknown for method b (known: angle_1, angle_2, apex_height, apex_shift, height, leg_angle, radius, size, tilt, truncation)
    """

    size: float = 160.0          # mm: side length of the top triangle (before truncation)
    height: float = 60.0         # mm: height of the top above the ground
    truncation: float = 45.0     # mm: from each top corner to its leg's G1 line, along the bisector
    radius: float = 150.0        # mm: radius of the legs' arcs
    leg_angle: float = 22.0      # deg: turn of the legs' arcs before they run straight down
    tilt: float = 10.0           # deg: the side planes' tilt from the vertical, outwards
    apex_height: float = 15.0    # mm: height of the flap apices above the ground (basic only)
    apex_shift: float = 0.0      # mm: shift of every flap apex along its top edge
    angle_1: float = 60.0        # deg: first corner angle of the top triangle
    angle_2: float = 60.0        # deg: second corner angle (the third makes 180)

    UNITS = {"size": "mm", "height": "mm", "truncation": "mm", "radius": "mm", "leg_angle": "deg",
             "tilt": "deg", "apex_height": "mm", "apex_shift": "mm", "angle_1": "deg", "angle_2": "deg"}
    HELP = {
        "size": "side length of the top triangle", "height": "height of the top above the ground",
        "truncation": "distance from a top corner to its leg's G1 line",
        "radius": "radius of the legs' arcs (solved per leg in 'straight')",
        "leg_angle": "turn of the legs' arcs before they run straight to the ground",
        "tilt": "tilt of the side planes from the vertical (solved per flap in 'straight')",
        "apex_height": "height of the flap apices above the ground ('basic' only)",
        "apex_shift": "shift of each flap apex along its top edge",
        "angle_1": "first corner angle of the top triangle", "angle_2": "second corner angle",
    }

    METHOD = "b"

    def __post_init__(self):
        self._check_finite()
        for name in ("size", "height", "truncation", "radius", "leg_angle", "angle_1", "angle_2"):
            if getattr(self, name) <= 0:
                raise InputError(f"tripod parameter {name}: must be positive, got {getattr(self, name)}")
        if self.angle_1 + self.angle_2 >= 180:
            raise InputError(f"tripod parameters angle_1 + angle_2 = {self.angle_1 + self.angle_2} deg: "
                             "the top triangle needs them below 180")
        if not 0 < self.leg_angle <= 90:
            raise InputError(f"tripod parameter leg_angle: must be in (0, 90] deg, got {self.leg_angle}")
        if not -60 < self.tilt < 80:
            raise InputError(f"tripod parameter tilt: must be in (-60, 80) deg, got {self.tilt}")
        if self.apex_height < 0:
            raise InputError(f"tripod parameter apex_height: must be >= 0, got {self.apex_height}")


@dataclass(frozen=True)
class MirrorTripodParameters(DesignParameters):
    """Parameters of the tripod by method (c), with defaults that give a pleasing model.

    Examples
    --------
    >>> from nurbsfold import MirrorTripodParameters, build_mirror_tripod
    >>> par = MirrorTripodParameters.with_overrides({"tilt": 30.0})
    >>> par.tilt, par.UNITS["tilt"], par.HELP["tilt"]
    (30.0, 'deg', 'tilt of each mirror plane from the vertical, about its axis')
    >>> build_mirror_tripod(parameters=par).model
    <FoldedModel 'tripod-c-basic': 31 panels, 9 creases>
    >>> MirrorTripodParameters.defaults("plane").height       # the plane variant's own proportions
    17.0
    """

    size: float = 160.0          # mm: side length of the sheet's triangle
    height: float = 60.0         # mm: height of the flat top above the ground
    truncation: float = 60.0     # mm: from each corner of the triangle to its leg's G1 line
    radius: float = 40.0         # mm: radius of the legs' arcs
    leg_angle: float = 60.0      # deg: turn of the legs' arcs before they run straight
    tilt: float = 40.0           # deg: tilt of the mirror planes from the vertical
    reach: float = 0.55          # fraction of a leg's boundary where the crease meets it

    UNITS = {"size": "mm", "height": "mm", "truncation": "mm", "radius": "mm", "leg_angle": "deg",
             "tilt": "deg", "reach": ""}
    HELP = {"size": "side length of the sheet's triangle", "height": "height of the flat top",
            "truncation": "distance from a corner to its leg's G1 line",
            "radius": "radius of the legs' arcs",
            "leg_angle": "turn of the legs' arcs before they run straight",
            "tilt": "tilt of each mirror plane from the vertical, about its axis",
            "reach": "fraction of a leg's boundary where its crease meets it (0..1)"}

    METHOD = "c"
    #: ``plane``: proportions whose boundary reaches the ground (a low top, wide flaps hanging
    #: vertically, the creases meeting the perimeter on the legs' planar feet)
    VARIANT_DEFAULTS = {"plane": {"height": 17.0, "radius": 30.0, "tilt": 45.0, "reach": 0.6}}

    def __post_init__(self):
        self._check_finite()
        for f in fields(self):
            value = getattr(self, f.name)
            if value <= 0:
                raise InputError(f"tripod parameter {f.name}: must be positive, got {value}")
        if not self.reach < 1:
            raise InputError(f"tripod parameter reach: must be in (0, 1), got {self.reach}")
        if not self.tilt < 90:
            raise InputError(f"tripod parameter tilt: must be in (0, 90) deg, got {self.tilt}")
        if not self.leg_angle <= 90:
            raise InputError(f"tripod parameter leg_angle: must be in (0, 90] deg, got {self.leg_angle}")

    def _as_b(self) -> TripodParameters:
        return TripodParameters(size=self.size, height=self.height, truncation=self.truncation,
                                radius=self.radius, leg_angle=self.leg_angle)
