"""The curved-folded tripod by mirror reflection, method (c) (the paper's case study).

The **preliminary surface** is the sheet before folding: the top triangle truncated at its corners
by the legs' G1 lines — a hexagon, flat at ``height`` — and at each corner a generalised cylinder
(the leg) that bends down from its G1 line (arc of ``radius`` through ``leg_angle``, then
straight) and whose development fills the triangle's corner out to the sheet's perimeter.  Then
three planes slice it and reflect the side flaps: plane k contains the axis through the two points
where crease k meets the perimeter (on the legs of its two corners, at ``reach`` of the way down
the leg's boundary) and is tilted about that axis by ``tilt`` from the vertical.  Each crease is a
straight segment across the flat top and two planar curves on the legs; the method is exact (the
pattern is the development of the preliminary surface, unchanged).

Patches: the flat top is a central triangle and three trapezoids (one per edge, rulings from the
inner triangle's edge to the perimeter, so a crease parallel to the edge crosses all of them); each
leg is two half-cylinders (one per side of the bisector), each split where its crease meets the
perimeter, so every crease crosses every ruling of the panels it cuts.

Only the ``basic`` variant exists for this method: a straight boundary needs a planar preliminary
surface, which leaves no curved crease; a boundary in the ground plane would need the legs' boundary
curves — which lie on the cylinders and are not planar — to be mirrored into one plane.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields, replace

import numpy as np

from ..errors import GeometryError, InputError
from ..methods.mirror.reflection import mirror_fold, require_no_collisions
from ..sheet.model import FoldedModel, Seam
from ..geometry.integral import Integral
from ..geometry.nurbs import NurbsCurve, split_curve
from ..sheet.panel import IDENTITY, Panel, SplineCut, rigid_fit
from ..geometry.patch import DevelopablePatch
from .parameters import DesignParameters
from .tripod import TripodParameters, layout, leg_directrix, place_flat

VARIANTS = ("basic",)
_REASONS = {
    "straight": "a straight boundary needs a planar preliminary surface, which leaves no curved "
                "crease: the straight variant is impossible by mirror reflection (use --method b)",
    "plane": "the legs' boundary curves lie on the cylinders and are not planar, so no mirror plane "
             "lays the boundary in the ground plane (use --method b)",
}
_Z = np.array([0.0, 0.0, 1.0])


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
    <FoldedModel 'tripod-c-basic': 25 panels, 9 creases>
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


@dataclass
class MirrorTripod:
    """A built tripod by method (c): the folded model and its preliminary (unfolded) sheet."""

    model: FoldedModel
    sheet: FoldedModel
    variant: str
    parameters: MirrorTripodParameters
    build_time: float


def _unit(v):
    return v / np.linalg.norm(v)


def _ruled(p: NurbsCurve, q: NurbsCurve, name: str) -> DevelopablePatch:
    return DevelopablePatch(p, q, name=name)


def _half_legs(lay, k: int, par: MirrorTripodParameters):
    """The two half-cylinders of leg k, each split where its crease meets the perimeter:
    ``{side: ([(upper patch, flipped), (tip patch, flipped)], [their perimeter bounds])}`` for
    side "+" (towards a_k) and "-"."""
    from scipy.optimize import brentq                # on first use: the CLI starts fast

    full = leg_directrix(lay, k, par.radius, par._as_b())
    arc = Integral(full)
    total = float(arc(full.domain[1])[0])
    if total <= par.truncation:
        raise GeometryError(f"tripod leg {k + 1}: the leg reaches the ground after {total:.4g} mm, "
                            f"before the sheet's corner ({par.truncation} mm from its G1 line)")
    u_corner = brentq(lambda t: arc(t)[0] - par.truncation, *full.domain, xtol=1e-14)
    directrix = split_curve(full, u_corner)[0]
    # the perimeter crosses the half-leg's rulings where v = 1 - s / truncation (a straight line in
    # the development): the crease meets it at s = reach * truncation
    u_meet = brentq(lambda t: arc(t)[0] - par.reach * par.truncation, *directrix.domain, xtol=1e-14)
    upper, tip = split_curve(directrix, u_meet)
    out = {}
    for side, target in (("+", lay.a[k]), ("-", lay.b[k - 1])):
        offset = target - lay.g1[k]
        parts = []
        for piece in (upper, tip):
            moved = piece.with_poles(piece.poles + offset)
            patch = _ruled(piece, moved, f"leg {k + 1}{side}")
            flip = np.dot(patch.normals([piece.domain[0]])[0], _Z) < 0
            if flip:                           # orient every patch with its normal up at the top
                patch = _ruled(moved, piece, f"leg {k + 1}{side}")
            parts.append((patch, flip))
        perimeter = [_perimeter_bound(patch, flip, arc, par.truncation) for patch, flip in parts]
        out[side] = (parts, perimeter)
    return out, u_meet


def _perimeter_bound(patch: DevelopablePatch, flipped: bool, arc: Integral, truncation: float):
    """The v-bound of a half-leg patch along the sheet's perimeter (fitted to the arc length)."""
    from ..geometry.fitting import fit_curve

    def v_edge(u):
        s = arc(u) / truncation
        return ((s if flipped else 1.0 - s))[:, None]

    return SplineCut(patch, fit_curve(v_edge, patch.p, 1e-13, degree=5))


