"""The curved-folded tripod (the paper's case study), built by the constructive method (b).

Three curved creases around a triangular top.  The **top surface** is a flat middle (the top
triangle, its corners cut off by the legs' G1 lines) plus one generalised cylinder per corner: the
**leg**, whose rulings are perpendicular to the corner's bisector and whose directrix, in the
bisector's vertical plane, turns down on a circular arc of radius ``radius`` through ``leg_angle``
and then runs straight to the ground.  Each **side flap** is a planar triangle hanging from one
straight crease segment (an edge of the top triangle between two G1 lines) down to its apex P3,
plus two cones with apex P3 across the curved creases on the two legs.  Each crease thus runs
leg → straight segment → leg, and every crease point on a leg is found in closed form from the
cone condition |X − P3| = |X̃ − P3'| (:mod:`nurbsfold.methods.constructive.construction`), with the crease
tangent at the top the intersection of the side plane with the top plane — input variant (2).

Variants (the three of the paper's case study):

- ``basic``: the flap apices at ``apex_height`` above the ground, legs cut at the ground;
- ``plane``: the apices on the ground, so the whole boundary lies in the ground plane;
- ``straight`` (default): as ``plane`` and the boundary edges are straight lines — the sheet is a
  triangle.  This closes under two conditions per leg and flap (the two creases of a leg meet on
  the ground; the two boundary rulings at each apex are collinear in the development), settled by
  a root finder adjusting each leg's radius and each flap's tilt.

All lengths in mm, angles in degrees.  Non-symmetric tripods come from other corner angles of the
top triangle (``angle_1``, ``angle_2``) or a shifted apex (``apex_shift``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..sheet.crease import Crease
from ..errors import GeometryError, InputError, NurbsfoldError
from ..methods.constructive.construction import Cone, construct, crease_terms, solutions_2d
from ..sheet.model import FoldedModel, Seam
from ..geometry.nurbs import NurbsCurve, fit_rational
from ..sheet.panel import IDENTITY, Panel, RigidMotion, rigid_fit
from ..geometry.patch import DevelopablePatch
from .tripod_parameters import TripodParameters

VARIANTS = ("basic", "plane", "straight")
_Z = np.array([0.0, 0.0, 1.0])
_WIDTH_MARGIN = 1.6      # first leg patch width relative to its G1 line (then fitted to the creases)
_EXTENT_MARGIN = 0.1     # the fitted leg reaches this far (in G1 widths) past its creases
_EXTENT_LIMIT = 50.0     # creases farther out (in G1 widths) are left to construct() to refuse
#: The creases' fits t(u) start with each span of the leg's directrix (arc, line) halved this
#: often: at the fit's 1e-12 a crease needs at least these 16 spans, 32 in the straight variant
#: (whose creases end in the corners of its triangle) — every span of the coarser rounds was
#: refined, on every variant and proportion measured — so their fits are skipped.
_FIT_HALVINGS = {"basic": 3, "plane": 3, "straight": 4}


@dataclass
class Tripod:
    """A built tripod: the folded model and what the build found."""

    model: FoldedModel
    variant: str
    parameters: TripodParameters
    radii: np.ndarray             # per leg (solved in 'straight')
    tilts: np.ndarray             # per flap, deg (solved in 'straight')
    closure: float                # residual of the closure conditions ('straight'), relative
    build_time: float
    #: the closure's Jacobian d(residual)/d(radii, tilts) at the solution ('straight': the
    #: Broyden estimate, reused by a rebuild that starts from this tripod), else None
    closure_jacobian: np.ndarray | None = None
    #: residual evaluations the closure solve took ('straight')
    closure_evaluations: int = 0


# ------------------------------------------------------------------------------ layout
@dataclass
class _Layout:
    corners: np.ndarray          # (3, 3) top triangle B_k, counter-clockwise, at z = height
    outward: np.ndarray          # (3, 3) unit outward bisectors b_k (horizontal)
    g1: np.ndarray               # (3, 3) G1 line centres
    a: np.ndarray                # (3, 3) crease k leaves the flat top at a_k (leg k) ...
    b: np.ndarray                # (3, 3) ... and b_k (leg k + 1)
    centre: np.ndarray


def layout(par: TripodParameters) -> _Layout:
    a1, a2 = np.radians(par.angle_1), np.radians(par.angle_2)
    a3 = np.pi - a1 - a2
    # triangle with side B1B2 = size and angles a1 at B1, a2 at B2 (law of sines)
    s12 = par.size
    s13 = s12 * np.sin(a2) / np.sin(a3)
    b1, b2 = np.array([0.0, 0.0]), np.array([s12, 0.0])
    b3 = s13 * np.array([np.cos(a1), np.sin(a1)])
    tri = np.array([b1, b2, b3])
    tri -= tri.mean(axis=0)
    corners = np.column_stack([tri, np.full(3, par.height)])
    outward, g1, a, b = (np.zeros((3, 3)) for _ in range(4))
    for k in range(3):
        prev_, this, next_ = corners[k - 1], corners[k], corners[(k + 1) % 3]
        bis = _unit(_unit(this - prev_) + _unit(this - next_))
        outward[k] = bis
        g1[k] = this - par.truncation * bis
        # where the G1 line (through g1, normal bis) meets the two edges at this corner
        for target, other in ((a, next_), (None, prev_)):
            e = _unit(other - this)
            t = -par.truncation / np.dot(e, bis)
            if not 0 < t < np.linalg.norm(other - this) / 2:
                raise GeometryError(f"tripod: truncation {par.truncation} mm cuts corner {k + 1} past "
                                    "the middle of its edges; make it smaller")
            if target is a:
                a[k] = this + t * e
            else:
                b[k - 1] = this + t * e
    return _Layout(corners, outward, g1, a, b, corners.mean(axis=0))


def _unit(v):
    return v / np.linalg.norm(v)


def _z_cross(v: np.ndarray) -> np.ndarray:
    """ẑ × v of one vector (what ``np.cross(_Z, v)`` computes)."""
    return np.array([-v[1], v[0], 0.0])


def _cross_z(v: np.ndarray) -> np.ndarray:
    """Row-wise v × ẑ of (n, 3) arrays (what ``np.cross(v, _Z)`` computes)."""
    return np.stack([v[:, 1], -v[:, 0], np.zeros(len(v))], axis=1)


def leg_directrix(lay: _Layout, k: int, radius: float, par: TripodParameters,
                  beyond: float = 0.0) -> NurbsCurve:
    """Arc of ``radius`` through ``leg_angle`` from the G1 line, then straight to the ground (and
    ``beyond`` mm further, below it)."""
    theta, length, r = _leg_shape(k, radius, par, beyond)
    bis, top = lay.outward[k], lay.g1[k]
    centre = top - radius * _Z
    arc = NurbsCurve.circular_arc(centre, radius, 0.0, theta, x_axis=_Z, y_axis=bis)
    p0, p1, p2 = arc.poles
    c = arc.weights[1]
    tangent = np.cos(theta) * bis - np.sin(theta) * _Z
    ground = p2 + length * tangent
    if not beyond:
        ground[2] = 0.0                          # exactly on the ground
    # The line continues the arc as a rational quadratic span whose middle weight and pole make the
    # *homogeneous* curve C1 at the joint: then the joint knot can be single and the leg surface is
    # C1 (OCCT offsets only C1 surfaces into solids).
    w_m = 1 + r * (1 - c)
    p_m = p2 + (r * c / w_m) * (p2 - p1)
    span = r * theta
    double = NurbsCurve(2, [0, 0, 0, theta, theta, theta + span] + [theta + span] * 2,
                        np.vstack([p0, p1, p2, p_m, ground]), np.array([1.0, c, 1.0, w_m, 1.0]))
    return fit_rational(lambda u: double.homogeneous(u)[0], lambda u: double.homogeneous(u)[1], 2,
                        np.array([0, 0, 0, theta, theta + span, theta + span, theta + span]))


def _leg_shape(k: int, radius: float, par: TripodParameters, beyond: float = 0.0):
    """(turn θ of the arc, length of the straight part, its parameter span over the arc's) of
    leg k's directrix, or the GeometryError that the leg cannot be built."""
    theta, length, r = _leg_shapes(np.array([radius], float), par, beyond, legs=[k])
    return theta, float(length[0]), float(r[0])


def _leg_shapes(radii: np.ndarray, par: TripodParameters, beyond: float = 0.0, legs=(0, 1, 2)):
    """:func:`_leg_shape` of the legs numbered ``legs`` with ``radii`` at once: θ and arrays of
    the lengths and spans, or the GeometryError for the first leg that cannot be built."""
    theta = np.radians(par.leg_angle)
    drop = radii * (1 - np.cos(theta))
    for i in np.flatnonzero(drop >= par.height)[:1]:
        raise GeometryError(f"tripod leg {legs[i] + 1}: an arc of radius {radii[i]:.4g} mm through "
                            f"{par.leg_angle} deg drops {drop[i]:.4g} mm, more than the height {par.height} mm")
    length = (par.height - drop) / np.sin(theta) + beyond
    r = (length / radii) / theta
    # the rational span of the line has its middle pole (r c / w_m)·R tan(θ/2) past the arc's end
    # (c = cos(θ/2) the arc's middle weight, w_m = 1 + r (1 − c)); it must lie before the ground
    c = np.cos(theta / 2)
    for i in np.flatnonzero(r * c / (1 + r * (1 - c)) * radii * np.tan(theta / 2) >= length)[:1]:
        raise GeometryError(f"tripod leg {legs[i] + 1}: the straight part of the leg is too short for its arc")
    return theta, length, r


def _apex(lay: _Layout, k: int, tilt_deg: float, par: TripodParameters, variant: str) -> np.ndarray:
    return _apices(lay, np.full(3, tilt_deg, float), par, variant)[k]


def _apices(lay: _Layout, tilts: np.ndarray, par: TripodParameters, variant: str) -> np.ndarray:
    """The three flap apices P3 (3, 3): below the middle of each crease segment (shifted by
    ``apex_shift`` along it), tilted outward by ``tilts`` (deg)."""
    along = lay.b - lay.a
    along = along / np.linalg.norm(along, axis=1)[:, None]
    out = _cross_z(along)                        # outward normal of edge k (counter-clockwise top)
    drop = par.height - (par.apex_height if variant == "basic" else 0.0)
    mid = (lay.a + lay.b) / 2 + par.apex_shift * along
    return mid + (drop * np.tan(np.radians(tilts)))[:, None] * out - drop * _Z


def _flat_apex(lay: _Layout, k: int, apex: np.ndarray) -> np.ndarray:
    """P3 unfolded about its crease segment into the plane of the top (outside the top)."""
    return _flat_apices(lay, np.asarray(apex, float)[None, :], rows=[k])[0]


def _flat_apices(lay: _Layout, apices: np.ndarray, rows=(0, 1, 2)) -> np.ndarray:
    """The flap apices (n, 3) of the crease segments ``rows`` of the layout unfolded about them, (n, 2)."""
    rows = list(rows)
    a3, b3 = lay.a[rows], lay.b[rows]
    a, b = a3[:, :2], b3[:, :2]
    ra, rb = np.linalg.norm(apices - a3, axis=1), np.linalg.norm(apices - b3, axis=1)
    d = np.linalg.norm(b - a, axis=1)
    x = (ra ** 2 - rb ** 2 + d ** 2) / (2 * d)
    h = np.sqrt(np.maximum(ra ** 2 - x ** 2, 0.0))
    ex = (b - a) / d[:, None]
    return a + x[:, None] * ex + h[:, None] * np.stack([ex[:, 1], -ex[:, 0]], axis=1)   # right of a→b


def _leg_panel(lay: _Layout, k: int, radius: float, par: TripodParameters,
               extent=(-0.5 * _WIDTH_MARGIN, 0.5 * _WIDTH_MARGIN), directrix=None, arc=None) -> Panel:
    """Leg k, the cylinder over its directrix (``leg_directrix``, unless given); ``extent`` is the
    span of its rulings across the directrix, in units of the G1 line's width (counter-clockwise
    positive); ``arc`` the directrix's arc length (an Integral) where it was measured already."""
    if directrix is None:
        directrix = leg_directrix(lay, k, radius, par)
    along = _z_cross(lay.outward[k])              # ruling direction, counter-clockwise
    width = np.linalg.norm(lay.a[k] - lay.b[k - 1])
    p = directrix.with_poles(directrix.poles + extent[0] * width * along)
    q = directrix.with_poles(directrix.poles + extent[1] * width * along)
    # a cylinder by construction: the directrix and its translate across the leg
    # (the directrix lies in the bisector's vertical plane, perpendicular to the rulings: it is
    # the cylinder's orthogonal section, its arc length the development's unrolled length)
    patch = DevelopablePatch.constructed(p, q, "cylinder", direction=along, name=f"leg {k + 1}", unrolled=arc)
    u0 = patch.domain[0]
    dev = patch.development.points([u0, u0], [0.0, 1.0])
    placement, _ = rigid_fit(dev, np.array([p.poles[0][:2], q.poles[0][:2]]))
    return Panel(patch, 0.0, 1.0, IDENTITY, placement, f"leg {k + 1}")


def _fitted_legs(lay, par, radii, apices) -> list[Panel]:
    """The legs, each just wide enough for its two creases (plus a margin): the creases' closed
    forms v*(u) across the leg's directrix (:func:`_crease_offsets`) give their reach.  A crease
    that runs off far (a ruling nearly parallel to it) keeps the nominal width, so construct()
    names the ruling."""
    from ..geometry.integral import Integral

    directrices = [leg_directrix(lay, k, radii[k], par) for k in range(3)]
    arcs = [Integral(d) for d in directrices]
    reach = [[-0.5, 0.5] for _ in range(3)]     # the G1 line, where both creases start
    sampled = [_sampled(d, a) for d, a in zip(directrices, arcs)]     # each leg's two creases share them
    for k in range(3):
        flat = _flat_apex(lay, k, apices[k])
        for j in (k, (k + 1) % 3):
            offset = _crease_offsets(lay, j, directrices[j], arcs[j], apices[k], flat, sampled=sampled[j])
            if np.all(np.isfinite(offset)) and np.abs(offset).max() < _EXTENT_LIMIT:
                reach[j] += [offset.min(), offset.max()]
    return [_leg_panel(lay, k, radii[k], par, (min(reach[k]) - _EXTENT_MARGIN, max(reach[k]) + _EXTENT_MARGIN),
                       directrices[k], arcs[k]) for k in range(3)]


def _sampled(directrix: NurbsCurve, arc, samples: int = 257):
    """The directrix's points G(u) and arc lengths s(u) at ``samples`` uniform parameters."""
    u = np.linspace(*directrix.domain, samples)
    return directrix(u), arc(u)


def _crease_offsets(lay, j, directrix: NurbsCurve, arc, apex, flat, samples: int = 257,
                    sampled=None) -> np.ndarray:
    """Where the crease of the cone with ``apex`` (and 2D apex ``flat``) crosses the rulings of
    leg j at ``samples`` rulings, in G1 widths across its directrix (counter-clockwise positive).

    The leg unrolls onto the pattern as the top's continuation (see :func:`_closure`): the ruling
    at u is G(u) + w·L in 3D and Q(u) + w·L' in the pattern, G the directrix's point, Q = g1 +
    s(u)·b (s its arc length), and the crease lies where |X − A| = |X̃ − A'|, linear in w — the
    constructive crease v*(u) on a leg as wide as the G1 line per unit of v, without building
    the leg (:func:`_crease_v` on a built leg is the reference the tests compare with).
    ``sampled``: :func:`_sampled` of the directrix, where evaluated already."""
    points, lengths = sampled if sampled is not None else _sampled(directrix, arc, samples)
    bis = lay.outward[j]
    along = _z_cross(bis)
    g = points - apex
    q = lay.g1[j][:2] + lengths[:, None] * bis[:2] - flat
    with np.errstate(divide="ignore", invalid="ignore"):
        w = (np.einsum("ij,ij->i", q, q) - np.einsum("ij,ij->i", g, g)) / (2 * (g @ along - q @ along[:2]))
    return w / np.linalg.norm(lay.a[j] - lay.b[j - 1])


def _crease_v(leg: Panel, cone: Cone, tangent, hint, u: np.ndarray):
    """(v*(u), A') of the crease that ``cone`` makes across ``leg``, with the 2D apex A' the
    solution nearest ``hint``."""
    cands, p13, p12 = solutions_2d(leg, cone, tangent=tangent)
    a2 = min(cands, key=lambda c: np.linalg.norm(c - hint))
    num, den, _ = crease_terms(leg, u, cone, a2, p13, p12)
    return num / den, a2


def _v_on_top_ruling(panel: Panel, point: np.ndarray) -> float:
    (p,), (e,) = panel.patch.rulings([panel.domain[0]])
    return float(np.dot(point - p[0], e[0]) / np.dot(e[0], e[0]))


# ---------------------------------------------------------------------------- closure
def _crease_inputs(lay, legs, apices, k):
    """For flap k: (leg panel, tangent input, 2D apex hint) of its two cones (a on leg k, b on k+1)."""
    along = _unit(lay.b[k] - lay.a[k])
    hint = _flat_apex(lay, k, apices[k])
    leg_a, leg_b = legs[k], legs[(k + 1) % 3]
    ta = ((leg_a.domain[0], _v_on_top_ruling(leg_a, lay.a[k])), -along)
    tb = ((leg_b.domain[0], _v_on_top_ruling(leg_b, lay.b[k])), along)
    return (leg_a, ta, hint), (leg_b, tb, hint)


def _ground_points(lay, legs, apices):
    """Per flap: the 2D apex and, on each of its legs, v* and the 2D crease point at the ground."""
    out = []
    for k in range(3):
        sides = []
        for leg, tangent, hint in _crease_inputs(lay, legs, apices, k):
            ug = np.array([leg.domain[1]])
            v, a2 = _crease_v(leg, Cone(apices[k]), tangent, hint, ug)
            v = float(v[0])
            sides.append((v, leg.patch.development.points(ug, [v])[0] @ leg.placement.matrix.T
                          + leg.placement.offset, a2))
        out.append(sides)
    return out


def _closure(lay, par, radii, tilts):
    """The straight variant's six closure conditions in closed form, without building a patch:
    per leg, its two creases' ground points (v on the leg) must coincide; per flap, its two
    creases' ground points in the pattern and its flat apex must be collinear.

    Leg k is the cylinder over its directrix (an arc of ``radius`` through ``leg_angle``, then a
    line to the ground) along the unit ruling direction L; it unrolls onto the pattern as the
    top's continuation: the ground ruling is G + w·L in 3D and Q + w·L' in the pattern, G the
    directrix's ground point, Q = g1 + s_g·b (the G1 line's centre plus the directrix's length
    along the outward bisector).  The flap's 2D apex A' is the apex unfolded about its crease
    segment (it meets both inputs of the crease's construction: |A' − a| = |A − a| and the
    crease tangent's condition along the segment), and on each ruling the crease lies where
    |X − A| = |X̃ − A'|, linear in w:

        w = (|Q − A'|² − |G − A|²) / (2 [(G − A)·L − (Q − A')·L'])

    (the constructive crease v*(u) of :mod:`nurbsfold.methods.constructive.construction` on the
    ground ruling).  :func:`_closure_from_patches` is the same residual from built leg patches."""
    radii, tilts = np.asarray(radii, float), np.asarray(tilts, float)
    theta, length, _ = _leg_shapes(radii, par)
    bis = lay.outward
    end = lay.g1 + radii[:, None] * (np.sin(theta) * bis + (np.cos(theta) - 1) * _Z)
    ground = end + length[:, None] * (np.cos(theta) * bis - np.sin(theta) * _Z)
    ground[:, 2] = 0.0
    pattern = lay.g1[:, :2] + (radii * theta + length)[:, None] * bis[:, :2]
    along = -_cross_z(bis)
    width = np.linalg.norm(lay.a - lay.b[[2, 0, 1]], axis=1) * _WIDTH_MARGIN
    apices = _apices(lay, tilts, par, "straight")
    flat = _flat_apices(lay, apices)
    # flap k's two creases: on leg k (side a) and on leg k + 1 (side b); arrays (flap, side, ...)
    legs = np.array([[0, 1], [1, 2], [2, 0]])
    g, q, ell = ground[legs] - apices[:, None], pattern[legs] - flat[:, None], along[legs]
    w = (np.sum(q ** 2, axis=2) - np.sum(g ** 2, axis=2)) / \
        (2 * (np.sum(g * ell, axis=2) - np.sum(q * ell[..., :2], axis=2)))
    d = q + w[..., None] * ell[..., :2]                  # the ground points from the flat apex
    res = np.empty(6)
    # leg k carries crease k (side a of flap k) and crease k-1 (side b of flap k-1)
    res[0::2] = (w[:, 0] - w[[2, 0, 1], 1]) / width
    da, db = d[:, 0], d[:, 1]
    res[1::2] = (da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]) / (np.linalg.norm(da, axis=1) * np.linalg.norm(db, axis=1))
    return res


