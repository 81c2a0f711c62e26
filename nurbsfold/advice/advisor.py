"""The method advisor (the paper's comparison of the methods, as code): which design methods can make a model.

Input is a :class:`ModelDescription` — per crease whether it is planar and curved and the kinds
of the patches on its two sides, whether the patches form a cycle, whether the boundary is made
of straight lines or lies in one plane.  :func:`describe` builds it from a
:class:`~nurbsfold.sheet.model.FoldedModel` (methods b, c, the gallery) or a
:class:`~nurbsfold.meshes.model.MeshModel` (method a) by measuring them;
:func:`nurbsfold.advice.from_analysis.describe_file` builds it from the analysis of a file.

The rules, per crease and for the whole model:

- (a) isometry enforcement always applies (the general method), at a cost: a mesh of planar
  faces, not an exact smooth surface;
- (b) constructive generates a cone or a cylinder across each crease from the panel on its other
  side (any developable): a crease with neither side a plane, cylinder or cone (two tangent or
  general developables) is not (b) without approximating one side by cylinders and cones; a
  cycle of patches cannot be built one construction after another;
- (c) mirror reflection makes planar creases only: a non-planar crease is not (c); nor is a
  boundary of straight lines running between the ends of a curved crease (it needs a planar
  preliminary surface, which leaves no curved crease).  A boundary in one plane it makes by
  trimming the folded sheet with that plane (:func:`nurbsfold.methods.mirror.trimming.trim`: the
  tripod's ``plane`` variant, where its proportions let the boundary reach the ground).

Examples
--------
>>> d = ModelDescription("helix fold", (CreaseInfo("crease", ("tangent", "tangent"), planar=False),))
>>> advise(d).applicable
('a',)
"""

from __future__ import annotations

import os
import re
from dataclasses import asdict, dataclass

import numpy as np

from .._words import count
from ..errors import InputError

METHODS = ("a", "b", "c")
METHOD_NAMES = {"a": "isometry enforcement", "b": "constructive", "c": "mirror reflection"}
KINDS = ("plane", "cylinder", "cone", "tangent", "general", "nondevelopable")
_GENERATED = {"plane", "cylinder", "cone"}           # what method (b) generates across a crease
COSTS = {
    "a": "a mesh of planar faces, not exact: isometric to its flat twin to the solver tolerance, "
         "but it stands for the smooth surface only up to its faces (facet distance ~ h^2), and a "
         "NURBS fit of it is only nearly developable",
    "b": "smooth NURBS, nearly exact: the crease is found in closed form on every ruling and "
         "fitted by a spline, converging with the samples (h^6 for the quintic fit)",
    "c": "smooth NURBS, exact to floating point: the creases are plane sections and the flat "
         "pattern is the unchanged development",
}
_TRIPOD_C = ("make the creases planar: a flat hexagonal top (the triangle truncated at its corners) "
             "with a cylinder bending down at each corner and going on as a planar extension, the flaps "
             "reflected in three tilted planes - the tripod by (c), variant basic (nurbsfold tripod "
             "--method c), or with the boundary trimmed by the ground, where a low top lets it reach "
             "the ground, variant plane (--method c --variant plane)")


@dataclass(frozen=True)
class CreaseInfo:
    """One crease (a chain of crease pieces that continue each other).

    ``sides`` holds the kinds of the patches on its two sides, one pair per piece (a single pair
    is accepted); kinds are those of :data:`KINDS`.  ``planarity`` is the largest distance from
    the best plane relative to the model size, when measured.
    """

    name: str
    sides: tuple
    planar: bool
    curved: bool = True
    planarity: float | None = None
    pieces: tuple = ()

    def __post_init__(self):
        sides = tuple(self.sides)
        if len(sides) == 2 and all(isinstance(s, str) for s in sides):
            sides = (sides,)
        pairs = tuple(tuple(p) for p in sides)
        if not pairs or any(len(p) != 2 or not set(p) <= set(KINDS) for p in pairs):
            raise InputError(f"crease {self.name!r}: sides must be pairs of {', '.join(KINDS)}, got {self.sides!r}")
        object.__setattr__(self, "sides", pairs)
        object.__setattr__(self, "pieces", tuple(self.pieces) or (self.name,))


