"""Chains of edges: the paths a set of edges forms between the nodes where other than two meet."""

from __future__ import annotations

import numpy as np

def chains(ends: np.ndarray, stop=()) -> list[list[tuple[int, bool]]]:
    """Chain edges given by their end nodes ``ends`` (k, 2) into paths joined at nodes where
    exactly two edges meet, except at the nodes in ``stop`` (on the sheet's boundary, or a sharp
    kink).  Returns per chain its edges as ``(edge index, reversed)``, in order; closed loops
    come last."""
    ends = np.asarray(ends, int).reshape(-1, 2)
    stop = {int(x) for x in stop}
    incident: dict[int, list[int]] = {}
    for e, (a, b) in enumerate(ends.tolist()):
        incident.setdefault(a, []).append(e)
        incident.setdefault(b, []).append(e)
    used = np.zeros(len(ends), bool)
    out = []

    def walk(node, edge):
        path = []
        while True:
            used[edge] = True
            a, b = ends[edge]
            rev = node != a
            path.append((int(edge), bool(rev)))
            node = a if rev else b
            nxt = [f for f in incident[node] if not used[f]]
            if len(incident[node]) != 2 or node in stop or not nxt:
                return path
            edge = nxt[0]

    for node in sorted(incident):
        if len(incident[node]) != 2 or node in stop:
            for e in incident[node]:
                if not used[e]:
                    out.append(walk(node, e))
    for e in range(len(ends)):
        if not used[e]:
            out.append(walk(int(ends[e][0]), e))
    return out
