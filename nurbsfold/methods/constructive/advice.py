"""What would work when a constructive step is refused: the generators and points that keep the
crease inside the input panel.

:func:`~nurbsfold.methods.constructive.construct` refuses a crease that leaves the input panel
(or has no 2D apex or direction at all) naming the ruling where it fails.  A designer then wants
to know which way to move.  This module answers by scanning one parameter at a time, with the
same closed form of the crease on every ruling (``crease_terms``, the paper's section on the
constructive method), and reports the intervals for which the crease stays inside:

- for a cone, the **apex height**: the apex moved along the surface normal at the middle of the
  crease points (its tangential position kept);
- for a cylinder, the **direction's elevation**: the angle of the ruling direction above the
  tangent plane there (its azimuth kept);
- for input (1), **where P2 may lie** on its own ruling (the range of v at P2's u).

Each interval is computed on a grid of the parameter and the value nearest the given one is
checked with the full construction before it is suggested, so a suggestion is a step that builds.
"""

from __future__ import annotations

import numpy as np

from ...errors import NurbsfoldError
from ...sheet.panel import Panel
from .construction import _SAMPLES, Cone, Cylinder, _folded_rulings, construct, crease_terms, solutions_2d

_HEIGHTS = 160          # apex heights scanned (logarithmic, both sides of the surface)
_ELEVATIONS = 358       # cylinder elevations scanned (one per degree, 0 and 180 left out)
_V_SAMPLES = 101        # positions of P2 scanned on its ruling


def _stays_inside(panel: Panel, generator, rulings, bounds, **inputs) -> bool:
    """Whether one of the two 2D solutions puts the crease inside the panel on every ruling."""
    try:
        cands, p1_3, p1_2 = solutions_2d(panel, generator, **inputs)
    except NurbsfoldError:
        return False
    u, normals = rulings[0], rulings[-1]
    lo, hi = bounds
    slack = 1e-9 * np.abs(hi - lo)
    # the generated rulings must leave the input on one side all along (else the fold angle passes
    # through 0 or 180 deg where they cross its tangent plane: construct refuses that too)
    toward = (np.asarray(generator.apex, float) - rulings[1]) if isinstance(generator, Cone) else \
        np.asarray(generator.direction, float)[None, :]
    side = np.einsum("ij,ij->i", np.broadcast_to(toward, normals.shape), normals)
    if not (np.all(side > 0) or np.all(side < 0)):
        return False
    for sol in cands:
        num, den, scale = crease_terms(panel, u, generator, sol, p1_3, p1_2, rulings=rulings[1:5])
        if np.any(np.abs(den) <= 1e-10 * scale):
            continue
        v = num / den
        if np.all((v >= np.minimum(lo, hi) - slack) & (v <= np.maximum(lo, hi) + slack)):
            return True
    return False


def _intervals(values: np.ndarray, ok: np.ndarray) -> list[tuple[float, float]]:
    """The runs of consecutive ``ok`` samples, as (first, last) values."""
    runs, start = [], None
    for i, good in enumerate(ok):
        if good and start is None:
            start = i
        if start is not None and (not good or i == len(ok) - 1):
            end = i if good else i - 1
            runs.append((float(values[start]), float(values[end])))
            start = None
    return runs


def _builds(panel, generator, inputs) -> bool:
    try:
        construct(panel, generator, **inputs)
        return True
    except NurbsfoldError:
        return False


def _nearest_working(values, ok, given, make, panel, inputs, tries: int = 6):
    """The feasible value nearest ``given`` whose full construction builds, or None."""
    order = np.argsort(np.abs(values - given))
    for i in [k for k in order if ok[k]][:tries]:
        if _builds(panel, make(values[i]), inputs):
            return float(values[i])
    return None


def _family(panel, rulings, bounds, inputs, values, given, make, option, found, none) -> str:
    """The intervals of a one-parameter family of generators (``make(value)``) that keep the
    crease inside, as ``found(runs)``, with the nearest one that builds as ``option(generator)``."""
    ok = np.array([_stays_inside(panel, make(x), rulings, bounds, **inputs) for x in values])
    runs = _intervals(values, ok)
    if not runs:
        return none
    best = _nearest_working(values, ok, given, make, panel, inputs)
    return found(runs) + ("" if best is None else f"; e.g. {option(make(best))} builds")