@dataclass(frozen=True)
class ModelDescription:
    """What the advisor needs to know about a model.

    ``straight_boundary``: a side of the sheet runs straight (in the flat pattern, and straight in
    3D piece by piece) between the two ends of a curved crease — the straight tripod.
    ``planar_boundary``: the whole boundary lies in one plane.  ``design`` (e.g. ``"tripod"``)
    only specialises the wording of the suggested changes.
    """

    name: str
    creases: tuple = ()
    cycle: bool = False
    straight_boundary: bool = False
    planar_boundary: bool = False
    representation: str = "description"
    design: str | None = None
    notes: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "creases", tuple(self.creases))
        object.__setattr__(self, "notes", tuple(self.notes))


@dataclass(frozen=True)
class Verdict:
    """Whether one method applies; if not, why (``reasons``) and what would change it
    (``changes``).  ``blocked``: only dropping a requirement of the design (its boundary) would."""

    method: str
    applies: bool
    reasons: tuple = ()
    changes: tuple = ()
    blocked: bool = False
    cost: str = ""

    @property
    def possible(self) -> bool:
        """Applies, or applies after a design change that keeps the design's requirements."""
        return self.applies or not self.blocked


@dataclass
class Advice:
    """The advisor's verdicts: ``model`` (method -> :class:`Verdict`) and ``creases`` (one
    ``(CreaseInfo, {method: Verdict})`` per crease)."""

    description: ModelDescription
    model: dict
    creases: list

    @property
    def applicable(self) -> tuple:
        """The methods that make the model as it is, e.g. ``("a", "b")``."""
        return tuple(m for m in METHODS if self.model[m].applies)

    def as_dict(self) -> dict:
        return {"description": asdict(self.description), "applicable": list(self.applicable),
                "model": {m: asdict(v) for m, v in self.model.items()},
                "creases": [{"crease": asdict(c), "verdicts": {m: v.applies for m, v in vs.items()}}
                            for c, vs in self.creases]}

    def text(self) -> str:
        """A readable report."""
        d = self.description
        pieces = sum(len(c.pieces) for c in d.creases)
        chains = (f" in {count(len(d.creases), 'chain')} (creases that continue each other)"
                  if pieces != len(d.creases) else "")
        lines = [f"{d.name} ({d.representation}; {count(pieces, 'crease')}{chains}"
                 + (", patches form a cycle" if d.cycle else "")
                 + (", straight boundary" if d.straight_boundary else "")
                 + (", boundary in one plane" if d.planar_boundary else "") + ")",
                 "  methods that apply: " + ", ".join(f"({m})" for m in self.applicable)]
        for m in METHODS:
            v = self.model[m]
            state = "applies" if v.applies else ("after a design change" if v.possible else "no")
            lines.append(f"  ({m}) {METHOD_NAMES[m]}: {state}")
            lines += [f"      why not: {r}" for r in v.reasons]
            lines += [f"      change: {c}" for c in v.changes]
            lines.append(f"      cost: {v.cost}")
        lines.append("  per crease:" + ("" if d.creases else " (no crease)"))
        for c, vs in self.creases:
            sides = ", ".join(f"{a}|{b}" for a, b in dict.fromkeys(c.sides))
            flat = "planar" if c.planar else "not planar" + (f" ({c.planarity:.1e})" if c.planarity else "")
            verdict = " ".join(f"({m}) {'yes' if vs[m].applies else 'no'}" for m in METHODS)
            of = f" (a chain of {count(len(c.pieces), 'crease')})" if len(c.pieces) > 1 else ""
            lines.append(f"    {c.name}{of}: {'curved' if c.curved else 'straight'}, {flat}, {sides}: {verdict}")
        lines += [f"  note: {n}" for n in d.notes]
        return "\n".join(lines)


