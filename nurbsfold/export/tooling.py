"""Crease tooling as geometry: perforations, scores and the mirrored back side of a flat pattern.

A curved crease in card or sheet metal is made by cutting along it: **perforated** (cut through in
dashes, the bridges between them holding the sheet), **scored** (cut or pressed part way, one
continuous line) or left as a drawn **line** (folded by hand along the mark).  Here every crease of
a :class:`~nurbsfold.sheet.pattern.FlatPattern` is turned into that geometry, per assignment:

* ``perforate``: dashes of exactly ``cut`` mm of arc length with bridges of exactly ``bridge``
  mm between them, along the exact crease (each dash the crease's own NURBS between two
  parameters, split by knot insertion, so it lies on the crease exactly).  The crease holds
  ``n = floor(L / (cut + bridge))`` dashes; the end bridges are half a bridge each plus half of
  the remainder ``L − n·(cut + bridge)``, so they are never shorter than half a bridge and the
  dashes sit centred on the crease.  A crease shorter than ``cut + bridge`` gets one dash of
  ``L − bridge`` centred (none if ``L <= bridge``).  Layer ``PERFORATION``.
* ``score``: the whole crease on layer ``SCORE``.
* ``line``: the crease kept on ``MOUNTAIN`` / ``VALLEY`` as it is.

A score opens on the outside of its fold, so a mountain (seen from the front, the pattern's +z
side) is scored from the front and a valley from the back.  With ``back=True`` the valley scores
move to a second pattern, :func:`back_side`: the outline and those scores mirrored about the
vertical line through the middle of the pattern's box, so that the sheet turned over (about its
vertical axis) registers with it.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.geometry.nurbs import NurbsCurve
>>> from nurbsfold.sheet.pattern import FlatPattern, PatternCurve
>>> crease = PatternCurve(NurbsCurve.line([0.0, 0.0], [20.0, 0.0]), "MOUNTAIN", "crease 1")
>>> tooled = apply_tooling(FlatPattern((crease,)), Tooling(mountain="perforate", cut=3.0, bridge=1.0))
>>> [c.layer for c in tooled.front.curves][:2], len(tooled.front.curves)
(['PERFORATION', 'PERFORATION'], 5)
>>> [round(float(c.curve(np.array(c.curve.domain))[0, 0]), 6) for c in tooled.front.curves]
[0.5, 4.5, 8.5, 12.5, 16.5]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry.integral import Integral
from ..geometry.nurbs import NurbsCurve
from ..sheet.pattern import FlatPattern, PatternCurve

#: The tools a crease can be made with.
TOOLS = ("line", "perforate", "score")
_CREASE_LAYERS = {"MOUNTAIN": "M", "VALLEY": "V"}


@dataclass(frozen=True)
class Tooling:
    """How the creases are cut: a tool per assignment and the perforation's dash and bridge.

    Parameters
    ----------
    mountain, valley:
        One of :data:`TOOLS` for the mountain and the valley creases.
    cut:
        Length of a perforation dash, mm of arc length (> 0).
    bridge:
        Length of the uncut bridge between two dashes, mm (> 0); the crease ends keep half a
        bridge (or more, see the module text).
    back:
        Write the valley scores on a mirrored back-side pattern instead of the front.
    """

    mountain: str = "line"
    valley: str = "line"
    cut: float = 3.0
    bridge: float = 1.0
    back: bool = False

    def __post_init__(self):
        for which in ("mountain", "valley"):
            if getattr(self, which) not in TOOLS:
                raise InputError(f"tooling: --{which} must be one of {TOOLS}, got {getattr(self, which)!r}")
        for which in ("cut", "bridge"):
            value = getattr(self, which)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise InputError(f"tooling: the {which} length must be a positive number of mm, got {value!r}")

    def tool(self, assignment: str) -> str:
        """The tool of a crease with ``assignment`` ``"M"`` or ``"V"``."""
        return self.mountain if assignment == "M" else self.valley

    @property
    def is_plain(self) -> bool:
        """True when every crease stays a drawn line (the pattern is unchanged)."""
        return self.mountain == self.valley == "line"

    def as_dict(self) -> dict:
        return {"mountain": self.mountain, "valley": self.valley, "cut_mm": self.cut,
                "bridge_mm": self.bridge, "back_side": self.back}


@dataclass(frozen=True)
class Tooled:
    """The result of :func:`apply_tooling`: the front pattern, the back pattern (or ``None``) and
    per crease what was made of it (``crease``, ``assignment``, ``tool``, ``length_mm``,
    ``dashes``, ``end_bridge_mm``)."""

    front: FlatPattern
    back: FlatPattern | None
    creases: tuple[dict, ...]


def parameters_at_lengths(curve: NurbsCurve, lengths, integral: Integral | None = None) -> np.ndarray:
    """The parameters of ``curve`` at the arc lengths ``lengths`` from its start (vectorised Newton
    on the exact arc length, from a tabulated first guess; to ~1e-13 of the length).

    Examples
    --------
    >>> from nurbsfold.geometry.nurbs import NurbsCurve
    >>> quarter = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
    >>> u = parameters_at_lengths(quarter, [5 * np.pi / 2])        # half way along the arc
    >>> np.round(quarter(u), 9).tolist()
    [[7.071067812, 7.071067812, 0.0]]
    """
    integral = integral or Integral(curve)
    s = np.atleast_1d(np.asarray(lengths, dtype=float))
    u0, u1 = curve.domain
    grid = np.linspace(u0, u1, 257)
    table = integral(grid)
    u = np.interp(s, table, grid)
    for _ in range(30):
        speed = np.linalg.norm(curve.derivatives(u, 1)[1], axis=1)
        step = (integral(u) - s) / np.where(speed > 0, speed, 1.0)
        u = np.clip(u - step, u0, u1)
        if np.max(np.abs(step), initial=0.0) <= 1e-15 * (u1 - u0):
            break
    return u


def dash_intervals(length: float, cut: float, bridge: float) -> np.ndarray:
    """The perforation's dashes on a crease of arc length ``length``: an ``(n, 2)`` array of
    their start and end arc lengths (the module text gives the rule).

    Examples
    --------
    >>> dash_intervals(10.0, 3.0, 1.0).tolist()   # 2 dashes; ends: half a bridge + half the 2 mm left
    [[1.5, 4.5], [5.5, 8.5]]
    >>> dash_intervals(3.0, 3.0, 1.0).tolist()           # shorter than one period: one dash, centred
    [[0.5, 2.5]]
    """
    n = int(np.floor(length / (cut + bridge) + 1e-12))
    if n == 0:
        return np.array([[bridge / 2, length - bridge / 2]]) if length > bridge else np.empty((0, 2))
    end = (length - n * cut - (n - 1) * bridge) / 2
    starts = end + np.arange(n) * (cut + bridge)
    return np.stack([starts, starts + cut], axis=1)


def _insert(knots: np.ndarray, pw: np.ndarray, p: int, u: float):
    """Boehm's insertion of the knot ``u`` until it has multiplicity ``p`` (vectorised per pass)."""
    while (s := int(np.sum(knots == u))) < p:
        k = int(np.searchsorted(knots, u, side="right")) - 1
        i = np.arange(k - p + 1, k - s + 1)
        a = ((u - knots[i]) / (knots[i + p] - knots[i]))[:, None]
        pw = np.concatenate([pw[: k - p + 1], (1 - a) * pw[i - 1] + a * pw[i], pw[k - s:]])
        knots = np.insert(knots, k + 1, u)
    return knots, pw


