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
        from ..mesh import read_obj

        vertices, faces = read_obj(p)
        return MeshInput(_mesh(p, vertices, _triangulate(faces)), "obj")
    return _read_fold(p)


def _triangulate(faces) -> list:
    """Polygons with more than four corners become triangle fans (FoldMesh takes 3 and 4)."""
    out = []
    for f in faces:
        f = list(f)
        if len(f) <= 4:
            out.append(f)
        else:
            out += [[f[0], f[k], f[k + 1]] for k in range(1, len(f) - 1)]
    return out


def _mesh(path, vertices, faces, vertices2d=None):
    from ..mesh import FoldMesh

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
        mesh = _mesh(path, v3, _triangulate(faces), v2)
    except InputError as exc:
        if v2 is None or "vertices2d" not in str(exc):
            raise
        warnings.append(f"the crease pattern was not usable ({exc}); analysed without it")
        mesh = _mesh(path, v3, _triangulate(faces))
    pairs = None
    edges, assignment = folded.get("edges_vertices"), folded.get("edges_assignment")
    if isinstance(edges, list) and isinstance(assignment, list) and len(edges) == len(assignment):
        e = np.array(edges, dtype=int).reshape(-1, 2)
        mv = np.array([str(a).upper() in ("M", "V") for a in assignment], bool)
        pairs = e[mv]
    return MeshInput(mesh, "fold", crease_pairs=pairs, warnings=warnings)


def from_object(obj):
    """A :class:`BrepInput` or :class:`MeshInput` of a FoldedModel, MeshModel or FoldMesh."""
    from ..mesh import FoldMesh
    from ..mesh_model import MeshModel
    from ..model import FoldedModel

    if isinstance(obj, FoldedModel):
        return BrepInput(obj.faces(), [p.name or f"panel {k + 1}" for k, p in enumerate(obj.panels)], "model",
                         declared=[p.patch.kind for p in obj.panels], model=obj)
    if isinstance(obj, MeshModel):
        declared = [obj.panel_kinds[k] for k in obj.face_panel]
        return MeshInput(obj.mesh, "mesh model", crease_lines=list(obj.creases), crease_names=list(obj.crease_names),
                         declared=declared)
    if isinstance(obj, FoldMesh):
        return MeshInput(obj, "mesh")
    raise InputError(f"analyze: expected a file path, a FoldedModel, a MeshModel or a FoldMesh, "
                     f"got {type(obj).__name__}")