def build_mirror_tripod(variant: str = "basic", parameters: MirrorTripodParameters | None = None,
                        **overrides) -> MirrorTripod:
    """Build the tripod by method (c) (see the module docstring).

    ``**overrides`` replace single fields of ``parameters``.

    Raises
    ------
    GeometryError
        For the ``plane`` and ``straight`` variants, with the geometric reason.

    Examples
    --------
    >>> from nurbsfold import GeometryError, build_mirror_tripod
    >>> tri = build_mirror_tripod(radius=35.0)
    >>> tri.model, tri.sheet                               # folded, and its preliminary surface
    (<FoldedModel 'tripod-c-basic': 25 panels, 9 creases>, <FoldedModel 'tripod-c-sheet': 16 panels, 0 creases>)
    >>> sorted({p.kind for p in tri.model.patches}), {c.assignment for c in tri.model.creases}
    (['cylinder', 'plane'], {'M'})
    >>> try:
    ...     build_mirror_tripod("straight")
    ... except GeometryError as exc:
    ...     print(exc)
    tripod by method c, variant 'straight': a straight boundary needs a planar preliminary surface, which leaves no curved crease: the straight variant is impossible by mirror reflection (use --method b)
    """
    t0 = time.perf_counter()
    if variant in _REASONS:
        raise GeometryError(f"tripod by method c, variant {variant!r}: {_REASONS[variant]}")
    if variant not in VARIANTS:
        raise InputError(f"tripod variant {variant!r}: must be one of basic, plane, straight")
    par = parameters or MirrorTripodParameters()
    if overrides:
        par = replace(par, **overrides)
    lay = layout(par._as_b())
    panels, seams = [], []
    # flat top: the central triangle and one trapezoid per edge
    m = lay.g1
    centre = DevelopablePatch(NurbsCurve.line(m[0], m[1]), NurbsCurve.line(m[2], m[2]), name="top centre")
    panels.append(Panel(centre, placement=place_flat(centre), name="top centre"))
    trapezoids = []
    for k in range(3):
        j = (k + 1) % 3
        # from the perimeter inwards, so that the normal is up (+z)
        trap = DevelopablePatch(NurbsCurve.line(lay.a[k], lay.b[k]), NurbsCurve.line(m[k], m[j]),
                                name=f"top {k + 1}")
        trapezoids.append(trap)
        panels.append(Panel(trap, placement=place_flat(trap), name=f"top {k + 1}"))
    seams += [_seam(centre, "lower", trapezoids[0], "upper"),
              _seam(centre, "end", trapezoids[1], "upper"),
              _seam(centre, "start", trapezoids[2], "upper")]
    legs = {}
    for k in range(3):
        halves, _ = _half_legs(lay, k, par)
        for side, (parts, perimeter) in halves.items():
            for (patch, flip), bound, part in zip(parts, perimeter, ("upper", "tip")):
                lower, upper = (bound, 1.0) if flip else (0.0, bound)
                name = f"leg {k + 1}{side} {part}"
                panels.append(Panel(patch, lower, upper, IDENTITY, None, name))
                legs[(k, side, part)] = (patch, flip)
    # place the legs in the pattern: each half-leg's first ruling on its trapezoid's end ruling
    placed = []
    for panel in panels:
        placed.append(_place_leg(panel, placed) if panel.placement is None else panel)
    panels = placed
    sheet = FoldedModel(panels, [], seams + _leg_seams(legs, trapezoids), name="tripod-c-sheet")
    planes = [_plane(lay, k, legs, panels, par) for k in range(3)]
    model = sheet
    for k, plane in enumerate(planes):
        j = (k + 1) % 3
        before = len(model.creases)
        model = mirror_fold(model, [plane], only=[f"top {k + 1}", f"leg {k + 1}+ upper", f"leg {j + 1}- upper"],
                            name=f"tripod-c-{variant}", check_collisions=False)
        renamed = tuple(replace(c, name=c.name.replace("crease 1 on", f"crease {k + 1} on"))
                        for c in model.creases[before:])
        model = FoldedModel(model.panels, model.creases[:before] + renamed, model.seams, name=model.name,
                            tolerance=model.tolerance)
    require_no_collisions(model, "folded at its three corners")
    return MirrorTripod(model, sheet, variant, par, time.perf_counter() - t0)


