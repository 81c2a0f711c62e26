"""Method (c): mirror reflection (the paper's method (c)).

Slice the sheet with a plane Π (n·(x − o) = 0) and reflect the part on the side the normal points
to; keep the other.  On every ruling the crease is at v* = n·(o − p) / n·e, so the crease is an exact
NURBS (a product of the patch's splines), it lies in Π, and its rulings continue straight across
it in the development (Fuchs–Tabachnikov): the flat pattern is the development of the input,
unchanged, with the crease drawn at v*.  The fold angle is ρ = 2γ with cos γ = |n_S·n_Π|.

Several planes are applied in sequence; each acts on the sheet as the earlier ones left it.  A
plane need not cross every ruling: panels are split where its crease meets their bounding curves
(:mod:`nurbsfold.methods.mirror.slicing`).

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
from ...sheet.panel import RigidMotion, Panel, PlaneCut
from .slicing import checked_plane, crossings, heights, shared_splits, side, split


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

    Each plane may enter and leave a panel through its bounding curves (its boundary, earlier
    creases, trimming curves), cut it in several separate pieces, pass through a corner or end on
    an earlier crease: the panel is split at the rulings where the crease meets its bounds (exact
    roots, :mod:`nurbsfold.methods.mirror.slicing`), each piece lies wholly on one side or is crossed by
    the crease on every ruling.  The pieces of one plane's crease that join end to end on the sheet
    form one crease (``crease k on <panel>``), separate ones are numbered (``crease k.1 on ...``).

    Raises
    ------
    GeometryError
        When a plane misses the sheet or only touches it (at a point), when a ruling lies in a
        plane (the plane contains it, or is tangent to the sheet along it) or a panel lies in it —
        each naming the plane, the panel and the ruling; and when the folded sheet passes through
        itself, naming two panels that collide; and when a crease folds flat or its fold
        angle changes sign (unless ``flat_folds="keep"``).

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
    planes = [checked_plane(i, pl) for i, pl in enumerate(planes)]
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
        panels, creases, new = _reflect(panels, creases, origin, normal, k, size, selected)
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
    span = f"fold angle from {d.span_deg[0]:.1f} to {d.span_deg[1]:.1f} deg"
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


def _reflect(panels, creases, origin, normal, k: int, size: float, selected=None):
    """One plane: split the panels it acts on where its crease meets their bounds, reflect the
    pieces beyond it, cut the pieces it crosses; returns the new panels and creases."""
    plane = f"plane {k + 1}"
    mirror = RigidMotion.reflection(origin, normal)

    def acts(panel):
        return selected is None or panel.name in selected or panel.name.split(".")[0] in selected

    at = {id(p): crossings(p, PlaneCut(p.patch, origin, normal, p.motion), size, plane)
          for p in panels if acts(p)}
    at = shared_splits(panels, creases, at)
    out, cut_creases, succ = [], [], {}
    pieces = {id(p): split(p, at.get(id(p), ()), f".{k + 1}") for p in panels}
    for panel in panels:
        parts = pieces[id(panel)]
        for piece in parts:
            base = piece.name if len(parts) > 1 else f"{panel.name}.{k + 1}"
            cut = PlaneCut(piece.patch, origin, normal, piece.motion, span=piece.domain)
            where = side(piece, cut, size) if acts(panel) else "near"
            if where == "in":
                raise GeometryError(f"{plane}: {piece.name!r} lies in the plane (the plane is tangent to "
                                    f"the sheet along its rulings u in [{piece.domain[0]:.6g}, "
                                    f"{piece.domain[1]:.6g}]); move or tilt the plane")
            if where != "cut":
                moved = _with_motion(piece, piece.motion.then(mirror)) if where == "beyond" else piece
                out.append(moved)
                succ[(id(piece), "lower")] = succ[(id(piece), "upper")] = moved
                continue
            kept = set(piece.creased)
            below = replace(piece, upper=cut, name=f"{base}a", creased=tuple(sorted((kept & {"lower"}) | {"upper"})))
            above = replace(piece, lower=cut, name=f"{base}b", creased=tuple(sorted((kept & {"upper"}) | {"lower"})))
            if heights(piece, cut, [np.mean(piece.domain)])[1, 0] > 0:
                above = _with_motion(above, piece.motion.then(mirror))
            else:
                below = _with_motion(below, piece.motion.then(mirror))
            out += [below, above]
            succ[(id(piece), "lower")], succ[(id(piece), "upper")] = below, above
            cut_creases.append((Crease((below, above)), panel.name))
    if not cut_creases:
        raise GeometryError(_missed(panels, origin, normal, k, size, acts))
    kept_creases = []
    for crease in creases:
        a, b = (pieces[id(p)] for p in crease.panels)
        if len(a) != len(b):     # pragma: no cover - panels joined by a crease share their splits
            raise GeometryError(f"{plane}: {crease.name!r} joins panels split differently")
        for x, y in zip(a, b):
            kept_creases.append(Crease((succ[(id(x), crease.sides[0])], succ[(id(y), crease.sides[1])]),
                                       crease.sides, name=crease.name))
    new = _named(cut_creases, k, size)
    return out, kept_creases + new, new


def _named(cut_creases, k: int, size: float) -> list[Crease]:
    """Name the crease pieces of plane k: one crease where they join end to end on the sheet
    (``crease k on <panel>``), several (``crease k.1 on ...``, ``crease k.2 on ...``) where they are
    separate."""
    creases = [c for c, _ in cut_creases]
    ends = [np.hstack([c.points3d(np.array(c.domain)), c.points2d(np.array(c.domain))]) for c in creases]
    parent = list(range(len(creases)))

    def root(i):
        while parent[i] != i:
            i = parent[i]
        return i

    tol = 1e-9 * size
    for i in range(len(creases)):
        for j in range(i):
            d = np.linalg.norm(ends[i][:, None, :] - ends[j][None, :, :], axis=2)
            if d.min() <= tol:
                parent[root(i)] = root(j)
    roots = list(dict.fromkeys(root(i) for i in range(len(creases))))
    named = []
    for i, (crease, panel_name) in enumerate(cut_creases):
        label = f"{k + 1}" if len(roots) == 1 else f"{k + 1}.{roots.index(root(i)) + 1}"
        named.append(replace(crease, name=f"crease {label} on {panel_name}"))
    return named


def _missed(panels, origin, normal, k: int, size: float, acts) -> str:
    where = f"plane {k + 1} (origin {origin.tolist()}, normal {np.round(normal, 6).tolist()})"
    for p in panels:
        if acts(p):
            u = np.linspace(*p.domain, 257)
            h = heights(p, PlaneCut(p.patch, origin, normal, p.motion), u)
            i = int(np.argmin(np.abs(h).min(axis=0)))
            if np.abs(h[:, i]).min() <= 1e-9 * size:
                return (f"{where} only touches the sheet (at ruling u={u[i]:.6g} of {p.name!r}): it crosses "
                        "none of its panels, so it makes no crease")
    return f"{where} misses the sheet: it crosses none of its panels, so it makes no crease"


def _with_motion(panel: Panel, motion: RigidMotion) -> Panel:
    return replace(panel, motion=motion)
