"""The curved-folded tripod by isometry enforcement, method (a) (the paper's method (a) on its case study).

The three steps of method (a), on a mesh along guessed rulings:

1. **Guess.**  The designer lays out the rulings: the legs' cylinders and the flaps' apices of the
   tripod layout (:mod:`nurbsfold.designs.tripod`), sampled by
   :func:`~nurbsfold.meshes.model.ruling_mesh` into strips of quads (the legs) and cone fans (the
   flaps: "a large triangle and two cone fans where a space curve meets a straight line", seed
   Figure 3).  The crease is only guessed: every crease point is moved along its leg ruling by up
   to ``guess`` mm (a smooth bump, zero at the crease's ends), and the cone rulings follow it — the
   guessed mesh is *not* developable (its angle defects are reported).
2. **Flatten.**  The planar twin: every edge and quad diagonal as long as in the guess, in the
   least-squares sense (Length goals in 2D).
3. **Equalize.**  Both frames move until every 3D edge equals its 2D twin (EqualLength), with the
   top anchored in 3D (Anchor), quads planar (Planarize), rulings straight in both frames when
   they have inner vertices (StraightRulings: exactly, their inner vertices eliminated), a Rod along every curved crease that keeps it fair on the way and decays to zero, a
   soft pull towards the guess that decays too (it keeps the solve near the guess along the
   mesh's mechanisms), and the boundary that stands on the ground kept there (OnPlane: the legs'
   feet; for ``plane`` and ``straight`` the whole boundary); ``straight`` also keeps each sheet
   edge straight in the pattern (a non-decaying Rod in 2D).

The result is a :class:`~nurbsfold.meshes.model.MeshModel` with its solver histories; its smooth
NURBS counterpart is :func:`nurbsfold.methods.isometry.strip_fit.fit_strips`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError, InputError
from ..meshes.fold_mesh import FoldMesh
from ..meshes.metrics import angle_defects
from ..meshes.model import MeshModel, ruling_mesh
from ..methods.isometry.goals import Anchor, EqualLength, OnPlane, Planarize, Rod
from ..methods.isometry.enforcement import SolveResult, flatten, solve
from ..methods.isometry.rulings import StraightRulings
from ..methods.isometry.on_mesh import folded_quads
from .tripod import TripodParameters, build_tripod

DEFAULT_RESOLUTION = 16      # strips per curved panel
DEFAULT_GUESS = 2.0          # mm: how far the guessed crease is off a developable one


@dataclass
class IsometryTripod:
    """A tripod built by method (a): the mesh model and what the three steps measured."""

    mesh_model: MeshModel
    variant: str
    parameters: TripodParameters
    resolution: int
    guess_defect: float            # largest angle defect of the guessed mesh (rad)
    flatten: SolveResult
    equalize: SolveResult
    build_time: float

    @property
    def history(self) -> np.ndarray:
        return self.equalize.history


def guess_mesh(variant: str = "straight", parameters: TripodParameters | None = None, *,
               resolution: int = DEFAULT_RESOLUTION, segments: int = 1, guess: float = DEFAULT_GUESS) -> MeshModel:
    """Step 1: the guessed 3D mesh along the layout's rulings (no planar twin yet).

    Raises
    ------
    InputError
        On a resolution below 2, segments below 1 or a non-finite or negative guess.
    """
    return _guess(variant, parameters, {}, resolution, segments, guess)[0]


def _guess(variant, parameters, overrides, resolution, segments, guess) -> tuple[MeshModel, TripodParameters]:
    if int(resolution) != resolution or resolution < 2:
        raise InputError(f"tripod (a): resolution must be an integer >= 2, got {resolution!r}")
    if not (np.isfinite(guess) and guess >= 0):
        raise InputError(f"tripod (a): guess must be a finite distance >= 0 mm, got {guess!r}")
    layout = build_tripod(variant, parameters, **overrides)
    mm = ruling_mesh(layout.model, rulings=int(resolution), segments=segments,
                     name=f"tripod-a-{variant}")
    v3 = mm.mesh.vertices3d.copy()
    if guess > 0:
        _displace_creases(mm, v3, guess)
    return mm.with_mesh(FoldMesh(v3, mm.mesh.faces)), layout.parameters


def _displace_creases(mm: MeshModel, v3: np.ndarray, guess: float) -> None:
    """Move every curved crease's points along their leg rulings by a bump of height ``guess``,
    then redraw every ruling straight through its moved ends."""
    leg_dir = {}
    for panel, row in mm.rulings:
        if mm.panel_kinds[panel] == "cylinder" and len(row) >= 2:
            d = v3[row[-1]] - v3[row[0]]
            n = np.linalg.norm(d)
            if n > 0:
                for v in (row[0], row[-1]):
                    leg_dir[int(v)] = d / n
    fractions = [(row, _fractions(v3, row)) for _, row in mm.rulings if len(row) > 2]
    for k, line in enumerate(mm.creases):
        if len(line) < 3:
            continue
        s = np.linspace(0.0, 1.0, len(line))
        sign = 1.0 if k % 2 else -1.0
        for v, si in zip(line[1:-1], s[1:-1]):
            d = leg_dir.get(int(v))
            if d is not None:
                v3[v] += sign * guess * np.sin(np.pi * si) * d
    for row, t in fractions:
        a, b = v3[row[0]], v3[row[-1]]
        v3[row[1:-1]] = a + t[1:-1, None] * (b - a)


def straighten_twin(guessed: MeshModel, mesh: FoldMesh) -> FoldMesh:
    """The planar twin with every ruling straight again: the inner vertices of each ruling of
    ``guessed`` put back on the chord of its ends, at their fractions along the 3D ruling.

    The least-squares twin of a non-developable guess is free to bend a ruling cut into
    segments (collinear vertices brace nothing across it); the rulings are straight in 3D, and
    the equalize step keeps them straight in both frames, so it starts from straight ones."""
    v2 = mesh.vertices2d.copy()
    for _, row in guessed.rulings:
        if len(row) > 2:
            t = _fractions(mesh.vertices3d, row)
            v2[row[1:-1]] = v2[row[0]] + t[1:-1, None] * (v2[row[-1]] - v2[row[0]])
    return FoldMesh(mesh.vertices3d, mesh.faces, v2)


def _fractions(v3, row):
    d = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(v3[row], axis=0), axis=1))]
    return d / d[-1]


def _ground(mm: MeshModel, size: float) -> np.ndarray:
    z = mm.mesh.vertices3d[:, 2]
    boundary = np.unique(mm.mesh.boundary_edges)
    return boundary[np.abs(z[boundary]) <= 1e-9 * size]


def _sheet_edges(mm: MeshModel, ground: np.ndarray) -> list[np.ndarray]:
    """The boundary loop cut at the sheet's corners (vertices where two creases end)."""
    ends = np.concatenate([[c[0], c[-1]] for c in mm.creases])
    vals, counts = np.unique(ends, return_counts=True)
    corners = set(vals[counts >= 2].tolist()) & set(ground.tolist())
    loop = _boundary_loop(mm.mesh.boundary_edges)
    cut = [i for i, v in enumerate(loop) if v in corners]
    if len(cut) < 2:
        raise GeometryError(f"tripod (a) 'straight': found {len(cut)} sheet corners on the ground, expected 3")
    loop = loop[cut[0]:] + loop[:cut[0]]
    cut = [c - cut[0] for c in cut] + [len(loop)]
    return [np.array((loop + loop[:1])[a:b + 1]) for a, b in zip(cut[:-1], cut[1:])]