# ----------------------------------------------------------------------------------- rules
def _crease_verdicts(c: CreaseInfo, design: str | None) -> dict:
    """The verdicts of one crease (the model-level requirements are not applied here)."""
    nondev = [p for p in c.sides if "nondevelopable" in p]
    out = {"a": Verdict("a", True, cost=COSTS["a"])}
    if nondev:
        why = f"{c.name}: a side is not developable: no exact method applies to it"
        fix = "make both sides developable (method (a) does, moving the surface)"
        return {**out, "b": Verdict("b", False, (why,), (fix,)), "c": Verdict("c", False, (why,), (fix,))}
    bad = [p for p in c.sides if not set(p) & _GENERATED]
    if bad:
        a, b = bad[0]
        out["b"] = Verdict("b", False, (
            f"{c.name}: between a {a} and a {b} developable: (b) generates a cone or a cylinder across "
            "a crease, and neither side is one",), (
            f"approximate one side of {c.name} by cylinders and cones (generated from the other side), "
            "or build it by (a)",))
    else:
        out["b"] = Verdict("b", True, cost=COSTS["b"])
    if c.planar or not c.curved:
        out["c"] = Verdict("c", True, cost=COSTS["c"])
    else:
        off = f" ({c.planarity:.1e} of the size off its best plane)" if c.planarity is not None else ""
        fix = _TRIPOD_C if design == "tripod" else (
            f"make {c.name} planar: put it in one plane and make the two sides mirror images in it "
            "(rulings collinear across it in the flat pattern, Fuchs-Tabachnikov)")
        out["c"] = Verdict("c", False, (f"{c.name}: not planar{off}: a mirror crease lies in its plane",), (fix,))
    return out


def _combine(method: str, verdicts: list, extra: list, blocked: bool) -> Verdict:
    """The model verdict of a method from its crease verdicts and model-level (reason, change)s."""
    reasons = [r for v in verdicts for r in v.reasons] + [r for r, _ in extra if r]
    changes = list(dict.fromkeys([c for v in verdicts for c in v.changes] + [c for _, c in extra]))
    if reasons:
        return Verdict(method, False, tuple(reasons), tuple(changes), blocked, COSTS[method])
    return Verdict(method, True, cost=COSTS[method])


def advise(model) -> Advice:
    """The advisor's verdicts for a :class:`ModelDescription` (or anything :func:`describe` takes).

    Examples
    --------
    >>> d = ModelDescription("mirrored cone", (CreaseInfo("crease", ("cone", "cone"), planar=True),))
    >>> advise(d).applicable
    ('a', 'b', 'c')
    """
    d = model if isinstance(model, ModelDescription) else describe(model)
    per = [(c, _crease_verdicts(c, d.design)) for c in d.creases]
    tripod = d.design == "tripod"
    b_extra = [("the patches form a cycle: a cycle cannot be built one construction after another",
                "break the cycle (slit the sheet across one patch of it), or build it by (a)")] if d.cycle else []
    curved = any(c.curved for c in d.creases)
    c_extra = []            # requirements of the design that (c) cannot meet: (reason, what to drop)
    if d.straight_boundary and curved:
        c_extra.append(("the boundary is straight lines between the ends of a curved crease: it needs a "
                        "planar preliminary surface, which leaves no curved crease", "the straight boundary"))
    blocked = bool(c_extra)
    drop = "drop " + " and ".join(x for _, x in c_extra) if c_extra else ""
    c_verdicts = [v["c"] for _, v in per]
    if tripod and (blocked or not all(v.applies for v in c_verdicts)):
        # one change says it all for the tripod: the basic or plane variant with a hexagonal top
        change = (drop + ": only the basic and plane variants can be made by (c); " if drop else "") + _TRIPOD_C
        c_verdicts = [Verdict("c", v.applies, v.reasons) for v in c_verdicts]
        c_extra = [(r, change) for r, _ in c_extra] or [(None, change)]
    else:
        c_extra = [(r, drop) for r, _ in c_extra]
    verdicts = {"a": Verdict("a", True, cost=COSTS["a"]),
                "b": _combine("b", [v["b"] for _, v in per], b_extra, False),
                "c": _combine("c", c_verdicts, c_extra, blocked)}
    return Advice(d, verdicts, per)


# ------------------------------------------------------------------------------ describing
@dataclass
class _Piece:
    """A crease piece as measured: 3D polyline, end keys (shared ends have equal keys)."""

    name: str
    points: np.ndarray
    kinds: tuple
    keys: tuple
    ends2d: np.ndarray
    on_boundary: tuple


