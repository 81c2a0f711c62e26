"""The curved-folded tripod by mirror reflection, method (c) (the paper's case study).

The **preliminary surface** is the sheet before folding: the top triangle truncated at its corners
by the legs' G1 lines — a hexagon, flat at ``height`` — and at each corner a generalised cylinder
(the leg) that bends down from its G1 line on an arc of ``radius`` through ``leg_angle`` and goes
on as a **planar extension**, the plane tangent to the arc's last ruling (G1 with the cylinder;
``leg_angle`` 90 makes it vertical); the leg's development fills the triangle's corner out to the
sheet's perimeter.  Then three planes slice it and reflect the side flaps: plane k contains the
axis through the two points where crease k meets the perimeter (on the legs of its two corners,
at ``reach`` of the way down the leg's boundary) and is tilted about that axis by ``tilt`` from
the vertical.  Each crease is a straight segment across the flat top and planar curves on the
legs (straight on their planar extensions); the method is exact (the pattern is the development
of the preliminary surface, unchanged).  The reflected parts of a leg cannot end vertically
aligned with it (the paper, section 2 (c)): a mirror image of the leg's tangent plane is tilted
by twice the angle between it and the mirror; the planar extensions carry both on, G1, down to
where the sheet ends.

Patches: the flat top is a central triangle and three trapezoids (one per edge, rulings from the
inner triangle's edge to the perimeter, so a crease parallel to the edge crosses all of them); each
leg is two half-cylinders (one per side of the bisector) and their planar extensions, split where
the crease meets the perimeter.

Variants:

- ``basic``: the sheet's perimeter is the boundary (legs and flaps end above the ground);
- ``plane``: the legs run on below the ground and the folded sheet is trimmed by the ground plane
  (:func:`nurbsfold.methods.mirror.trimming.trim`): its boundary is the exact section by z = 0.
  This needs the whole perimeter below the ground after folding.  The folded shape hangs from
  the top whatever its ``height``, so the perimeter's highest point, a depth d below the top, sets
  the limit height/size < d/size; above it the build is refused naming both.  Its defaults
  (``VARIANT_DEFAULTS``) are proportions that reach the ground;
- ``straight`` is refused: a straight boundary needs a planar preliminary surface, which leaves no
  curved crease.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..errors import GeometryError, InputError
from ..methods.mirror.reflection import mirror_fold, require_no_collisions
from ..methods.mirror.trimming import trim
from ..sheet.model import FoldedModel, Seam
from ..geometry.integral import Integral
from ..geometry.nurbs import NurbsCurve, split_curve
from ..sheet.panel import IDENTITY, Panel, SplineCut, rigid_fit
from ..geometry.patch import DevelopablePatch, nearly_planar
from .tripod import layout, leg_directrix, place_flat
from .tripod_parameters import MirrorTripodParameters

VARIANTS = ("basic", "plane")
_REASONS = {
    "straight": "a straight boundary needs a planar preliminary surface, which leaves no curved "
                "crease: the straight variant is impossible by mirror reflection (use --method b)",
}
_Z = np.array([0.0, 0.0, 1.0])


@dataclass
class MirrorTripod:
    """A built tripod by method (c): the folded model and its preliminary (unfolded) sheet."""

    model: FoldedModel
    sheet: FoldedModel
    variant: str
    parameters: MirrorTripodParameters
    build_time: float


#: The perimeter's fits start with each directrix piece halved this often: at their 1e-13 every
#: piece needs at least these 8 spans (every span of the coarser rounds was refined, measured), so
#: their fits are skipped.
_PERIMETER_HALVINGS = 3


def _unit(v):
    return v / np.linalg.norm(v)


def _ruled(p: NurbsCurve, q: NurbsCurve, name: str, direction, foot: bool = False, unrolled=None) -> DevelopablePatch:
    """A half-leg patch: a piece of the directrix and its translate by ``direction`` (q − p), a
    cylinder by construction (``unrolled``: the piece's arc length, the directrix being its
    orthogonal section); the straight foot (a line and its translate) a plane by construction;
    another piece whose poles are (nearly) in one plane is left to the checked constructor to call
    a plane."""
    if foot:
        return DevelopablePatch.constructed(p, q, "plane", name=name)
    if nearly_planar(p, q):
        return DevelopablePatch(p, q, name=name)
    return DevelopablePatch.constructed(p, q, "cylinder", direction=direction, name=name, unrolled=unrolled)


def _half_legs(lay, k: int, par: MirrorTripodParameters, variant: str):
    """The two half-cylinders of leg k with their planar feet, split where the crease meets the
    perimeter: ``{side: [(name, patch, flipped, perimeter bound, upper), ...]}`` for side "+"
    (towards a_k) and "-", in order down the leg (``upper``: above the crease's end on the
    perimeter, where the mirror plane acts)."""
    from scipy.optimize import brentq                # on first use: the CLI starts fast

    # 'plane': the leg runs on below the ground (which trims it) to the sheet's corner
    beyond = par.truncation if variant == "plane" else 0.0
    full = leg_directrix(lay, k, par.radius, par._as_b(), beyond=beyond)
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
    # the arc ends at u = leg_angle (rad): from there the leg is its planar foot, G1 with the arc
    u_foot = np.radians(par.leg_angle)
    cuts = sorted(u for u in (u_meet, u_foot) if directrix.domain[0] < u < directrix.domain[1])
    pieces, rest = [], directrix
    for u in cuts:
        piece, rest = split_curve(rest, u)
        pieces.append(piece)
    pieces.append(rest)
    out = {}
    perimeter = [_perimeter_fit(piece, arc, par.truncation) for piece in pieces]   # both sides share it
    # each piece's arc length from its start (the G1 line's offset is perpendicular to the
    # directrix's plane: the directrix is the half-legs' orthogonal section)
    lengths = [arc.since(piece.domain[0]) for piece in pieces]
    for side, target in (("+", lay.a[k]), ("-", lay.b[k - 1])):
        offset = target - lay.g1[k]
        parts = []
        for piece, fitted, length in zip(pieces, perimeter, lengths):
            upper = piece.domain[1] <= u_meet
            foot = piece.domain[0] >= u_foot
            name = f"leg {k + 1}{side} " + {(True, False): "upper", (True, True): "upper foot",
                                            (False, False): "tip", (False, True): "foot"}[upper, foot]
            moved = piece.with_poles(piece.poles + offset)
            patch = _ruled(piece, moved, name, offset, foot, length)
            flip = np.dot(patch.normals([piece.domain[0]])[0], _Z) < 0
            if flip:                           # orient every patch with its normal up at the top
                patch = _ruled(moved, piece, name, -offset, foot, length)
            bound = SplineCut(patch, fitted if flip else fitted.with_poles(1.0 - fitted.poles))
            parts.append((name, patch, flip, bound, upper))
        out[side] = parts
    return out


def _perimeter_fit(piece: NurbsCurve, arc: Integral, truncation: float) -> NurbsCurve:
    """s(u) / truncation on the knots of a directrix piece (s its arc length from the G1 line),
    fitted: the v-bound along the sheet's perimeter of the half-leg patches over ``piece`` whose
    rulings run towards the perimeter (flipped ones; the others' is 1 minus it)."""
    from ..geometry.fitting import fit_curve

    def v_edge(u):
        return (arc(u) / truncation)[:, None]

    return fit_curve(v_edge, piece, 1e-13, degree=5, pointwise=True, halvings=_PERIMETER_HALVINGS)


def build_mirror_tripod(variant: str = "basic", parameters: MirrorTripodParameters | None = None,
                        **overrides) -> MirrorTripod:
    """Build the tripod by method (c) (see the module docstring).

    ``parameters`` default to the variant's (:meth:`MirrorTripodParameters.defaults`);
    ``**overrides`` replace single fields of them.

    Raises
    ------
    GeometryError
        For the ``straight`` variant, with the geometric reason; for ``plane`` where the
        proportions keep part of the boundary above the ground, naming height/size and its limit.

    Examples
    --------
    >>> from nurbsfold import GeometryError, build_mirror_tripod
    >>> tri = build_mirror_tripod(radius=35.0)
    >>> tri.model, tri.sheet                               # folded, and its preliminary surface
    (<FoldedModel 'tripod-c-basic': 31 panels, 9 creases>, <FoldedModel 'tripod-c-sheet': 22 panels, 0 creases>)
    >>> sorted({p.kind for p in tri.model.patches}), {c.assignment for c in tri.model.creases}
    (['cylinder', 'plane'], {'M'})
    >>> try:
    ...     build_mirror_tripod("straight")
    ... except GeometryError as exc:
    ...     print(exc)
    tripod by method c, variant 'straight': a straight boundary needs a planar preliminary surface, which leaves no curved crease: the straight variant is impossible by mirror reflection (use --method b)

    The ``plane`` variant, its boundary trimmed by the ground, and refused for a taller top:

    >>> build_mirror_tripod("plane").model
    <FoldedModel 'tripod-c-plane': 31 panels, 15 creases>
    >>> try:
    ...     build_mirror_tripod("plane", height=30.0)
    ... except GeometryError as exc:
    ...     print(exc)
    tripod by method c, variant 'plane': the boundary reaches the ground only for height/size below 0.1186 (the sheet's edge on 'leg 1+ upper foot.1b' comes up to 18.97 mm below the top), got height/size = 0.1875; lower the height, or move the creases inward (a larger reach or tilt)
    """
    t0 = time.perf_counter()
    if variant in _REASONS:
        raise GeometryError(f"tripod by method c, variant {variant!r}: {_REASONS[variant]}")
    if variant not in VARIANTS:
        raise InputError(f"tripod variant {variant!r}: must be one of basic, plane, straight")
    par = parameters or MirrorTripodParameters.defaults(variant)
    if overrides:
        par = replace(par, **overrides)
    lay = layout(par._as_b())
    panels, seams = [], []
    # flat top: the central triangle and one trapezoid per edge
    m = lay.g1
    # the top's patches lie in the plane z = height by construction
    centre = DevelopablePatch.constructed(NurbsCurve.line(m[0], m[1]), NurbsCurve.line(m[2], m[2]), "plane",
                                          name="top centre")
    panels.append(Panel(centre, placement=place_flat(centre), name="top centre"))
    trapezoids = []
    for k in range(3):
        j = (k + 1) % 3
        # from the perimeter inwards, so that the normal is up (+z)
        trap = DevelopablePatch.constructed(NurbsCurve.line(lay.a[k], lay.b[k]), NurbsCurve.line(m[k], m[j]),
                                            "plane", name=f"top {k + 1}")
        trapezoids.append(trap)
        panels.append(Panel(trap, placement=place_flat(trap), name=f"top {k + 1}"))
    seams += [_seam(centre, "lower", trapezoids[0], "upper"),
              _seam(centre, "end", trapezoids[1], "upper"),
              _seam(centre, "start", trapezoids[2], "upper")]
    legs = {}
    for k in range(3):
        for side, parts in _half_legs(lay, k, par, variant).items():
            legs[(k, side)] = parts
            for name, patch, flip, bound, _ in parts:
                lower, upper = (bound, 1.0) if flip else (0.0, bound)
                panels.append(Panel(patch, lower, upper, IDENTITY, None, name))
    # place the legs in the pattern: each half-leg's first ruling on its trapezoid's end ruling
    placed, ends = [], []
    for panel in panels:
        placed.append(_place_leg(panel, placed, ends) if panel.placement is None else panel)
        ends.append(_end_rulings(placed[-1]))
    panels = placed
    sheet = FoldedModel(panels, [], seams + _leg_seams(legs, trapezoids), name="tripod-c-sheet")
    planes = [_plane(lay, k, legs, panels, par) for k in range(3)]
    model = sheet
    for k, plane in enumerate(planes):
        j = (k + 1) % 3
        acted = [f"top {k + 1}"] + [name for key in ((k, "+"), (j, "-"))
                                    for name, *_, upper in legs[key] if upper]
        before = len(model.creases)
        model = mirror_fold(model, [plane], only=acted, name=f"tripod-c-{variant}", check_collisions=False)
        renamed = tuple(replace(c, name=c.name.replace("crease 1 on", f"crease {k + 1} on"))
                        for c in model.creases[before:])
        model = FoldedModel(model.panels, model.creases[:before] + renamed, model.seams, name=model.name,
                            tolerance=model.tolerance)
    if variant == "plane":
        model = _on_the_ground(model, par)
    require_no_collisions(model, "folded at its three corners")
    return MirrorTripod(model, sheet, variant, par, time.perf_counter() - t0)


def _end_rulings(panel: Panel) -> list:
    """The panel's two end rulings: (u, u), (0, 1) and their 3D points, at its start and end."""
    return [(uu, ss, panel.patch.points(np.array(uu), np.array(ss)))
            for uu, ss in (((panel.domain[0],) * 2, (0.0, 1.0)), ((panel.domain[1],) * 2, (0.0, 1.0)))]


def _place_leg(panel: Panel, panels, ends) -> Panel:
    """Place a half-leg patch in the pattern: its development's first ruling onto the ruling where
    it meets the flat top (upper parts) or the upper part's last ruling (tip parts); ``ends``
    holds :func:`_end_rulings` of each of the placed ``panels``."""
    patch = panel.patch
    u0 = patch.domain[0]
    x3 = patch.points([u0, u0], [0.0, 1.0])
    # find the placed panel whose edge holds these two 3D points: a trapezoid or an upper part
    for other, rulings in zip(panels, ends):
        for uu, ss, y3 in rulings:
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
            parts = legs[(k, side)]
            seams += [_seam(a[1], "end", b[1], "start") for a, b in zip(parts[:-1], parts[1:])]
        # the two halves of a leg meet along the bisector (the directrix: v = 0 unless flipped)
        for (_, a, fa, *_), (_, b, fb, *_) in zip(legs[(k, "+")], legs[(k, "-")]):
            seams.append(_seam(a, "upper" if fa else "lower", b, "upper" if fb else "lower"))
        plus, minus = legs[(k, "+")][0][1], legs[((k + 1) % 3, "-")][0][1]
        seams.append(_seam(trapezoids[k], "start", plus, "start"))
        seams.append(_seam(trapezoids[k], "end", minus, "start"))
    return seams


def _plane(lay, k: int, legs, panels, par: MirrorTripodParameters):
    """Mirror plane k: through the two perimeter points of crease k, tilted about their axis."""
    j = (k + 1) % 3
    points = []
    for key in ((k, "+"), (j, "-")):
        name, _, flip, _, _ = [part for part in legs[key] if part[4]][-1]    # the last above the crease's end
        panel = next(p for p in panels if p.name == name)
        s = 0.0 if flip else 1.0               # the perimeter side of the panel
        points.append(panel.points3d([panel.domain[1]], [s])[0])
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


def _edge_points(panel: Panel, edge: str, u: np.ndarray) -> np.ndarray:
    """3D points of one outline edge of ``panel`` (``FoldedModel.outline_edges``) at ``u`` in [0, 1]."""
    u0, u1 = panel.domain
    if edge in ("start", "end"):
        return panel.points3d(np.full(len(u), u0 if edge == "start" else u1), u)
    return panel.points3d(u0 + u * (u1 - u0), np.full(len(u), 0.0 if edge == "lower" else 1.0))


def _highest_outline_point(model: FoldedModel) -> tuple[float, str]:
    """The highest point of the folded sheet's outline: (z, panel name), each edge sampled and
    its highest sample refined by a bounded search; of panels as high to rounding (the symmetric
    ones) the first is named."""
    from scipy.optimize import minimize_scalar

    best, where = -np.inf, ""
    tie = 1e-9 * model.size
    t = np.linspace(0.0, 1.0, 257)
    for panel in model.panels:
        for edge in model.outline_edges(panel):
            z = _edge_points(panel, edge, t)[:, 2]
            i = int(np.argmax(z))
            lo, hi = t[max(i - 1, 0)], t[min(i + 1, len(t) - 1)]
            found = minimize_scalar(lambda x: -_edge_points(panel, edge, np.array([x]))[0, 2], bounds=(lo, hi),
                                    method="bounded", options={"xatol": 1e-12})
            top = max(float(z[i]), -float(found.fun))
            if top > best + tie:
                best, where = top, panel.name
            best = max(best, top)
    return best, where


def _on_the_ground(model: FoldedModel, par: MirrorTripodParameters) -> FoldedModel:
    """The folded sheet trimmed by the ground plane (the boundary laid on the ground, exactly),
    or GeometryError where its outline does not reach the ground everywhere.  The folded shape
    hangs from the top independently of ``height`` (the legs run on below the ground), so the
    outline's highest point, ``depth`` below the top, gives the limit: height < depth."""
    z, where = _highest_outline_point(model)
    depth = par.height - z
    if z >= -1e-9 * model.size:
        raise GeometryError(
            f"tripod by method c, variant 'plane': the boundary reaches the ground only for "
            f"height/size below {depth / par.size:.4g} (the sheet's edge on {where!r} comes up to "
            f"{depth:.4g} mm below the top), got height/size = {par.height / par.size:.4g}; lower "
            "the height, or move the creases inward (a larger reach or tilt)")
    trimmed = trim(model, np.zeros(3), -_Z, what="the ground plane")
    t = np.linspace(0.0, 1.0, 65)
    off = max(float(np.abs(_edge_points(p, e, t)[:, 2]).max()) for p in trimmed.panels
              for e in trimmed.outline_edges(p))
    if off > 1e-12 * trimmed.size:    # pragma: no cover - the trim is an exact plane section
        raise GeometryError(f"tripod by method c, variant 'plane': the trimmed boundary is {off:.2g} mm off the ground")
    return trimmed
