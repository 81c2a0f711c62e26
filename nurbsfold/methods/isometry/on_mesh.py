"""Method (a) on a mesh of one's own: flatten (if no twin is given), equalize, label the creases.

A folded OBJ mesh carries no panels, rulings or creases.  :func:`isometry_on_mesh` runs the
steps 2 and 3 of method (a) (flatten, equalize) on it with default goals (the generic part of
:func:`nurbsfold.designs.tripod_isometry.equalize_goals`):

- **EqualLength** on every bracing edge (edges and one diagonal per quad) between 3D and 2D;
- **Planarize** on the quads;
- a soft **Anchor** of every 3D vertex to where it starts, decaying to zero (it keeps the solve
  near the given mesh along its mechanisms and leaves no residual), and hard anchors on the
  vertices asked for.

With a planar twin given, the twin stays as it is (it is the pattern that gets cut) and only the
folded mesh moves; without one, the twin is the least-squares flattening
(:func:`~nurbsfold.methods.isometry.enforcement.flatten`) and both frames move (the mismatch of a mesh that
is not quite developable is shared between them).

The solved mesh is then labelled (:func:`crease_model`): an interior edge folding more than
``crease_angle`` is a crease edge, crease edges are chained into polylines (split where more than
two meet), and faces joined across the other edges form the panels.  The faces are oriented
counter-clockwise in the flat pattern, so that a positive fold angle is a valley seen on the
pattern as drawn (the DXF's MOUNTAIN / VALLEY layers).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ...geometry.graph import chains
from ...errors import GeometryError, InputError
from ...meshes.fold_mesh import FoldMesh, read_obj
from ...meshes.metrics import CREASE_ANGLE, fold_angles
from ...meshes.model import MeshModel
from .goals import Anchor, EqualLength, Planarize
from .enforcement import SolveResult, flatten, solve

#: Edges folding more than this are creases (degrees; the analysis's threshold for meshes).
DEFAULT_CREASE_ANGLE = float(np.degrees(CREASE_ANGLE))
#: Weight of the decaying pull of every vertex towards the given mesh.
DEFAULT_STAY = 1e-2


@dataclass
class MeshIsometry:
    """The result of :func:`isometry_on_mesh`."""

    mesh_model: MeshModel
    flatten: SolveResult | None       # None when the planar twin was given
    equalize: SolveResult
    reoriented: bool                  # the faces were reversed to run counter-clockwise in 2D
    build_time: float

    def as_dict(self) -> dict:
        """The solver figures, for the JSON report."""
        return {"twin": "flattened" if self.flatten is not None else "given",
                "faces_reversed": self.reoriented,
                "flatten": None if self.flatten is None else self.flatten.as_dict(),
                "equalize": self.equalize.as_dict(), "build_time_s": self.build_time}


#: A planar twin whose z varies more than this (relative to its size) is refused.
TWIN_PLANARITY = 1e-9


def read_meshes(path3d, path2d=None) -> FoldMesh:
    """The folded mesh of an OBJ file and, from a second OBJ with the same faces, its planar
    twin (:meth:`FoldMesh.from_obj`); the twin must lie in a plane z = const (its z is dropped).

    Raises
    ------
    FileFormatError
        If a file cannot be read as OBJ.
    InputError
        If the meshes are invalid, differ in topology, or the twin is not in a plane z = const.
    """
    if path2d is not None:
        v2, _ = read_obj(path2d)
        z = v2[:, 2]
        size = float(np.linalg.norm(np.ptp(v2, axis=0)))
        k = int(np.argmax(np.abs(z - z[0])))
        if abs(z[k] - z[0]) > TWIN_PLANARITY * max(size, 1e-300):
            raise InputError(f"{path2d}: the planar twin must lie in a plane z = const, but vertex {k} has "
                             f"z = {z[k]:.6g} and vertex 0 z = {z[0]:.6g} (counted from 0)")
    return FoldMesh.from_obj(path3d, path2d)


def folded_quads(mesh: FoldMesh) -> np.ndarray:
    """Indices into ``mesh.quads`` of the quads folded through themselves along their diagonal:
    their two halves face opposite ways in 3D and the same way in the pattern (a bow-tie, a
    180 deg fold no length goal sees)."""
    if not len(mesh.quads) or mesh.vertices2d is None:
        return np.zeros(0, dtype=np.int64)
    q = mesh.quads
    signs = []
    for v in (mesh.vertices3d, np.c_[mesh.vertices2d, np.zeros(mesh.n_vertices)]):
        a, b, c, d = (v[q[:, k]] for k in range(4))
        signs.append(np.einsum("ij,ij->i", np.cross(b - a, c - a), np.cross(c - a, d - a)))
    return np.flatnonzero(np.sign(signs[0]) != np.sign(signs[1]))


def counter_clockwise(mesh: FoldMesh) -> tuple[FoldMesh, bool]:
    """``mesh`` with its faces running counter-clockwise in the planar twin (reversed if they all
    run clockwise), and whether they were reversed.

    Raises
    ------
    GeometryError
        If some faces run one way and some the other: the pattern overlaps itself there.
    """
    v2 = mesh.vertices2d
    twice = np.zeros(len(mesh.faces))
    for arr, ids in ((mesh.triangles, mesh.triangle_ids), (mesh.quads, mesh.quad_ids)):
        if len(arr):
            p = v2[arr]
            nxt = np.roll(p, -1, axis=1)
            twice[ids] = np.sum(p[..., 0] * nxt[..., 1] - p[..., 1] * nxt[..., 0], axis=1)
    if np.all(twice > 0):
        return mesh, False
    if np.all(twice < 0):
        return FoldMesh(mesh.vertices3d, [f[::-1] for f in mesh.faces], v2), True
    minority = twice < 0 if np.sum(twice < 0) <= np.sum(twice > 0) else twice > 0
    f = int(np.flatnonzero(minority)[0])
    raise GeometryError(f"the planar twin folds over itself: face {f} {list(mesh.faces[f])} runs the other way "
                        f"round in 2D ({int(minority.sum())} of {len(twice)} faces; indices counted from 0)")


def crease_model(mesh: FoldMesh, *, crease_angle: float = DEFAULT_CREASE_ANGLE, name: str = "mesh") -> MeshModel:
    """Label a folded mesh: creases (edges folding more than ``crease_angle`` degrees, chained
    into polylines) and panels (faces joined across the other edges), no rulings.

    Raises
    ------
    InputError
        If ``crease_angle`` is not in [0, 180).
    """
    if not (np.isfinite(crease_angle) and 0 <= crease_angle < 180):
        raise InputError(f"crease angle: must be in [0, 180) degrees, got {crease_angle!r}")
    ie, ief = mesh.interior_edges, mesh.interior_edge_faces
    crease = np.abs(fold_angles(mesh)) > np.radians(crease_angle)
    lines = []
    for chain in chains(ie[crease]):
        path = [ie[crease][e][::-1] if rev else ie[crease][e] for e, rev in chain]
        lines.append(np.array([path[0][0]] + [p[1] for p in path], dtype=np.int64))
    joined = ief[~crease]
    n = len(mesh.faces)
    graph = coo_matrix((np.ones(len(joined)), (joined[:, 0], joined[:, 1])), shape=(n, n))
    face_panel = connected_components(graph, directed=False)[1]
    count = int(face_panel.max()) + 1
    return MeshModel(mesh, name, face_panel, [f"panel {k + 1}" for k in range(count)], ["general"] * count,
                     [], lines, [f"crease {k + 1}" for k in range(len(lines))])


def _anchors(mesh: FoldMesh, anchors) -> np.ndarray:
    try:
        idx = np.array([] if anchors is None else anchors, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"anchor: expected vertex indices, got {anchors!r}") from None
    bad = [a for a in idx.tolist() if not (np.isfinite(a) and a == int(a) and 0 <= a < mesh.n_vertices)]
    if bad:
        raise InputError(f"anchor: vertex {bad[0]:g} is not a vertex index 0..{mesh.n_vertices - 1} "
                         "(counted from 0, in the OBJ file's order)")
    return np.unique(idx.astype(np.int64))


def isometry_on_mesh(mesh: FoldMesh, *, anchors=None, method: str = "newton", tol: float | None = None,
                     max_iter: int | None = None, stay: float = DEFAULT_STAY, crease_angle: float = DEFAULT_CREASE_ANGLE,
                     name: str = "mesh", progress=None) -> MeshIsometry:
    """Make a folded mesh isometric to its planar twin (see the module docstring).

    Parameters
    ----------
    mesh : FoldMesh
        The folded mesh, with its planar twin (``vertices2d``) or without (then flattened).
    anchors : sequence of int, optional
        3D vertices locked where they are.
    method : {"newton", "relax"}
    tol : float, optional
        Convergence tolerance of the equalize step (relative to the mesh size); default 1e-12
        for ``newton``, 1e-10 for ``relax`` (linear convergence: thousands of sweeps).
    max_iter : int, optional
        The equalize step's budget (default: :func:`~nurbsfold.methods.isometry.solve`'s); a
        ``relax`` solve that reaches it above ``tol`` returns its best state with a
        :class:`~nurbsfold.errors.SolveWarning`.
    stay : float
        Weight of the decaying pull towards the given mesh.
    crease_angle : float
        Degrees: edges folding more than this are creases (:func:`crease_model`).
    progress : callable, optional
        ``progress(step, iteration, residual)``, step ``"flatten"`` or ``"equalize"``.

    Raises
    ------
    GeometryError
        When the goals cannot be met (names the goals left and where), the given twin overlaps
        itself, or the solve folds a quad through itself.
    InputError
        On an anchor that is no vertex, a disconnected mesh, a bad crease angle.
    """
    t0 = time.perf_counter()
    if tol is None:
        tol = 1e-10 if method == "relax" else 1e-12
    locked = _anchors(mesh, anchors)
    crease_model(mesh, crease_angle=crease_angle)            # validates the angle before solving

    def report(step):
        return None if progress is None else (lambda it, r: progress(step, it, r))

    flat = None
    if mesh.vertices2d is None:
        flat = flatten(mesh, method=method, tol=tol, max_iter=20 if method == "newton" else None,
                       progress=report("flatten"))
        mesh = flat.mesh
    mesh, reoriented = counter_clockwise(mesh)
    goals = [EqualLength(mesh.bracing_edges),
             Anchor(np.arange(mesh.n_vertices), weight=stay, decay=True, name="near the given mesh")]
    if len(locked):
        goals.append(Anchor(locked, name="anchor"))
    if len(mesh.quads):
        goals.append(Planarize(mesh.quads))
    result = solve(mesh, goals, method, tol=tol, max_iter=max_iter, fix=None if flat is not None else "2d",
                   progress=report("equalize"))
    bad = folded_quads(result.mesh)
    if len(bad):
        f = int(result.mesh.quad_ids[bad[0]])
        raise GeometryError(f"the solve folded quad {f} {list(result.mesh.faces[f])} through itself along its "
                            f"diagonal ({len(bad)} such quads; indices counted from 0)")
    mm = crease_model(result.mesh, crease_angle=crease_angle, name=name)
    mm = replace(mm, history={"equalize": result} if flat is None else {"flatten": flat, "equalize": result})
    return MeshIsometry(mm, flat, result, reoriented, time.perf_counter() - t0)