def describe(model, *, planar_tol: float = 1e-9, straight_tol: float = 1e-6) -> ModelDescription:
    """Measure a model into a :class:`ModelDescription`.

    Parameters
    ----------
    model : FoldedModel, MeshModel, or a built design holding one (``.model`` / ``.mesh_model``)
    planar_tol : float
        A crease is planar within this distance from its best plane (relative to the size).
    straight_tol : float
        Relative tolerance of straight lines, coincident points and the boundary's plane.

    Raises
    ------
    InputError
        For anything else.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> wall = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])        # two cylinder panels, one crease
    >>> from nurbsfold import advise, build_tripod, describe
    >>> d = describe(wall)
    >>> [(c.name, c.sides, c.planar, c.curved) for c in d.creases], d.cycle, d.representation
    ([('crease 1 on patch 0', (('cylinder', 'cylinder'),), True, True)], False, 'smooth NURBS')
    >>> advise(d).applicable                                   # a planar crease: all three methods
    ('a', 'b', 'c')
    >>> tripod = describe(build_tripod("plane"))                # a design is described by its model
    >>> tripod.design, tripod.planar_boundary, len(tripod.creases), advise(tripod).applicable
    ('tripod', True, 3, ('a', 'b'))
    """
    from ..sheet.protocol import SheetModel

    if isinstance(model, ModelDescription):
        return model
    inner = getattr(model, "mesh_model", None) or getattr(model, "model", None)
    if not isinstance(model, SheetModel) and isinstance(inner, SheetModel):
        model = inner                         # a design's result: its model
    if isinstance(model, SheetModel) and model.exact:
        kind, (size, pieces, boundary, cycle, notes) = "smooth NURBS", _folded(model, straight_tol)
    elif isinstance(model, SheetModel):
        kind, (size, pieces, boundary, cycle, notes) = "mesh", _mesh(model)
    else:
        raise InputError(f"describe: expected a FoldedModel or a MeshModel, got {type(model).__name__}")
    creases, straight = _chains(pieces, boundary, size, planar_tol, straight_tol)
    pts = np.concatenate([p for p, _, _ in boundary]) if boundary else np.zeros((0, 3))
    planar_boundary = len(pts) >= 3 and _plane_distance(pts) <= straight_tol * size
    design = "tripod" if re.fullmatch(r"tripod-[abc]-(basic|plane|straight)", model.name) else None
    return ModelDescription(model.name, tuple(creases), cycle, straight, bool(planar_boundary), kind, design,
                            tuple(notes))


def _plane_distance(points: np.ndarray) -> float:
    c = points - points.mean(axis=0)
    return float(np.abs(c @ np.linalg.svd(c, full_matrices=False)[2][-1]).max()) if len(c) >= 3 else 0.0


