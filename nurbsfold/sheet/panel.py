"""Panels: regions of a developable patch between two v-bounds, placed in 3D and in the pattern.

A :class:`Panel` is the part u0 <= u <= u1, lower(u) <= v <= upper(u) of a
:class:`~nurbsfold.geometry.patch.DevelopablePatch`, moved rigidly in 3D by an :class:`RigidMotion` (rotations
and reflections: mirror folding composes reflections) and in the flat pattern by a 2D rigid
motion of the patch's development.  Its points are addressed by (u, s), s in [0, 1]:
v = lower(u) + s·(upper(u) − lower(u)).

A v-bound is either a constant or a :class:`PlaneCut`, the crease where a plane meets the rulings
of the *moved* patch, v*(u) = n·(o − M p(u)) / n·(M e(u)) (the paper's method (c)).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..geometry.nurbs import NurbsCurve, fit_rational, product_knots, restricted


@dataclass(frozen=True)
class RigidMotion:
    """x -> matrix @ x + offset with an orthogonal ``matrix`` (det ±1)."""

    matrix: np.ndarray = field(default_factory=lambda: np.eye(3))
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def reflection(cls, origin, normal) -> "RigidMotion":
        """The mirror in the plane through ``origin`` with unit ``normal``."""
        n = np.asarray(normal, float) / np.linalg.norm(normal)
        m = np.eye(len(n)) - 2 * np.outer(n, n)
        return cls(m, 2 * np.dot(n, origin) * n)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self._identity:                   # x @ I + 0 is x: a copy, without the product
            return np.array(x, dtype=float)
        return np.asarray(x) @ self.matrix.T + self.offset

    def rotate(self, x: np.ndarray) -> np.ndarray:
        """Vectors (rows of ``x``) turned by the motion's matrix (no offset)."""
        if self._identity:
            return np.array(x, dtype=float)
        return np.asarray(x) @ self.matrix.T

    @cached_property
    def _identity(self) -> bool:
        return bool(np.array_equal(self.matrix, np.eye(len(self.offset))) and not np.any(self.offset))

    def then(self, other: "RigidMotion") -> "RigidMotion":
        """``other`` applied after ``self``."""
        return RigidMotion(other.matrix @ self.matrix, other.matrix @ self.offset + other.offset)

    @cached_property
    def orientation(self) -> float:
        """+1 for a proper motion, −1 when it contains a reflection."""
        return float(np.sign(np.linalg.det(self.matrix)))

    @property
    def is_identity(self) -> bool:
        return np.allclose(self.matrix, np.eye(len(self.offset))) and not np.any(self.offset)


IDENTITY = RigidMotion()
IDENTITY_2D = RigidMotion(np.eye(2), np.zeros(2))


def rigid_fit(src, dst) -> tuple[RigidMotion, float]:
    """The proper rigid motion (rotation + translation, no reflection) taking the points ``src``
    closest to ``dst`` (Kabsch), and the largest remaining distance."""
    src, dst = np.asarray(src, float), np.asarray(dst, float)
    cs, cd = src.mean(0), dst.mean(0)
    uu, _, vt = np.linalg.svd((src - cs).T @ (dst - cd))
    fix = np.eye(src.shape[1])
    fix[-1, -1] = np.sign(np.linalg.det(uu @ vt))
    rot = (uu @ fix @ vt).T
    motion = RigidMotion(rot, cd - rot @ cs)
    return motion, float(np.linalg.norm(motion(src) - dst, axis=1).max())


