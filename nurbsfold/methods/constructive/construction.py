"""Method (b): the constructive crease, per ruling, in closed form (the paper's method (b); Lotus-style).

From an input panel X = p + v·e (folded, 3D) with its flat image X̃ = p̃ + v·ẽ (|e| = |ẽ|), a
**cone** with apex A (3D) and A' (2D) is generated across the crease found on every ruling where
|X − A| = |X̃ − A'| — the v² terms cancel:

    v*(u) = (|p̃ − A'|² − |p − A|²) / (2 [(p − A)·e − (p̃ − A')·ẽ]),

and a **generalised cylinder** with unit direction d (3D) and d' (2D), through P1 / P1', where
(X − P1)·d = (X̃ − P1')·d':

    v*(u) = [(P1 − p)·d − (P1' − p̃)·d'] / [e·d − ẽ·d'].

A' (or d') follows from one of the paper's two inputs (:mod:`.conditions`): (1) two points P1, P2
the crease passes through (a circle–circle intersection), or (2) a point P1 with the crease's
tangent there (a line–circle intersection).  Of the two mirror solutions the default keeps the generated pattern off
the input (``choose=None``); ``choose=0`` / ``1`` picks one explicitly.

The crease is built exactly on the input patch, γ = p + t·e with t a cubic B-spline fitted to v*
(products of splines are splines), and the generated patch is exactly developable for any γ:
(1 − w)·γ + w·A is a cone, γ + w·L·d a cylinder.  The only error left is the fit of t, measured
by :meth:`Construction.isometry_error` as max | |γ − A| − |γ̃ − A'| | on a dense check grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...sheet.collisions import FLAT_FOLD, fold_defects
from ...sheet.crease import Crease
from ...geometry.fitting import fit_curve
from ...errors import GeometryError, InputError
from ...sheet.panel import IDENTITY, RigidMotion, Panel, SplineCut, rigid_fit
from ...geometry.patch import DevelopablePatch, nearly_planar
from .conditions import Cone, Cylinder, _apex, _crease_points, _direction, _on_tangent_plane, solutions_2d

_SAMPLES = 129          # rulings on which v* is checked (errors name the first bad one)


@dataclass(frozen=True)
class GeneratedCone:
    """The cone a step generated: its 3D ``apex`` and the apex's image ``apex_2d`` (A') in the
    flat pattern."""

    apex: np.ndarray
    apex_2d: np.ndarray


@dataclass(frozen=True)
class GeneratedCylinder:
    """The cylinder a step generated: its unit 3D ruling ``direction`` and the direction's image
    ``direction_2d`` (d') in the flat pattern."""

    direction: np.ndarray
    direction_2d: np.ndarray


@dataclass(frozen=True)
class Construction:
    """The result of one constructive step: the trimmed input, the generated panel, the crease.

    ``generator`` is what was generated, with its image in the flat pattern: a
    :class:`GeneratedCone` or a :class:`GeneratedCylinder` (``apex_2d`` / ``direction_2d`` and
    ``apex`` / ``direction`` read through to it, ``None`` for the other kind); ``fit_error`` the
    error of the crease's spline fit t(u) to v*(u) (in units of v).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])])
    >>> from nurbsfold import Cone, construct
    >>> step = construct(sheet.panels[0], Cone([0, 0, 130.0]), through=[(0.2, 0.5), (1.8, 0.55)],
    ...                  name="cone")
    >>> step.input.name, step.generated.name, step.crease.sides, step.crease.assignment
    ('patch 0', 'cone', ('lower', 'upper'), 'M')
    >>> step.isometry_error() < 1e-11, step.fit_error < 1e-12
    (True, True)
    >>> model = FoldedModel([step.input, step.generated], [step.crease])     # a model of the step
    >>> model
    <FoldedModel 'model': 2 panels, 1 crease>
    """

    input: Panel
    generated: Panel
    crease: Crease
    generator: GeneratedCone | GeneratedCylinder
    fit_error: float

    @property
    def apex(self) -> np.ndarray | None:
        """The cone's 3D apex (``None`` for a cylinder)."""
        return getattr(self.generator, "apex", None)

    @property
    def apex_2d(self) -> np.ndarray | None:
        """The cone's apex in the flat pattern, A' (``None`` for a cylinder)."""
        return getattr(self.generator, "apex_2d", None)

    @property
    def direction(self) -> np.ndarray | None:
        """The cylinder's 3D ruling direction (``None`` for a cone)."""
        return getattr(self.generator, "direction", None)

    @property
    def direction_2d(self) -> np.ndarray | None:
        """The cylinder's direction in the flat pattern, d' (``None`` for a cone)."""
        return getattr(self.generator, "direction_2d", None)

    def isometry_error(self, samples: int = 2001) -> float:
        """max over a dense check grid of the 3D/2D mismatch of distances to the apex (cone) or
        of heights along the direction (cylinder), relative to the input patch size."""
        u = np.linspace(*self.crease.domain, samples)
        g3, g2 = self.crease.points3d(u), self.crease.points2d(u, 0)
        g = self.generator
        if isinstance(g, GeneratedCone):
            # the generator's apex (a cone over a straight crease is a planar patch: no apex kind)
            err = np.abs(np.linalg.norm(g3 - g.apex, axis=1) - np.linalg.norm(g2 - g.apex_2d, axis=1))
        else:
            h3, h2 = (g3 - g3[0]) @ g.direction, (g2 - g2[0]) @ g.direction_2d
            err = np.abs(h3 - h2)
        return float(err.max()) / self.input.patch.size


# --------------------------------------------------------------------------- the step
_REMEMBERED_RULINGS = 16     # parameter arrays a patch remembers its folded rulings at


def _folded_rulings(panel: Panel, u):
    """Base points and rulings of the panel's patch at ``u``, folded (3D) and in the pattern
    (read-only arrays).  The patch remembers them for its last few parameter arrays and the
    panel's motion and placement: the second crease a design puts on one panel (a tripod's leg
    carries two) asks for the same samples as the first, round for round of the fit."""
    u = np.ascontiguousarray(u, dtype=float)
    memo = panel.patch.__dict__.setdefault("_folded_rulings", {})
    key = (id(panel.motion), id(panel.placement), u.shape, u.tobytes())
    if key in memo:
        return memo[key][2]
    (p,), (e,) = panel.patch.rulings(u)
    p2, e2 = panel.patch.development.rulings(u)
    out = (panel.motion(p), panel.motion.rotate(e), panel.placement(p2), panel.placement.rotate(e2))
    for a in out:
        a.setflags(write=False)
    # the motion and placement are kept with the values: their ids in the key stay theirs
    memo[key] = (panel.motion, panel.placement, out)
    if len(memo) > _REMEMBERED_RULINGS:
        del memo[next(iter(memo))]
    return out


def crease_terms(panel: Panel, u, generator: Cone | Cylinder, sol2d, p1_3, p1_2, rulings=None):
    """Numerator and denominator of v*(u) (patch parameter of the crease on each ruling);
    ``rulings`` may give ``_folded_rulings(panel, u)`` already evaluated."""
    p3, e3, p2, e2 = rulings if rulings is not None else _folded_rulings(panel, np.atleast_1d(np.asarray(u, float)))
    if isinstance(generator, Cone):
        return _cone_terms(p3, e3, p2, e2, _apex(generator), sol2d)
    else:
        d = _direction(generator)
        num = (p1_3 - p3) @ d - (p1_2 - p2) @ sol2d
        den = e3 @ d - e2 @ sol2d
        scale = np.sqrt(_row_dot(e3, e3))
    return num, den, scale


def _cone_terms(p3, e3, p2, e2, apex, apex_2d, scaled: bool = True):
    """:func:`crease_terms` of a cone with the (checked) ``apex``: numerator, denominator and
    the denominator's scale (``None`` unless ``scaled``)."""
    r3, r2 = p3 - apex, p2 - apex_2d
    num = _row_dot(r2, r2) - _row_dot(r3, r3)
    den = 2 * (_row_dot(r3, e3) - _row_dot(r2, e2))
    if not scaled:
        return num, den, None
    e3e3 = _row_dot(e3, e3)
    return num, den, np.sqrt(e3e3) * (np.sqrt(_row_dot(r3, r3)) + np.sqrt(e3e3))


def _row_dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products of (m, k) arrays, k <= 3: the column products summed in order (what
    ``np.sum(a * b, 1)`` computes, without its reduction machinery)."""
    out = a[:, 0] * b[:, 0]
    for j in range(1, a.shape[1]):
        out = out + a[:, j] * b[:, j]
    return out


def construct(panel: Panel, generator: Cone | Cylinder, *, through=None, tangent=None,
              choose=None, tolerance: float = 1e-12, degree: int = 5, spans: int = 0,
              halvings: int = 0, name: str = "") -> Construction:
    """One constructive step on ``panel`` (see the module docstring).

    Parameters
    ----------
    panel:
        The input panel (a panel of a model, or the generated panel of an earlier step).
    generator:
        :class:`Cone` (apex) or :class:`Cylinder` (direction and length).
    through:
        Input (1): two points (u, v) of the input patch the crease must pass through.
    tangent:
        Input (2): ((u, v), T) — a point of the crease and the crease's 3D tangent there.
    choose:
        Which of the two 2D solutions: 0 or 1, a 2D point (the solution nearest to it), or
        ``None`` to take the one whose pattern does not overlap the input.
    tolerance:
        Target of the fit of t(u) to v*(u), in units of v.
    degree:
        Degree of the B-spline t(u) (5: error O(h⁶); 3: O(h⁴)).
    spans:
        Start the fit of t(u) from this many uniform spans (with ``tolerance=np.inf``: exactly
        these spans, for convergence studies).
    halvings:
        Start the fit of t(u) with every span of the input's directrix halved this many times
        (a design that knows its creases need that many spans skips the fits of the coarser
        rounds; the error check still refines where they do not suffice).

    Raises
    ------
    InputError
        On malformed inputs (coincident points, a tangent off the surface, an apex on the
        tangent plane).
    GeometryError
        When neither 2D solution gives a valid crease (it leaves the panel, rulings cross, the
        generated panel folds through the input), naming the ruling.

    Examples
    --------
    Input (1), two points the crease passes through, on a cylinder sheet:

    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])])
    >>> from nurbsfold import Cone, construct
    >>> step = construct(sheet.panels[0], Cone([0, 0, 130.0]), through=[(0.2, 0.5), (1.8, 0.55)])
    >>> step.generated.patch.kind, step.isometry_error() < 1e-11
    ('cone', True)
    >>> x = sheet.panels[0].patch.points([0.2], [0.5])               # the crease passes (u, v)
    >>> float(np.linalg.norm(step.crease.points3d([0.2]) - x)) < 1e-9
    True
    >>> g3 = step.crease.points3d([1.0])[0]                          # |γ − A| = |γ̃ − A'|: isometric
    >>> g2 = step.crease.points2d([1.0])[0]
    >>> abs(float(np.linalg.norm(g3 - [0, 0, 130.0]) - np.linalg.norm(g2 - step.apex_2d))) < 1e-9
    True
    """
    cands, p1_3, p1_2 = solutions_2d(panel, generator, through=through, tangent=tangent)
    if choose is None:
        order = [0, 1]
    elif np.ndim(choose) == 1:
        order = [int(np.argmin([np.linalg.norm(c - np.asarray(choose, float)) for c in cands]))]
    else:
        order = [int(choose)]
    uv = _crease_points(panel, through, tangent)
    errors = []
    for k in order:
        try:
            return _build(panel, generator, cands[k], p1_3, p1_2, (tolerance, degree, spans, halvings), name,
                          check_overlap=choose is None, uv=uv)
        except GeometryError as exc:
            errors.append(exc)
    raise errors[0] if len(errors) == 1 else GeometryError(f"{errors[0]} (and the other solution: {errors[1]})")


def _build(panel, generator, sol2d, p1_3, p1_2, fit, name, check_overlap, uv):
    is_cone = isinstance(generator, Cone)
    u = np.linspace(*panel.domain, _SAMPLES)
    rulings = _folded_rulings(panel, u)
    num, den, scale = crease_terms(panel, u, generator, sol2d, p1_3, p1_2, rulings)
    bad = np.abs(den) <= 1e-10 * scale
    points = panel.motion(panel.patch.points(uv[:, 0], uv[:, 1]))
    flat = _on_tangent_plane(panel, uv, _apex(generator) - points if is_cone else
                             np.tile(_direction(generator), (len(points), 1)), "the apex" if is_cone else "the direction")
    if bad.any():
        i = int(np.argmax(bad))
        raise GeometryError(f"no crease on ruling u={u[i]:.6g} of {panel.name!r}: the denominator of v* vanishes"
                            + (f" ({flat})" if flat else ""))
    if flat:
        raise GeometryError(flat)
    v = num / den            # the patch parameter of the crease on each ruling
    lo, hi = panel.v(u, np.zeros_like(u)), panel.v(u, np.ones_like(u))
    slack = 1e-9 * (hi - lo)
    inside = (v >= lo - slack) & (v <= hi + slack)
    if not inside.all():
        i = int(np.argmin(inside))
        side = "lower" if v[i] < lo[i] else "upper"
        how = (f"crosses the earlier crease that bounds {panel.name!r}" if side in panel.creased
               else f"leaves {panel.name!r}")
        raise GeometryError(f"the crease {how} at ruling u={u[i]:.6g} (v*={v[i]:.6g} "
                            f"outside [{lo[i]:.6g}, {hi[i]:.6g}])")

    def v_star(uq):
        if is_cone:          # the apex checked once, not per round of the fit
            n, d_, _ = _cone_terms(*_folded_rulings(panel, uq), apex, sol2d, scaled=False)
        else:
            n, d_, _ = crease_terms(panel, uq, generator, sol2d, p1_3, p1_2)
        return (n / d_)[:, None]

    apex = _apex(generator) if is_cone else None

    tolerance, degree, spans, halvings = fit
    t = fit_curve(v_star, panel.patch.p, tolerance, degree=degree, spans=spans, pointwise=True,
                  halvings=halvings)
    fit_error = float(np.abs(t(u)[:, 0] - v).max())
    cut = SplineCut(panel.patch, t)
    _, _, p2, e2 = rulings
    # which side of the input is kept: the one opposite the generated surface in the pattern
    g2 = p2 + cut(u)[:, None] * e2
    toward = (sol2d - g2) if is_cone else np.broadcast_to(sol2d, g2.shape)
    keep_below = float(np.median(np.sum(e2 * toward, 1))) > 0
    dropped_side = "upper" if keep_below else "lower"
    if not isinstance(getattr(panel, dropped_side), float) or dropped_side in panel.creased:
        raise GeometryError(f"{name or panel.name}: this solution would cut off the crease that "
                            f"already bounds {panel.name!r} (the generated surface must lie beyond "
                            "the new crease, away from the earlier one)")
    trimmed = Panel(panel.patch, panel.lower if keep_below else cut, cut if keep_below else panel.upper,
                    panel.motion, panel.placement, panel.name,
                    tuple(sorted(set(panel.creased) | {"upper" if keep_below else "lower"})))
    gamma3 = cut.curve3d.transformed(panel.motion.matrix, panel.motion.offset)
    if is_cone:
        far = gamma3.with_poles(np.tile(_apex(generator), (len(gamma3.poles), 1)))
    else:
        far = gamma3.with_poles(gamma3.poles + generator.length * _direction(generator))
    gen_name = name or f"{'cone' if is_cone else 'cylinder'} on {panel.name}"
    # of the two orientations of the generated patch, the one whose development lands on the crease
    # by a proper motion is the one consistent with the sheet's side (the other needs a mirror).
    # A development keeps the patch's orientation (X_u × X_v becomes +z), so it is the one whose
    # rulings leave the 2D crease to the left of its direction of travel (v = 0 on the crease)
    # or to the right (v = 1 on it).  Where they leave it to one side all along, that decides,
    # and the first ruling places the development (its two ends onto the 2D crease's first point
    # and the apex A', or that point's translate by L·d'); else both are tried and the placement
    # whose residual on the crease is smaller kept.
    step = np.diff(g2, axis=0)
    turn = step[:, 0] * toward[:-1, 1] - step[:, 1] * toward[:-1, 0]
    options = ((gamma3, far, "lower"), (far, gamma3, "upper"))
    if np.median(turn) < 0:
        options = options[::-1]
    far2 = np.broadcast_to(sol2d, g2.shape) if is_cone else g2 + generator.length * sol2d
    tiny = 1e-9 * np.abs(turn).max()
    if np.all(turn > tiny) or np.all(turn < -tiny):
        first, second, crease_side = options[0]
        generated = _generated_patch(first, second, crease_side, generator, gen_name)
        placement = _first_ruling_placement(generated, crease_side, u[0], g2[0], far2[0])
    else:
        tried = []
        for first, second, side in options:
            patch = _generated_patch(first, second, side, generator, gen_name)
            motion, residual = _placement(patch, side, g2[::16], u[::16], sol2d if is_cone else None)
            tried.append((residual, side, patch, motion))
            if residual <= 1e-6 * panel.patch.size:
                break
        _, crease_side, generated, placement = min(tried, key=lambda o: o[0])
    gen_panel = Panel(generated, 0.0, 1.0, IDENTITY, placement, gen_name, (crease_side,))
    # the generated rulings in the pattern, from the 2D crease to A' (or along d')
    _check_rulings_do_not_cross(*((g2, far2) if crease_side == "lower" else (far2, g2)), crease_side, u, gen_name)
    if check_overlap and _overlaps(trimmed, gen_panel):
        raise GeometryError(f"{gen_name}: this 2D solution makes the pattern overlap the input")
    # the input lies on the crease's side away from the generated surface: along -e~ where it
    # keeps what is below the crease (+e~ else), seen from the 2D crease's chords
    inward = (-1.0 if keep_below else 1.0) * e2[:-1]
    a_side = np.sign(np.sum(step[:, 0] * inward[:, 1] - step[:, 1] * inward[:, 0]))
    crease = Crease((trimmed, gen_panel), ("upper" if keep_below else "lower", crease_side),
                    name=f"crease {panel.name} | {gen_name}").oriented(a_side)
    _check_fold(crease, u, gen_name, "apex" if is_cone else "direction")
    made = GeneratedCone(_apex(generator), sol2d) if is_cone else GeneratedCylinder(_direction(generator), sol2d)
    return Construction(trimmed, gen_panel, crease, made, fit_error)


def _generated_patch(first, second, crease_side: str, generator, name: str) -> DevelopablePatch:
    """The generated patch between the 3D crease and the apex (or the crease's translate along the
    direction): a cone or cylinder by construction (developable, of that kind — a cone whose poles
    lie in one plane is left to the checked constructor to call a plane), checked only for
    regularity (the rulings must not cross: the apex or direction off the crease's tangents)."""
    try:
        if nearly_planar(first, second):                  # the classification decides
            return DevelopablePatch(first, second, name=name)
        if isinstance(generator, Cone):
            patch = DevelopablePatch.constructed(first, second, "cone", apex=_apex(generator), name=name)
        else:
            d = _direction(generator)
            patch = DevelopablePatch.constructed(first, second, "cylinder", name=name,
                                                 direction=d if crease_side == "lower" else -d)
        patch._check_regular()
    except InputError as exc:          # a generated patch that folds back on itself
        raise GeometryError(f"{name}: generated rulings cross ({exc})") from None
    return patch


def _placement(generated: DevelopablePatch, crease_side: str, g2: np.ndarray, u: np.ndarray,
               apex2d) -> tuple[RigidMotion, float]:
    """The proper 2D rigid motion putting the generated patch's development on the crease (and
    its apex on A'), with the largest remaining distance."""
    s = 0.0 if crease_side == "lower" else 1.0
    src = generated.development.points(u, np.full(len(u), s))
    dst = g2
    if apex2d is not None:
        src = np.vstack([src, generated.development.points(u[:1], [1.0 - s])])
        dst = np.vstack([dst, apex2d])
    return rigid_fit(src, dst)


def _first_ruling_placement(generated: DevelopablePatch, crease_side: str, u0: float, crease_2d,
                            far_2d) -> RigidMotion:
    """The proper 2D rigid motion putting the generated patch's first ruling (at ``u0``) onto
    the pattern's: its crease end onto ``crease_2d``, its far end onto ``far_2d`` (the apex A',
    or the crease point's translate along d')."""
    s = 0.0 if crease_side == "lower" else 1.0
    src = generated.development.points([u0, u0], [s, 1.0 - s])
    return rigid_fit(src, np.array([crease_2d, far_2d]))[0]


def _check_rulings_do_not_cross(a: np.ndarray, b: np.ndarray, crease_side: str, u: np.ndarray, name: str):
    """Generated rulings must not cross: the 2D crease seen from the apex turns one way only
    (cone), or advances one way across the direction (cylinder); ``a`` and ``b`` are the
    rulings' ends in the pattern at s = 0 and s = 1, at ``u``."""
    ruling = b - a
    step = np.diff(a if crease_side == "lower" else b, axis=0)
    turn = ruling[:-1, 0] * step[:, 1] - ruling[:-1, 1] * step[:, 0]
    sign = np.sign(turn[np.argmax(np.abs(turn))])
    bad = turn * sign < -1e-12 * np.abs(turn).max()
    if bad.any():
        i = int(np.argmax(bad))
        raise GeometryError(f"{name}: generated rulings cross near u={u[i]:.6g}")


def _check_fold(crease: Crease, u: np.ndarray, name: str, what: str):
    """The generated panel must fold against the input along the crease: refused when its fold
    angle is 0 all along (no fold), reaches 180 deg inside the crease (folded flat onto the input;
    at an end of the crease it is a touch along the boundary, accepted) or changes sign
    between two rulings, which happens where the generated rulings cross the input's tangent plane
    (the cone's apex or the cylinder's direction on that plane there): through 0 mountain and
    valley swap, through 180 deg the generated surface folds through the input."""
    d = fold_defects(crease, u)
    where = f"the crease on {crease.panels[0].name!r}"
    if d.largest <= FLAT_FOLD:
        raise GeometryError(f"{name}: the {what} lies on the input surface's tangent plane all along "
                            f"{where}: the fold angle is 0 (no fold)")
    if d.sign_changes:
        a, b = d.where
        effect = ("the fold angle passes through 180 deg there (the generated surface folds through the input)"
                  if d.through_flat else "the fold angle passes through 0 there (mountain and valley swap)")
        raise GeometryError(f"{name}: the {what} lies on the input surface's tangent plane between rulings "
                            f"u={a:.6g} and u={b:.6g} of {crease.panels[0].name!r}: {effect}")
    if d.flat_inside:
        raise GeometryError(f"{name}: the fold angle along {where} reaches 180 deg (the generated surface "
                            "folds flat onto the input): move the " + what)


def _overlaps(a: Panel, b: Panel, samples: int = 24) -> bool:
    """Whether the middle of panel b falls inside panel a in the flat pattern (coarse test)."""
    from matplotlib.path import Path

    u = np.linspace(*a.domain, samples)
    loop = np.vstack([a.points2d(u, np.zeros_like(u)), a.points2d(u[::-1], np.ones_like(u))])
    ub = np.linspace(*b.domain, samples)[1:-1]
    inner = b.points2d(ub, np.full(len(ub), 0.5))
    return bool(Path(loop).contains_points(inner).any())
