"""Developable patches: degree 1×n B-spline surfaces that know their kind and their development.

Convention, everywhere in nurbsfold: **U runs along the directrix** (degree n) and **V is the
straight direction** (degree 1, ``v`` in [0, 1]).  A patch is X(u, v) = p(u) + v·e(u) with
``p`` the boundary curve at v = 0, ``q`` the one at v = 1 and e = q − p the ruling.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.geometry.nurbs import NurbsCurve
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
>>> cyl = DevelopablePatch.cylinder(arc, [0, 0, 5.0])
>>> cyl.kind
'cylinder'
>>> d = cyl.development.points([np.pi / 2], [1.0])      # the far corner, unrolled
>>> np.round(d, 9).tolist()
[[15.707963268, 5.0]]
"""

from __future__ import annotations

from enum import StrEnum
from functools import cached_property

import numpy as np

from ..errors import InputError, NotDevelopableError
from .nurbs import NurbsCurve, common_basis
from .rows import cross as _cross
from ..tolerances import DEFAULT, Tolerance

KINDS = ("plane", "cylinder", "cone", "tangent", "general")
_CHECK_SAMPLES = 201
_SHORTEST_RULING = 1e-6      # relative to the patch size: e = q - p keeps ~10 digits of its direction


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _vector3(name: str, value) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: expected three finite numbers, got {value!r}")
    return arr


def nearly_planar(p: NurbsCurve, q: NurbsCurve, factor: float = 1e3, tolerance: Tolerance = DEFAULT) -> bool:
    """Whether the poles of two boundary curves lie within ``factor`` times the kind tolerance
    (relative to their extent) of one plane: then only the checked constructor's classification
    can tell a plane from a cylinder or cone, and a construction leaves the patch to it."""
    poles = np.vstack([p.poles, q.poles])
    centred = poles - poles.mean(axis=0)
    size = float(np.linalg.norm(poles.max(axis=0) - poles.min(axis=0)))
    off_plane = np.abs(centred @ np.linalg.svd(centred, full_matrices=False)[2][2]).max()
    return bool(off_plane <= factor * tolerance.kind * size)


class PatchKind(StrEnum):
    """What a developable patch is: ``plane``, ``cylinder``, ``cone``, ``tangent`` (a tangent
    developable) or ``general``.  A member equals, prints and serialises as its value
    (``PatchKind.CONE == "cone"``; its repr is ``'cone'`` too, so lists of kinds read as before)."""

    PLANE = "plane"
    CYLINDER = "cylinder"
    CONE = "cone"
    TANGENT = "tangent"
    GENERAL = "general"

    def __repr__(self) -> str:
        return repr(self.value)