def _sub_curve(curve: NurbsCurve, a: float, b: float) -> NurbsCurve:
    """``curve`` between the parameters ``a < b``, exactly (knot insertion on the homogeneous
    poles, as :func:`nurbsfold.geometry.nurbs.split_curve` does, but vectorised)."""
    p = curve.degree
    w = np.ones(len(curve.poles)) if curve.weights is None else curve.weights
    knots, pw = curve.knots.astype(float), np.hstack([curve.poles * w[:, None], w[:, None]])
    u0, u1 = curve.domain
    # only the poles of the spans that [a, b] meets matter: cut the (unclamped) window out first
    first = int(np.searchsorted(knots, a, side="right")) - 1
    last = min(int(np.searchsorted(knots, b, side="right")) - 1, len(pw) - 1)
    knots, pw = knots[first - p: last + p + 2], pw[first - p: last + 1]
    if b < u1:                         # keep the part before b
        knots, pw = _insert(knots, pw, p, b)
        cut = int(np.searchsorted(knots, b, side="left"))
        knots = np.r_[knots[: cut + p], b]
        pw = pw[: len(knots) - p - 1]
    if a > u0:                         # keep the part after a
        knots, pw = _insert(knots, pw, p, a)
        cut = int(np.searchsorted(knots, a, side="left"))
        knots = np.r_[a, knots[cut:]]
        pw = pw[cut - 1:]
    weights = None if curve.weights is None else pw[:, -1]
    return NurbsCurve(p, knots, pw[:, :-1] / pw[:, -1:], weights)