def _line_distance(points: np.ndarray) -> float:
    """Largest distance of the points from the line through the first and the last."""
    d, r = points[-1] - points[0], points - points[0]
    off = r - np.outer(r @ d, d) / (d @ d) if d @ d > 0 else r
    return float(np.linalg.norm(off, axis=1).max())


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances of points (k, d) from the segments a[j] b[j] (m, d): shape (k, m)."""
    ab = b - a
    t = np.einsum("kmd,md->km", points[:, None] - a[None], ab) / np.maximum(np.einsum("md,md->m", ab, ab), 1e-300)
    foot = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
    return np.linalg.norm(points[:, None] - foot, axis=2)


def _has_cycle(n: int, seams: np.ndarray, creases: np.ndarray) -> bool:
    """Whether the creases make a cycle among the smooth surfaces (panels joined by seams)."""
    from scipy.sparse import coo_matrix            # scipy on first use: the CLI starts fast
    from scipy.sparse.csgraph import connected_components

    seams, creases = np.asarray(seams, int).reshape(-1, 2), np.asarray(creases, int).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(seams)), (seams[:, 0], seams[:, 1])), shape=(n, n))
    comp = connected_components(graph, directed=False)[1]
    e = comp[creases]
    if np.any(e[:, 0] == e[:, 1]):
        return True
    e = np.unique(np.sort(e, axis=1), axis=0)
    nodes, inv = np.unique(e, return_inverse=True)
    inv = inv.reshape(-1, 2)
    k = len(nodes)
    parts = connected_components(coo_matrix((np.ones(len(e)), (inv[:, 0], inv[:, 1])), shape=(k, k)),
                                 directed=False)[0] if k else 0
    return len(e) > k - parts


def _chains(pieces, boundary, size, planar_tol, straight_tol):
    """Join crease pieces at interior ends shared by exactly two pieces; measure every chain.
    Returns the CreaseInfos and whether a straight side runs between the ends of a curved one."""
    keys = [k for p in pieces for k in p.keys]
    count = {k: keys.count(k) for k in keys}
    inner = {k for p in pieces for k, b in zip(p.keys, p.on_boundary) if not b and count[k] == 2}
    label = list(range(len(pieces)))

    def root(i):
        while label[i] != i:
            i = label[i]
        return i

    for k in inner:
        i, j = [n for n, p in enumerate(pieces) if k in p.keys][:2]
        label[root(i)] = root(j)
    groups = {}
    for i in range(len(pieces)):
        groups.setdefault(root(i), []).append(pieces[i])      # in the order of the first piece
    creases, straight = [], False
    for members in groups.values():
        pts = np.concatenate([p.points for p in members])
        curved = any(_line_distance(p.points) > straight_tol * size for p in members)
        flat = _plane_distance(pts) / size
        names = tuple(p.name for p in members)
        name = _common_name(names)
        creases.append(CreaseInfo(name, tuple(p.kinds for p in members), flat <= planar_tol, curved, flat, names))
        free = [(p.ends2d[e], p.on_boundary[e]) for p in members for e in (0, 1) if p.keys[e] not in inner]
        if curved and len(free) == 2 and all(b for _, b in free):
            straight |= _straight_side(free[0][0], free[1][0], boundary, size, straight_tol)
    return creases, straight


def _common_name(names: tuple) -> str:
    """The words the piece names start with ("crease 1 top", "crease 1 leg a" -> "crease 1")."""
    common = os.path.commonprefix([n.split() for n in names]) if len(names) > 1 else names[0].split()
    while len(names) > 1 and common and common[-1] in ("on", "of", "|", "-", "leg", "top"):
        common = common[:-1]
    return " ".join(common) or " + ".join(names)


def _straight_side(e1, e2, boundary, size, tol) -> bool:
    """Whether boundary pieces cover the 2D segment e1 e2, each panel's share straight in 3D."""
    length = np.linalg.norm(e2 - e1)
    if length <= tol * size or not boundary:
        return False
    on, covered = {}, 0.0
    for p3, p2, panel in boundary:
        if _segment_distance(p2, e1[None], e2[None]).max() <= tol * size:
            on.setdefault(panel, []).append(p3)
            covered += np.linalg.norm(p2[-1] - p2[0])
    straight = all(_line_distance(np.concatenate(v)) <= tol * size for v in on.values())
    return bool(straight and covered >= (1 - 1e-6) * length)


def _folded(model, tol):
    """Crease pieces, boundary pieces, cycle and notes of a FoldedModel."""
    from ..sheet.model import edge_coordinates

    size = model.size
    t = np.linspace(0.0, 1.0, 33)
    boundary = []
    for k, panel in enumerate(model.panels):
        u0, u1 = panel.domain
        edges = []
        for side, s in (("lower", 0.0), ("upper", 1.0)):
            if model.is_crease_edge(panel, side) or side in panel.creased:
                continue
            if isinstance(getattr(panel, side), float) and model.is_seam_end(panel.patch, side):
                continue
            edges.append((u0 + t * (u1 - u0), np.full(len(t), s)))
        edges += [(np.full(len(t), u), t) for end, u in (("start", u0), ("end", u1))
                  if not model.is_seam_end(panel.patch, end)]
        for u, s in edges:
            p3, p2 = panel.points3d(u, s), panel.points2d(u, s)
            if np.linalg.norm(p2.max(axis=0) - p2.min(axis=0)) > tol * size:
                boundary.append((p3, p2, k))
    pieces, ends = [], []
    for c in model.creases:
        u = np.linspace(*c.domain, 65)
        e2 = c.points2d(u[[0, -1]], 0)
        pieces.append(_Piece(c.name, c.points3d(u), (c.panels[0].patch.kind, c.panels[1].patch.kind),
                             (), e2, ()))
        ends.append(np.hstack([pieces[-1].points[[0, -1]], e2]))
    if pieces:
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components
        from scipy.spatial import cKDTree

        ends = np.concatenate(ends) / size
        pairs = cKDTree(ends).query_pairs(tol, output_type="ndarray")
        labels = connected_components(coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])),
                                                 shape=(len(ends),) * 2), directed=False)[1]
        seg = [np.concatenate([p[a:b] for p, _, _ in boundary] or [np.zeros((0, 3))]) for a, b in ((0, -1), (1, None))]
        for i, p in enumerate(pieces):
            dist = _segment_distance(p.points[[0, -1]], *seg).min(axis=1, initial=np.inf)
            p.keys, p.on_boundary = (int(labels[2 * i]), int(labels[2 * i + 1])), tuple(dist <= tol * size)
    index = {id(p): k for k, p in enumerate(model.panels)}
    seams = []
    for seam in model.seams:
        for pa in model.panels_of(seam.patch_a):
            xa = pa.points3d(*edge_coordinates(pa, seam.end_a, np.array([0.0, 1.0])))
            for pb in model.panels_of(seam.patch_b):
                xb = pb.points3d(*edge_coordinates(pb, seam.end_b, np.array([0.0, 1.0])))
                if _overlap(xa, xb, tol * size):
                    seams.append((index[id(pa)], index[id(pb)]))
    creases = [(index[id(c.panels[0])], index[id(c.panels[1])]) for c in model.creases]
    cycle = _has_cycle(len(model.panels), seams, creases)
    notes = [f"patch {p.name or '?'!r} is a general developable (no plane, cylinder, cone or tangent form)"
             for p in model.patches if p.kind == "general"]
    return size, pieces, boundary, cycle, notes


