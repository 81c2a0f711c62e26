"""Planar polygons given as vertex index sequences: their Newell vectors (normal times twice the area)."""

from __future__ import annotations

import numpy as np


def newell_vectors(points: np.ndarray, polygons) -> np.ndarray:
    """Newell vectors of planar polygons (vertex index sequences into 3D or 2D ``points``),
    ``(P, 3)``: the right-hand normal times twice the area, robust to straight corners."""
    p = np.asarray(points, float)
    p = p if p.shape[1] == 3 else np.c_[p, np.zeros(len(p))]
    out = np.zeros((len(polygons), 3))
    sizes = np.array([len(q) for q in polygons])
    for k in np.unique(sizes):
        sel = np.flatnonzero(sizes == k)
        rel = p[np.array([polygons[i] for i in sel])]
        rel = rel - rel[:, :1]
        out[sel] = np.cross(rel, np.roll(rel, -1, axis=1)).sum(axis=1)
    return out