def _boundary_loop(edges: np.ndarray) -> list[int]:
    nxt = {}
    for a, b in edges.tolist():
        nxt.setdefault(a, []).append(b)
        nxt.setdefault(b, []).append(a)
    start = int(edges[0, 0])
    loop, prev = [start], None
    while True:
        cur = loop[-1]
        options = [w for w in nxt[cur] if w != prev]
        if not options or options[0] == start:
            break
        prev = cur
        loop.append(options[0])
    if len(loop) != len(nxt):
        raise GeometryError("tripod (a): the sheet's boundary is not a single loop")
    return loop


def equalize_goals(guessed: MeshModel, mesh: FoldMesh, variant: str, *, rod_weight: float = 1e-2,
                   stay: float = 1e-2) -> list:
    """The goals of step 3 on the flattened ``mesh`` of the ``guessed`` tripod (see the module
    docstring); the benchmarks solve the same goals with either backend."""
    size = mesh.size
    goals = [EqualLength(mesh.bracing_edges),
             Anchor(guessed.panel_vertices("top"), name="anchor top"),
             Anchor(np.arange(mesh.n_vertices), weight=stay, decay=True, name="near guess")]
    if len(mesh.quads):
        goals.append(Planarize(mesh.quads))
    curved = [c for c in guessed.creases if len(c) >= 3]
    if curved:
        goals.append(Rod(curved, weight=rod_weight, rest="start", name="rod creases"))
    inner = [row for _, row in guessed.rulings if len(row) >= 3]
    if inner:
        goals.append(StraightRulings(inner, name="straight rulings"))
    ground = _ground(guessed, size)          # the guess moves creases horizontally: z is kept
    goals.append(OnPlane(ground, normal=(0, 0, 1), name="ground"))
    if variant == "straight":
        goals.append(Rod(_sheet_edges(guessed, ground), decay=False, frame="2d", name="straight edges"))
    return goals


