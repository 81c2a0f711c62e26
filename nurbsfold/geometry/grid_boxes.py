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


class _Stacked:
    """The box hierarchies of several meshes, level by level in one flat array of boxes each
    (levels above a mesh's top repeat its one top box): per mesh and level, the offset of its
    boxes and the grid shape they have."""

    def __init__(self, boxes: list[GridBoxes]):
        depth = max(len(b.levels) for b in boxes)
        self.depth = depth
        self.offset = np.zeros((len(boxes), depth), int)
        self.rows = np.zeros((len(boxes), depth), int)
        self.columns = np.zeros((len(boxes), depth), int)
        self.lo, self.hi = [], []
        for k in range(depth):
            start = 0
            los, his = [], []
            for m, b in enumerate(boxes):
                lo, hi = b.levels[min(k, len(b.levels) - 1)]
                self.offset[m, k], (self.rows[m, k], self.columns[m, k]) = start, lo.shape[:2]
                start += lo.shape[0] * lo.shape[1]
                los.append(lo.reshape(-1, 3))
                his.append(hi.reshape(-1, 3))
            self.lo.append(np.concatenate(los))
            self.hi.append(np.concatenate(his))


def _children(index: np.ndarray, columns: np.ndarray, rows_below: np.ndarray, columns_below: np.ndarray):
    """The (up to four) blocks of the level below of each block ``index`` (flat over its level's
    grid of ``columns`` columns): (k, 4) flat indices over the grid below and which of them exist."""
    i, j = np.divmod(index, columns)
    ci = 2 * i[:, None] + np.array([0, 0, 1, 1])
    cj = 2 * j[:, None] + np.array([0, 1, 0, 1])
    valid = (ci < rows_below[:, None]) & (cj < columns_below[:, None])
    return ci * columns_below[:, None] + cj, valid


def meeting_cells_of(boxes: list[GridBoxes], pairs: np.ndarray):
    """For the pairs (a, b) of meshes (indices into ``boxes``, shape (k, 2)): the pairs of cells
    of a and b whose boxes meet (closed boxes), as (pair, cell of a, cell of b), grouped by pair
    in the order of ``pairs`` — every pair's hierarchies descended together, level by level, in
    one pass for all pairs."""
    st = _Stacked(boxes)
    pairs = np.asarray(pairs, int).reshape(-1, 2)
    pair = np.arange(len(pairs))
    ia = ib = np.zeros(len(pairs), int)
    for k in range(st.depth - 1, -1, -1):
        ma, mb = pairs[pair, 0], pairs[pair, 1]
        if k < st.depth - 1:
            ca, va = _children(ia, st.columns[ma, k + 1], st.rows[ma, k], st.columns[ma, k])
            cb, vb = _children(ib, st.columns[mb, k + 1], st.rows[mb, k], st.columns[mb, k])
            keep = va[:, :, None] & vb[:, None, :]
            ia = np.repeat(ca[:, :, None], 4, axis=2)[keep]          # (what broadcasting to keep gives)
            ib = np.repeat(cb[:, None, :], 4, axis=1)[keep]
            pair = np.repeat(pair, 16)[keep.ravel()]
            ma, mb = pairs[pair, 0], pairs[pair, 1]
        at_a, at_b = st.offset[ma, k] + ia, st.offset[mb, k] + ib
        meet = ((st.lo[k][at_a] <= st.hi[k][at_b]) & (st.lo[k][at_b] <= st.hi[k][at_a])).all(axis=1)
        pair, ia, ib = pair[meet], ia[meet], ib[meet]
        if not len(ia):
            break
    return pair, ia, ib


def meeting_triangles_of(boxes: list[GridBoxes], pairs: np.ndarray):
    """For the pairs (a, b) of meshes (indices into ``boxes``): the pairs of triangles of a and b
    whose boxes meet (closed boxes), as (pair, triangle of a, triangle of b), grouped by pair in
    the order of ``pairs`` and in the order of their cells within a pair."""
    pair, ca, cb = meeting_cells_of(boxes, pairs)
    pairs = np.asarray(pairs, int).reshape(-1, 2)
    cells = np.array([b.cells for b in boxes])
    na, nb = cells[pairs[pair, 0]][:, None], cells[pairs[pair, 1]][:, None]
    zero = np.zeros_like(na)
    ta = (ca[:, None] + np.hstack([zero, zero, na, na])).ravel()
    tb = (cb[:, None] + np.hstack([zero, nb, zero, nb])).ravel()
    pair = np.repeat(pair, 4)
    # the triangles' own boxes, of all meshes in one array each
    start = np.r_[0, np.cumsum(2 * cells)[:-1]]
    lo = np.concatenate([b.triangle_lo for b in boxes])
    hi = np.concatenate([b.triangle_hi for b in boxes])
    at_a, at_b = start[pairs[pair, 0]] + ta, start[pairs[pair, 1]] + tb
    meet = ((lo[at_a] <= hi[at_b]) & (lo[at_b] <= hi[at_a])).all(axis=1)
    return pair[meet], ta[meet], tb[meet]


def meeting_triangles(a: GridBoxes, b: GridBoxes) -> tuple[np.ndarray, np.ndarray]:
    """The pairs of triangles (indices) of ``a`` and ``b`` whose boxes meet (closed boxes), in
    the order of their cells (:func:`meeting_triangles_of` for the one pair)."""
    _, ta, tb = meeting_triangles_of([a, b], [(0, 1)])
    return ta, tb
