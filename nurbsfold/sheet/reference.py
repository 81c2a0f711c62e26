"""The flat pattern of a thick sheet: the development of its reference surface, the offset by d of
the designed surface (:attr:`nurbsfold.sheet.offset.SheetOffset.reference`), with its creases
where the neighbouring panels' offsets meet (:func:`nurbsfold.sheet.offset.meet`).

The offset X_d = X + d·n(u) of a developable panel (n its unit normal, constant along each ruling)
has the same rulings, and its development is the designed one's moved along each ruling:
x_d(u, v) = x(u, v) + d·c(u).  The tangent map Φ(u) of the development (the same all along the
ruling: it takes the ruling ê to f̂, the ruling of the development, n × ê to J·f̂ and n to +z)
gives x_d,u = Φ(X_u + d·n′); n′ is tangent and orthogonal to the ruling (the shape operator
kills the ruling direction and is symmetric), n′ = β·(n × ê) with β = n′·(n × ê), so
c′(u) = β(u)·J·f̂(u), integrated once per panel (:class:`~nurbsfold.geometry.nurbs.Integral`).

Each panel's development is then placed by the rigid motion that puts its offset crease (or its
seam ruling) onto the already placed neighbour's, from the first panel on along the creases and
seams; what is left between the two images of a crease is reported as the pattern's crease gap
(zero for a straight crease; a curved crease's offsets need not meet the two developments in
congruent curves).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ..geometry.fitting import fit_curve
from ..geometry.integral import Integral
from ..geometry.nurbs import NurbsCurve
from .continuation import Continuation
from .offset import crease_sides, meet
from .panel import edge_coordinates, reaches, rigid_fit


def _unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def normal_derivative(patch, u) -> tuple[np.ndarray, np.ndarray]:
    """The unit normal n(u) of ``patch`` (that of X_u × X_v) and its derivative n′(u), in closed
    form from the B-spline derivatives: n = m/|m|, m = (p′ + e′/2) × e."""
    (_, dp, ddp), (e, de, dde) = patch.rulings(u, 2)
    m = np.cross(dp + 0.5 * de, e)
    dm = np.cross(ddp + 0.5 * dde, e) + np.cross(dp + 0.5 * de, de)
    size = np.linalg.norm(m, axis=1, keepdims=True)
    n = m / size
    return n, (dm - n * np.einsum("ij,ij->i", n, dm)[:, None]) / size


class OffsetDevelopment:
    """The development of one panel's patch offset by ``d`` along the panel's sheet normal, in the
    patch's own frame (x_d = x + d′·c(u), d′ = ±d as the panel's motion keeps or flips the sheet
    normal against the patch normal)."""

    def __init__(self, panel, d: float):
        self.panel, self.d = panel, d
        self.base = panel.patch.development
        self.signed = panel.motion.orientation * d
        patch = panel.patch
        self._cx = Integral(panel.basis, lambda u: self.drift_rate(u)[:, 0])
        self._cy = Integral(panel.basis, lambda u: self.drift_rate(u)[:, 1])
        self._u0 = panel.domain[0]
        self.patch = patch

    def drift_rate(self, u) -> np.ndarray:
        """c′(u) = β·J·f̂ (the module text)."""
        u = np.atleast_1d(np.asarray(u, float))
        n, dn = normal_derivative(self.panel.patch, u)
        e = self.panel.patch.rulings(u)[1][0]
        beta = np.einsum("ij,ij->i", dn, np.cross(n, _unit(e)))
        f = _unit(self.base.rulings(u)[1])
        return beta[:, None] * np.stack([-f[:, 1], f[:, 0]], axis=1)

    def drift(self, u) -> np.ndarray:
        u = np.atleast_1d(np.asarray(u, float))
        return np.stack([self._cx(u) - self._cx([self._u0]), self._cy(u) - self._cy([self._u0])], axis=1)

    def rulings(self, u):
        """Developed base point and ruling of the offset, as :meth:`Development.rulings`."""
        p, e = self.base.rulings(u)
        return p + self.signed * self.drift(u), e

    def ruling_derivatives(self, u):
        exact = self.base.ruling_derivatives(u)
        if exact is None:
            return None
        return exact[0] + self.signed * self.drift_rate(u), exact[1]

    def points(self, u, v) -> np.ndarray:
        u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
        p, e = self.rulings(u.ravel())
        return (p + v.reshape(-1, 1) * e).reshape(u.shape + (2,))


class OffsetPatch:
    """The exact offset of a panel's patch by d along the sheet normal, in the patch's frame, as
    far as :func:`nurbsfold.geometry.strain.ruled_strain` needs it: p_d = p + d′·n, e_d = e."""

    def __init__(self, panel, d: float):
        self.patch, self.signed = panel.patch, panel.motion.orientation * d

    def rulings(self, u, order: int = 0):
        u = np.atleast_1d(np.asarray(u, float))
        ps, es = self.patch.rulings(u, order)
        if order == 0:
            return [ps[0] + self.signed * normal_derivative(self.patch, u)[0]], es
        n, dn = normal_derivative(self.patch, u)
        ps = [ps[0] + self.signed * n, ps[1] + self.signed * dn] + list(ps[2:])
        return ps, es


class ReferencePattern:
    """The flat pattern of ``model``'s surface offset by ``d``: per panel, its development
    (:class:`OffsetDevelopment`), the v of its offset creases, and its placement."""

    def __init__(self, model, d: float, samples: int = 65):
        self.model, self.d, self.samples = model, float(d), samples
        self.developments = {id(p): OffsetDevelopment(p, d) for p in model.panels}
        self.reach = Continuation(model)
        self._bounds: dict[tuple[int, str], object] = {}
        for crease in model.creases:
            (pa, _), (pb, _) = crease_sides(crease)
            for panel, side, other in ((pa, crease.sides[0], pb), (pb, crease.sides[1], pa)):
                self._bounds[(id(panel), str(side))] = other

    def bound(self, panel, side: str, u) -> np.ndarray:
        """The v of ``panel``'s ``side`` on the reference surface at ``u``: the designed bound at a
        free edge, where the neighbour's offset cuts the ruling at a crease."""
        u = np.atleast_1d(np.asarray(u, float))
        other = self._bounds.get((id(panel), side))
        if other is None or self.d == 0:
            return panel.v(u, np.full(len(u), 0.0 if side == "lower" else 1.0))
        return meet(panel, other, self.d, u, what=f"panel {panel.name!r} {side} crease", reach=self.reach).v

    def local_points(self, panel, u, s) -> np.ndarray:
        """Unplaced developed points of ``panel`` at panel coordinates (u, s) of the reference."""
        u, s = np.broadcast_arrays(np.asarray(u, float), np.asarray(s, float))
        flat_u = u.ravel()
        lo, hi = self.bound(panel, "lower", flat_u), self.bound(panel, "upper", flat_u)
        v = lo + s.ravel() * (hi - lo)
        return self.developments[id(panel)].points(flat_u, v).reshape(u.shape + (2,))

    def points2d(self, panel, u, s) -> np.ndarray:
        return self.placements[id(panel)](self.local_points(panel, u, s))

    @cached_property
    def _placed(self) -> tuple[dict, dict]:
        """Placements of the panels, from the first one along creases and seams, and the gaps left
        between the two images of each crease (mm)."""
        model = self.model
        links = self._links()
        first = model.panels[0]
        placements = {id(first): first.placement}
        gaps: dict[str, float] = {}
        queue = [first]
        while queue:
            panel = queue.pop(0)
            for other, name, pairs in links.get(id(panel), []):
                mine, theirs = pairs(panel), pairs(other)     # the same points, seen from each panel
                target = placements[id(panel)](mine)
                if id(other) not in placements:
                    motion, _ = rigid_fit(theirs, target)
                    placements[id(other)] = motion
                    queue.append(other)
                if name:
                    placed = placements[id(other)](theirs)
                    gaps[name] = max(gaps.get(name, 0.0), float(np.linalg.norm(placed - target, axis=1).max()))
        for panel in model.panels:           # a component not joined to the first keeps its own place
            placements.setdefault(id(panel), panel.placement)
        return placements, gaps

    @property
    def placements(self) -> dict:
        return self._placed[0]

    @property
    def crease_gaps(self) -> dict:
        """Per crease, the largest distance between its images from its two panels, mm."""
        return self._placed[1]

    def _links(self) -> dict:
        """For each panel, its neighbours with the matching points (unplaced, on each panel)."""
        links: dict[int, list] = {}
        for crease in self.model.creases:
            (pa, sa), (pb, sb) = crease_sides(crease)
            u = np.linspace(*pa.domain, self.samples)
            found = meet(pa, pb, self.d, u, what=f"crease {crease.name!r}", reach=self.reach) if self.d else None

            def pairs(panel, pa=pa, pb=pb, sa=sa, sb=sb, u=u, found=found):
                if panel is pa:
                    return self.local_points(pa, u, np.full(len(u), sa))
                ub = u if found is None else found.u_other
                return self.local_points(pb, ub, np.full(len(u), sb))

            links.setdefault(id(pa), []).append((pb, crease.name, pairs))
            links.setdefault(id(pb), []).append((pa, crease.name, pairs))
        t = np.linspace(0.0, 1.0, 5)
        for seam in self.model.seams:
            for pa in self.model.panels_of(seam.patch_a):
                for pb in self.model.panels_of(seam.patch_b):
                    if not (reaches(pa, seam.end_a) and reaches(pb, seam.end_b)):
                        continue
                    ca = edge_coordinates(pa, seam.end_a, t)
                    cb = edge_coordinates(pb, seam.end_b, t[::-1] if seam.reversed else t)
                    if np.abs(pa.points3d(*ca) - pb.points3d(*cb)).max() > self.model.tolerance.seam * pa.patch.size:
                        continue

                    def pairs(panel, pa=pa, ca=ca, cb=cb):
                        return self.local_points(panel, *(ca if panel is pa else cb))

                    links.setdefault(id(pa), []).append((pb, "", pairs))
                    links.setdefault(id(pb), []).append((pa, "", pairs))
        return links

    def isometry(self, samples: int = 48) -> float:
        """The largest strain between each panel's exact offset (:class:`OffsetPatch`) and its
        development (:func:`nurbsfold.geometry.strain.ruled_strain`, across the panel as placed on
        the reference surface)."""
        from ..geometry.strain import interior_samples, ruled_strain

        worst = 0.0
        for panel in self.model.panels:
            u, du = interior_samples(panel.basis.breakpoints, samples)
            s = np.linspace(0.02, 0.98, 5)
            lo, hi = self.bound(panel, "lower", u), self.bound(panel, "upper", u)
            v = lo[:, None] + s[None, :] * (hi - lo)[:, None]
            worst = max(worst, ruled_strain(OffsetPatch(panel, self.d), self.developments[id(panel)], u, v, du))
        return worst

    def report(self) -> dict:
        """The report's ``pattern_reference`` entry: the offset developed, the strain of its
        development, and per crease the gap left between its two images, mm."""
        return {"offset_mm": self.d, "isometry": self.isometry(),
                "crease_gap_mm": {k: float(v) for k, v in self.crease_gaps.items()}}

    def crease_curve(self, crease) -> NurbsCurve:
        """The crease in the reference pattern, as placed by its first panel (2D B-spline)."""
        (pa, sa), _ = crease_sides(crease)
        tol = self.model.tolerance.fit * pa.patch.size
        return fit_curve(lambda u: self.points2d(pa, u, np.full(len(u), sa)), pa.basis, tol)