@dataclass(frozen=True, eq=False)
class PlaneCut:
    """The crease of plane (origin, unit normal) on a patch moved by ``motion``, over the u
    interval ``span`` (the whole patch when ``None``)."""

    patch: object
    origin: np.ndarray
    normal: np.ndarray
    motion: RigidMotion
    span: tuple | None = None

    def terms(self, u):
        """α(u), β(u) with v*(u) = α / β: α = n·(o − M p), β = n·(R e)."""
        (p,), (e,) = self.patch.rulings(u)
        return self.terms_of(p, e)

    def terms_of(self, p, e):
        """:meth:`terms` of the rulings p(u), e(u) evaluated already."""
        n = self.normal
        alpha = np.dot(self.origin, n) - self.motion(p) @ n
        beta = (e @ self.motion.matrix.T) @ n
        return alpha, beta

    def __call__(self, u) -> np.ndarray:
        alpha, beta = self.terms(np.atleast_1d(np.asarray(u, float)))
        return alpha / beta

    @cached_property
    def curve3d(self) -> NurbsCurve:
        """The crease on the unmoved patch as an exact NURBS of degree 2n.

        With p = P/W, e = E/W (homogeneous), γ = p + (α/β)·e = [β̂ P + α̂ E] / (β̂ W), where
        α̂ = n·(oW − R P − tW), β̂ = n·R E are splines of the patch's basis: numerator and
        denominator are exact products of splines (the paper's method (c)).
        """
        patch, n, m = self.patch, self.normal, self.motion
        rn = m.matrix.T @ n                        # n·(R x) = (Rᵀn)·x
        c = float(np.dot(self.origin, n) - np.dot(m.offset, n))

        def hom(u):
            ph, w = patch.p.homogeneous(u)
            qh, _ = patch.q.homogeneous(u)
            eh = qh - ph
            a_hat = c * w - ph @ rn
            b_hat = eh @ rn
            return b_hat[:, None] * ph + a_hat[:, None] * eh, b_hat * w

        basis = patch.p if self.span is None else restricted(patch.p, self.span)
        degree, knots = product_knots(basis.knots, basis.degree, 2)
        return _exact_or_fitted(patch, hom, degree, knots, basis)


@dataclass(frozen=True, eq=False)
class SplineCut:
    """A crease given on the patch by a B-spline v = t(u) (the constructive method's fit)."""

    patch: object
    t: NurbsCurve        # scalar (dim 1) B-spline over the patch's u domain

    def __call__(self, u) -> np.ndarray:
        return self.t(np.atleast_1d(np.asarray(u, float)))[:, 0]

    @cached_property
    def curve3d(self) -> NurbsCurve:
        """γ = p + t·e on the unmoved patch as an exact NURBS: (P + t E) / W in homogeneous form,
        a product of splines."""
        patch, t = self.patch, self.t

        def hom(u):
            ph, w = patch.p.homogeneous(u)
            qh, _ = patch.q.homogeneous(u)
            return ph + t(u) * (qh - ph), w

        degree, knots = product_knots(patch.p.knots, patch.p.degree, other=(t.knots, t.degree))
        return _exact_or_fitted(patch, hom, degree, knots)


Bound = float | PlaneCut | SplineCut

#: Creases are exact NURBS up to this degree; beyond it (long chains of constructions multiply
#: degrees) they are fitted by quintic B-splines to 1e-11 of the patch size.
MAX_EXACT_DEGREE = 13


def _exact_or_fitted(patch, hom, degree: int, knots: np.ndarray, basis=None) -> NurbsCurve:
    if degree <= MAX_EXACT_DEGREE:
        return fit_rational(lambda u: hom(u)[0], lambda u: hom(u)[1], degree, knots)
    from ..geometry.fitting import fit_curve

    def points(u):
        num, w = hom(u)
        return num / w[:, None]

    return fit_curve(points, patch.p if basis is None else basis, 1e-11 * patch.size, degree=5, pointwise=True)


def bound_values(bound: Bound, u: np.ndarray) -> np.ndarray:
    if isinstance(bound, (PlaneCut, SplineCut)):
        return bound(u)
    return np.full(np.shape(u), float(bound))


def _bound_on(bound: Bound, u: np.ndarray, p: np.ndarray, e: np.ndarray) -> np.ndarray:
    """:func:`bound_values` with the patch's rulings p(u), e(u) at ``u`` given."""
    if isinstance(bound, PlaneCut):
        alpha, beta = bound.terms_of(p, e)
        return alpha / beta
    return bound_values(bound, u)


class Side(StrEnum):
    """Which v-bound of a panel: ``lower`` (v at s = 0) or ``upper`` (s = 1).  A member equals,
    prints and serialises as its value (``Side.UPPER == "upper"``; its repr is ``'upper'``)."""

    LOWER = "lower"
    UPPER = "upper"

    def __repr__(self) -> str:
        return repr(self.value)


