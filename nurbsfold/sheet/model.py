"""The folded model: panels placed in 3D and in one flat pattern, the creases between them, the
smooth seams between patches, and the measured accuracy of it all.

Examples
--------
>>> import numpy as np
>>> from nurbsfold import NurbsCurve, DevelopablePatch
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
>>> model = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
>>> len(model.panels), len(model.creases)
(1, 0)
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .collisions import fold_defects
from .crease import Crease
from .metrics import Metrics
from ..geometry.fitting import fit_curve
from ..geometry.strain import interior_samples, ruled_strain
from ..errors import GeometryError, InputError
from ..geometry.nurbs import NurbsCurve, restricted
from .panel import RigidMotion, Panel, edge_coordinates, reaches as _reaches
from .pattern import FlatPattern, PatternCurve
from ..geometry.patch import DevelopablePatch
from ..tolerances import DEFAULT, Tolerance


@dataclass(frozen=True)
class Seam:
    """Two patches joined smoothly along a straight edge.

    ``end_a`` / ``end_b`` name the edge of each patch: ``"start"`` / ``"end"`` (its first / last
    ruling) or ``"lower"`` / ``"upper"`` (its v = 0 / v = 1 boundary, which must be a line).  Both
    edges are traversed the same way by a parameter t in [0, 1] (``reversed``: b runs backwards).
    """

    patch_a: DevelopablePatch
    end_a: str
    patch_b: DevelopablePatch
    end_b: str
    reversed: bool = False

    def parameter(self, which: str) -> float:
        patch, end = (self.patch_a, self.end_a) if which == "a" else (self.patch_b, self.end_b)
        return patch.domain[0 if end == "start" else 1]

    def involves(self, patch, end: str) -> bool:
        return (self.patch_a is patch and self.end_a == end) or (self.patch_b is patch and self.end_b == end)


class FoldedModel:
    """Panels, creases and seams of one folded sheet.

    Build one from patches (:meth:`from_patches`, a flat-laid sheet to fold with
    :func:`~nurbsfold.methods.mirror.reflection.mirror_fold`), from the panels and creases of constructive
    steps (:func:`~nurbsfold.methods.constructive.construction.construct`, ``build_chain``), or take one from a
    design (``build_tripod(...).model``).  :meth:`metrics` measures it, :meth:`flat_pattern` is its
    pattern, :meth:`faces` / :meth:`shell` its B-rep, ``write_outputs`` writes all of them.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> wall = DevelopablePatch.cylinder(arc, [0, 0, 40.0], name="wall")
    >>> flap = DevelopablePatch.plane_region(NurbsCurve.line([50, 0, 0], [50, -30, 0]),
    ...                                      NurbsCurve.line([50, 0, 40], [50, -30, 40]), name="flap")
    >>> sheet = FoldedModel.from_patches([flap, wall], name="sheet")   # joined along their ruling
    >>> sheet, len(sheet.seams), [p.kind for p in sheet.patches]
    (<FoldedModel 'sheet': 2 panels, 0 creases>, 1, ['plane', 'cylinder'])
    >>> round(sheet.size, 6)                   # the diagonal of its bounding box, mm
    102.469508
    >>> layers = [c.layer for c in sheet.flat_pattern(rulings=0).curves]
    >>> layers.count("OUTLINE")            # two long edges per panel, the two free end rulings
    6
    """

    #: B-spline panels, exact to rounding (see :class:`~nurbsfold.sheet.protocol.SheetModel`).
    exact: ClassVar[bool] = True

    def __init__(self, panels: list[Panel], creases: list[Crease] = (), seams: list[Seam] = (),
                 *, name: str = "model", tolerance: Tolerance = DEFAULT):
        if not panels:
            raise InputError("model: no panels")
        self.panels = tuple(panels)
        self.creases = tuple(creases)
        self.seams = tuple(seams)
        self.name = name
        self.tolerance = tolerance
        self._derived = {}       # what is computed from the model on first use (see _derive)
        self._frozen = True

    def __setattr__(self, name, value):
        if self.__dict__.get("_frozen"):
            raise AttributeError(f"model {self.name!r}: a FoldedModel is immutable ({name!r} cannot be set); "
                                 "make a new one (replace_panel, or FoldedModel(panels, creases, seams))")
        object.__setattr__(self, name, value)

    def _derive(self, key, compute):
        """``compute()``, computed on the first call with ``key`` and kept: a model is immutable,
        so its measurements, pattern, faces and solids are computed once (lazily: a rebuild that
        nobody measures or exports costs only its construction)."""
        if key not in self._derived:
            self._derived[key] = compute()
        return self._derived[key]

    # ------------------------------------------------------------------------ lookups
    def panel_index(self, key) -> int:
        """The index of a panel given by its index or its name.

        Raises
        ------
        InputError
            If no panel has that index or name (the message lists the names), or several have the name.
        """
        if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
            if not -len(self.panels) <= key < len(self.panels):
                raise InputError(f"model {self.name!r}: no panel {key} (it has {len(self.panels)})")
            return int(key) % len(self.panels)
        found = [k for k, p in enumerate(self.panels) if p.name == key]
        if len(found) != 1:
            how = "no" if not found else f"{len(found)} panels with the"
            raise InputError(f"model {self.name!r}: {how} panel named {key!r}; panels: "
                             f"{', '.join(repr(p.name) for p in self.panels)}")
        return found[0]

    def panel(self, key) -> Panel:
        """A panel by its index or its name (see :meth:`panel_index`)."""
        return self.panels[self.panel_index(key)]

    def replace_panel(self, key, panel: Panel) -> "FoldedModel":
        """A new model with the panel ``key`` (index or name) replaced by ``panel``; every crease
        of the old panel is rebuilt on the new one (its curves derived anew), seams and the other
        panels are kept.

        Examples
        --------
        >>> import numpy as np
        >>> from dataclasses import replace
        >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
        >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
        >>> wall = mirror_fold(FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])]),
        ...                    [([0, 0, 80.0], [1, 1, 1])])
        >>> top = wall.panel("patch 0.1b")
        >>> moved = wall.replace_panel("patch 0.1b", replace(top, name="top"))
        >>> [p.name for p in moved.creases[0].panels], [p.name for p in wall.creases[0].panels]
        (['patch 0.1a', 'top'], ['patch 0.1a', 'patch 0.1b'])
        """
        from dataclasses import replace

        k = self.panel_index(key)
        old = self.panels[k]
        panels = self.panels[:k] + (panel,) + self.panels[k + 1:]
        creases = tuple(replace(c, panels=tuple(panel if p is old else p for p in c.panels))
                        if any(p is old for p in c.panels) else c for c in self.creases)
        return FoldedModel(panels, creases, self.seams, name=self.name, tolerance=self.tolerance)

    # --------------------------------------------------------------------------- building
    @classmethod
    def from_patches(cls, patches, *, name: str = "model", tolerance: Tolerance = DEFAULT) -> "FoldedModel":
        """An unfolded model from patches joined along rulings (a sheet from a STEP shell).

        Patches sharing an end ruling are oriented consistently (the u direction of a patch is
        reversed where its normal disagrees with its neighbour's) and their developments are
        placed into one flat pattern.  Separate components are laid side by side.
        """
        patches = list(patches)
        if not patches:
            raise InputError("patches: no patches given")
        size = max(p.size for p in patches)
        tol = tolerance.joint * size
        placed: dict[int, RigidMotion] = {}
        seams: list[Seam] = []
        x_shift, done = None, set()
        for root in range(len(patches)):
            if root in placed:
                continue
            placed[root] = _shift(0.0)
            queue = [root]
            while queue:
                i = queue.pop(0)
                for j in range(len(patches)):
                    if j == i or j in placed:
                        continue
                    match = _shared_ruling(patches[i], patches[j], tol)
                    if match is None:
                        continue
                    end_i, end_j, flip_v = match
                    if flip_v:
                        raise GeometryError(
                            f"patches {patches[i].name or i!r} and {patches[j].name or j!r} share a "
                            "ruling with opposite v directions; orient both faces' V the same way")
                    ui, uj = _end_param(patches[i], end_i), _end_param(patches[j], end_j)
                    ni, nj = patches[i].normals([ui])[0], patches[j].normals([uj])[0]
                    if np.dot(ni, nj) < 0:
                        patches[j] = _reverse_u(patches[j])
                        end_j = "start" if end_j == "end" else "end"
                        uj = _end_param(patches[j], end_j)
                    placed[j] = _align(patches[i], ui, placed[i], patches[j], uj)
                    seams.append(Seam(patches[i], end_i, patches[j], end_j))
                    queue.append(j)
            comp = [k for k in placed if k not in done]
            done.update(comp)
            # lay this component to the right of the previous ones (its own extent decides where)
            xs = np.concatenate([placed[k](patches[k].development.points(*patches[k].grid(33)[:2]))
                                 .reshape(-1, 2)[:, 0] for k in comp])
            dx = x_shift - float(xs.min()) if x_shift is not None else 0.0
            for k in comp:
                placed[k] = placed[k].then(_shift(dx))
            x_shift = float(xs.max()) + dx + 0.1 * size
        panels = [Panel(p, 0.0, 1.0, placement=placed[k], name=p.name or f"patch {k}")
                  for k, p in enumerate(patches)]
        return cls(panels, [], seams, name=name, tolerance=tolerance)

    # ------------------------------------------------------------------------- properties
    @property
    def patches(self) -> list[DevelopablePatch]:
        out = []
        for panel in self.panels:
            if all(panel.patch is not p for p in out):
                out.append(panel.patch)
        return out

    @property
    def panel_names(self) -> list[str]:
        """The name of every panel (``panel k``, counted from 1, where a panel has none)."""
        return [p.name or f"panel {k + 1}" for k, p in enumerate(self.panels)]

    @property
    def panel_kinds(self) -> list[str]:
        """The kind of every panel's patch (``plane``, ``cylinder``, ``cone``, ``tangent``, ``general``)."""
        return [p.patch.kind for p in self.panels]

    @property
    def size(self) -> float:
        """Diagonal of the bounding box of the folded model (measured once)."""
        def measure():           # the 3D points of each panel's grid(33) (its 2D ones not needed)
            pts = np.concatenate([p.points3d(*np.meshgrid(np.linspace(*p.domain, 33), [0.0, 1.0], indexing="ij"))
                                  .reshape(-1, 3) for p in self.panels])
            return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))

        return self._derive("size", measure)

    def panels_of(self, patch) -> list[Panel]:
        return [p for p in self.panels if p.patch is patch]

    def is_seam_end(self, patch, end: str) -> bool:
        """Whether edge ``end`` ("start", "end", "lower", "upper") of ``patch`` is a smooth seam."""
        return any(s.involves(patch, end) for s in self.seams)

    def is_crease_edge(self, panel: Panel, side: str) -> bool:
        """Whether the ``side`` bound of ``panel`` is (part of) a crease."""
        return any(p is panel and sd == side for c in self.creases for p, sd in zip(c.panels, c.sides))

    def is_split_end(self, panel: Panel, end: str) -> bool:
        """Whether end ruling ``end`` ("start" or "end") of ``panel`` is where another panel of the
        same patch begins: a ruling inside the sheet, where a plane split the panel (it is no
        outline)."""
        u = panel.domain[0 if end == "start" else 1]
        other = 1 if end == "start" else 0
        return any(q is not panel and q.patch is panel.patch and q.domain[other] == u for q in self.panels)

    # ---------------------------------------------------------------------------- metrics
    def metrics(self, samples: int = 48, *, developability: bool = True) -> Metrics:
        """Measure the model (see :class:`Metrics`), once per ``samples``: the caller gets its own
        copy of the measurement.  ``developability=False`` leaves out the one figure that
        OpenCascade measures (on the panels' B-rep faces: :meth:`developability`), 0 in its place,
        so that it can be measured in another process."""
        key = ("metrics", samples) if developability else ("metrics without OCCT", samples)
        return copy.deepcopy(self._derive(key, lambda: self._measure(samples, developability)))

    def developability(self, samples: int = 48) -> float:
        """The largest |K|·size² over the panels (``Metrics.developability``): OCCT's Gaussian
        curvature of every panel's B-rep face at the interior samples the other figures use."""
        from .. import _occ

        out = 0.0
        for panel in self.panels:
            u, _ = interior_samples(panel.basis.breakpoints, samples)
            uu, ss = np.meshgrid(u, _OFF_THE_EDGES, indexing="ij")
            uv = np.stack([uu.ravel(), panel.v(uu, ss).ravel()], axis=1)
            k = _occ.gaussian_curvature(panel.face(occ=True), uv)
            out = max(out, float(np.abs(k).max()) * panel.patch.size ** 2)
        return out

    def _measure(self, samples: int, developability: bool = True) -> Metrics:
        size = self.size
        m = Metrics.smooth()
        for panel in self.panels:
            u, du = interior_samples(panel.basis.breakpoints, samples)
            m.isometry = max(m.isometry, _panel_strain(panel, u, _OFF_THE_EDGES, du))
        if developability:
            m.developability = self.developability(samples)
        for crease in self.creases:
            u = np.linspace(*crease.domain, 4 * samples + 1)
            gap = np.linalg.norm(crease.points2d(u, 0) - crease.points2d(u, 1), axis=1).max()
            l3, l2 = crease.curve3d.length(), crease.curve2d.length()
            pts = crease.points3d(u)
            centred = pts - pts.mean(axis=0)
            normal = np.linalg.svd(centred, full_matrices=False)[2][2]
            rho = crease.fold_angle(u)
            defects = fold_defects(crease)
            m.crease_gap = max(m.crease_gap, float(gap) / size)
            m.crease_length_mismatch = max(m.crease_length_mismatch, abs(l3 - l2) / l3)
            m.creases.append({
                "name": crease.name, "assignment": crease.assignment, "length_3d": l3,
                "length_2d": l2, "planarity": float(np.abs(centred @ normal).max()) / size,
                "ruling_angle_rad": float(crease.ruling_angle(u).max()),
                "fold_angle_range_deg": [float(np.degrees(rho.min())), float(np.degrees(rho.max()))],
                "flat_folded": defects.folds_flat, "fold_angle_sign_changes": defects.sign_changes,
            })
        t = np.linspace(0.0, 1.0, 9)
        for seam in self.seams:
            for pa in self.panels_of(seam.patch_a):
                for pb in self.panels_of(seam.patch_b):
                    if not (_reaches(pa, seam.end_a) and _reaches(pb, seam.end_b)):
                        continue           # a piece split off inside its patch: not on this seam
                    ca = edge_coordinates(pa, seam.end_a, t)
                    cb = edge_coordinates(pb, seam.end_b, t[::-1] if seam.reversed else t)
                    xa, xb = pa.points3d(*ca), pb.points3d(*cb)
                    if np.abs(xa - xb).max() > self.tolerance.seam * size:
                        continue           # panels of these patches that do not meet here
                    na, nb = pa.normals(ca[0], ca[1]), pb.normals(cb[0], cb[1])
                    angle = np.arctan2(np.linalg.norm(np.cross(na, nb), axis=1), np.einsum("ij,ij->i", na, nb))
                    m.g1 = max(m.g1, float(angle.max()))
                    gap = np.linalg.norm(pa.points2d(*ca) - pb.points2d(*cb), axis=1)
                    m.seam_gap = max(m.seam_gap, float(gap.max()) / size)
        return m

    # ------------------------------------------------------------------------ flat pattern
    def outline_edges(self, panel: Panel) -> list[str]:
        """The edges of ``panel`` on the sheet's boundary: ``"lower"`` / ``"upper"`` (its v-bounds)
        and ``"start"`` / ``"end"`` (its end rulings), leaving out creases, smooth seams, rulings
        where a split panel goes on, and edges shrunk to a point (a cone's apex, a fan's centre)."""
        edges = []
        for side in ("lower", "upper"):
            bound = getattr(panel, side)
            if self.is_crease_edge(panel, side) or side in panel.creased:
                continue
            if isinstance(bound, float) and self.is_seam_end(panel.patch, side):
                continue
            ends = panel.points2d(np.array(panel.domain), np.full(2, 0.0 if side == "lower" else 1.0))
            middle = panel.points2d([np.mean(panel.domain)], [0.0 if side == "lower" else 1.0])
            if max(np.linalg.norm(ends - middle, axis=1)) > self.tolerance.geometric * panel.patch.size:
                edges.append(side)
        for end, u in zip(("start", "end"), panel.domain):
            seam = self.is_seam_end(panel.patch, end) and _reaches(panel, end)
            if not seam and not self.is_split_end(panel, end):
                a, b = panel.points2d([u, u], [0.0, 1.0])
                if np.linalg.norm(b - a) > self.tolerance.geometric * max(panel.patch.size, 1e-300):
                    edges.append(end)
        return edges

    def flat_pattern(self, rulings: int = 8, *, reference=0.0) -> FlatPattern:
        """The flat pattern: outline, mountain and valley creases, and ``rulings`` rulings per
        panel (0 for none), as exact or fitted 2D B-splines (computed once per ``rulings`` and
        offset).  ``reference`` (mm, or a :class:`nurbsfold.sheet.reference.ReferencePattern` of
        this model): the pattern of the surface offset by that much along the sheet normal, its
        creases where the neighbouring offset panels meet."""
        if not isinstance(reference, (int, float)):
            return self._develop(rulings, reference)
        return self._derive(("flat_pattern", rulings, float(reference)), lambda: self._develop(rulings, reference))

    def _develop(self, rulings: int, reference) -> FlatPattern:
        ref = reference if not isinstance(reference, (int, float)) else None
        if ref is None and reference:
            from .reference import ReferencePattern

            ref = ReferencePattern(self, reference)

        def points2d(panel, u, s):
            return panel.points2d(u, s) if ref is None else ref.points2d(panel, u, s)

        curves: list[PatternCurve] = []
        for panel in self.panels:
            dev, place = panel.patch.development, panel.placement
            for edge in self.outline_edges(panel):
                if edge in ("start", "end"):
                    u = panel.domain[0 if edge == "start" else 1]
                    a, b = points2d(panel, np.array([u, u]), np.array([0.0, 1.0]))
                    curves.append(PatternCurve(NurbsCurve.line(a, b), "OUTLINE", f"{panel.name} {edge} ruling"))
                    continue
                bound = getattr(panel, edge)
                if isinstance(bound, float) and ref is None:
                    c = dev.curve(bound)
                    c = (c if panel.span is None else restricted(c, panel.domain)).transformed(place.matrix, place.offset)
                else:       # a boundary given by a curve on the patch (not a crease)
                    s_side = 0.0 if edge == "lower" else 1.0
                    c = fit_curve(lambda u, s=s_side: points2d(panel, u, np.full(len(u), s)),
                                  panel.basis, self.tolerance.fit * panel.patch.size)
                curves.append(PatternCurve(c, "OUTLINE", f"{panel.name} {edge} edge"))
            if rulings:
                us = np.linspace(*panel.domain, rulings + 2)[1:-1]
                a, b = points2d(panel, us, np.zeros_like(us)), points2d(panel, us, np.ones_like(us))
                curves += [PatternCurve(NurbsCurve.line(x, y), "RULINGS", f"{panel.name} ruling")
                           for x, y in zip(a, b)]
        for crease in self.creases:
            layer = "VALLEY" if crease.assignment == "V" else "MOUNTAIN"
            curve = crease.curve2d if ref is None else ref.crease_curve(crease)
            curves.append(PatternCurve(curve, layer, crease.name, crease.fold_angle, crease.assignment))
        return FlatPattern(tuple(curves))

    # ------------------------------------------------------------------------------ B-rep
    def faces(self, *, occ: bool = False) -> list:
        """The folded panels as build123d Faces on exact B-spline surfaces (``occ=True``: the raw
        OCCT faces, see :meth:`nurbsfold.sheet.panel.Panel.face`)."""
        return [panel.face(occ=occ) for panel in self.panels]

    def shell(self, *, occ: bool = False):
        """The folded sheet sewn into a build123d Shell (a Compound of shells when the model has
        separate components; ``occ=True``: the raw OCCT shape)."""
        from .. import _occ

        shell = _occ.instance(self._derive("shell", lambda: _occ.sew(self.faces(occ=True), allow_many=True)))
        return shell if occ else _occ.to_build123d(shell)

    def collisions(self) -> list:
        """Where panels pass through each other, away from the creases, seams and corners they
        share (neighbours around a crease included): one :class:`nurbsfold.sheet.collisions.Collision`
        per pair of panels, with a point near the crossing; a broad phase on bounding boxes, then
        triangle meshes sampled from the exact panels (see :mod:`nurbsfold.sheet.collisions`)."""
        from .collisions import collisions

        return list(self._derive("collisions", lambda: collisions(self)))

    def self_intersections(self) -> list[tuple[str, str]]:
        """Pairs of panels, by name, that pass through each other (see :meth:`collisions`).
        Empty for a sheet that folds without colliding; :func:`nurbsfold.methods.mirror.mirror_fold`
        runs it by default."""
        return [(self.panels[c.a].name, self.panels[c.b].name) for c in self.collisions()]

    # ------------------------------------------------------------- the rest of the protocol
    def solid(self, thickness: float, *, fuse: bool = False, offset="mid", occ: bool = False):
        """Every panel thickened by ``thickness`` mm into a valid solid, as one compound, or fused
        into one solid with ``fuse=True``; ``offset`` (``inner`` / ``mid`` / ``outer`` / a fraction
        K) puts the sheet between the offsets −K·T and (1 − K)·T of the panels, mitred at the
        creases (:func:`nurbsfold.sheet.solid.sheet_solid`).  Built once per thickness, ``fuse``
        and offset (a :class:`~nurbsfold.sheet.solid.SheetSolid` of its own for each caller, its
        shapes build123d objects, or raw OCCT shapes with ``occ=True``)."""
        from .solid import sheet_solid

        key = ("solid", float(thickness), bool(fuse), offset if isinstance(offset, str) else float(offset))
        made = self._derive(key, lambda: sheet_solid(self, thickness, fuse=fuse, offset=offset))
        return made.handed_out(occ=occ)

    def fold_data(self, *, rulings_per_panel: int | None = None):
        """The panels cut along their rulings into planar faces, the creases' edges with their
        assignment and fold angle (:func:`nurbsfold.sheet.tessellation.fold_data`)."""
        from .tessellation import fold_data

        return fold_data(self, rulings_per_panel=rulings_per_panel)

    def preview(self, samples: int = 33):
        """Every panel as a grid of points and every crease as a polyline
        (:class:`~nurbsfold.sheet.protocol.Preview`): ``samples`` rulings a panel, each its two
        ends (rulings are straight, and a developable panel is flat between neighbouring ones)."""
        from .protocol import Preview

        panels = [panel.grid(samples, 2)[2] for panel in self.panels]
        creases = []
        for crease in self.creases:
            u = np.linspace(*crease.domain, 4 * samples)
            creases.append((crease.points3d(u), "VALLEY" if crease.assignment == "V" else "MOUNTAIN"))
        return Preview(panels, creases)

    def summary(self) -> dict:
        """The report's ``model`` entry: counts of panels, creases, seams; size; patch kinds."""
        return {"model": {"panels": len(self.panels), "creases": len(self.creases), "seams": len(self.seams),
                          "size_mm": self.size, "patch_kinds": sorted({p.kind for p in self.patches})}}

    def __repr__(self) -> str:
        from .._words import count

        return f"<FoldedModel {self.name!r}: {count(len(self.panels), 'panel')}, {count(len(self.creases), 'crease')}>"