class DevelopablePatch:
    """A degree 1×n (rational) B-spline surface X(u, v) = p(u) + v·(q(u) − p(u)), v in [0, 1].

    Build one with the constructors (:meth:`ruled`, :meth:`plane_region`, :meth:`cylinder`,
    :meth:`cone`, :meth:`tangent_developable`, :meth:`from_face`).  The constructor checks
    developability on a dense set of rulings and raises :class:`NotDevelopableError` naming the
    worst ruling when the surface is not developable within ``tolerance.developable``.

    Attributes
    ----------
    p, q:
        The boundary curves at v = 0 and v = 1, on one common degree, knot vector and weights.
    kind:
        One of ``"plane"``, ``"cylinder"``, ``"cone"``, ``"tangent"``, ``"general"``.
    apex:
        The cone's apex (``kind == "cone"``), else ``None``.
    direction:
        The unit ruling direction of a cylinder (``kind == "cylinder"``), else ``None``.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, NotDevelopableError, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
    >>> cone = DevelopablePatch.cone(arc, [0, 0, 20.0], reach=0.5)   # halfway up to the apex
    >>> cone
    <DevelopablePatch cone, degree 1x2, 3 poles>
    >>> np.round(cone.apex, 9).tolist(), np.round(cone.points([0.0], [1.0]), 9).tolist()
    ([0.0, 0.0, 20.0], [[5.0, 0.0, 10.0]])
    >>> round(float(cone.development.isometry_error()), 9)               # its exact flat image
    0.0
    >>> twisted = NurbsCurve.line([0, 0, 0], [1, 0, 0]), NurbsCurve.line([0, 0, 1], [0, 1, 1])
    >>> try:
    ...     DevelopablePatch.ruled(*twisted)                 # a hyperbolic paraboloid is refused
    ... except NotDevelopableError as exc:
    ...     print(exc)
    patch (unnamed) is not developable: worst ruling at u=0 (ruling 0 of 201) has det[p', q', q-p] defect 1 > tolerance 1e-08
    """

    def __init__(self, p: NurbsCurve, q: NurbsCurve, *, tolerance: Tolerance = DEFAULT,
                 name: str = "", regression: tuple[NurbsCurve, float, float] | None = None):
        self._setup(p, q, tolerance, name, regression)
        self._check_rulings()
        self.__dict__["defect"] = self._check_developable()
        self._check_regular()
        kind, self.apex, self.direction = self._classify()
        self.kind = PatchKind(kind)
        self._frozen = True

    def _setup(self, p, q, tolerance, name, regression):
        if p.dim != 3 or q.dim != 3:
            raise InputError(f"patch {name!r}: boundary curves must be 3D, got {p.dim}D and {q.dim}D")
        self.p, self.q = common_basis([p, q])
        self.name = name
        self.tolerance = tolerance
        self._regression = regression
        self._unrolled = None

    @classmethod
    def constructed(cls, p: NurbsCurve, q: NurbsCurve, kind: str, *, apex=None, direction=None,
                    name: str = "", tolerance: Tolerance = DEFAULT,
                    regression: tuple[NurbsCurve, float, float] | None = None,
                    unrolled=None) -> "DevelopablePatch":
        """A patch that one of the library's own constructions made developable of a known
        ``kind`` — a curve and its translate (``"cylinder"``, unit ``direction`` along the
        rulings), a curve and its apex (``"cone"``, ``apex``), coplanar curves (``"plane"``), a
        patch moved by an isometry — so the checks that user input gets (sampled ruling lengths,
        developability, regularity, the kind's classification) are skipped: valid by
        construction.  :attr:`defect` is measured on first use.  The caller vouches for the
        kind; :class:`DevelopablePatch` (the checked constructor) gives the same patch.

        ``unrolled`` (a cylinder whose directrix p lies in a plane perpendicular to its rulings:
        p is its orthogonal section) is the arc length of p from the start of its domain as an
        :class:`~nurbsfold.geometry.integral.Integral` the construction measured already (of p or
        a translate of it): the development unrolls the section by it instead of tabulating its
        own.

        >>> import numpy as np
        >>> from nurbsfold.geometry.nurbs import NurbsCurve
        >>> arc = NurbsCurve.circular_arc([0, 0, 0], 10.0, 0.0, np.pi / 2)
        >>> fast = DevelopablePatch.constructed(arc, arc.with_poles(arc.poles + [0, 0, 5.0]), "cylinder",
        ...                                     direction=[0, 0, 1.0])
        >>> checked = DevelopablePatch.cylinder(arc, [0, 0, 5.0])
        >>> fast.kind == checked.kind, fast.direction.tolist() == checked.direction.tolist()
        (True, True)
        >>> fast.defect == checked.defect
        True
        """
        patch = cls.__new__(cls)
        patch._setup(p, q, tolerance, name, regression)
        patch._unrolled = unrolled if kind == "cylinder" else None
        patch.kind = PatchKind(kind)
        patch.apex = None if apex is None else _vector3("apex", apex)
        patch.direction = None if direction is None else _unit(_vector3("direction", direction))
        if (patch.kind == "cone") != (patch.apex is not None) or \
                (patch.kind == "cylinder") != (patch.direction is not None):
            raise InputError(f"patch {name!r}: a constructed {kind} needs "
                             + ("its apex" if kind == "cone" else "its direction" if kind == "cylinder"
                                else "neither apex nor direction"))
        patch._frozen = True
        return patch

    @cached_property
    def defect(self) -> float:
        """The largest developability defect det[p', q', q − p] (relative) over the sampled
        rulings (measured by the checked constructor, else on first use)."""
        return self._developability_defect()[0]

    def __setattr__(self, name, value):
        if self.__dict__.get("_frozen"):
            raise AttributeError(f"patch {self.name!r}: a DevelopablePatch is immutable ({name!r} cannot be "
                                 "set); build a new patch")
        object.__setattr__(self, name, value)

    @property
    def regression(self) -> tuple[NurbsCurve, float, float] | None:
        """The edge of regression of a tangent developable (curve, start, stop), else ``None``."""
        return self._regression

    # ------------------------------------------------------------------------- constructors
    @classmethod
    def ruled(cls, p: NurbsCurve, q: NurbsCurve, **kw) -> "DevelopablePatch":
        """The ruled surface between two curves (refused unless developable)."""
        return cls(p, q, **kw)

    @classmethod
    def plane_region(cls, p: NurbsCurve, q: NurbsCurve, **kw) -> "DevelopablePatch":
        """A planar region between two coplanar curves; refused unless both lie in one plane."""
        patch = cls(p, q, **kw)
        if patch.kind != "plane":
            raise NotDevelopableError(f"plane_region {patch.name!r}: the two curves are not coplanar")
        return patch

    @classmethod
    def cylinder(cls, directrix: NurbsCurve, direction, **kw) -> "DevelopablePatch":
        """A generalised cylinder: the directrix swept by the vector ``direction`` (its length is
        the ruling length)."""
        d = _vector3("direction", direction)
        if np.linalg.norm(d) == 0:
            raise InputError("direction: zero-length ruling direction")
        return cls(directrix, directrix.with_poles(directrix.poles + d), **kw)

    @classmethod
    def cone(cls, directrix: NurbsCurve, apex, reach: float = 1.0, **kw) -> "DevelopablePatch":
        """A cone from the directrix towards ``apex``; ``reach`` in (0, 1] is how far along each
        ruling the patch goes (1: up to the apex)."""
        a = _vector3("apex", apex)
        if not 0 < reach <= 1:
            raise InputError(f"reach: must be in (0, 1], got {reach}")
        return cls(directrix, directrix.with_poles(directrix.poles + reach * (a - directrix.poles)), **kw)

    @classmethod
    def tangent_developable(cls, curve: NurbsCurve, start: float = 0.0, stop: float = 1.0,
                            **kw) -> "DevelopablePatch":
        """The tangent developable of a space curve c: X(u, v) = c + ((1 − v)·start + v·stop)·c'(u).

        ``start`` and ``stop`` measure the ruling in units of the curve's parameter speed; the
        edge of regression is at ``-start / (stop - start)``.  The curve must be polynomial with
        nowhere-vanishing curvature (an inflection makes the surface fold back on itself).
        """
        if curve.is_rational:
            raise InputError("curve: tangent developables need a polynomial (non-rational) curve")
        if curve.degree < 2:
            raise InputError("curve: a straight curve has no tangent developable (degree >= 2 needed)")
        if not np.isfinite(start) or not np.isfinite(stop) or start == stop:
            raise InputError(f"start, stop: need two different finite values, got {start}, {stop}")
        if start * stop < 0:
            raise InputError(f"start, stop: {start} and {stop} lie on both sides of the edge of regression "
                             "(the curve itself, at 0): the surface would have a cuspidal edge inside; "
                             "keep both on one side")
        u = np.linspace(*curve.domain, _CHECK_SAMPLES)
        _, d1, d2 = curve.derivatives(u, 2)
        speed = np.linalg.norm(d1, axis=1)
        if speed.min() <= 1e-9 * speed.max():
            i = int(np.argmin(speed))
            raise InputError(f"curve: its speed vanishes near u={u[i]:.6g} (a cusp or repeated poles): "
                             "its tangent developable has no ruling there")
        binormal = np.cross(d1, d2)
        kappa = np.linalg.norm(binormal, axis=1) / speed ** 3
        i = int(np.argmin(kappa))
        # a zero of the curvature between two samples shows as a binormal flipping its direction
        flips = np.flatnonzero(np.einsum("ij,ij->i", binormal[:-1], binormal[1:]) < 0)
        if len(flips):
            i = int(flips[0])
        if len(flips) or kappa[i] * _extent(curve.poles) < 1e-6:
            raise InputError(
                f"curve: curvature vanishes near u={u[i]:.6g} (inflection or straight piece); "
                "its tangent developable would fold back on itself"
            )
        deriv = _derivative_curve(curve)
        p = _combine(curve, deriv, start)
        q = _combine(curve, deriv, stop)
        return cls(p, q, regression=(curve, float(start), float(stop)), **kw)

    @classmethod
    def from_face(cls, face, **kw) -> "DevelopablePatch":
        """A patch from a build123d/OCP face whose surface is degree 1 in one direction."""
        from .. import _occ  # OCP only where it is needed

        name = kw.pop("name", "face")
        data = _occ.face_surface_data(face)
        if not data["natural_bounds_match"]:
            raise InputError(
                f"{name}: the face is trimmed by curves other than its parameter rectangle; "
                "nurbsfold reads patches bounded by their two boundary curves and end rulings "
                "(untrim or split the face first)")
        poles, weights = np.asarray(data["poles"]), data["weights"]
        ku, kv, du, dv = data["knots_u"], data["knots_v"], data["degree_u"], data["degree_v"]
        if dv == 1 and poles.shape[1] == 2:
            pass
        elif du == 1 and poles.shape[0] == 2:
            poles = poles.transpose(1, 0, 2)
            weights = None if weights is None else np.asarray(weights).T
            ku, kv, du, dv = kv, ku, dv, du
        else:
            raise NotDevelopableError(
                f"{name}: surface of degree ({du}, {dv}) with {poles.shape[0]}×{poles.shape[1]} poles "
                "is not given as a ruled surface: a developable patch must be degree 1 with two poles "
                "in one direction (rebuild the face as a ruled surface)"
            )
        w0 = w1 = None
        if weights is not None:
            weights = np.asarray(weights)
            if not np.allclose(weights[:, 0], weights[:, 1], rtol=1e-12, atol=0):
                raise NotDevelopableError(
                    f"{name}: weights differ across the straight direction (rulings not linearly "
                    "parametrised); rebuild the face with equal weights on both rows"
                )
            w0 = w1 = weights[:, 0]
        p = NurbsCurve(du, ku, poles[:, 0], w0)
        q = NurbsCurve(du, ku, poles[:, 1], w1)
        return cls(p, q, name=name, **kw)

    # --------------------------------------------------------------------------- evaluation
    @property
    def domain(self) -> tuple[float, float]:
        """Parameter interval of u (v is always [0, 1])."""
        return self.p.domain

    @cached_property
    def size(self) -> float:
        """The diagonal of the poles' bounding box: the length that makes errors relative."""
        return _extent(np.vstack([self.p.poles, self.q.poles]))

    @cached_property
    def poles(self) -> np.ndarray:
        """Poles of the surface, shape (n, 2, 3): ``poles[i, 0]`` on p, ``poles[i, 1]`` on q."""
        return np.stack([self.p.poles, self.q.poles], axis=1)

    @cached_property
    def _p_and_q(self) -> NurbsCurve:
        """p and q as one 6D curve (they share degree, knots and weights): both evaluated in one
        call, column by column the same arithmetic as each alone."""
        return self.p.with_poles(np.hstack([self.p.poles, self.q.poles]))

    def rulings(self, u, order: int = 0) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Derivatives up to ``order`` of p(u) and e(u): ``([p, p', ...], [e, e', ...])``."""
        both = self._p_and_q.derivatives(u, order)
        return [d[:, :3] for d in both], [d[:, 3:] - d[:, :3] for d in both]

    def points(self, u, v) -> np.ndarray:
        """X(u, v) for arrays u, v of one shape; returns shape ``u.shape + (3,)``."""
        u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
        (p,), (e,) = self.rulings(u.ravel())
        return (p + v.reshape(-1, 1) * e).reshape(u.shape + (3,))

    def normals(self, u, v=0.5) -> np.ndarray:
        """Unit normals X_u × X_v (constant along each ruling for a developable patch)."""
        u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
        (_, dp), (e, de) = self.rulings(u.ravel(), 1)
        xu = dp + v.reshape(-1, 1) * de
        return _unit(_cross(xu, e)).reshape(u.shape + (3,))

    def grid(self, nu: int, nv: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A parameter grid (U, V) of shape (nu, nv) and its points, shape (nu, nv, 3)."""
        uu, vv = np.meshgrid(np.linspace(*self.domain, nu), np.linspace(0, 1, nv), indexing="ij")
        return uu, vv, self.points(uu, vv)

    @cached_property
    def development(self):
        """The isometric flat image of this patch (:class:`nurbsfold.geometry.develop.Development`)."""
        from .develop import develop

        return develop(self)

    def to_face(self, *, occ: bool = False):
        """This patch as a build123d ``Face`` on an exact OCCT ``Geom_BSplineSurface`` (with
        ``occ=True`` the raw ``TopoDS_Face``, without importing build123d)."""
        from .. import _occ

        weights = None if self.p.weights is None else np.stack([self.p.weights] * 2, axis=1)
        surface = _occ.surface_to_occ(self.poles, weights, self.p.knots, [0, 0, 1, 1], self.p.degree, 1)
        face = _occ.face_from_surface(surface)
        return face if occ else _occ.to_build123d(face)

    def transformed(self, matrix, offset=None, *, name: str | None = None) -> "DevelopablePatch":
        """The patch moved by an affine isometry x -> matrix @ x + offset (exact, on the poles),
        named ``name`` (default: this patch's name; patches are immutable)."""
        reg = self._regression
        if reg is not None:
            reg = (reg[0].transformed(matrix, offset), reg[1], reg[2])
        m = np.asarray(matrix, dtype=float)
        shift = np.zeros(3) if offset is None else np.asarray(offset, dtype=float)
        # an isometry keeps the patch developable, regular and of its kind: no checks again
        moved = DevelopablePatch.constructed(
            self.p.transformed(m, offset), self.q.transformed(m, offset), self.kind,
            apex=None if self.apex is None else m @ self.apex + shift,
            direction=None if self.direction is None else m @ self.direction,
            tolerance=self.tolerance, name=self.name if name is None else name, regression=reg,
            unrolled=self._unrolled)        # arc lengths are kept by isometries
        if "defect" in self.__dict__:
            moved.__dict__["defect"] = self.defect
        return moved

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return f"<DevelopablePatch{label} {self.kind}, degree 1x{self.p.degree}, {len(self.p.poles)} poles>"

    # ------------------------------------------------------------------------------ checks
    def _samples(self) -> np.ndarray:
        bp = self.p.breakpoints
        u = np.unique(np.concatenate([np.linspace(*self.domain, _CHECK_SAMPLES), bp]))
        # avoid evaluating exactly on the ends where one-sided derivatives are fine anyway
        return u

    def _check_rulings(self):
        u = self._samples()
        (_,), (e,) = self.rulings(u)
        length = np.linalg.norm(e, axis=1)
        i = int(np.argmin(length))
        if length[i] <= self.tolerance.geometric * self.size:
            raise InputError(
                f"patch {self.name or '(unnamed)'}: ruling at u={u[i]:.6g} has zero length "
                "(the two boundary curves touch)"
            )
        if length[i] <= _SHORTEST_RULING * self.size:
            raise InputError(
                f"patch {self.name or '(unnamed)'}: ruling at u={u[i]:.6g} is {length[i] / self.size:.3g} of the "
                f"patch size long, below {_SHORTEST_RULING:g} (the two boundary curves nearly touch): "
                "rulings this short lose their direction to rounding")

    def _check_developable(self) -> float:
        """Largest developability defect over the sampled rulings; raises if above tolerance."""
        worst, i, u = self._developability_defect()
        if worst > self.tolerance.developable:
            raise NotDevelopableError(
                f"patch {self.name or '(unnamed)'} is not developable: worst ruling at u={u[i]:.6g} "
                f"(ruling {i} of {len(u)}) has det[p', q', q-p] defect {worst:.3g} "
                f"> tolerance {self.tolerance.developable:.3g}"
            )
        return worst

    def _developability_defect(self) -> tuple[float, int, np.ndarray]:
        """(largest defect, its ruling's index, the sampled u)."""
        u = self._samples()
        (_, dp), (e, de) = self.rulings(u, 1)
        dq = dp + de
        det = np.einsum("ij,ij->i", np.cross(dp, dq), e)
        speed = np.maximum(np.linalg.norm(dp, axis=1), np.linalg.norm(dq, axis=1))
        scale = np.linalg.norm(e, axis=1) * speed ** 2
        # where both boundary curves stop (p' = q' = 0) the defect is rounding over rounding: such a
        # ruling is singular, refused as such by _check_regular
        moving = speed > 1e-9 * speed.max()
        defect = np.where(moving, np.abs(det) / np.where(scale > 0, scale, 1.0), 0.0)
        i = int(np.argmax(defect))
        return float(defect[i]), i, u

    def _check_regular(self):
        """Refuse singular patches.  X_u × X_v = (p' + v e') × e is linear in v; along a developable
        ruling it keeps its direction (the normal) and may vanish at one v: the apex of a cone or
        the edge of regression of a tangent developable, allowed on the boundary (v = 0 or 1) but
        not inside, where the rulings cross.  Where it vanishes on a whole ruling (the boundary
        curves stop, or run along the ruling) the surface has no normal there and, typically, folds
        back on itself: its normal reverses."""
        u = self._samples()
        (_, dp), (e, de) = self.rulings(u, 1)
        c0, c1 = _cross(dp, e), _cross(dp + de, e)
        scale = np.maximum(np.linalg.norm(dp, axis=1), np.linalg.norm(dp + de, axis=1)) * np.linalg.norm(e, axis=1)
        tiny = 1e-9 * scale.max()
        n0, n1 = np.linalg.norm(c0, axis=1), np.linalg.norm(c1, axis=1)
        crossing = (np.einsum("ij,ij->i", c0, c1) < 0) & (n0 > tiny) & (n1 > tiny)
        if crossing.any():
            i = int(np.argmax(crossing))
            v = float(n0[i] / (n0[i] + n1[i]))
            raise InputError(
                f"patch {self.name or '(unnamed)'}: the rulings cross inside the patch (an apex or edge "
                f"of regression at v={v:.6g} on ruling u={u[i]:.6g}); it must lie on the boundary or beyond")
        mid = c0 + c1
        length = np.linalg.norm(mid, axis=1)
        flat = length <= 2 * tiny
        flips = np.einsum("ij,ij->i", mid[:-1], mid[1:]) < 0
        if flat.any() or flips.any():
            i = int(np.argmax(flat)) if flat.any() else int(np.argmax(flips))
            raise InputError(
                f"patch {self.name or '(unnamed)'} is singular near ruling u={u[i]:.6g}: X_u × X_v vanishes "
                "along it (the boundary curves stop or run along the ruling there), so the surface has no "
                "normal there or folds back on itself")

    def _classify(self):
        tol, size = self.tolerance.kind, self.size
        u = self._samples()
        (p,), (e,) = self.rulings(u)
        pts = np.vstack([p, p + e])
        centred = pts - pts.mean(axis=0)
        _, s, vt = np.linalg.svd(centred, full_matrices=False)
        if np.abs(centred @ vt[2]).max() <= tol * size:
            return "plane", None, None
        eh = _unit(e)
        d = eh[len(eh) // 2]
        if np.linalg.norm(np.cross(eh, d), axis=1).max() <= tol:
            return "cylinder", None, d * np.sign(np.dot(d, eh.sum(axis=0)))
        # least-squares common point of all ruling lines
        proj = np.eye(3)[None] - eh[:, :, None] * eh[:, None, :]
        a = proj.sum(axis=0)
        b = np.einsum("kij,kj->i", proj, p)
        apex = np.linalg.solve(a, b)
        miss = np.linalg.norm(np.einsum("kij,kj->ki", proj, apex - p), axis=1)
        if miss.max() <= tol * size and np.linalg.norm(apex) < 1e6 * size:
            return "cone", apex, None
        if self._regression is not None:
            return "tangent", None, None
        return "general", None, None


def _extent(points: np.ndarray) -> float:
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))


def _derivative_curve(curve: NurbsCurve) -> NurbsCurve:
    """c' as a B-spline of degree k − 1 (polynomial curves)."""
    k, t, c = curve.degree, curve.knots, curve.poles
    dt = (t[k + 1 : -1] - t[1:-k - 1])[:, None]
    dc = np.where(dt > 0, k * (c[1:] - c[:-1]) / np.where(dt > 0, dt, 1.0), 0.0)
    return NurbsCurve(k - 1, t[1:-1], dc)


def _combine(curve: NurbsCurve, deriv: NurbsCurve, s: float) -> NurbsCurve:
    """curve + s·deriv on the basis of ``curve`` (deriv elevated first)."""
    c, d = common_basis([curve, deriv])
    return c.with_poles(c.poles + s * d.poles)