@dataclass(frozen=True, eq=False)
class Panel:
    """A region of one patch, placed in 3D (``motion``) and in the flat pattern (``placement``).

    ``lower`` and ``upper`` bound v: numbers, or the curves (:class:`PlaneCut`, :class:`SplineCut`)
    that mirror_fold and construct trim panels with; ``creased`` names the bounds that are creases
    (:class:`Side`).  A panel is immutable: a changed panel is a new one (``dataclasses.replace``),
    and everything derived from it (its crease curves, its faces) is derived anew.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, NurbsCurve, Panel
    >>> from nurbsfold.sheet.panel import RigidMotion
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
    >>> band = Panel(DevelopablePatch.cylinder(arc, [0, 0, 5.0]), lower=0.25, upper=0.75, name="band")
    >>> u, s = [0.0, np.pi / 2], [0.0, 1.0]                   # panel coordinates: s runs lower..upper
    >>> band.points3d(u, s).round(9).tolist(), band.points2d(u, s).round(9).tolist()
    ([[10.0, 0.0, 1.25], [0.0, 10.0, 3.75]], [[0.0, 1.25], [15.707963268, 3.75]])
    >>> from dataclasses import replace
    >>> band = replace(band, motion=RigidMotion.reflection([0, 0, 0], [1, 0, 0]))  # mirrored in x = 0
    >>> band.points3d([0.0], [0.0]).round(9).tolist(), round(float(band.normals([0.0])[0, 0]), 9)
    ([[-10.0, 0.0, 1.25]], 1.0)
    """

    patch: object
    lower: Bound = 0.0
    upper: Bound = 1.0
    motion: RigidMotion = IDENTITY
    placement: RigidMotion = IDENTITY_2D
    name: str = ""
    creased: tuple = ()      # which of "lower" / "upper" are creases (also where the bound is 0 or 1)
    span: tuple | None = None  # the panel's u interval when it covers only part of the patch

    def __post_init__(self):
        object.__setattr__(self, "creased", tuple(as_side(s, f"panel {self.name!r}: creased") for s in self.creased))

    @property
    def domain(self) -> tuple[float, float]:
        """The panel's u interval: ``span``, or the patch's whole domain."""
        return self.patch.domain if self.span is None else (float(self.span[0]), float(self.span[1]))

    @property
    def basis(self) -> NurbsCurve:
        """The patch's directrix restricted to the panel's u interval (exact): its knots are the
        breakpoints that fits and samples of the panel respect."""
        return self.patch.p if self.span is None else restricted(self.patch.p, self.domain)

    def v(self, u, s) -> np.ndarray:
        """The patch parameter v of panel coordinates (u, s)."""
        u, s = np.broadcast_arrays(np.asarray(u, float), np.asarray(s, float))
        lo = bound_values(self.lower, u.ravel()).reshape(u.shape)
        hi = bound_values(self.upper, u.ravel()).reshape(u.shape)
        return lo + s * (hi - lo)

    def points3d(self, u, s) -> np.ndarray:
        """Folded 3D points at panel coordinates (u, s): the rulings evaluated once, for the
        bounds (a plane's cut is a function of them) and for the points (the arithmetic of
        ``patch.points(u, v(u, s))``)."""
        u, s = np.broadcast_arrays(np.asarray(u, float), np.asarray(s, float))
        (p,), (e,) = self.patch.rulings(u.ravel())
        lo, hi = (_bound_on(b, u.ravel(), p, e).reshape(u.shape) for b in (self.lower, self.upper))
        v = lo + s * (hi - lo)
        return self.motion((p + v.reshape(-1, 1) * e).reshape(u.shape + (3,)))

    def points2d(self, u, s) -> np.ndarray:
        """Flat-pattern points at panel coordinates (u, s)."""
        return self.placement(self.patch.development.points(u, self.v(u, s)))

    def normals(self, u, s=None) -> np.ndarray:
        """Sheet normals of the folded panel along the rulings at ``u`` (reflections flip them,
        so that the normal stays on the same side of the sheet).  A developable surface's normal
        is constant along each ruling, so it is taken in the middle of the panel (away from a
        cone's apex); ``s`` is accepted for symmetry with :meth:`points3d` and ignored."""
        u = np.atleast_1d(np.asarray(u, float))
        n = self.patch.normals(u, self.v(u, np.full(len(u), 0.5)))
        return self.motion.orientation * (n @ self.motion.matrix.T)

    def grid(self, nu: int, ns: int = 2):
        """Panel coordinates (U, S) and the 3D and 2D points there, shapes (nu, ns[, d])."""
        uu, ss = np.meshgrid(np.linspace(*self.domain, nu), np.linspace(0, 1, ns), indexing="ij")
        return uu, ss, self.points3d(uu, ss), self.points2d(uu, ss)

    def edge_curve3d(self, side: str) -> NurbsCurve:
        """The exact 3D curve of the ``"lower"`` or ``"upper"`` boundary, on the unmoved patch."""
        bound = self.lower if side == "lower" else self.upper
        if isinstance(bound, (PlaneCut, SplineCut)):
            curve = bound.curve3d
        else:
            p, q = self.patch.p, self.patch.q
            curve = p.with_poles(p.poles + float(bound) * (q.poles - p.poles))
        return curve if self.span is None else restricted(curve, self.domain)

    def face(self, *, occ: bool = False):
        """The panel as a build123d Face on the exact patch surface, moved by ``motion`` (with
        ``occ=True`` the raw OCCT ``TopoDS_Face``, which is what the library's own code uses: it
        needs no build123d).

        Built once per panel (a panel is immutable) and handed out as an instance of that face
        (:func:`nurbsfold._occ.instance`): moving what this returns leaves the panel's face alone."""
        from .. import _occ

        face = _occ.instance(self._face)
        return face if occ else _occ.to_build123d(face)

    @cached_property
    def _face(self):
        from .. import _occ

        lo, hi = self.edge_curve3d("lower"), self.edge_curve3d("upper")
        u0, u1 = self.domain
        a0, a1 = lo(np.array([u0, u1]))
        b0, b1 = hi(np.array([u0, u1]))
        # an end where the panel narrows to a point (a crease through its corner) has no edge
        tiny = 1e-12 * self.patch.size
        loop = [lo]
        if np.linalg.norm(b1 - a1) > tiny:
            loop.append(NurbsCurve.line(a1, b1))
        loop.append(hi.reversed())
        if np.linalg.norm(a0 - b0) > tiny:
            loop.append(NurbsCurve.line(b0, a0))
        surface = _occ.surface_to_occ(*_surface_args(self.patch))
        face = _occ.face_from_wire_on_surface(surface, loop)
        if self.motion.is_identity:
            return face
        return _occ.transform(face, self.motion.matrix, self.motion.offset)


def _surface_args(patch):
    weights = None if patch.p.weights is None else np.stack([patch.p.weights] * 2, axis=1)
    return patch.poles, weights, patch.p.knots, np.array([0.0, 0.0, 1.0, 1.0]), patch.p.degree, 1


def as_side(side, what: str) -> Side:
    """``side`` as a :class:`Side`, or an InputError naming ``what``."""
    try:
        return Side(side)
    except ValueError:
        raise InputError(f"{what}: expected 'lower' or 'upper', got {side!r}") from None


def edge_coordinates(panel: "Panel", end: str, t: np.ndarray):
    """Panel coordinates (u, s) of the points at t in [0, 1] along one edge of the panel."""
    u0, u1 = panel.domain
    if end in ("start", "end"):
        return np.full(len(t), u0 if end == "start" else u1), t
    return u0 + t * (u1 - u0), np.full(len(t), 0.0 if end == "lower" else 1.0)


def reaches(panel: "Panel", end: str) -> bool:
    """Whether ``panel`` reaches its patch's ``end`` ruling ("start" / "end"; always true for the
    "lower" / "upper" edges)."""
    if end not in ("start", "end"):
        return True
    k = 0 if end == "start" else 1
    return panel.domain[k] == panel.patch.domain[k]
