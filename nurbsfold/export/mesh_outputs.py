"""All outputs of a mesh model (method (a)): STEP solid and surface, DXF, SVG, FOLD, PNG and JSON.

The :class:`~nurbsfold.meshes.model.MeshModel` is written as it is, planar faces and straight
edges (no surface is fitted here):

* ``name-surface.step``: one planar face per mesh face, sewn into a shell.  A quad that is not
  planar to :data:`PLANARITY` of its size (and to OCCT's 1e-7 mm, the plane tolerance of a polygon
  face) is split into two triangles along its 0-2 diagonal (:func:`mesh_polygons`);
* ``name.step``: every such polygon extruded by the thickness along its unit normal, a compound
  of per-face prisms, each checked with BRepCheck.  The normal is the right-hand normal of the
  face's vertex order, i.e. the sheet's +z side when the faces are counter-clockwise in the flat
  pattern (as :func:`~nurbsfold.meshes.model.ruling_mesh` makes them), the side the smooth models
  thicken to; a negative thickness goes to the other side.  The volume is the 3D area times the
  thickness (prisms of neighbouring faces overlap inside a fold and leave a wedge outside it);
* ``name.dxf`` / ``name.svg``: the flat pattern (``vertices2d``, :func:`mesh_pattern`): the
  boundary chained into closed loops (OUTLINE), every crease as polylines on MOUNTAIN or VALLEY by
  the sign of each edge's fold angle, every other interior edge (rulings, facet diagonals, seams)
  as a line on RULINGS;
* ``name.fold``: FOLD 1.2 (:func:`mesh_fold_dict`), crease pattern and folded form, every mesh
  edge with its assignment and fold angle;
* ``name.png``: the folded mesh beside the flat pattern;
* ``name.json``: the report (metrics, mesh counts, solid, parameters, timings, files).

Fold angles are :func:`~nurbsfold.meshes.metrics.fold_angles`: valley > 0, relative to the faces'
orientation.  A crease edge is a valley if its angle is positive, a mountain if negative, and takes
its crease's prevailing assignment (the sign of the median) if it is exactly flat.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _occ
from ..errors import GeometryError, InputError
from ..meshes.fold_mesh import newell_vectors
from ..meshes.metrics import fold_angles, quad_planarity
from ..geometry.nurbs import NurbsCurve
from ..sheet.pattern import FlatPattern, PatternCurve
from ..atomic import atomic_bundle
from .bundle import OUTPUTS, report_header, solid_report, timed_steps, write_report
from .dxf import write_dxf
from .fold import fold_document, write_fold_document
from .preview import write_preview
from .step import SheetSolid, check_thickness
from .svg import write_svg

#: The suffixes written for a mesh model called ``name`` (those of :data:`~.bundle.OUTPUTS`).
MESH_OUTPUTS = OUTPUTS

#: How many steps :func:`write_mesh_outputs` reports to its ``progress`` callback.
MESH_STEPS = 12

#: A quad whose diagonals miss each other by more than this fraction of its longer diagonal is
#: written as two triangles.
PLANARITY = 1e-7
_OCC_PLANE = 1e-7     # mm: what a polygon face takes for planar at OCCT's default tolerance

_LAYER = {"M": "MOUNTAIN", "V": "VALLEY"}
_REPORT_KEYS = {"name", "method", "nurbsfold", "python", "parameters", "metrics", "solid", "mesh",
                "timings_s", "files"}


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
def mesh_fold_dict(mm, labels: MeshEdges | None = None) -> dict:
    """The FOLD 1.2 object of ``mm``: crease pattern (key frame, 2D) and folded form (3D).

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
    return fold_document(mm.name, v2, mm.mesh.vertices3d, mm.mesh.faces, labels.edges, labels.assignment,
                         np.degrees(labels.angle), pattern_extra={"nurbsfold:creases": creases})