# ------------------------------------------------------------------------------- helpers
#: The sheet parameters s of the samples across each ruling: off the edges, where a cone's apex
#: has no curvature.
_OFF_THE_EDGES = np.linspace(0.02, 0.98, 5)


def _panel_strain(panel: Panel, u: np.ndarray, s: np.ndarray, du: np.ndarray) -> float:
    """Strain between a panel's surface and its development (:func:`nurbsfold.geometry.strain.ruled_strain`
    at the points (u, v(u, s)) of the panel), plus the non-rigidity of its motion and placement
    (strain is invariant under rigid motions, so the patch is evaluated moved to the origin:
    rounding in the difference gauge scales with the coordinates' magnitude)."""
    patch = panel.patch
    local = patch.transformed(np.eye(3), -patch.poles.reshape(-1, 3).mean(axis=0))
    uu, ss = np.meshgrid(u, s, indexing="ij")
    strain = ruled_strain(local, local.development, u, panel.v(uu, ss), du)
    rigid = max(float(np.abs(m.matrix.T @ m.matrix - np.eye(len(m.offset))).max())
                for m in (panel.motion, panel.placement))
    return max(strain, rigid)


def _shift(dx: float) -> RigidMotion:
    return RigidMotion(np.eye(2), np.array([dx, 0.0]))


