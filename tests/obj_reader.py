"""A small, independent Wavefront OBJ reader for the tests (text + numpy, no nurbsfold import).

Reads ``v x y z [w]`` and ``f a b c ...`` records (1-based, negative indices relative to the end,
``a/t/n`` forms), keeps ``#`` comment lines and ignores every other record.
"""

from __future__ import annotations

import numpy as np


def read_obj(path) -> tuple[np.ndarray, list[list[int]], list[str]]:
    """``(vertices (n, 3), faces as 0-based index lists, comment lines)`` of an OBJ file."""
    vertices, faces, comments = [], [], []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            head, _, rest = line.strip().partition(" ")
            if head == "#" or line.startswith("#"):
                comments.append(line[1:].strip())
            elif head == "v":
                vertices.append([float(x) for x in rest.split()[:3]])
            elif head == "f":
                ids = [int(tok.split("/")[0]) for tok in rest.split()]
                faces.append([i - 1 if i > 0 else len(vertices) + i for i in ids])
    return np.array(vertices, dtype=float).reshape(-1, 3), faces, comments
