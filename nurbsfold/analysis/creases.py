"""Creases: curvature, torsion, inflections, simpler sub-curves, planarity, fold angle and the
Fuchs–Tabachnikov check, from samples along each crease.

The samples come from exact B-rep edges (:mod:`nurbsfold.analysis.brep`, with the edge curve's
derivatives) or from mesh polylines (:mod:`nurbsfold.analysis.meshes`).  A crease is a chain of
crease edges joined where exactly two of them meet; each B-rep edge (or each run of mesh edges
between the same two patches) is a **part** of it.

**Fuchs–Tabachnikov.**  A crease is planar iff the rulings on its two sides are aligned across
it in the development.  A STEP file has no development, but the development keeps the angle each
ruling makes with the crease tangent T.  With r₁, r₂ the rulings pointing into the two sides, the
rulings continue straight across the crease in the development iff ∠(r₁, T) + ∠(r₂, T) = π; the
mismatch |∠(r₁, T) + ∠(r₂, T) − π| is reported (where a side is planar its rulings are undefined
and the sample is skipped).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .curves import (Inflection, Piece, analytic_frame, arc_length, discrete_frame, inflections,
                     polyline_deviation, split_into_pieces)
from .fits import plane_fit
from .options import AnalysisOptions

@dataclass
class CreaseSamples:
    """Samples along one crease, in order.

    ``fold`` is the signed fold angle (rad, valley > 0), ``mismatch`` the Fuchs–Tabachnikov
    mismatch (rad, NaN where not defined), ``part`` the part index of each sample and ``parts``
    the pair of patch indices of each part (a part starts at the junction sample it shares with
    the part before).  ``d1``..``d3`` are analytic derivatives (B-rep) or ``None`` (a polyline).
    """

    points: np.ndarray
    fold: np.ndarray
    mismatch: np.ndarray
    part: np.ndarray
    parts: list
    d1: np.ndarray | None = None
    d2: np.ndarray | None = None
    d3: np.ndarray | None = None
    name: str = ""

    @property
    def polyline(self) -> bool:
        return self.d1 is None


@dataclass
class CreasePart:
    """One B-rep edge of a crease, or one run of mesh edges between the same two patches."""

    patches: list
    length: float
    planarity: float              # max distance to the best plane / part length
    straightness: float           # max distance to the chord line / part length
    fold_angle_deg: list          # [min, max]
    ft_mismatch_deg: float | None


@dataclass
class CreaseReport:
    """Everything measured along one crease (lengths in mm, curvature in 1/mm, angles in degrees,
    ``planarity`` relative to the crease length)."""

    index: int
    name: str
    length: float
    patches: list
    planarity: float
    planar: bool
    plane_normal: list | None
    curvature: dict
    torsion: dict
    inflections: list
    pieces: list
    fold_angle_deg: dict
    profile: dict                 # curvature, torsion and fold angle at fractions of the length
    assignment: str
    fuchs_tabachnikov: dict
    parts: list
    closed: bool = False
    polyline: list = field(default_factory=list, repr=False)     # for drawing (not in the JSON)
    samples: CreaseSamples | None = field(default=None, repr=False)   # the raw samples (not in the JSON)


def _stats(x: np.ndarray) -> dict:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if not len(x):
        return {"min": None, "max": None, "mean": None}
    return {"min": float(x.min()), "max": float(x.max()), "mean": float(x.mean())}


def crease_report(s: CreaseSamples, index: int, options: AnalysisOptions) -> CreaseReport:
    """The :class:`CreaseReport` of one crease's samples."""
    p = np.asarray(s.points, float)
    length = float(arc_length(p)[-1])
    scale = max(length, 1e-300)
    centroid, normal, dist = plane_fit(p)
    planarity = dist / scale
    planar = planarity <= options.planar
    if s.polyline:
        kappa, tau, binormal = discrete_frame(p)
    else:
        kappa, tau, binormal = analytic_frame(s.d1, s.d2, s.d3)
    if s.polyline:
        curved = polyline_deviation(p) > options.curve * scale
    else:
        curved = kappa * scale > 10 * options.curve
    breaks = np.flatnonzero(np.diff(s.part) != 0) + 1
    pieces = split_into_pieces(p, breaks, tol=options.curve, polyline=s.polyline)
    # torsion is a property of the curved pieces: on a straight piece its formula divides
    # rounding by |d1 x d2|² ~ 0 (the curve's own derivatives, but no frame to twist)
    twisted = np.array(curved, bool)
    for pc in pieces:
        if pc.kind == "line":
            twisted[pc.start:pc.stop + 1] = False
    tau_on = np.where(twisted, np.abs(tau), np.nan)
    fold = np.degrees(np.asarray(s.fold, float))
    folded = fold[np.abs(fold) > np.degrees(options.crease_angle) / 2]
    assignment = "V" if len(folded) and np.all(folded > 0) else "M" if len(folded) and np.all(folded < 0) else \
        ("mixed" if len(folded) else "flat")
    mm = np.asarray(s.mismatch, float)
    checked = np.isfinite(mm)
    if checked.any():
        worst = float(mm[checked].max())
        aligned = worst <= options.aligned
        ft = {"max_mismatch_deg": float(np.degrees(worst)), "samples": int(checked.sum()),
              "aligned": bool(aligned), "agrees_with_planarity": bool(aligned == planar)}
    else:
        ft = {"max_mismatch_deg": None, "samples": 0, "aligned": None, "agrees_with_planarity": None,
              "note": "no rulings on both sides (a side is planar): nothing to check"}
    parts = []
    for k, pair in enumerate(s.parts):
        idx = np.flatnonzero(s.part == k)
        if not len(idx):
            continue
        # a part starts at its junction sample; the next junction closes it (lengths and fits)
        q = p[np.r_[idx, idx[-1] + 1]] if idx[-1] + 1 < len(p) else p[idx]
        lk = float(arc_length(q)[-1])
        sk = max(lk, 1e-300)
        chord = q[-1] - q[0]
        cn = np.linalg.norm(chord)
        off = (q - q[0]) - np.outer((q - q[0]) @ (chord / cn), chord / cn) if cn > 0 else q - q[0]
        mk = mm[idx][np.isfinite(mm[idx])]
        parts.append(CreasePart([int(x) for x in pair], lk, plane_fit(q)[2] / sk,
                                float(np.linalg.norm(off, axis=1).max()) / sk,
                                [float(fold[idx].min()), float(fold[idx].max())],
                                float(np.degrees(mk.max())) if len(mk) else None))
    total = scale
    s_len = arc_length(p)
    piece_dicts = [_piece_dict(pc, p, s_len, total) for pc in pieces]
    infl: list[Inflection] = inflections(p, kappa, binormal, curved)
    pairs = sorted({tuple(sorted(int(x) for x in pair)) for pair in s.parts})
    at = np.unique(np.linspace(0, len(p) - 1, min(len(p), 41)).round().astype(int))
    profile = {"fraction": (s_len[at] / total).tolist(), "curvature": kappa[at].tolist(),
               "torsion": np.where(twisted, tau, np.nan)[at].tolist(), "fold_angle_deg": fold[at].tolist()}
    step = max(1, len(p) // 400)
    return CreaseReport(
        index=index, name=s.name or f"crease {index + 1}", length=length, patches=[list(x) for x in pairs],
        planarity=float(planarity), planar=bool(planar), plane_normal=normal.tolist() if planar else None,
        curvature=_stats(kappa), torsion={"max_abs": _stats(tau_on)["max"], "mean_abs": _stats(tau_on)["mean"]},
        inflections=[vars(x) for x in infl], pieces=piece_dicts, fold_angle_deg=_stats(fold),
        profile=profile, assignment=assignment, fuchs_tabachnikov=ft, parts=[vars(x) for x in parts],
        closed=bool(np.linalg.norm(p[0] - p[-1]) <= 1e-9 * total and len(p) > 2),
        polyline=np.r_[p[::step], p[-1:]].tolist(), samples=s)


def _piece_dict(pc: Piece, p: np.ndarray, s: np.ndarray, total: float) -> dict:
    return {"kind": pc.kind, "from": float(s[pc.start] / total), "to": float(s[pc.stop] / total),
            "length": pc.length, "fit_error": pc.error / total, "start_point": p[pc.start].tolist(),
            "end_point": p[pc.stop].tolist(), **pc.parameters}


#: Two crease edges meeting at a sharper angle than this (rad) are two creases.
KINK = np.radians(60.0)


def kinked(node_of_end: np.ndarray, tangent_of_end: np.ndarray) -> set:
    """Nodes where exactly two edge ends meet with directions (pointing away from the node)
    that turn by more than :data:`KINK`."""
    out = set()
    node_of_end = np.asarray(node_of_end).ravel()
    t = np.asarray(tangent_of_end, float).reshape(-1, 3)
    for node in np.unique(node_of_end):
        k = np.flatnonzero(node_of_end == node)
        if len(k) == 2:
            a, b = t[k[0]], t[k[1]]
            cos = -np.dot(a, b) / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-300)
            if np.arccos(np.clip(cos, -1, 1)) > KINK:
                out.add(int(node))
    return out
