"""Method (c): mirror reflection (DESIGN.md 2(c)).

Slice the sheet with a plane Π (n·(x − o) = 0) and reflect the part on the side the normal points
to; keep the other.  On every ruling the crease is at v* = n·(o − p) / n·e, so the crease is an exact
NURBS (a product of the patch's splines), it lies in Π, and its rulings continue straight across
it in the development (Fuchs–Tabachnikov): the flat pattern is the development of the input,
unchanged, with the crease drawn at v*.  The fold angle is ρ = 2γ with cos γ = |n_S·n_Π|.

Several planes are applied in sequence; each acts on the sheet as the earlier ones left it.

Examples
--------
>>> import numpy as np
>>> from nurbsfold import NurbsCurve, DevelopablePatch
>>> from nurbsfold.sheet.model import FoldedModel
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
>>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
>>> folded = mirror_fold(sheet, [([0, 0, 20.0], [0, 0.3, 1.0])])
>>> len(folded.panels), len(folded.creases), folded.creases[0].assignment in "MV"
(2, 1, True)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...sheet.collisions import fold_defects
from ...sheet.crease import Crease
from ...errors import GeometryError, InputError
from ...sheet.model import FoldedModel
from ...sheet.panel import Isometry, Panel, PlaneCut, bound_values

_RULING_SAMPLES = 257


def _plane(index: int, plane) -> tuple[np.ndarray, np.ndarray]:
    try:
        origin, normal = (np.asarray(x, dtype=float).reshape(3) for x in plane)
    except (TypeError, ValueError):
        raise InputError(f"plane {index + 1}: expected (origin, normal), two triples of numbers") from None
    if not (np.all(np.isfinite(origin)) and np.all(np.isfinite(normal))):
        raise InputError(f"plane {index + 1}: non-finite origin or normal")
    length = np.linalg.norm(normal)
    if length == 0:
        raise InputError(f"plane {index + 1}: the normal has zero length")
    return origin, normal / length


def mirror_fold(model: FoldedModel, planes, *, only=None, name: str | None = None,
                check_collisions: bool = True, flat_folds: str = "refuse") -> FoldedModel:
    """Fold ``model`` by reflecting it in each plane of ``planes`` in turn.

    Parameters
    ----------
    model:
        The sheet (e.g. :meth:`FoldedModel.from_patches`), folded or not.
    planes:
        Sequence of (origin, normal); the side the normal points to is reflected.
    only:
        Names of the panels the planes act on (a local fold, e.g. one reflected corner): a name
        selects that panel and the panels split from it by earlier planes ("leg 1" also selects
        "leg 1.1a"); the others are kept as they are.  ``None``: the whole sheet.
    check_collisions:
        Refuse a folded sheet that passes through itself (:meth:`FoldedModel.self_intersections`:
        panels crossing each other, neighbours around a crease included, away from what they
        share).  ``False`` skips it, e.g. for the intermediate steps of a design checked once at
        its end.
    flat_folds:
        ``"refuse"`` (default): a crease whose fold angle reaches ±180° inside it (the sheet folded
        flat onto itself; at the crease's ends, where an edge ruling comes to lie on the sheet, it
        is a touch, accepted and reported in the metrics) or changes sign along it (through 180° one side passes through the other; through
        0 mountain and valley swap) is refused, naming the crease, the fold angle range and where
        it changes sign.  ``"keep"``: such creases are kept, and the metrics report them
        (``flat_folded``, ``fold_angle_sign_changes`` per crease).

    Raises
    ------
    GeometryError
        When a plane misses the sheet, when a ruling the crease must cross is parallel to the
        plane, or when a crease would leave its face through a boundary curve (it must cross
        every ruling of the panels it cuts) — each naming the plane, the panel and the ruling;
        when a crease folds flat or its fold angle changes sign (unless ``flat_folds="keep"``);
        and when the folded sheet passes through itself, naming two panels that collide.

    Examples
    --------
    A cylinder wall with its top reflected in an oblique plane (the side its normal points to):

    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, GeometryError, NurbsCurve, mirror_fold
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> folded = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])], name="wall")
    >>> folded, [p.name for p in folded.panels], [p.motion.orientation for p in folded.panels]
    (<FoldedModel 'wall': 2 panels, 1 crease>, ['patch 0.1a', 'patch 0.1b'], [1.0, -1.0])
    >>> [(c.name, c.assignment, type(c.cut).__name__) for c in folded.creases]   # an exact plane section
    [('crease 1 on patch 0', 'M', 'PlaneCut')]
    >>> try:
    ...     mirror_fold(sheet, [([0, 0, 100.0], [0, 0, 1])])
    ... except GeometryError as exc:
    ...     print(exc)
    plane 1 (origin [0.0, 0.0, 100.0], normal [0.0, 0.0, 1.0]) misses the sheet: it crosses none of its panels, so it makes no crease
    """
    if flat_folds not in ("refuse", "keep"):
        raise InputError(f"flat_folds: expected 'refuse' or 'keep', got {flat_folds!r}")
    planes = [_plane(i, pl) for i, pl in enumerate(planes)]
    if not planes:
        raise InputError("planes: give at least one mirror plane")
    panels, creases = list(model.panels), list(model.creases)
    size = model.size
    selected = None if only is None else set(only)
    unknown = (selected or set()) - {p.name for p in panels} - {p.name.split(".")[0] for p in panels}
    if unknown:
        raise InputError(f"only: no panel named {sorted(unknown)[0]!r} in the model")
    new_names = []
    for k, (origin, normal) in enumerate(planes):
        panels, new = _reflect(panels, origin, normal, k, size, selected)
        creases = [_moved(c, panels) for c in creases] + new
        new_names += [c.name for c in new]
    new_creases = [c for c in creases if c.name in new_names]
    folded = FoldedModel(panels, creases, model.seams, name=name or model.name, tolerance=model.tolerance)
    if flat_folds == "refuse":
        for crease in new_creases:
            require_sound_fold(crease)
    if check_collisions:
        require_no_collisions(folded, f"folded by {len(planes)} plane{'s' * (len(planes) > 1)}")
    return folded


def require_sound_fold(crease: Crease) -> None:
    """Raise GeometryError when the fold angle of ``crease`` reaches ±180° or changes sign."""
    d = fold_defects(crease)
    if d.sound:
        return
    u = np.linspace(*crease.domain, 257)
    rho = np.degrees(crease.fold_angle(u))
    span = f"fold angle from {rho.min():.1f} to {rho.max():.1f} deg"
    if d.sign_changes:
        a, b = d.where
        how = ("passes through 180 deg (one side folds through the other)" if d.through_flat else
               "passes through 0 (mountain and valley swap)")
        raise GeometryError(f"{crease.name!r}: the {span} changes sign between u={a:.6g} and u={b:.6g}: it "
                            f"{how}; tilt the plane towards the rulings (to keep such folds: flat_folds='keep', --flat-folds keep)")
    raise GeometryError(f"{crease.name!r}: the {span} reaches 180 deg (the sheet folds flat onto itself); "
                        "tilt the plane (to keep such folds: flat_folds='keep', --flat-folds keep)")


def require_no_collisions(model: FoldedModel, how: str) -> None:
    """Raise GeometryError naming two panels of ``model`` that pass through each other."""
    hits = model.collisions()
    if hits:
        first = hits[0]
        a, b = model.panels[first.a].name, model.panels[first.b].name
        at = ", ".join(f"{x:.4g}" for x in first.point)
        more = f" (and {len(hits) - 1} more pair{'s' * (len(hits) > 2)})" if len(hits) > 1 else ""
        raise GeometryError(f"{model.name!r} {how} passes through itself: panels {a!r} and {b!r} intersect "
                            f"away from their creases, near ({at}){more}; fold less far, or move the plane")


def _moved(crease: Crease, panels: list[Panel]) -> Crease:
    """The crease re-attached to the current panel objects (panels are replaced when moved)."""
    new = []
    for old, side in zip(crease.panels, crease.sides):
        bound = getattr(old, side)
        new.append(next((p for p in panels if p.patch is old.patch and getattr(p, side) is bound), old))
    return Crease(tuple(new), crease.sides, name=crease.name)


def _reflect(panels, origin, normal, k: int, size: float, selected=None):
    mirror = Isometry.reflection(origin, normal)
    out, creases, cut_any = [], [], False
    for panel in panels:
        if selected is not None and panel.name not in selected and panel.name.split(".")[0] not in selected:
            out.append(panel)
            continue
        u = np.linspace(*panel.domain, _RULING_SAMPLES)
        cut = PlaneCut(panel.patch, origin, normal, panel.motion)
        alpha, beta = cut.terms(u)
        lo, hi = bound_values(panel.lower, u), bound_values(panel.upper, u)
        e_len = np.linalg.norm(panel.patch.rulings(u)[1][0], axis=1)
        eps = 1e-12 * size
        heights = np.stack([lo * beta - alpha, hi * beta - alpha])  # n·(X − o), folded, at lo / hi
        if np.all(heights >= -eps) and np.any(heights > eps):
            out.append(_with_motion(panel, panel.motion.then(mirror)))   # wholly beyond: reflect
            continue
        if np.all(heights <= eps):
            out.append(panel)                                            # wholly near: keep
            continue
        sin_angle = np.abs(beta) / e_len
        j = int(np.argmin(sin_angle))
        if sin_angle[j] <= 1e-9 or np.any(np.sign(beta) != np.sign(beta[0])):
            raise GeometryError(
                f"plane {k + 1}: ruling u={u[j]:.6g} of {panel.name!r} is parallel to the plane "
                f"(sin = {sin_angle[j]:.2g}) where the crease must cross it"
            )
        # a crease may end in a corner of the panel (it meets the boundary exactly on a ruling)
        crosses = (heights[0] * heights[1] < 0) | (np.abs(heights).min(axis=0) <= 1e-9 * size)
        if not np.all(crosses):
            i = int(np.argmin(crosses))
            raise GeometryError(
                f"plane {k + 1}: the crease would leave {panel.name!r} through a boundary curve near "
                f"ruling u={u[i]:.6g}; it must cross every ruling of the panel it cuts"
            )
        cut_any = True
        kept = set(panel.creased)
        below = Panel(panel.patch, panel.lower, cut, panel.motion, panel.placement, f"{panel.name}.{k + 1}a",
                      tuple(sorted((kept & {"lower"}) | {"upper"})))
        above = Panel(panel.patch, cut, panel.upper, panel.motion, panel.placement, f"{panel.name}.{k + 1}b",
                      tuple(sorted((kept & {"upper"}) | {"lower"})))
        if heights[1, 0] > 0:
            above = _with_motion(above, panel.motion.then(mirror))
        else:
            below = _with_motion(below, panel.motion.then(mirror))
        out += [below, above]
        creases.append(Crease((below, above), name=f"crease {k + 1} on {panel.name}"))
    if not cut_any:
        raise GeometryError(f"plane {k + 1} (origin {origin.tolist()}, normal {np.round(normal, 6).tolist()}) "
                            "misses the sheet: it crosses none of its panels, so it makes no crease")
    return out, creases


def _with_motion(panel: Panel, motion: Isometry) -> Panel:
    return replace(panel, motion=motion)