def _place_leg(panel: Panel, panels) -> Panel:
    """Place a half-leg patch in the pattern: its development's first ruling onto the ruling where
    it meets the flat top (upper parts) or the upper part's last ruling (tip parts)."""
    patch = panel.patch
    u0 = patch.domain[0]
    x3 = patch.points([u0, u0], [0.0, 1.0])
    # find the placed panel whose edge holds these two 3D points: a trapezoid or an upper part
    for other in panels:
        for uu, ss in (((other.domain[0],) * 2, (0.0, 1.0)), ((other.domain[1],) * 2, (0.0, 1.0))):
            y3 = other.patch.points(np.array(uu), np.array(ss))
            for order in ((0, 1), (1, 0)):
                if np.abs(y3[list(order)] - x3).max() <= 1e-7 * patch.size:
                    dst = other.placement(other.patch.development.points(np.array(uu), np.array(ss)))[list(order)]
                    src = patch.development.points([u0, u0], [0.0, 1.0])
                    motion, residual = rigid_fit(src, dst)
                    return Panel(patch, panel.lower, panel.upper, IDENTITY, motion, panel.name)
    raise GeometryError(f"tripod (c): {panel.name!r} does not meet the flat top")  # pragma: no cover


def _edge_ends(patch: DevelopablePatch, end: str) -> np.ndarray:
    u0, u1 = patch.domain
    if end in ("start", "end"):
        u = u0 if end == "start" else u1
        return patch.points([u, u], [0.0, 1.0])
    v = 0.0 if end == "lower" else 1.0
    return patch.points([u0, u1], [v, v])


def _seam(a: DevelopablePatch, end_a: str, b: DevelopablePatch, end_b: str) -> Seam:
    """The seam between two patch edges, the direction of b's edge found from the end points."""
    ea, eb = _edge_ends(a, end_a), _edge_ends(b, end_b)
    tol = 1e-7 * max(a.size, b.size)
    if np.abs(ea - eb).max() <= tol:
        return Seam(a, end_a, b, end_b)
    if np.abs(ea - eb[::-1]).max() <= tol:
        return Seam(a, end_a, b, end_b, reversed=True)
    raise GeometryError(f"tripod (c): {a.name!r} {end_a} and {b.name!r} {end_b} do not meet")  # pragma: no cover


def _leg_seams(legs, trapezoids):
    seams = []
    for k in range(3):
        for side in ("+", "-"):
            (upper, _), (tip, _) = legs[(k, side, "upper")], legs[(k, side, "tip")]
            seams.append(_seam(upper, "end", tip, "start"))
        # the two halves of a leg meet along the bisector (the directrix: v = 0 unless flipped)
        for part in ("upper", "tip"):
            (a, fa), (b, fb) = legs[(k, "+", part)], legs[(k, "-", part)]
            seams.append(_seam(a, "upper" if fa else "lower", b, "upper" if fb else "lower"))
        plus, minus = legs[(k, "+", "upper")][0], legs[((k + 1) % 3, "-", "upper")][0]
        seams.append(_seam(trapezoids[k], "start", plus, "start"))
        seams.append(_seam(trapezoids[k], "end", minus, "start"))
    return seams


def _plane(lay, k: int, legs, panels, par: MirrorTripodParameters):
    """Mirror plane k: through the two perimeter points of crease k, tilted about their axis."""
    j = (k + 1) % 3
    points = []
    for key in ((k, "+", "upper"), (j, "-", "upper")):
        panel = next(p for p in panels if p.name == f"leg {key[0] + 1}{key[1]} upper")
        u1 = panel.domain[1]
        s = 0.0 if legs[key][1] else 1.0       # the perimeter side of the panel
        points.append(panel.points3d([u1], [s])[0])
    a, b = points
    axis = _unit(b - a)
    outward = np.cross(axis, _Z)
    mid_edge = (lay.a[k] + lay.b[k]) / 2
    if np.dot(outward, mid_edge - lay.centre) < 0:
        outward = -outward
    outward = _unit(outward - np.dot(outward, axis) * axis)
    up = np.cross(outward, axis)
    if up[2] < 0:
        up = -up
    tilt = np.radians(par.tilt)
    normal = np.cos(tilt) * outward + np.sin(tilt) * up
    return (a, normal)
