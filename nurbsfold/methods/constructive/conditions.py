"""Method (b)'s inputs (the paper, section 2(b)): the generator of a step (a :class:`Cone` with
its 3D apex A, or a :class:`Cylinder` with its 3D ruling direction d) and the conditions that fix
its image in the flat pattern, A' or d', from one of the paper's two inputs: (1) two points P1, P2
the crease passes through (a circle–circle intersection for A', a unit vector with a given
projection for d'), or (2) a point P1 with the crease's tangent there (a line–circle
intersection).  :func:`solutions_2d` gives the two mirror candidates; :mod:`.construction` builds
the step from one of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import GeometryError, InputError
from ...sheet.panel import Panel

@dataclass(frozen=True)
class Cone:
    """Generate a cone with this 3D apex.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])])
    >>> from nurbsfold import Cone, construct
    >>> step = construct(sheet.panels[0], Cone([0, 0, 130.0]), through=[(0.2, 0.5), (1.8, 0.55)])
    >>> step.generated.patch.kind, np.round(step.generated.patch.apex, 9).tolist()
    ('cone', [0.0, 0.0, 130.0])
    """

    apex: tuple


@dataclass(frozen=True)
class Cylinder:
    """Generate a generalised cylinder with this 3D ruling direction, ``length`` mm long.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])])
    >>> from nurbsfold import Cylinder, construct
    >>> tangent = [-np.sin(1.0), np.cos(1.0), 0.2]          # the crease's 3D tangent at (u, v) = (1, 0.5)
    >>> step = construct(sheet.panels[0], Cylinder([0, 0.3, 1.0], 50.0), tangent=((1.0, 0.5), tangent))
    >>> step.generated.patch.kind, step.crease.assignment, step.isometry_error() < 1e-10
    ('cylinder', 'V', True)
    >>> d = step.generated.patch.direction                   # unit, along the generator's direction
    >>> round(abs(float(d @ [0, 0.3, 1.0])) / float(np.linalg.norm([0, 0.3, 1.0])), 12)
    1.0
    """

    direction: tuple
    length: float


def _image_of_tangent(panel: Panel, u: float, v: float, tangent3d) -> np.ndarray:
    """The flat image of a 3D tangent vector at (u, v): same length, same signed angle to the
    ruling (measured about the sheet normal)."""
    try:
        t = np.asarray(tangent3d, float).reshape(3)
    except (TypeError, ValueError):
        raise InputError(f"tangent: T must be a 3D vector, got {tangent3d!r}") from None
    (_,), (e,) = panel.patch.rulings([u])
    e3 = e[0] @ panel.motion.matrix.T
    n = panel.normals([u])[0]
    length = np.linalg.norm(t)
    if not length > 0 or not np.all(np.isfinite(t)):
        raise InputError(f"tangent: the crease tangent must be a finite non-zero vector, got {tangent3d!r}")
    off = abs(float(np.dot(t, n))) / length
    if off > 1e-9:
        raise InputError(f"tangent: T leaves the tangent plane at (u={u:.6g}, v={v:.6g}) by "
                         f"{np.degrees(np.arcsin(min(off, 1.0))):.3g} deg; a crease tangent lies on the surface")
    angle = np.arctan2(np.dot(np.cross(e3, t), n), np.dot(e3, t))
    top, bottom = panel.points2d(np.array([u, u]), [1.0, 0.0])
    e2 = top - bottom
    e2 = e2 / np.linalg.norm(e2)
    c, s = np.cos(angle), np.sin(angle)
    return np.linalg.norm(t) * np.array([c * e2[0] - s * e2[1], s * e2[0] + c * e2[1]])


def _circle_circle(c1, r1, c2, r2) -> list[np.ndarray]:
    d = np.linalg.norm(c2 - c1)
    if d == 0:
        raise InputError("through: the two crease points P1 and P2 coincide")
    a = (r1 ** 2 - r2 ** 2 + d ** 2) / (2 * d)
    h2 = r1 ** 2 - a ** 2
    if h2 < -1e-12 * max(r1, r2) ** 2:
        raise GeometryError(
            f"no 2D apex: the circles |A'-P1'| = {r1:.6g} and |A'-P2'| = {r2:.6g} around points "
            f"{d:.6g} apart do not meet (the apex is too close to the crease points' distance)")
    h = np.sqrt(max(h2, 0.0))
    ex = (c2 - c1) / d
    ey = np.array([-ex[1], ex[0]])
    base = c1 + a * ex
    return [base + h * ey, base - h * ey]


def _line_circle(c, r, point_on_line, normal, offset) -> list[np.ndarray]:
    """Points X with |X − c| = r and normal·X = offset (normal a 2D vector)."""
    nn = np.dot(normal, normal)
    foot = c + (offset - np.dot(normal, c)) / nn * normal
    h2 = r ** 2 - np.dot(foot - c, foot - c)
    if h2 < -1e-12 * r ** 2:
        raise GeometryError(
            f"no 2D apex: the tangent condition and |A'-P1'| = {r:.6g} have no common point")
    h = np.sqrt(max(h2, 0.0))
    along = np.array([-normal[1], normal[0]]) / np.sqrt(nn)
    return [foot + h * along, foot - h * along]


def _unit_solutions(w: np.ndarray, c: float, what: str) -> list[np.ndarray]:
    """Unit 2D vectors x with x·w = c."""
    nw = np.linalg.norm(w)
    if nw == 0:
        raise InputError(f"{what}: degenerate condition (zero vector)")
    cos = c / nw
    if abs(cos) > 1 + 1e-12:
        raise GeometryError(f"no 2D direction: the condition needs cos = {cos:.6g}, outside [-1, 1]")
    cos = float(np.clip(cos, -1, 1))
    sin = np.sqrt(1 - cos ** 2)
    wh = w / nw
    perp = np.array([-wh[1], wh[0]])
    return [cos * wh + sin * perp, cos * wh - sin * perp]


def solutions_2d(panel: Panel, generator: Cone | Cylinder, *, through=None, tangent=None):
    """The two candidate 2D apices A' (cone) or unit directions d' (cylinder) for the input,
    with the first crease point P1 in 3D and 2D: ``(candidates, P1, P1')``."""
    uv = _crease_points(panel, through, tangent)
    p3 = panel.motion(panel.patch.points(uv[:, 0], uv[:, 1]))
    if through is not None and np.linalg.norm(p3[1] - p3[0]) <= 1e-9 * panel.patch.size:
        raise InputError(f"through: the two crease points P1 (u={uv[0, 0]:.6g}, v={uv[0, 1]:.6g}) and "
                         f"P2 (u={uv[1, 0]:.6g}, v={uv[1, 1]:.6g}) coincide on {panel.name!r}: "
                         "two distinct points are needed to place the crease")
    p2 = panel.placement(panel.patch.development.points(uv[:, 0], uv[:, 1]))
    if tangent is not None:
        t3 = np.asarray(tangent[1], float)
        t2 = _image_of_tangent(panel, *uv[0], t3)
    if isinstance(generator, Cone):
        apex = _apex(generator)
        r = np.linalg.norm(p3 - apex, axis=1)
        if through is not None:
            return _circle_circle(p2[0], r[0], p2[1], r[1]), p3[0], p2[0]
        # (P − A)·T = (P' − A')·T'  <=>  T'·A' = T'·P' − (P − A)·T
        return _line_circle(p2[0], r[0], p2[0], t2, np.dot(t2, p2[0]) - np.dot(p3[0] - apex, t3)), p3[0], p2[0]
    if isinstance(generator, Cylinder):
        d = _direction(generator)
        if through is not None:
            return _unit_solutions(p2[1] - p2[0], float(np.dot(p3[1] - p3[0], d)), "through"), p3[0], p2[0]
        return _unit_solutions(t2, float(np.dot(t3, d)), "tangent"), p3[0], p2[0]
    raise InputError(f"generator: expected Cone or Cylinder, got {type(generator).__name__}")


def _on_tangent_plane(panel: Panel, uv: np.ndarray, rulings: np.ndarray, what: str) -> str | None:
    """Why generated rulings (from each input crease point P towards the apex, or along the
    direction) that lie in the input surface's tangent plane at P cannot fold there, or None."""
    n = panel.normals(uv[:, 0])
    length = np.linalg.norm(rulings, axis=1)
    if not np.all(length > 1e-12 * panel.patch.size):
        return None                 # the apex on the point itself: refused as "no 2D apex"
    sin = np.abs(np.einsum("ij,ij->i", n, rulings)) / length
    for i in np.flatnonzero(sin <= 1e-9):
        return (f"{what} lies on the input surface's tangent plane at P{i + 1} (u={uv[i, 0]:.6g}, "
                f"v={uv[i, 1]:.6g}) of {panel.name!r}: the generated surface would not fold there "
                "(fold angle 0 or 180 deg)")
    return None


def _crease_points(panel: Panel, through, tangent) -> np.ndarray:
    """The parameter points (u, v) of input (1) (P1, P2) or input (2) (P1), checked to be
    finite and inside ``panel``: shape (2, 2) or (1, 2)."""
    if (through is None) == (tangent is None):
        raise InputError("construct: give exactly one of through=(P1, P2) or tangent=(P1, T)")
    if through is not None:
        raw, form = through, "through: expected two points ((u1, v1), (u2, v2))"
    else:
        if not (isinstance(tangent, (tuple, list)) and len(tangent) == 2):
            raise InputError(f"tangent: expected ((u1, v1), T), got {tangent!r}")
        raw, form = [tangent[0]], "tangent: expected ((u1, v1), T)"
    try:
        uv = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        uv = None
    if uv is None or uv.shape != (2 if through is not None else 1, 2):
        raise InputError(f"{form}, got {raw!r}")
    for i, (u, v) in enumerate(uv):
        where = f"u in [{panel.domain[0]:.6g}, {panel.domain[1]:.6g}]"
        inside = bool(np.isfinite(u) and panel.domain[0] <= u <= panel.domain[1])
        if inside:
            lo, hi = sorted((float(panel.v([u], [0.0])[0]), float(panel.v([u], [1.0])[0])))
            where += f", v in [{lo:.6g}, {hi:.6g}] at u={u:.6g}"
            inside = bool(lo - 1e-9 * (hi - lo) <= v <= hi + 1e-9 * (hi - lo))
        if not inside:
            raise InputError(f"P{i + 1}: parameter (u={u:.6g}, v={v:.6g}) is outside the input patch "
                             f"{panel.name!r} ({where})")
    return uv


def _apex(generator: Cone) -> np.ndarray:
    apex = np.asarray(generator.apex, float).reshape(3)
    if not np.all(np.isfinite(apex)):
        raise InputError(f"apex: non-finite coordinates {generator.apex!r}")
    return apex


def _direction(generator: Cylinder) -> np.ndarray:
    d = np.asarray(generator.direction, float).reshape(3)
    if not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0 or not generator.length > 0:
        raise InputError("cylinder: the direction must be finite and non-zero, the length positive")
    return d / np.linalg.norm(d)
