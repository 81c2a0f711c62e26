"""From an :class:`~nurbsfold.analysis.report.Analysis` to the advisor's
:class:`~nurbsfold.advice.advisor.ModelDescription`, so that ``nurbsfold advise FILE`` works on any file
:func:`~nurbsfold.analysis.analyze` reads.

A file says less than a model: the crease pieces, their planarity and the kinds on their two
sides are measured; whether the patches form a cycle is judged from the creases alone (smooth
seams are not followed), and the boundary requirements (straight lines, one plane) are a design
intent a file does not state — the description says so in its notes.
"""

from __future__ import annotations

import numpy as np

_KIND = {"non-developable": "nondevelopable"}


def describe_analysis(analysis):
    """The advisor's description of an analysed model."""
    from .advisor import CreaseInfo, ModelDescription, _has_cycle

    kinds = {p.index: _KIND.get(p.kind, p.kind) for p in analysis.patches}
    creases, links = [], []
    for c in analysis.creases:
        pairs = [tuple(part["patches"]) for part in c.parts if len(part.get("patches", ())) == 2]
        if not pairs:
            continue
        links += pairs
        straight = all(piece.get("kind") == "line" for piece in c.pieces) if c.pieces else False
        creases.append(CreaseInfo(c.name, tuple((kinds[a], kinds[b]) for a, b in pairs), planar=bool(c.planar),
                                  curved=not straight, planarity=float(c.planarity)))
    n = max(kinds, default=-1) + 1
    cycle = _has_cycle(n, np.zeros((0, 2), int), np.array(links, int).reshape(-1, 2)) if links else False
    notes = ["read from a file: a cycle is judged from the creases alone, and boundary requirements "
             "(straight lines, one plane) are not stated by a file"]
    if not analysis.verdict.get("developable", True):
        notes.append(f"not developable: {analysis.verdict.get('summary', '')}")
    return ModelDescription(analysis.name, tuple(creases), cycle=cycle, representation=analysis.source,
                            notes=tuple(notes))


def describe_file(path):
    """Analyse ``path`` (STEP, OBJ or FOLD) and describe it for the advisor."""
    from ..analysis import analyze

    return describe_analysis(analyze(path))