def build_isometry_tripod(variant: str = "straight", parameters: TripodParameters | None = None, *,
                          resolution: int = DEFAULT_RESOLUTION, segments: int = 1, guess: float = DEFAULT_GUESS,
                          method: str = "newton", tol: float = 1e-12, max_iter: int | None = None,
                          rod_weight: float = 1e-2, stay: float = 1e-2, progress=None, **overrides) -> IsometryTripod:
    """Build the tripod by method (a): guess, flatten, equalize.

    Parameters
    ----------
    variant : {"basic", "plane", "straight"}
    parameters : TripodParameters, optional
        The layout (``**overrides`` replace single fields).
    resolution : int
        Strips per curved panel (legs and cones).
    segments : int
        Edges per ruling (1: quads span whole rulings).
    guess : float
        mm: how far the guessed creases are off (0: the layout's rulings sampled as they are,
        which is still not isometric: chords of curved strips are shorter than their developments).
    method : {"newton", "relax"}
    tol : float
        Convergence tolerance of the equalize step (relative to the size).
    max_iter : int, optional
        The equalize step's budget (default: :func:`~nurbsfold.methods.isometry.solve`'s).  A
        ``relax`` solve that reaches it above ``tol`` returns its best state with a
        :class:`~nurbsfold.errors.SolveWarning` (``equalize.converged`` is then ``False``).
    progress : callable, optional
        ``progress(step, iteration, residual)``.

    Raises
    ------
    GeometryError
        When the goals cannot be met (names the goals with the largest residuals and where).

    Examples
    --------
    >>> tri = build_isometry_tripod("plane", resolution=6)
    >>> m = tri.mesh_model.metrics()
    >>> tri.equalize.converged, m.isometry < 1e-10, m.planarity < 1e-10
    (True, True, True)
    """
    t0 = time.perf_counter()
    guessed, par = _guess(variant, parameters, overrides, resolution, segments, guess)
    defect = float(angle_defects(guessed.mesh).max(initial=0.0))

    def report(step):
        return None if progress is None else (lambda it, r: progress(step, it, r))

    # the guess is not developable: the twin is a least-squares one, settled within a few steps
    flat = flatten(guessed.mesh, method=method, tol=tol, max_iter=20 if method == "newton" else None,
                   progress=report("flatten"))
    mesh = straighten_twin(guessed, flat.mesh)
    goals = equalize_goals(guessed, mesh, variant, rod_weight=rod_weight, stay=stay)
    result = solve(mesh, goals, method, tol=tol, max_iter=max_iter, fix=None, progress=report("equalize"))
    mm = guessed.with_mesh(result.mesh, history={"flatten": flat, "equalize": result})
    _refuse_folded_quads(mm, variant)
    return IsometryTripod(mm, variant, par, int(resolution), defect, flat, result, time.perf_counter() - t0)


def _refuse_folded_quads(mm: MeshModel, variant: str) -> None:
    """Refuse a solve that folded a quad through itself along its diagonal: the quad keeps its
    edges, its diagonal and its planarity, but its two halves face opposite ways in 3D while they
    face the same way in the pattern (a bow-tie: a 180 deg fold that no length goal sees)."""
    mesh = mm.mesh
    bad = folded_quads(mesh)
    if len(bad):
        f = int(mesh.quad_ids[bad[0]])
        raise GeometryError(
            f"tripod (a) {variant!r}: the solve folded quad {list(mesh.faces[f])} of "
            f"{mm.panel_names[mm.face_panel[f]]!r} through itself along its diagonal ({len(bad)} such "
            "quads): try a smaller guess or another resolution")


def solve_report(tri: IsometryTripod) -> dict:
    """The solver figures of the three steps, for the JSON report."""
    return {"resolution": tri.resolution, "guess_angle_defect_rad": tri.guess_defect,
            "flatten": tri.flatten.as_dict(), "equalize": tri.equalize.as_dict(), "build_time_s": tri.build_time}