def _overlap(xa: np.ndarray, xb: np.ndarray, tol: float) -> bool:
    """Whether two straight edges (their end points) share a piece of positive length."""
    short, long_ = (xa, xb) if np.linalg.norm(xa[1] - xa[0]) <= np.linalg.norm(xb[1] - xb[0]) else (xb, xa)
    if np.linalg.norm(short[1] - short[0]) <= tol:
        return False
    return bool(_segment_distance(short, long_[:1], long_[1:]).max() <= tol)


def _mesh(mm):
    """Crease pieces, boundary pieces, cycle and notes of a MeshModel (without a flat twin the
    boundary is not measured)."""
    m = mm.mesh
    v3, n, fp = m.vertices3d, m.n_vertices, np.asarray(mm.face_panel)
    v2 = m.vertices2d if m.vertices2d is not None else np.zeros((n, 2))
    ie = np.sort(m.interior_edges, axis=1)
    key, ce = ie[:, 0] * n + ie[:, 1], mm.crease_edges
    order = np.argsort(key)
    on_crease = np.isin(key, ce[:, 0] * n + ce[:, 1])
    pa, pb = fp[m.interior_edge_faces[:, 0]], fp[m.interior_edge_faces[:, 1]]
    cycle = _has_cycle(len(mm.panel_names), np.stack([pa, pb], 1)[~on_crease & (pa != pb)],
                       np.stack([pa, pb], 1)[on_crease])
    bverts = set(np.unique(m.boundary_edges).tolist())
    pieces = []
    for name, line in zip(mm.crease_names, mm.creases):
        line = np.asarray(line)
        want = np.sort(np.stack([line[:-1], line[1:]], 1), axis=1) @ np.array([n, 1])
        idx = order[np.minimum(np.searchsorted(key[order], want), len(key) - 1)]
        idx = idx[key[idx] == want]                       # crease edges on the boundary have no sides
        sides, counts = np.unique(np.sort(np.stack([pa[idx], pb[idx]], 1), axis=1), axis=0, return_counts=True)
        a, b = sides[np.argmax(counts)]
        ends = (int(line[0]), int(line[-1]))
        pieces.append(_Piece(name, v3[line], (mm.panel_kinds[a], mm.panel_kinds[b]), ends, v2[line[[0, -1]]],
                             tuple(e in bverts for e in ends)))
    face_of = m.edge_faces[m.edge_faces[:, 1] < 0][:, 0]
    boundary = [] if m.vertices2d is None else [(v3[e], v2[e], int(fp[f])) for e, f in zip(m.boundary_edges, face_of)]
    pleats = mm.metrics().pleats if m.vertices2d is not None and len(ie) else 0
    notes = [f"{pleats} pleats: facets fold against their neighbours, the mesh is no faithful developable "
             "(the pleats the paper warns of); mesh it along the rulings"] if pleats else []
    return m.size, pieces, boundary, cycle, notes