def _closure_from_patches(lay, par, radii, tilts):
    """:func:`_closure` from built leg patches and their developments (the constructive crease
    v* on each leg's ground ruling): the reference the closed form is tested against."""
    legs = [_leg_panel(lay, k, radii[k], par) for k in range(3)]
    apices = [_apex(lay, k, tilts[k], par, "straight") for k in range(3)]
    ground = _ground_points(lay, legs, apices)
    res = []
    for k in range(3):
        res.append(ground[k][0][0] - ground[k - 1][1][0])
        (_, c_a, a2), (_, c_b, _) = ground[k]
        da, db = c_a - a2, c_b - a2
        res.append((da[0] * db[1] - da[1] * db[0]) / (np.linalg.norm(da) * np.linalg.norm(db)))
    return np.array(res)


def _closure_bounds(par):
    lower = np.r_[np.full(3, 1e-3 * par.size), np.full(3, -59.0)]
    upper = np.r_[np.full(3, np.inf), np.full(3, 79.0)]
    return lower, upper


def _broyden(f, x0, lower, upper, scale, jacobian=None, max_iter: int = 40):
    """Newton steps on the closure with Broyden's rank-one updates of the Jacobian (the first
    one by forward differences unless ``jacobian`` is given, e.g. a previous solve's), halved
    back into the bounds and while the residual grows more than twofold.  Returns
    (x, residual, jacobian, evaluations), or None where a step leaves the bounds or stalls
    (then the caller falls back to the trust-region solve)."""
    x = np.clip(x0, lower + 1e-9, upper - 1e-9)
    fx = f(x)
    count = 1
    if jacobian is None:
        jacobian = np.empty((len(fx), len(x)))
        for j in range(len(x)):
            h = 1e-7 * scale[j]
            step = np.zeros(len(x))
            step[j] = h
            jacobian[:, j] = (f(x + step) - fx) / h
            count += 1
    jacobian = np.array(jacobian, dtype=float)
    for _ in range(max_iter):
        if np.abs(fx).max() <= 1e-14:
            return x, fx, jacobian, count
        try:
            dx = -np.linalg.solve(jacobian, fx)
        except np.linalg.LinAlgError:
            return None
        for _ in range(12):                       # backtrack into the bounds and to a smaller residual
            x_new = x + dx
            if np.all(x_new > lower) and np.all(x_new < upper):
                f_new = f(x_new)
                count += 1
                if np.abs(f_new).max() < max(np.abs(fx).max() * 2, 1e-13):
                    break
            dx = dx / 2
        else:
            return None
        df = f_new - fx
        jacobian += np.outer(df - jacobian @ dx, dx) / np.dot(dx, dx)
        if np.abs(f_new).max() >= np.abs(fx).max() and np.abs(dx / scale).max() < 1e-15:
            return x_new, f_new, jacobian, count          # no further progress: at rounding
        x, fx = x_new, f_new
    return (x, fx, jacobian, count) if np.abs(fx).max() <= 1e-12 else None


