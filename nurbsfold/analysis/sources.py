"""Inputs of the analysis: files (STEP, OBJ, FOLD) and in-memory models, read into one of two
forms — B-rep faces (exact surfaces) or a folded mesh (planar facets).

Every reading problem is a :class:`~nurbsfold.errors.FileFormatError` (or the mesh's own
:class:`~nurbsfold.errors.InputError`: a non-manifold edge, inconsistent orientation, a degenerate
face), its message starting with the file's path.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import FileFormatError, InputError, NurbsfoldError

STEP_SUFFIXES = (".step", ".stp")


@dataclass
class BrepInput:
    """B-rep faces to analyse, with names, intended kinds and (a FoldedModel's) flat pattern."""

    faces: list
    names: list
    kind: str                          # "step" or "model"
    declared: list | None = None
    model: object = None               # the FoldedModel (flat pattern, panels)


@dataclass
class MeshInput:
    """A folded mesh to analyse, with the creases it declares and its flat twin if any."""

    mesh: object                       # FoldMesh
    kind: str                          # "obj", "fold", "mesh model", "mesh"
    crease_pairs: np.ndarray | None = None
    crease_lines: list | None = None
    crease_names: list | None = None
    declared: list | None = None
    warnings: list = field(default_factory=list)


def _sniff(path: Path) -> str:
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
    except OSError as exc:
        raise FileFormatError(f"{path}: cannot read: {exc.strerror or exc}") from None
    text = head.lstrip()
    if text.startswith(b"ISO-10303-21"):
        return "step"
    if text.startswith(b"{"):
        return "fold"
    lines = [ln.split() for ln in head.decode("utf-8", "replace").splitlines()]
    if any(ln and ln[0] in ("v", "f") for ln in lines):
        return "obj"
    raise FileFormatError(f"{path}: not a STEP, OBJ or FOLD file (unknown suffix {path.suffix!r} and content)")


def file_kind(path) -> str:
    """``"step"``, ``"obj"`` or ``"fold"`` from the suffix, else from the content."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in STEP_SUFFIXES:
        return "step"
    if suffix in (".obj", ".fold"):
        return suffix[1:]
    return _sniff(p)


def read_input(path):
    """Read a file as :class:`BrepInput` (STEP) or :class:`MeshInput` (OBJ, FOLD)."""
    p = Path(os.fspath(path))
    if not p.is_file():
        raise FileFormatError(f"{p}: no such file")
    kind = file_kind(p)
    if kind == "step":
        from .. import _occ

        faces = _occ.read_step_faces(p)
        return BrepInput(faces, [f"face {i + 1}" for i in range(len(faces))], "step")
    if kind == "obj":
        from ..meshes.fold_mesh import read_obj

        vertices, faces = read_obj(p)
        return MeshInput(_mesh(p, vertices, _triangulate(faces, vertices)), "obj")
    return _read_fold(p)


def _triangulate(faces, vertices) -> list:
    """Faces for FoldMesh (triangles and quads): a polygon with more than four corners, or with a
    straight corner (a vertex inside one of its sides, as where a FOLD export closed a
    T-junction), is cut into triangles by ear clipping, no triangle degenerate."""
    out, n = [], len(vertices)
    for f in faces:
        try:
            f = [int(i) for i in f]
        except (TypeError, ValueError):
            f = None
        if f is None or len(f) < 3 or not all(0 <= i < n for i in f):
            out.append(f)                          # FoldMesh names what is wrong with it
        elif len(f) == 3 or (len(f) == 4 and not _straight_corners(vertices[f]).any()):
            out.append(f)
        else:
            out += ear_clip(vertices, f)
    return out


def _plane_coordinates(points: np.ndarray) -> np.ndarray:
    """The polygon's corners in 2D coordinates of its own plane, counter-clockwise (Newell)."""
    from ..geometry.polygons import newell_vectors

    normal = newell_vectors(points, [np.arange(len(points))])[0]
    size = np.linalg.norm(normal)
    if size == 0:
        return np.zeros((len(points), 2))
    normal /= size
    x = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    rel = points - points.mean(axis=0)
    return np.stack([rel @ x, rel @ np.cross(normal, x)], axis=1)


def _straight_corners(points: np.ndarray, rel: float = 1e-9) -> np.ndarray:
    p = _plane_coordinates(points)
    a, c = np.roll(p, 1, axis=0) - p, np.roll(p, -1, axis=0) - p
    cross = a[:, 0] * c[:, 1] - a[:, 1] * c[:, 0]
    return np.abs(cross) <= rel * np.linalg.norm(a, axis=1) * np.linalg.norm(c, axis=1)


def ear_clip(vertices: np.ndarray, face: list[int], rel: float = 1e-9) -> list[list[int]]:
    """Triangles of the simple planar polygon ``face`` (vertex ids into ``vertices``, 3D or 2D),
    by ear clipping in the polygon's plane: only strictly convex corners whose triangle holds no
    other corner are cut, so straight corners never make a degenerate triangle.

    Raises
    ------
    InputError
        If the polygon is not simple (no ear left to cut).
    """
    pts = np.asarray(vertices, float)[face]
    p = _plane_coordinates(np.c_[pts, np.zeros(len(pts))] if pts.shape[1] == 2 else pts)
    left = list(range(len(face)))
    tris = []

    def cross(i, j, k):
        return (p[j, 0] - p[i, 0]) * (p[k, 1] - p[i, 1]) - (p[j, 1] - p[i, 1]) * (p[k, 0] - p[i, 0])

    scale = float(np.ptp(p, axis=0).max()) ** 2 or 1.0
    while len(left) > 3:
        for n in range(len(left)):
            a, b, c = left[n - 1], left[n], left[(n + 1) % len(left)]
            if cross(a, b, c) <= rel * scale:
                continue                           # reflex or straight: not an ear
            if any(cross(a, b, d) >= -rel * scale and cross(b, c, d) >= -rel * scale and
                   cross(c, a, d) >= -rel * scale for d in left if d not in (a, b, c)):
                continue                           # another corner in or on the triangle
            tris.append([face[a], face[b], face[c]])
            left.pop(n)
            break
        else:
            raise InputError(f"face {face}: not a simple polygon (no corner can be cut off)")
    tris.append([face[i] for i in left])
    return tris


def _mesh(path, vertices, faces, vertices2d=None):
    from ..meshes.fold_mesh import FoldMesh

    try:
        return FoldMesh(vertices, faces, vertices2d)
    except NurbsfoldError as exc:
        raise type(exc)(f"{path}: {exc}") from None


def _frames(data: dict) -> list[dict]:
    """The FOLD frames with ``frame_inherit`` resolved (frame 0: the file's own key frame)."""
    key = {k: v for k, v in data.items() if not k.startswith("file_")}
    raw = [key] + [f for f in data.get("file_frames", []) if isinstance(f, dict)]
    out: list[dict | None] = [None] * len(raw)

    def resolve(i, seen=()):
        if out[i] is not None:
            return out[i]
        frame = dict(raw[i])
        parent = frame.get("frame_parent")
        if i > 0 and frame.get("frame_inherit") and isinstance(parent, int) and 0 <= parent < len(raw) \
                and parent not in seen + (i,):
            frame = {**{k: v for k, v in resolve(parent, seen + (i,)).items()
                        if k not in ("frame_parent", "frame_inherit")}, **frame}
        out[i] = frame
        return frame

    return [resolve(i) for i in range(len(raw))]


def _coords(frame, dim=None):
    c = frame.get("vertices_coords")
    if not isinstance(c, list) or not c:
        return None
    try:
        arr = np.array(c, dtype=float)
    except (TypeError, ValueError):
        return None
    if arr.ndim != 2 or (dim is not None and arr.shape[1] != dim):
        return None
    return arr


def _read_fold(path: Path) -> MeshInput:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FileFormatError(f"{path}: not a FOLD file (JSON): {exc}") from None
    if not isinstance(data, dict):
        raise FileFormatError(f"{path}: not a FOLD file (the JSON is not an object)")
    frames = _frames(data)
    folded = next((f for f in frames if "foldedForm" in (f.get("frame_classes") or []) and _coords(f, 3) is not None),
                  None) or next((f for f in frames if _coords(f, 3) is not None), None)
    if folded is None:
        raise FileFormatError(f"{path}: no frame with 3D vertices_coords (a folded form) to analyse")
    v3 = _coords(folded, 3)
    faces = folded.get("faces_vertices")
    if not isinstance(faces, list) or not faces:
        raise FileFormatError(f"{path}: the folded form has no faces_vertices")
    flat = next((f for f in frames if "creasePattern" in (f.get("frame_classes") or []) and _coords(f) is not None
                 and len(f["vertices_coords"]) == len(v3)), None)
    v2 = None
    if flat is not None and flat is not folded:
        c = _coords(flat)
        v2 = c[:, :2] if c.shape[1] >= 2 and (c.shape[1] == 2 or np.allclose(c[:, 2:], 0)) else None
    warnings = []
    try:
        mesh = _mesh(path, v3, _triangulate(faces, v3), v2)
    except InputError as exc:
        if v2 is None or "vertices2d" not in str(exc):
            raise
        warnings.append(f"the crease pattern was not usable ({exc}); analysed without it")
        mesh = _mesh(path, v3, _triangulate(faces, v3))
    pairs = None
    edges, assignment = folded.get("edges_vertices"), folded.get("edges_assignment")
    if isinstance(edges, list) and isinstance(assignment, list) and len(edges) == len(assignment):
        e = np.array(edges, dtype=int).reshape(-1, 2)
        mv = np.array([str(a).upper() in ("M", "V") for a in assignment], bool)
        pairs = e[mv]
    return MeshInput(mesh, "fold", crease_pairs=pairs, warnings=warnings)


def from_object(obj):
    """A :class:`BrepInput` or :class:`MeshInput` of a model (any
    :class:`~nurbsfold.sheet.protocol.SheetModel`: its B-rep faces when it is exact, its mesh when
    it is faceted) or of a FoldMesh."""
    from ..meshes.fold_mesh import FoldMesh
    from ..sheet.protocol import SheetModel

    if isinstance(obj, SheetModel) and obj.exact:
        return BrepInput(obj.faces(occ=True), obj.panel_names, "model", declared=obj.panel_kinds, model=obj)
    if isinstance(obj, SheetModel):
        declared = [obj.panel_kinds[k] for k in obj.face_panel]
        return MeshInput(obj.mesh, "mesh model", crease_lines=list(obj.creases), crease_names=list(obj.crease_names),
                         declared=declared)
    if isinstance(obj, FoldMesh):
        return MeshInput(obj, "mesh")
    raise InputError(f"analyze: expected a file path, a FoldedModel, a MeshModel or a FoldMesh, "
                     f"got {type(obj).__name__}")