# ------------------------------------------------------------------------------------ STEP
def mesh_polygons(mesh, planarity: float = PLANARITY) -> list[np.ndarray]:
    """The faces of ``mesh`` as planar polygons (vertex index arrays, in face order).

    Triangles are kept; a quad is kept when the distance of its diagonals (times the sine of their
    angle, :func:`~nurbsfold.meshes.metrics.quad_planarity`) is at most ``planarity`` of its longer
    diagonal and at most 1e-7 mm, and is split into the triangles (0, 1, 2), (0, 2, 3) otherwise.
    """
    split = set()
    q = mesh.quads
    if len(q):
        v = mesh.vertices3d
        diag = np.maximum(np.linalg.norm(v[q[:, 2]] - v[q[:, 0]], axis=1),
                          np.linalg.norm(v[q[:, 3]] - v[q[:, 1]], axis=1))
        split = set(mesh.quad_ids[quad_planarity(v, q) > np.minimum(planarity * diag, _OCC_PLANE)].tolist())
    out = []
    for f, face in enumerate(mesh.faces):
        face = np.array(face)
        out += [face[[0, 1, 2]], face[[0, 2, 3]]] if f in split else [face]
    return out


def polygon_areas(points: np.ndarray, polygons: list[np.ndarray]) -> np.ndarray:
    """Areas of planar polygons (vertex index arrays into 3D or 2D ``points``), ``(P,)``."""
    return np.linalg.norm(newell_vectors(points, polygons), axis=1) / 2


def mesh_faces(mm, polygons: list[np.ndarray] | None = None) -> list:
    """One planar OCCT face per polygon (:func:`mesh_polygons`), normals along the vertex order."""
    polygons = polygons if polygons is not None else mesh_polygons(mm.mesh)
    v = mm.mesh.vertices3d
    return [_occ.polygon_face(v[p]) for p in polygons]


def mesh_shell(mm, faces: list | None = None):
    """The folded mesh as one sewn shell of planar faces (a compound of shells if it falls apart).

    Raises
    ------
    GeometryError
        If sewing loses or merges faces.
    """
    faces = faces if faces is not None else mesh_faces(mm)
    shell = _occ.sew(faces, allow_many=True)
    got = len(shell.faces())
    if got != len(faces):
        raise GeometryError(f"mesh shell: sewing {len(faces)} planar faces gave {got} faces")
    return shell


def mesh_solid(mm, thickness: float, faces: list | None = None,
               polygons: list[np.ndarray] | None = None) -> SheetSolid:
    """The sheet as per-face prisms: every polygon extruded by ``thickness`` along its unit normal.

    ``faces`` (from :func:`mesh_faces`) must belong to ``polygons`` when both are given.

    Raises
    ------
    InputError
        If ``thickness`` is zero or not a number.
    ExportError
        If a prism is not a valid solid (BRepCheck).
    """
    check_thickness(thickness)
    polygons = polygons if polygons is not None else mesh_polygons(mm.mesh)
    faces = faces if faces is not None else mesh_faces(mm, polygons)
    normals = newell_vectors(mm.mesh.vertices3d, polygons)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    solids = [_occ.prism(f, thickness * n) for f, n in zip(faces, normals)]
    return SheetSolid(_occ.compound(solids), "per-face prisms", float(sum(_occ.volume(s) for s in solids)),
                      len(solids))


# ------------------------------------------------------------------------------- bundle
def _mesh_report(mm, labels: MeshEdges, polygons: list, loops: int) -> dict:
    m = mm.mesh
    asg = labels.assignment
    return {"vertices": m.n_vertices, "faces": len(m.faces), "triangles": len(m.triangles),
            "quads": len(m.quads), "edges": len(m.edges), "boundary_edges": int(np.sum(asg == "B")),
            "mountain_edges": int(np.sum(asg == "M")), "valley_edges": int(np.sum(asg == "V")),
            "facet_edges": int(np.sum(asg == "F")), "boundary_loops": loops, "polygons": len(polygons),
            "split_quads": len(polygons) - len(m.faces), "panels": len(mm.panel_names),
            "creases": len(mm.creases), "size_mm": m.size,
            "area_mm2": float(polygon_areas(m.vertices3d, polygons).sum()),
            "area_2d_mm2": float(polygon_areas(m.vertices2d, polygons).sum())}