def _end_param(patch, end: str) -> float:
    return patch.domain[0 if end == "start" else 1]


def _shared_ruling(a, b, tol: float):
    """(end of a, end of b, v reversed?) where a and b share an end ruling, else None."""
    for end_a in ("start", "end"):
        pa = a.points([_end_param(a, end_a)] * 2, [0.0, 1.0])
        for end_b in ("start", "end"):
            pb = b.points([_end_param(b, end_b)] * 2, [0.0, 1.0])
            if np.abs(pa - pb).max() <= tol:
                return end_a, end_b, False
            if np.abs(pa - pb[::-1]).max() <= tol:
                return end_a, end_b, True
    return None


def _reverse_u(patch: DevelopablePatch) -> DevelopablePatch:
    reg = patch.regression
    if reg is not None:
        c, start, stop = reg
        reg = (c.reversed(), -start, -stop)  # c'(u) changes sign under u -> u0 + u1 - u
    return DevelopablePatch(patch.p.reversed(), patch.q.reversed(), tolerance=patch.tolerance,
                            name=patch.name, regression=reg)


def _align(a, ua: float, place_a: RigidMotion, b, ub: float) -> RigidMotion:
    """The 2D rigid motion putting b's development onto a's placed development along the shared
    ruling (a at ua, b at ub)."""
    a0, a1 = place_a(a.development.points([ua, ua], [0.0, 1.0]))
    b0, b1 = b.development.points([ub, ub], [0.0, 1.0])
    da, db = a1 - a0, b1 - b0
    ang = np.arctan2(da[1], da[0]) - np.arctan2(db[1], db[0])
    rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    return RigidMotion(rot, a0 - rot @ b0)
