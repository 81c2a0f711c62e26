"""Box hierarchies of grid meshes: which triangles of two meshes may meet.

A triangle mesh sampled on a (columns × rows) grid of a patch's coordinates has its triangles in
cells (two per cell).  :class:`GridBoxes` keeps the axis-aligned bounding box of every cell and,
level by level, of every 2 × 2 block of the level below, up to one box around the whole mesh: a
bounding-volume hierarchy for free, from the grid.  :func:`meeting_triangles` descends two such
hierarchies together, keeping at each level only the pairs of blocks whose boxes meet, and returns
the pairs of triangles whose own boxes meet — exactly the pairs a test of all triangle boxes
against all would keep, in work proportional to the pairs that nearly meet (along a crease two
neighbouring panels share, the cells along it), not to the product of the meshes' sizes.

Examples
--------
Two flat strips of 10 × 3 grid points, one crossing the other's middle at right angles:

>>> import numpy as np
>>> u, s = np.meshgrid(np.linspace(0, 9, 10), np.linspace(0, 2, 3), indexing="ij")
>>> flat = np.column_stack([u.ravel(), s.ravel(), np.zeros(u.size)])
>>> upright = np.column_stack([np.full(u.size, 4.5), s.ravel() - 1, u.ravel() - 4.5])
>>> a, b = GridBoxes(flat, 10, 3), GridBoxes(upright, 10, 3)
>>> ia, ib = meeting_triangles(a, b)
>>> sorted(set((a.cell_of(ia) // 2).tolist()))          # the columns of a's cells met (2 cells a column)
[4]
>>> len(ia) == len(set(zip(ia.tolist(), ib.tolist()))) > 0
True
"""

from __future__ import annotations

import numpy as np


class GridBoxes:
    """The box hierarchy of the triangle mesh on a (``columns`` × ``rows``) grid of ``vertices``
    (row-major: vertex ``i·rows + j`` at column i, row j), triangulated cell by cell: cell (i, j),
    of corners p = (i, j), q = (i+1, j), r = (i+1, j+1), t = (i, j+1), has triangles p q r
    (numbered ``i·(rows-1) + j``) and p r t (that plus the number of cells).

    ``levels[0]`` holds the cells' boxes (lo, hi), each (columns-1, rows-1, 3); ``levels[k]`` the
    boxes of the 2 × 2 blocks of ``levels[k-1]`` (a block at an odd edge is 1 × 2, 2 × 1 or 1 × 1);
    the last level is one box.  ``triangle_lo``/``triangle_hi`` are the triangles' own boxes."""

    def __init__(self, vertices: np.ndarray, columns: int, rows: int):
        grid = np.asarray(vertices, float).reshape(columns, rows, 3)
        p, q, r, t = grid[:-1, :-1], grid[1:, :-1], grid[1:, 1:], grid[:-1, 1:]   # (i, j), (i+1, j), ...
        first = (np.minimum(np.minimum(p, q), r), np.maximum(np.maximum(p, q), r))     # triangle p q r
        second = (np.minimum(np.minimum(p, r), t), np.maximum(np.maximum(p, r), t))    # triangle p r t
        self.cells = (columns - 1) * (rows - 1)
        self.triangle_lo = np.concatenate([first[0].reshape(-1, 3), second[0].reshape(-1, 3)])
        self.triangle_hi = np.concatenate([first[1].reshape(-1, 3), second[1].reshape(-1, 3)])
        lo, hi = np.minimum(first[0], second[0]), np.maximum(first[1], second[1])
        self.levels = [(lo, hi)]
        while lo.shape[0] > 1 or lo.shape[1] > 1:
            lo, hi = _merged(lo, np.inf, np.minimum), _merged(hi, -np.inf, np.maximum)
            self.levels.append((lo, hi))

    def cell_of(self, triangle: np.ndarray) -> np.ndarray:
        """The cell (flat index ``i·(rows-1) + j``) each triangle lies in."""
        return np.asarray(triangle) % self.cells


def _merged(a: np.ndarray, empty: float, reduce) -> np.ndarray:
    """The 2 × 2 blocks of the (n, m, 3) array of box corners ``a``, padded with ``empty``."""
    n, m = a.shape[:2]
    padded = np.full((n + n % 2, m + m % 2, 3), empty)
    padded[:n, :m] = a
    pairs = reduce(padded[0::2], padded[1::2])
    return reduce(pairs[:, 0::2], pairs[:, 1::2])


def _children(index: np.ndarray, shape: tuple[int, int], below: tuple[int, int]):
    """The (up to four) blocks of the level below of each block ``index`` (flat over ``shape``):
    (k, 4) flat indices over ``below`` and which of them exist."""
    i, j = np.divmod(index, shape[1])
    ci = 2 * i[:, None] + np.array([0, 0, 1, 1])
    cj = 2 * j[:, None] + np.array([0, 1, 0, 1])
    valid = (ci < below[0]) & (cj < below[1])
    return ci * below[1] + cj, valid


def meeting_cells(a: GridBoxes, b: GridBoxes) -> tuple[np.ndarray, np.ndarray]:
    """The pairs of cells (flat indices) of ``a`` and ``b`` whose boxes meet (closed boxes)."""
    depth = max(len(a.levels), len(b.levels))
    levels_a = a.levels + [a.levels[-1]] * (depth - len(a.levels))
    levels_b = b.levels + [b.levels[-1]] * (depth - len(b.levels))
    ia = ib = np.zeros(1, int)
    for k in range(depth - 1, -1, -1):
        (lo_a, hi_a), (lo_b, hi_b) = levels_a[k], levels_b[k]
        if k < depth - 1:
            ca, va = _children(ia, levels_a[k + 1][0].shape[:2], lo_a.shape[:2])
            cb, vb = _children(ib, levels_b[k + 1][0].shape[:2], lo_b.shape[:2])
            keep = va[:, :, None] & vb[:, None, :]
            ia = np.repeat(ca[:, :, None], 4, axis=2)[keep]          # (what broadcasting to keep gives)
            ib = np.repeat(cb[:, None, :], 4, axis=1)[keep]
        la, ha = lo_a.reshape(-1, 3)[ia], hi_a.reshape(-1, 3)[ia]
        lb, hb = lo_b.reshape(-1, 3)[ib], hi_b.reshape(-1, 3)[ib]
        meet = ((la <= hb) & (lb <= ha)).all(axis=1)
        ia, ib = ia[meet], ib[meet]
        if not len(ia):
            break
    return ia, ib


def meeting_triangles(a: GridBoxes, b: GridBoxes) -> tuple[np.ndarray, np.ndarray]:
    """The pairs of triangles (indices) of ``a`` and ``b`` whose boxes meet (closed boxes), in
    the order of their cells."""
    ca, cb = meeting_cells(a, b)
    ta = (ca[:, None] + np.array([0, 0, a.cells, a.cells])).ravel()
    tb = (cb[:, None] + np.array([0, b.cells, 0, b.cells])).ravel()
    meet = ((a.triangle_lo[ta] <= b.triangle_hi[tb]) & (b.triangle_lo[tb] <= a.triangle_hi[ta])).all(axis=1)
    return ta[meet], tb[meet]
