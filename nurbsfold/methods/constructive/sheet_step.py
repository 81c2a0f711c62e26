"""One constructive step (method (b)) on a sheet of one's own: the inputs a designer gives.

:func:`~nurbsfold.methods.constructive.construction.construct` takes the crease points as patch parameters
(u, v) and a crease tangent exactly in the surface's tangent plane.  A designer reading a STEP file
knows points in space and a rough direction, so :func:`construct_on_sheet` also takes

- a crease point as a 3D point on the surface (:func:`surface_parameters` finds its (u, v); a
  point farther than :data:`POINT_TOLERANCE` of the patch size from the surface is refused, with
  the distance and the nearest surface point named);
- a tangent that leaves the tangent plane (:func:`tangent_in_surface` drops its normal component;
  one more than :data:`TANGENT_TILT` degrees off the surface is refused);
- a cylinder with no length (as long as the input's longest ruling),

and returns the two-panel :class:`~nurbsfold.sheet.model.FoldedModel` (the trimmed input and the
generated cone or cylinder, one crease) with what it used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import GeometryError, InputError
from ...sheet.model import FoldedModel
from ...sheet.panel import Panel
from ...sheet.protocol import SheetModel
from .construction import Cone, Construction, Cylinder, construct

#: A 3D crease point this far from the surface (relative to the patch size) is refused.
POINT_TOLERANCE = 1e-4
#: A crease tangent tilted more than this (degrees) out of the surface's tangent plane is refused.
TANGENT_TILT = 45.0


@dataclass
class SheetStep:
    """The result of :func:`construct_on_sheet`.

    Attributes
    ----------
    construction : Construction
        The constructive step (its ``isometry_error()`` is the method's own residual).
    model : FoldedModel
        The trimmed input panel and the generated panel, joined by the crease.
    points : list of dict
        Per crease point: ``uv`` (the patch parameters used), ``xyz`` (the surface point) and
        ``distance_mm`` (how far the given point was from it; 0 for points given as (u, v)).
    tangent : ndarray or None
        The crease tangent used (in the tangent plane), for input (2).
    generator : Cone or Cylinder
        The generator used (a cylinder with its length filled in).
    """

    construction: Construction
    model: FoldedModel
    points: list
    tangent: np.ndarray | None
    generator: object

    def as_dict(self) -> dict:
        """What was used and the step's own residual, for the JSON report."""
        g = self.generator
        c = self.construction
        return {"generator": ({"cone": {"apex": list(map(float, g.apex))}} if isinstance(g, Cone) else
                              {"cylinder": {"direction": list(map(float, g.direction)), "length_mm": g.length}}),
                "crease_points": self.points,
                "tangent": None if self.tangent is None else self.tangent.tolist(),
                "apex_2d": None if c.apex_2d is None else c.apex_2d.tolist(),
                "direction_2d": None if c.direction_2d is None else c.direction_2d.tolist(),
                "generated_kind": c.generated.patch.kind, "fit_error": c.fit_error,
                "isometry_error": c.isometry_error()}


def _ruling_frame(panel: Panel, u: np.ndarray):
    (p,), (e,) = panel.patch.rulings(u)
    return panel.motion(p), e @ panel.motion.matrix.T


def _nearest_on_ruling(panel: Panel, u: np.ndarray, x: np.ndarray):
    """Per u: the patch parameter v of the point of the panel's ruling nearest to ``x`` (within
    the panel's bounds) and its distance."""
    p, e = _ruling_frame(panel, u)
    lo, hi = panel.v(u, np.zeros_like(u)), panel.v(u, np.ones_like(u))
    v = np.clip(np.einsum("ij,ij->i", x - p, e) / np.einsum("ij,ij->i", e, e),
                np.minimum(lo, hi), np.maximum(lo, hi))
    return v, np.linalg.norm(p + v[:, None] * e - x, axis=1)


def surface_parameters(panel: Panel, point, what: str = "point",
                       tolerance: float = POINT_TOLERANCE) -> tuple[tuple[float, float], float]:
    """The patch parameters (u, v) of a 3D point on ``panel`` and its distance from the surface.

    Every ruling is a straight segment, so a dense scan of u with the nearest point on each
    ruling gives the start; Gauss–Newton on |X(u, v) − x|² (analytic X_u, X_v, kept inside the
    panel) refines it to rounding for a point on the surface.

    Raises
    ------
    InputError
        If ``point`` is not three finite numbers, or is farther than ``tolerance`` of the patch
        size from the panel (the message names the distance and the nearest surface point).
    """
    try:
        x = np.asarray(point, float).reshape(3)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected a 3D point, got {point!r}") from None
    if not np.all(np.isfinite(x)):
        raise InputError(f"{what}: non-finite coordinates {x.tolist()}")
    u0, u1 = panel.domain
    grid = np.linspace(u0, u1, 1025)
    vs, dist = _nearest_on_ruling(panel, grid, x[None, :])
    k = int(np.argmin(dist))
    u, v = float(grid[k]), float(vs[k])
    rot = panel.motion.matrix
    for _ in range(30):
        (p, dp), (e, de) = panel.patch.rulings(np.array([u]), 1)
        xu, xv = (dp[0] + v * de[0]) @ rot.T, e[0] @ rot.T
        r = panel.motion(p[0] + v * e[0]) - x
        step = np.linalg.lstsq(np.stack([xu, xv], axis=1), -r, rcond=None)[0]
        un = float(np.clip(u + step[0], u0, u1))
        lo, hi = sorted(panel.v([un], [0.0]).tolist() + panel.v([un], [1.0]).tolist())
        vn = float(np.clip(v + step[1], lo, hi))
        done = abs(un - u) <= 1e-15 * (u1 - u0) and abs(vn - v) <= 1e-15
        u, v = un, vn
        if done:
            break
    (v_near,), (d,) = _nearest_on_ruling(panel, np.array([u]), x[None, :])
    if d > dist[k]:                     # Gauss-Newton went astray: keep the scan's best
        u, v, d = float(grid[k]), float(vs[k]), float(dist[k])
    else:
        v = float(v_near)
    size = panel.patch.size
    if d > tolerance * size:
        near = panel.motion(panel.patch.points([u], [v]))[0]
        raise InputError(f"{what} ({', '.join(f'{c:.6g}' for c in x)}) is {d:.3g} mm off the surface of "
                         f"{panel.name!r} (more than {tolerance:g} of its size {size:.4g} mm); the nearest "
                         f"surface point is ({', '.join(f'{c:.6g}' for c in near)}) at u={u:.6g}, v={v:.6g}")
    return (u, v), float(d)


def tangent_in_surface(panel: Panel, uv, tangent, tilt: float = TANGENT_TILT) -> np.ndarray:
    """``tangent`` with its component along the surface normal at ``uv`` dropped.

    Raises
    ------
    InputError
        If ``tangent`` is not a finite non-zero 3D vector or leaves the tangent plane by more
        than ``tilt`` degrees.
    """
    try:
        t = np.asarray(tangent, float).reshape(3)
    except (TypeError, ValueError):
        raise InputError(f"tangent: expected a 3D vector, got {tangent!r}") from None
    if not (np.all(np.isfinite(t)) and np.linalg.norm(t) > 0):
        raise InputError(f"tangent: the crease tangent must be a finite non-zero vector, got {t.tolist()}")
    n = panel.normals([uv[0]])[0]
    along = t - np.dot(t, n) * n
    angle = float(np.degrees(np.arctan2(abs(np.dot(t, n)), np.linalg.norm(along))))
    if angle > tilt:
        raise InputError(f"tangent ({', '.join(f'{c:.6g}' for c in t)}) leaves the surface of {panel.name!r} "
                         f"at P1 (u={uv[0]:.6g}, v={uv[1]:.6g}) by {angle:.3g} deg (more than {tilt:g}): "
                         "give the crease's direction along the surface")
    return along


def _longest_ruling(panel: Panel) -> float:
    u = np.linspace(*panel.domain, 257)
    lo, hi = panel.v(u, np.zeros_like(u)), panel.v(u, np.ones_like(u))
    _, e = _ruling_frame(panel, u)
    return float((np.abs(hi - lo) * np.linalg.norm(e, axis=1)).max())


def parameter_ranges(panel: Panel) -> str:
    """The panel's U range and its V range (per ruling when a crease bounds it), as text.

    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> parameter_ranges(FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])]).panels[0])
    "'patch 0' has U in [0, 2] and V in [0, 1]"
    """
    u = np.linspace(*panel.domain, 65)
    lo, hi = panel.v(u, np.zeros_like(u)), panel.v(u, np.ones_like(u))
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    if np.ptp(lo) <= 1e-12 and np.ptp(hi) <= 1e-12:
        v = f"V in [{lo[0]:.6g}, {hi[0]:.6g}]"
    else:
        v = f"V between {lo.min():.6g} .. {lo.max():.6g} (lower bound) and {hi.min():.6g} .. {hi.max():.6g} (upper)"
    return f"{panel.name!r} has U in [{panel.domain[0]:.6g}, {panel.domain[1]:.6g}] and {v}"


def from_fractions(panel: Panel, fu: float, fv: float, label: str = "point") -> tuple[float, float]:
    """The patch parameters (u, v) at fractions (``fu``, ``fv``) of the panel's U range and of
    the V range of the ruling at that u (0: its start, 1: its end).

    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> panel = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])]).panels[0]
    >>> from_fractions(panel, 0.25, 0.5)
    (0.5, 0.5)
    """
    if not all(np.isfinite([fu, fv])) or not (0 <= fu <= 1 and 0 <= fv <= 1):
        raise InputError(f"{label}: fractions ({fu:g}, {fv:g}) of the face's U and V ranges must lie in [0, 1] "
                         f"({parameter_ranges(panel)})")
    u0, u1 = panel.domain
    u = u0 + fu * (u1 - u0)
    return float(u), float(panel.v([u], [fv])[0])


def _point(panel: Panel, given, label: str, fractions: bool = False):
    """(u, v) and its record from a crease point given as (u, v), as fractions of the ranges,
    or as a 3D point."""
    try:
        values = np.asarray(given, float).ravel()
    except (TypeError, ValueError):
        values = np.zeros(0)
    if fractions and values.shape != (2,):
        raise InputError(f"{label}: as fractions, a crease point is two numbers FU,FV in [0, 1], got {given!r}")
    if values.shape == (2,) and fractions:
        uv, distance = from_fractions(panel, float(values[0]), float(values[1]), label), 0.0
    elif values.shape == (2,):
        uv, distance = (float(values[0]), float(values[1])), 0.0
    elif values.shape == (3,):
        uv, distance = surface_parameters(panel, values, label)
    else:
        raise InputError(f"{label}: expected (u, v) patch parameters or an (x, y, z) point, got {given!r}")
    inside = bool(np.all(np.isfinite(uv)) and panel.domain[0] <= uv[0] <= panel.domain[1])
    xyz = panel.motion(panel.patch.points([uv[0]], [uv[1]]))[0] if inside else np.full(3, np.nan)
    return uv, {"uv": list(uv), "xyz": xyz.tolist(), "distance_mm": distance}


def construct_on_sheet(sheet, generator, *, face: int | None = None, through=None,
                       tangent=None, choose=None, name: str | None = None,
                       fractions: bool = False) -> SheetStep:
    """Generate a cone or cylinder across a closed-form crease on one panel of ``sheet``.

    Parameters
    ----------
    sheet : FoldedModel or list of DevelopablePatch
        An unfolded sheet (:func:`nurbsfold.sheet.io.read_sheet`, :meth:`FoldedModel.from_patches`),
        or the patches of a file (:func:`nurbsfold.sheet.io.read_patches`): then the chosen patch is
        developed on its own, in its own parametrisation.
    generator : Cone or Cylinder
        A :class:`Cylinder` with ``length=None`` is as long as the input's longest ruling.
    face : int, optional
        Which panel or patch (counted from 1) is the input; needed when there are several.  The
        others are not part of the result (the crease runs across the input panel only).
    through : two points
        Input (1): the crease points P1, P2, each (u, v) patch parameters or an (x, y, z) point
        on the surface.
    tangent : (P1, T)
        Input (2): a crease point (as above) and the crease's 3D direction there (its normal
        component is dropped, :func:`tangent_in_surface`).
    choose : 0, 1 or None
        Which of the two 2D solutions (``None``: the one whose pattern does not overlap the input).
    fractions : bool
        Crease points are fractions (FU, FV) of the face's U range and of the ruling's V range,
        each in [0, 1] (:func:`from_fractions`), instead of patch parameters.
    name : str, optional
        The model's name (default: the sheet's, or the patch's).

    Raises
    ------
    InputError
        On malformed inputs, a face number out of range, or several faces and no ``face``.
    GeometryError
        When the construction has no valid answer (see :func:`~.constructive.construct`); the
        message adds the face's U and V ranges and what would work
        (:func:`~.advice.advise`: the apex heights or cylinder directions that keep the
        crease inside, where P2 may lie).
    """
    model = isinstance(sheet, SheetModel)
    if model and not sheet.exact:
        raise InputError(f"construct: {sheet.name!r} is a mesh; method (b) needs the exact panels of a "
                         "smooth model (a FoldedModel) or developable patches")
    items = sheet.panels if model else list(sheet)
    if not items:
        raise InputError("construct: the sheet has no faces")
    if face is None:
        if len(items) != 1:
            raise InputError(f"the sheet has {len(items)} faces ({', '.join(repr(p.name) for p in items)}): "
                             "choose the input face by its number (--face K on the command line)")
        face = 1
    if isinstance(face, bool) or int(face) != face or not 1 <= face <= len(items):
        raise InputError(f"face {face!r}: the sheet has {len(items)} face(s), counted from 1")
    chosen = items[int(face) - 1]
    if model:
        panel, tolerance = chosen, sheet.tolerance
        name = name or sheet.name
    else:
        one = FoldedModel.from_patches([chosen], name=name or chosen.name or "sheet", tolerance=chosen.tolerance)
        panel, tolerance, name = one.panels[0], one.tolerance, one.name
    if (through is None) == (tangent is None):
        raise InputError("construct: give exactly one of through=(P1, P2) or tangent=(P1, T)")
    if isinstance(generator, Cylinder) and generator.length is None:
        generator = Cylinder(generator.direction, _longest_ruling(panel))
    if not isinstance(generator, (Cone, Cylinder)):
        raise InputError(f"generator: expected Cone or Cylinder, got {type(generator).__name__}")
    t3 = None
    if through is not None:
        if len(through) != 2:
            raise InputError(f"through: expected two crease points, got {len(through)}")
        (uv1, rec1), (uv2, rec2) = _point(panel, through[0], "P1", fractions), _point(panel, through[1], "P2", fractions)
        records, kw = [rec1, rec2], {"through": [uv1, uv2]}
    else:
        if not (isinstance(tangent, (tuple, list)) and len(tangent) == 2):
            raise InputError(f"tangent: expected (P1, T), got {tangent!r}")
        uv1, rec1 = _point(panel, tangent[0], "P1", fractions)
        records = [rec1]
        if np.all(np.isfinite(uv1)) and panel.domain[0] <= uv1[0] <= panel.domain[1]:
            t3 = tangent_in_surface(panel, uv1, tangent[1])
        else:
            t3 = tangent[1]         # construct names the point outside the patch
        kw = {"tangent": (uv1, t3)}
    try:
        c = construct(panel, generator, choose=choose, **kw)
    except GeometryError as exc:
        from .advice import advise

        hint = advise(panel, generator, **kw)
        raise GeometryError(f"{exc}; {parameter_ranges(panel)}" + (f"; {hint}" if hint else "")) from None
    model = FoldedModel([c.input, c.generated], [c.crease], name=name, tolerance=tolerance)
    return SheetStep(c, model, records, None if t3 is None else np.asarray(t3, float), generator)