def _frame(panel: Panel, uv: np.ndarray):
    """The middle of the crease points on the surface, and the unit normal there."""
    mid = uv.mean(axis=0)
    u = np.array([mid[0]])
    point = panel.motion(panel.patch.points(u, [mid[1]]))[0]
    return point, panel.normals(u)[0]


def _fmt(x) -> str:
    return ",".join(f"{c:.4g}" for c in x)


def _ranges(runs, unit: str) -> str:
    return ", ".join(f"{a:.4g} .. {b:.4g}{unit}" for a, b in runs)


def advise(panel: Panel, generator, *, through=None, tangent=None) -> str:
    """A sentence saying what would work for a refused step on ``panel``, or ``""``.

    Examples
    --------
    A cone whose apex sits too low over a cylinder sheet: the crease leaves the sheet; the
    advice names the apex heights that keep it inside and an apex that builds.

    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> from nurbsfold.methods.constructive import Cone
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> panel = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])]).panels[0]
    >>> text = advise(panel, Cone([0, 0, 30.0]), through=[(0.2, 0.5), (1.8, 0.55)])
    >>> text.startswith("the crease stays inside for apex heights")
    True
    """
    inputs = {"through": through} if through is not None else {"tangent": tangent}
    uv = np.array(through if through is not None else [tangent[0]], float)
    u = np.linspace(*panel.domain, _SAMPLES)
    rulings = (u, *_folded_rulings(panel, u), panel.normals(u))
    bounds = (panel.v(u, np.zeros_like(u)), panel.v(u, np.ones_like(u)))
    point, normal = _frame(panel, uv)
    parts = []
    if isinstance(generator, Cone):
        apex = np.asarray(generator.apex, float)
        h0 = float((apex - point) @ normal)
        foot = apex - h0 * normal
        mags = panel.patch.size * np.logspace(-2, 1.5, _HEIGHTS // 2)
        parts.append(_family(
            panel, rulings, bounds, inputs, np.concatenate([-mags[::-1], mags]), h0,
            lambda h: Cone(foot + h * normal), lambda g: f"--apex {_fmt(g.apex)}",
            lambda runs: (f"the crease stays inside for apex heights {_ranges(runs, ' mm')} along the surface "
                          f"normal ({_fmt(normal)}) at ({_fmt(point)}) (the given apex is at {h0:.4g} mm; "
                          f"heights scanned up to ±{mags[-1]:.4g} mm)"),
            f"no apex height along the surface normal at ({_fmt(point)}) keeps the crease inside"))
    elif isinstance(generator, Cylinder):
        d = np.asarray(generator.direction, float)
        d = d / np.linalg.norm(d)
        along = d - (d @ normal) * normal
        if np.linalg.norm(along) < 1e-9:
            (_,), (e,) = panel.patch.rulings([uv[0, 0]])
            along = e[0] @ panel.motion.matrix.T
        along = along / np.linalg.norm(along)
        e0 = float(np.degrees(np.arctan2(d @ normal, d @ along)))
        angles = np.linspace(-179.0, 179.0, _ELEVATIONS + 1)
        parts.append(_family(
            panel, rulings, bounds, inputs, angles[np.abs(angles) >= 1.0], e0,
            lambda a: Cylinder(np.cos(np.radians(a)) * along + np.sin(np.radians(a)) * normal, generator.length),
            lambda g: f"--direction {_fmt(g.direction)}",
            lambda runs: (f"the crease stays inside for directions at elevations {_ranges(runs, ' deg')} above "
                          f"the tangent plane at ({_fmt(point)}) towards ({_fmt(along)}) (the given one is at "
                          f"{e0:.3g} deg)"),
            f"no direction of elevation 1 .. 179 deg above the tangent plane at ({_fmt(point)}) "
            "keeps the crease inside"))
    if through is not None:
        u2 = float(uv[1, 0])
        lo, hi = sorted((float(panel.v([u2], [0.0])[0]), float(panel.v([u2], [1.0])[0])))
        vs = np.linspace(lo, hi, _V_SAMPLES)
        ok = np.array([_stays_inside(panel, generator, rulings, bounds, through=[tuple(uv[0]), (u2, v)])
                       for v in vs])
        runs = _intervals(vs, ok)
        if runs:
            parts.append(f"with this generator P2 keeps the crease inside for v in {_ranges(runs, '')} at u={u2:.6g}")
        else:
            parts.append(f"with this generator no P2 on the ruling u={u2:.6g} keeps the crease inside")
    return "; ".join(parts)