def write_mesh_outputs(mm, out_dir, name: str, *, thickness: float = 1.0, method: str = "a",
                       parameters: dict | None = None, timings: dict | None = None, progress=None,
                       extra_report: dict | None = None) -> dict:
    """Write every output of the mesh model ``mm`` into ``out_dir`` as ``name.*``; return the report.

    Parameters
    ----------
    mm : MeshModel
        With its planar twin (``mm.mesh.vertices2d``).
    out_dir : path
        Created when missing.
    name : str
        The files are ``name`` + each suffix of :data:`MESH_OUTPUTS`.
    thickness : float
        Of the STEP solid, mm (negative: on the sheet's other side).
    method : str
        Recorded in the report and the preview's title.
    parameters, timings : dict, optional
        Recorded in the report; ``timings`` (seconds) is extended by this function's steps.
    progress : callable, optional
        ``progress(step_name)`` is called before each step.
    extra_report : dict, optional
        Merged into the report's top level (e.g. solver histories); its keys must not be the
        report's own.

    Returns
    -------
    dict
        The JSON report (also written as ``name.json``).

    Raises
    ------
    InputError
        If the mesh has no planar twin, the thickness is invalid or ``extra_report`` reuses a key.
    ExportError, GeometryError
        If an output cannot be built or written; the files appear in ``out_dir`` only if all of
        them were written, a failure leaves the folder as it was.

    Examples
    --------
    >>> import os, tempfile
    >>> from nurbsfold import build_isometry_tripod, write_mesh_outputs
    >>> mm = build_isometry_tripod("plane", resolution=4).mesh_model
    >>> with tempfile.TemporaryDirectory() as out:
    ...     report = write_mesh_outputs(mm, out, "tripod-a-plane")
    ...     files = sorted(os.listdir(out))
    >>> files
    ['tripod-a-plane-surface.step', 'tripod-a-plane.dxf', 'tripod-a-plane.fold', 'tripod-a-plane.json', 'tripod-a-plane.png', 'tripod-a-plane.step', 'tripod-a-plane.svg']
    >>> report["mesh"]["creases"], report["solid"]["construction"], report["metrics"]["isometry"] < 1e-10
    (9, 'per-face prisms', True)
    """
    _twin(mm)
    check_thickness(thickness)
    extra = dict(extra_report or {})
    clash = sorted(set(extra) & _REPORT_KEYS)
    if clash:
        raise InputError(f"extra_report: the keys {clash} are the report's own")
    timings = dict(timings or {})
    report = report_header(name, method, parameters)
    step = timed_steps(timings, progress)
    with atomic_bundle(out_dir) as stage:
        polygons = step("polygons", lambda: mesh_polygons(mm.mesh))
        faces = step("faces", lambda: mesh_faces(mm, polygons))
        shell = step("shell", lambda: mesh_shell(mm, faces))

        def solid_file():
            result = mesh_solid(mm, thickness, faces, polygons)
            # every prism passed BRepCheck (prism): checking their compound again would only repeat it
            _occ.write_step(result.shape, stage / f"{name}.step", check=False)
            return result

        solid = step("step solid", solid_file)
        step("step surface", lambda: _occ.write_step(shell, stage / f"{name}-surface.step"))
        labels = step("edges", lambda: mesh_edges(mm))
        pattern = step("flat pattern", lambda: mesh_pattern(mm, labels))
        step("dxf", lambda: write_dxf(pattern, stage / f"{name}.dxf", deterministic=True))
        step("svg", lambda: write_svg(pattern, stage / f"{name}.svg"))
        step("fold", lambda: write_fold_document(mesh_fold_dict(mm, labels), stage / f"{name}.fold"))
        v3 = mm.mesh.vertices3d
        step("png", lambda: write_preview(stage / f"{name}.png", pattern, [],
                                          [(v3[line], layer) for _, layer, line in crease_runs(mm, labels)],
                                          title=f"{name} ({method})" if method else name,
                                          facets=[v3[p] for p in polygons]))
        metrics = step("metrics", mm.metrics)
        report["metrics"] = metrics.as_dict()
        report["solid"] = solid_report(solid, thickness)
        report["mesh"] = _mesh_report(mm, labels, polygons, len(pattern.by_layer("OUTLINE")))
        report["timings_s"] = timings
        report["files"] = [f"{name}{suffix}" for suffix in MESH_OUTPUTS]
        report.update(extra)
        write_report(report, stage / f"{name}.json")
    return report
