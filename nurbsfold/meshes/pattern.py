"""A mesh model's flat pattern and FOLD data: every edge labelled by its role.

The flat pattern (:func:`mesh_pattern`) is drawn from ``vertices2d``: the boundary chained into
closed loops (OUTLINE), every crease as polylines on MOUNTAIN or VALLEY by the sign of each edge's
fold angle, every other interior edge (rulings, facet diagonals, seams) as a line on RULINGS.  The
FOLD data (:func:`mesh_fold_data`) is the mesh as it is: every mesh edge with its assignment and
fold angle.

Fold angles are :func:`~nurbsfold.meshes.metrics.fold_angles`: valley > 0, relative to the faces'
orientation.  A crease edge is a valley if its angle is positive, a mountain if negative, and takes
its crease's prevailing assignment (the sign of the median) if it is exactly flat.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError, InputError
from ..geometry.nurbs import NurbsCurve
from ..sheet.pattern import FlatPattern, PatternCurve
from ..sheet.protocol import FoldData
from .metrics import fold_angles

_LAYER = {"M": "MOUNTAIN", "V": "VALLEY"}


# ------------------------------------------------------------------------------ edge labels
@dataclass(frozen=True)
class MeshEdges:
    """Every edge of a mesh model with its role in the pattern.

    Attributes
    ----------
    edges : (E, 2) int array
        ``mesh.edges`` (sorted vertex pairs, in the mesh's order).
    assignment : (E,) str array
        ``"B"`` boundary, ``"M"`` / ``"V"`` crease edge by the sign of its fold angle, ``"F"`` any
        other interior edge.
    angle : (E,) float array
        Signed fold angle (rad, valley > 0); 0 on the boundary.
    creases : list of int arrays
        Per crease of the model, its edges (indices into ``edges``) in order along it.
    """

    edges: np.ndarray
    assignment: np.ndarray
    angle: np.ndarray
    creases: list


def _edge_index(mesh, pairs: np.ndarray) -> np.ndarray:
    """Indices into ``mesh.edges`` of vertex pairs ``(k, 2)``; -1 where a pair is no edge."""
    n = mesh.n_vertices
    keys = mesh.edges[:, 0] * n + mesh.edges[:, 1]
    want = np.min(pairs, axis=1) * n + np.max(pairs, axis=1)
    idx = np.minimum(np.searchsorted(keys, want), len(keys) - 1)
    return np.where(keys[idx] == want, idx, -1)


def mesh_edges(mm) -> MeshEdges:
    """Label every edge of ``mm`` (a :class:`~nurbsfold.meshes.model.MeshModel`), see :class:`MeshEdges`.

    Raises
    ------
    GeometryError
        If two consecutive vertices of a crease are not joined by a mesh edge.
    """
    mesh = mm.mesh
    inner = mesh.edge_faces[:, 1] >= 0
    angle = np.zeros(len(mesh.edges))
    angle[inner] = fold_angles(mesh)
    assignment = np.where(inner, "F", "B")
    creases = []
    for name, line in zip(mm.crease_names, mm.creases):
        line = np.asarray(line)
        idx = _edge_index(mesh, np.stack([line[:-1], line[1:]], axis=1))
        if np.any(idx < 0):
            k = int(np.flatnonzero(idx < 0)[0])
            raise GeometryError(f"crease {name!r}: vertices {line[k]} and {line[k + 1]} are not joined by a mesh edge")
        on = idx[inner[idx]]        # a crease edge on the boundary stays "B"
        a = angle[on]
        prevailing = "V" if len(a) and np.median(a) > 0 else "M"
        assignment[on] = np.where(a > 0, "V", np.where(a < 0, "M", prevailing))
        creases.append(idx)
    return MeshEdges(mesh.edges, assignment, angle, creases)


# ---------------------------------------------------------------------------- flat pattern
def boundary_loops(mesh) -> list[np.ndarray]:
    """The boundary of ``mesh`` as closed vertex loops (the first vertex is not repeated).

    Every boundary edge is walked in the direction its face gives it, so the loops of a mesh
    whose faces are counter-clockwise in 2D run counter-clockwise around the sheet and clockwise
    around holes.  At a vertex where the boundary touches itself the walk takes the outgoing edge
    to the lowest vertex.  Deterministic: loops start at their lowest half-edge.
    """
    a, b = [], []
    for arr in (mesh.triangles, mesh.quads):
        if len(arr):
            a.append(arr.ravel())
            b.append(np.roll(arr, -1, axis=1).ravel())
    a, b = np.concatenate(a), np.concatenate(b)
    n = mesh.n_vertices
    on = ~np.isin(b * n + a, a * n + b)
    order = np.lexsort((b[on], a[on]))
    a, b = a[on][order], b[on][order]
    first = np.searchsorted(a, np.arange(n + 1))      # outgoing half-edges of v: first[v]:first[v+1]
    used = np.zeros(len(a), bool)
    loops = []
    for start in range(len(a)):
        if used[start]:
            continue
        loop, h = [], start
        while True:
            used[h] = True
            loop.append(int(a[h]))
            v = int(b[h])
            if v == a[start]:
                break
            free = np.flatnonzero(~used[first[v]:first[v + 1]])
            if not len(free):
                raise GeometryError(f"boundary_loops: the boundary does not close at vertex {v}")
            h = first[v] + int(free[0])
        loops.append(np.array(loop))
    return loops


def _polyline(points: np.ndarray) -> NurbsCurve:
    """The degree-1 curve through ``points`` (uniform parameters 0, 1, ...)."""
    m = len(points)
    return NurbsCurve(1, np.r_[0.0, np.arange(m, dtype=float), m - 1.0], points)


def crease_runs(mm, labels: MeshEdges | None = None) -> list[tuple[str, str, np.ndarray]]:
    """The creases as ``(name, layer, vertex indices)`` polylines of one assignment each.

    A crease whose edges change sign is split where they do (its pieces are named ``name (k/n)``);
    crease edges on the boundary are left out (they are outline).
    """
    labels = labels if labels is not None else mesh_edges(mm)
    out = []
    for name, line, idx in zip(mm.crease_names, mm.creases, labels.creases):
        asg = labels.assignment[idx]
        cut = np.flatnonzero(asg[1:] != asg[:-1]) + 1
        pieces = [(s, e) for s, e in zip(np.r_[0, cut], np.r_[cut, len(idx)]) if asg[s] in _LAYER]
        for k, (s, e) in enumerate(pieces):
            label = name if len(pieces) == 1 else f"{name} ({k + 1}/{len(pieces)})"
            out.append((label, _LAYER[asg[s]], np.asarray(line)[s:e + 1]))
    return out


def mesh_pattern(mm, labels: MeshEdges | None = None) -> FlatPattern:
    """The flat pattern of ``mm`` from ``vertices2d``: closed outline loops (OUTLINE), the creases
    as polylines (MOUNTAIN / VALLEY), every other interior edge as a line (RULINGS).

    Raises
    ------
    InputError
        If the mesh has no planar twin.
    """
    v2 = _twin(mm)
    labels = labels if labels is not None else mesh_edges(mm)
    curves = [PatternCurve(_polyline(v2[np.r_[loop, loop[0]]]), "OUTLINE", f"outline {k}")
              for k, loop in enumerate(boundary_loops(mm.mesh))]
    curves += [PatternCurve(_polyline(v2[line]), layer, name) for name, layer, line in crease_runs(mm, labels)]
    curves += [PatternCurve(NurbsCurve.line(v2[i], v2[j]), "RULINGS", f"edge {i}-{j}")
               for i, j in labels.edges[labels.assignment == "F"].tolist()]
    return FlatPattern(curves)


def _twin(mm) -> np.ndarray:
    if mm.mesh.vertices2d is None:
        raise InputError(f"mesh model {mm.name!r}: the mesh has no planar twin (vertices2d); flatten it first")
    return mm.mesh.vertices2d


# ------------------------------------------------------------------------------------ FOLD
def mesh_fold_data(mm, labels: MeshEdges | None = None) -> FoldData:
    """The FOLD data of ``mm``: crease pattern (2D) and folded form (3D).

    Every mesh edge is a FOLD edge (``edges_vertices`` = ``mesh.edges``), with assignment
    ``B``/``M``/``V``/``F`` (:class:`MeshEdges`) and ``edges_foldAngle`` in degrees: 0 on the
    boundary, the signed dihedral elsewhere (valley > 0; on ``F`` edges the mesh's facet bending).
    ``faces_vertices`` are the mesh faces as they are (counter-clockwise in 2D when the mesh's
    are).  ``nurbsfold:creases`` lists per crease its name, prevailing assignment, edge ids and
    vertex ids.
    """
    v2 = _twin(mm)
    labels = labels if labels is not None else mesh_edges(mm)
    creases = []
    for name, line, idx in zip(mm.crease_names, mm.creases, labels.creases):
        a = labels.angle[idx]
        creases.append({"name": name, "assignment": "V" if len(a) and np.median(a) > 0 else "M",
                        "edges": [int(e) for e in idx], "vertices": [int(v) for v in line]})
    return FoldData(mm.name, v2, mm.mesh.vertices3d, mm.mesh.faces, labels.edges, labels.assignment,
                    np.degrees(labels.angle), pattern_extra={"nurbsfold:creases": creases})