def _solve_straight(lay, par, start=None, method: str = "broyden"):
    """Radii and tilts that close the straight variant's boundary into a triangle.

    ``method="broyden"`` (default): Newton steps with Broyden updates (warm-started from
    ``start``: its solution and Jacobian), falling back to ``"least_squares"``, the bounded
    trust-region solve with a finite-difference Jacobian.  Returns (radii, tilts, residual,
    jacobian or None, residual evaluations)."""
    x0 = np.r_[np.full(3, par.radius), np.full(3, par.tilt)] if start is None else \
        np.r_[start.radii, start.tilts]
    calls = [0]

    def f(x):
        calls[0] += 1
        try:
            return _closure(lay, par, x[:3], x[3:])
        except NurbsfoldError:
            return np.full(6, 10.0)

    lower, upper = _closure_bounds(par)
    scale = np.r_[np.full(3, par.radius), np.full(3, 10.0)]
    found = None
    if method == "broyden":
        warm = None if start is None else start.closure_jacobian
        found = _broyden(f, x0, lower, upper, scale, warm)
        if found is None and warm is not None:          # a stale Jacobian: estimate it afresh
            found = _broyden(f, x0, lower, upper, scale)
    elif method != "least_squares":
        raise InputError(f"closure method {method!r}: must be 'broyden' or 'least_squares'")
    if found is not None:
        x, fx, jacobian, _ = found
    else:
        from scipy.optimize import least_squares      # imported on first solve: the CLI starts fast

        sol = least_squares(f, np.clip(x0, lower + 1e-9, upper - 1e-9), bounds=(lower, upper),
                            x_scale=scale, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
        x, fx, jacobian = sol.x, f(sol.x), None
    residual = float(np.abs(fx).max())
    if residual > 1e-10:
        raise GeometryError(f"tripod 'straight': the boundary cannot be closed into a triangle for "
                            f"these proportions (closure residual {residual:.2g}); try another height, "
                            "size, truncation or leg_angle")
    return x[:3], x[3:], residual, jacobian, calls[0]


# ------------------------------------------------------------------------------- build
def build_tripod(variant: str = "straight", parameters: TripodParameters | None = None,
                 start: "Tripod | None" = None, **overrides) -> Tripod:
    """Build the tripod by method (b).

    ``start`` (a previously built tripod) seeds the ``straight`` variant's closure solve with its
    solved radii and tilts — the interactive case, rebuilding after a small parameter change.

    Examples
    --------
    >>> tri = build_tripod("plane")
    >>> len(tri.model.creases), sorted({p.kind for p in tri.model.patches})
    (9, ['cone', 'cylinder', 'plane'])
    """
    t0 = time.perf_counter()
    if variant not in VARIANTS:
        raise InputError(f"tripod variant {variant!r}: must be one of {', '.join(VARIANTS)}")
    par = parameters or TripodParameters()
    if overrides:
        par = replace(par, **overrides)
    if variant == "basic" and par.apex_height >= par.height:
        raise InputError(f"tripod parameter apex_height: {par.apex_height} mm must be below the "
                         f"height {par.height} mm")
    lay = layout(par)
    jacobian, evaluations = None, 0
    if variant == "straight":
        radii, tilts, closure, jacobian, evaluations = _solve_straight(lay, par, start)
    else:
        radii, tilts, closure = np.full(3, par.radius), np.full(3, par.tilt), 0.0
    apices = [_apex(lay, k, tilts[k], par, variant) for k in range(3)]
    legs = _fitted_legs(lay, par, radii, apices)
    panels, creases, seams = [], [], []
    leg_creases = {k: [] for k in range(3)}      # (construction, side index in the leg)
    cones = []
    for k in range(3):
        for j, (leg_index, (leg, tangent, hint)) in enumerate(
                zip((k, (k + 1) % 3), _crease_inputs(lay, legs, apices, k))):
            c = construct(leg, Cone(apices[k]), tangent=tangent, choose=hint, halvings=_FIT_HALVINGS[variant],
                          name=f"cone {k + 1}{'ab'[j]}")
            legs[leg_index] = c.input
            leg_creases[leg_index].append(c)
            cones.append((k, j, c))
    # top: a fan of planar triangles around the centre; flaps: planar triangles down to P3
    ring = []
    for k in range(3):
        ring += [("crease", k, lay.a[k], lay.b[k]), ("g1", (k + 1) % 3, lay.b[k], lay.a[(k + 1) % 3])]
    fan = []
    for kind, k, start, end in ring:
        edge = NurbsCurve.line(start, end)
        patch = DevelopablePatch.constructed(edge, edge.with_poles(np.tile(lay.centre, (2, 1))), "plane",
                                             name=f"top {kind} {k + 1}")     # a triangle of the top
        fan.append((kind, k, Panel(patch, 0.0, 1.0, IDENTITY, place_flat(patch), patch.name)))
    flaps = []
    for k in range(3):
        edge = NurbsCurve.line(lay.a[k], lay.b[k])
        patch = DevelopablePatch.constructed(edge.with_poles(np.tile(apices[k], (2, 1))), edge, "plane",
                                             name=f"flap {k + 1}")           # a triangle to the apex
        a2 = cones[2 * k][2].apex_2d
        dev = patch.development.points([0.0, 1.0, 0.0], [1.0, 1.0, 0.0])
        placement, err = rigid_fit(dev, np.array([lay.a[k][:2], lay.b[k][:2], a2]))
        flaps.append(Panel(patch, 0.0, 1.0, IDENTITY, placement, patch.name))
    panels += [p for _, _, p in fan] + flaps + legs + [c.generated for _, _, c in cones]
    # creases: straight segments (top | flap) and curved ones (leg | cone), re-attached to the
    # final, twice-trimmed leg panels
    for (kind, k, top), flap in zip([f for f in fan if f[0] == "crease"], flaps):
        creases.append(Crease((top, flap), ("lower", "upper"), name=f"crease {k + 1} top"))
    for k, j, c in cones:
        leg = legs[k if j == 0 else (k + 1) % 3]
        side = c.crease.sides[0]
        creases.append(Crease((leg, c.generated), (side, c.crease.sides[1]),
                              name=f"crease {k + 1} leg {'ab'[j]}"))
    # smooth seams: around the fan, top | leg along the G1 lines, flap | cone along P3 rulings
    for i in range(6):
        seams.append(Seam(fan[i][2].patch, "end", fan[(i + 1) % 6][2].patch, "start"))
    for kind, k, top in fan:
        if kind == "g1":
            seams.append(Seam(legs[k].patch, "start", top.patch, "lower"))
    for k, j, c in cones:
        cone = c.generated
        flap_end = "start" if j == 0 else "end"
        seams.append(Seam(flaps[k].patch, flap_end, cone.patch, "start",
                          reversed=c.crease.sides[1] == "lower"))
    model = FoldedModel(panels, creases, seams, name=f"tripod-b-{variant}")
    return Tripod(model, variant, par, np.asarray(radii), np.asarray(tilts), closure,
                  time.perf_counter() - t0, jacobian, evaluations)


def place_flat(patch: DevelopablePatch):
    """Placement of a patch lying in the top plane: its development onto its own (x, y).  The
    development projects onto the patch's plane along a frame (a, b) from an origin o; with the
    normal up (+z: a, b horizontal) its inverse on (x, y) is the rotation [a b] (the columns a, b
    in x, y) and the offset o's (x, y), in closed form; else the rigid fit of its corners."""
    dev = patch.development
    frame = dev.frame[:, :2]
    if np.abs(dev.frame[:, 2]).max() <= 1e-14 and np.linalg.det(frame) > 0:
        return RigidMotion(frame.T.copy(), dev.origin[:2].copy())
    u = np.array(patch.domain)
    src = patch.development.points(np.r_[u, u[:1]], [0.0, 0.0, 1.0])
    dst = patch.points(np.r_[u, u[:1]], [0.0, 0.0, 1.0])[:, :2]
    motion, _ = rigid_fit(src, dst)
    return motion