def perforation(item: PatternCurve, cut: float, bridge: float) -> tuple[list[PatternCurve], float]:
    """The dashes of the crease ``item`` on layer ``PERFORATION`` and the length of its end
    bridges (mm)."""
    curve = item.curve
    integral = Integral(curve)
    length = float(integral(np.array([curve.domain[1]]))[0])
    spans = dash_intervals(length, cut, bridge)
    if not len(spans):
        return [], length
    u = parameters_at_lengths(curve, spans.ravel(), integral).reshape(-1, 2)
    dashes = [PatternCurve(_sub_curve(curve, a, b), "PERFORATION", f"{item.name} dash {k + 1}",
                           item.fold_angle, item.assignment)
              for k, (a, b) in enumerate(u)]
    return dashes, float(spans[0, 0])


def _assignment(item: PatternCurve) -> str:
    return item.assignment or _CREASE_LAYERS[item.layer]


def apply_tooling(pattern: FlatPattern, tooling: Tooling) -> Tooled:
    """The creases of ``pattern`` made with ``tooling`` (see the module text)."""
    front, back, report = [], [], []
    for item in pattern.curves:
        if item.layer not in _CREASE_LAYERS:
            front.append(item)
            continue
        assignment = _assignment(item)
        tool = tooling.tool(assignment)
        entry = {"crease": item.name, "assignment": assignment, "tool": tool,
                 "length_mm": item.curve.length(), "dashes": 0}
        if tool == "line":
            front.append(PatternCurve(item.curve, item.layer, item.name, item.fold_angle, assignment))
        elif tool == "score":
            score = PatternCurve(item.curve, "SCORE", item.name, item.fold_angle, assignment)
            (back if tooling.back and assignment == "V" else front).append(score)
            entry["side"] = "back" if tooling.back and assignment == "V" else "front"
        else:
            dashes, end = perforation(item, tooling.cut, tooling.bridge)
            front += dashes
            entry.update(dashes=len(dashes), end_bridge_mm=end)
        report.append(entry)
    front_pattern = FlatPattern(tuple(front))
    back_pattern = back_side(front_pattern, back) if tooling.back else None
    return Tooled(front_pattern, back_pattern, tuple(report))


def back_side(front: FlatPattern, scores: list[PatternCurve]) -> FlatPattern:
    """The back-side pattern: ``front``'s outline and the ``scores`` mirrored about the vertical
    line through the middle of the outline's box (x -> xmin + xmax − x), for the sheet turned over."""
    xmin, _, xmax, _ = FlatPattern(front.by_layer("OUTLINE")).bounds()
    mirror = np.diag([-1.0, 1.0])
    offset = np.array([xmin + xmax, 0.0])

    def flipped(item):
        # the mirror reverses orientation; run the curve backwards so loops keep their sense
        curve = item.curve.transformed(mirror, offset).reversed()
        return PatternCurve(curve, item.layer, item.name, None, item.assignment)

    return FlatPattern(tuple(flipped(c) for c in (*front.by_layer("OUTLINE"), *scores)))
