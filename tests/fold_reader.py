"""A small, independent FOLD reader for the tests (json + numpy only, no nurbsfold import).

It resolves ``file_frames`` with ``frame_parent`` / ``frame_inherit`` as the FOLD spec says: a
frame inheriting from its parent takes every parent property it does not set itself (file-level
``file_*`` properties are never part of a frame).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np


def frames(data: dict) -> list[dict]:
    """All frames of a FOLD object, frame 0 being the key frame, with inheritance resolved."""
    key = {k: v for k, v in data.items() if not k.startswith("file_")}
    raw = [key] + list(data.get("file_frames", []))
    resolved: list[dict | None] = [None] * len(raw)

    def resolve(i: int, seen=()) -> dict:
        if resolved[i] is not None:
            return resolved[i]
        if i in seen:
            raise ValueError(f"frame {i}: cyclic frame_parent chain")
        frame = dict(raw[i])
        if i > 0 and frame.get("frame_inherit") and "frame_parent" in frame:
            parent = resolve(int(frame["frame_parent"]), seen + (i,))
            frame = {**{k: v for k, v in parent.items() if k not in ("frame_parent", "frame_inherit")},
                     **frame}
        resolved[i] = frame
        return frame

    return [resolve(i) for i in range(len(raw))]


@dataclass
class FoldFile:
    """The crease pattern and the folded form of a two-frame FOLD file."""

    vertices2d: np.ndarray        # (V, 2)
    vertices3d: np.ndarray        # (V, 3)
    edges: np.ndarray             # (E, 2) vertex ids
    faces: list[list[int]]        # counter-clockwise vertex ids
    assignment: list[str]
    angle: np.ndarray             # degrees
    creases2d: list[dict]
    creases3d: list[dict]
    data: dict                    # the raw JSON object
    pattern: dict                 # the resolved crease-pattern frame
    folded: dict                  # the resolved folded frame


def read_fold(path) -> FoldFile:
    """Read a FOLD file with one crease-pattern frame and one folded-form frame."""
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    return from_dict(data)


def from_dict(data: dict) -> FoldFile:
    """Interpret a FOLD object (see :func:`read_fold`)."""
    all_frames = frames(data)
    pattern = next(f for f in all_frames if "creasePattern" in f.get("frame_classes", []))
    folded = next(f for f in all_frames if "foldedForm" in f.get("frame_classes", []))
    nv = len(pattern["vertices_coords"])
    edges = np.array(folded["edges_vertices"], dtype=int).reshape(-1, 2)
    return FoldFile(
        vertices2d=np.array(pattern["vertices_coords"], dtype=float).reshape(nv, -1),
        vertices3d=np.array(folded["vertices_coords"], dtype=float).reshape(-1, 3),
        edges=edges,
        faces=[list(map(int, f)) for f in folded["faces_vertices"]],
        assignment=list(folded["edges_assignment"]),
        angle=np.array(folded.get("edges_foldAngle", [0.0] * len(edges)), dtype=float),
        creases2d=pattern.get("nurbsfold:creases", []),
        creases3d=folded.get("nurbsfold:creases", []),
        data=data, pattern=pattern, folded=folded,
    )


def edge_length_mismatch(fold: FoldFile) -> float:
    """The largest |edge length in 2D − in 3D| of a FOLD file, relative to its folded size."""
    v2, v3, edges = fold.vertices2d, fold.vertices3d, fold.edges
    l2 = np.linalg.norm(v2[edges[:, 0]] - v2[edges[:, 1]], axis=1)
    l3 = np.linalg.norm(v3[edges[:, 0]] - v3[edges[:, 1]], axis=1)
    return float(np.abs(l2 - l3).max() / np.linalg.norm(np.ptp(v3, axis=0)))
