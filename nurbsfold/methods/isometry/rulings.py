"""Straight rulings, exactly: the goal :class:`StraightRulings` of method (a) (the paper's section
2(a): the mesh is laid along guessed rulings, and a developable's rulings are straight lines).

A ruling cut into segments has inner vertices; on a developable they lie on the straight line
between the ruling's ends.  :class:`StraightRulings` does not pull them there (a soft goal, as a
:class:`~.goals.Rod` kept straight would): it puts every inner vertex at a fixed fraction ``t`` of
the segment between the ruling's end vertices, in every frame given, and the solvers eliminate
its coordinates, ``p = (1 - t) a + t b`` (:meth:`~.problem.Problem.settle`).  The same fraction
in the folded mesh and its planar twin is exact, not a restriction: on a planar strip between two
rulings an isometry is affine, so it keeps the fractions along them.  What is left to solve is
the mesh of the rulings' end vertices; a quad strip between two rulings is planar and isometric
as soon as the quad of their ends is.

An inner vertex that cannot be eliminated — locked (an :class:`~.goals.Anchor`, or in a frame
held still by ``solve(..., fix=...)``), on two rulings, or on a ruling whose end is itself an inner
vertex of another — keeps the constraint as residual rows ``p - (1 - t) a - t b`` (a length; zero
at the solution).

Examples
--------
>>> import numpy as np
>>> from nurbsfold.methods.isometry.enforcement import solve
>>> from nurbsfold.methods.isometry.goals import Anchor, Length
>>> pts = np.array([[0.0, 0, 0], [1, 0.2, 0], [2, 0, 0], [3, 0, 0]])     # a bent ruling 0-1-2, a tail 3
>>> goals = [StraightRulings([[0, 1, 2]], frames=("3d",)), Length([[2, 3]], target=2.0), Anchor([0, 2])]
>>> res = solve(pts, goals)
>>> res.points().round(9).tolist()          # vertex 1 at its fraction 1/2 of the chord, 3 moved out
[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [4.0, 0.0, 0.0]]
>>> res.residuals["straightrulings"]        # nothing left as residual rows: vertex 1 eliminated
0.0
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from .goals import EqualLength, Goal, _check_range

__all__ = ["StraightRulings", "AlongRulings"]


class StraightRulings(Goal):
    """Rows of vertices (rulings, end to end) kept straight exactly in the frames given, every
    inner vertex at a fixed fraction between the row's ends: its fraction of the row's length in
    the first frame at the start (see the module docstring).

    Parameters
    ----------
    rows : sequence of vertex index sequences
        Each a ruling, three or more vertices from one end to the other.
    frames : tuple of str
        The frames the rulings are straight in (default the folded mesh and its planar twin).
    """

    units = "length"

    def __init__(self, rows, frames=("3d", "2d"), **kw):
        super().__init__(**kw)
        self.rows = [np.asarray(r, dtype=np.int64).ravel() for r in rows]
        bad = [k for k, r in enumerate(self.rows) if len(r) < 3]
        if not self.rows or bad:
            raise InputError(f"{self.name}: " + (f"ruling {bad[0]} needs three or more vertices" if bad
                                                 else "no rulings"))
        self.frames = tuple(frames)
        inner = np.concatenate([r[1:-1] for r in self.rows])
        self.inner = inner
        self.ends = np.concatenate([np.repeat([[r[0], r[-1]]], len(r) - 2, axis=0) for r in self.rows])
        self.t = np.zeros(len(inner))
        self.kept = np.arange(len(inner))          # the inner vertices left as residual rows

    def bind(self, layout, x0):
        self._frames = [layout.frame(f) for f in self.frames]
        self._frame, self._pattern = self._frames[0], None
        _check_range(self, np.concatenate(self.rows)[:, None])
        p = self.points(x0)
        lengths = [len(r) for r in self.rows]
        flat = np.concatenate(self.rows)
        step = np.linalg.norm(np.diff(p[flat], axis=0), axis=1)
        start = np.cumsum(lengths) - np.array(lengths)                 # each row's first vertex in flat
        run = np.r_[0.0, np.cumsum(step)]                              # arc length along all rows
        total = run[start + np.array(lengths) - 1] - run[start]
        zero = np.flatnonzero(~(total > 0))
        if len(zero):
            r = self.rows[zero[0]]
            raise InputError(f"{self.name}: ruling from vertex {r[0]} to {r[-1]} has zero length")
        row = np.repeat(np.arange(len(lengths)), np.array(lengths) - 2)
        inner = np.concatenate([np.arange(s + 1, s + n - 1) for s, n in zip(start, lengths)])
        self.t = (run[inner] - run[start[row]]) / total[row]
        self.kept = np.arange(len(self.inner))

    def eliminate(self, free):
        """The coordinates eliminated, given which of the full vector are ``free``:
        ``(cols, a, b, t)`` with ``x[cols] = (1 - t) x[a] + t x[b]``; the rest stay residual rows."""
        count = np.bincount(self.inner, minlength=self._frame.count)
        ok = count[self.inner] == 1
        ok &= count[self.ends[:, 0]] == 0
        ok &= count[self.ends[:, 1]] == 0
        for f in self._frames:
            ok &= free[f.cols(self.inner)].all(axis=1)
        self.kept, self._pattern = np.flatnonzero(~ok), None
        done = np.flatnonzero(ok)
        cols, a, b, t = [], [], [], []
        for f in self._frames:
            cols.append(f.cols(self.inner[done]).ravel())
            a.append(f.cols(self.ends[done, 0]).ravel())
            b.append(f.cols(self.ends[done, 1]).ravel())
            t.append(np.repeat(self.t[done], f.dim))
        return tuple(np.concatenate(v) for v in (cols, a, b, t))

    def merged(self, goal):
        """``goal`` with its rows along the eliminated rulings merged (:class:`AlongRulings`), or
        ``goal`` itself when it has none (only an :class:`~.goals.EqualLength` in frames this
        goal eliminates has such rows)."""
        if not isinstance(goal, EqualLength) or not set(goal.frames) <= set(self.frames) or not len(self.inner):
            return goal
        done = np.setdiff1d(np.arange(len(self.inner)), self.kept)
        if not len(done):
            return goal
        # each eliminated vertex's ruling (its ends) and fraction; an edge is along a ruling when
        # both its ends are that ruling's (an eliminated vertex on it or one of its end vertices)
        n = self._frame.count
        ruling = np.full(n, -1, np.int64)
        frac = np.zeros(n)
        pair = self.ends[done, 0] * n + self.ends[done, 1]
        ruling[self.inner[done]], frac[self.inner[done]] = pair, self.t[done]
        e = goal.edges
        i_in, j_in = ruling[e[:, 0]] >= 0, ruling[e[:, 1]] >= 0
        key = np.where(i_in, ruling[e[:, 0]], ruling[e[:, 1]])
        a, b = key // n, key % n

        def on(v, inside):                                 # v on the ruling (a, b): its fraction
            t = np.where(inside, frac[v], np.where(v == a, 0.0, 1.0))
            return t, np.where(inside, ruling[v] == key, (v == a) | (v == b))

        (ti, oki), (tj, okj) = on(e[:, 0], i_in), on(e[:, 1], j_in)
        along = (i_in | j_in) & oki & okj
        if not along.any():
            return goal
        rulings, group = np.unique(key[along], return_inverse=True)
        f = np.abs(ti - tj)[along]
        total = np.sqrt(np.bincount(group, f * f))
        most = np.zeros(len(rulings))
        np.maximum.at(most, group, f)
        edges = np.concatenate([e[~along], np.stack([rulings // n, rulings % n], 1)])
        factor = np.r_[np.ones(int(np.sum(~along))), total]
        report = np.r_[np.ones(int(np.sum(~along))), np.divide(most, total, out=np.zeros_like(total), where=total > 0)]
        return AlongRulings(goal, edges, factor, report)

    def _chords(self, x):
        k = self.kept
        out = []
        for f in self._frames:
            p = f.points(x)
            t = self.t[k][:, None]
            out.append((p[self.inner[k]] - (1 - t) * p[self.ends[k, 0]] - t * p[self.ends[k, 1]]).ravel())
        return out

    def residuals(self, x):
        return np.concatenate(self._chords(x)) if len(self.kept) else np.zeros(0)

    def jacobian_values(self, x):
        t = self.t[self.kept]
        per = np.stack([np.ones_like(t), t - 1, -t], 1)          # d/d(p, a, b)
        return np.concatenate([np.repeat(per, f.dim, axis=0).ravel() for f in self._frames])

    def _entries(self):
        k, rows, cols, m = self.kept, [], [], 0
        for f in self._frames:
            c = np.stack([f.cols(self.inner[k]), f.cols(self.ends[k, 0]), f.cols(self.ends[k, 1])], 2)
            cols.append(c.reshape(-1))                     # (vertex, coordinate, p/a/b)
            rows.append(np.repeat(np.arange(m, m + len(k) * f.dim), 3))
            m += len(k) * f.dim
        return np.concatenate(rows), np.concatenate(cols)

    def locate(self, rows):
        n = len(self.kept)
        out = []
        for r in rows:
            for f in self._frames:
                if r < n * f.dim:
                    v = self.inner[self.kept[r // f.dim]]
                    out.append(f"inner vertex {v} of a ruling, coordinate {'xyz'[r % f.dim]}")
                    break
                r -= n * f.dim
        return out


class AlongRulings(EqualLength):
    """An :class:`~.goals.EqualLength` whose rows along the rulings that :class:`StraightRulings`
    eliminates are merged, exactly: an edge of a ruling ``(a, b)`` between its vertices at
    fractions ``s`` and ``t`` is ``|s - t|`` times the ruling's end-to-end edge in every frame,
    so its residual and Jacobian row are ``|s - t|`` times the end-to-end ones, and the edges of a
    ruling together are one row, the end-to-end edge's times ``f = √Σ|s - t|²``: the same sum of
    squares, ``JᵀJ`` and ``Jᵀr`` (measured on the tripod at 10k vertices, a third of the
    EqualLength rows).  ``report`` is each row's largest edge residual per unit of it
    (``max|s - t| / f``), so the largest relative residual is the goal's own.  Used by the newton
    solve only; the goal's report and messages are the unmerged goal's."""

    def __init__(self, goal, edges, factor, report):
        super().__init__(edges, frames=goal.frames, name=goal.name)
        self.factor, self.report = factor, report

    def residuals(self, x):
        return super().residuals(x) * self.factor

    def linearised(self, x):
        r, v = super().linearised(x)
        return r * self.factor, (v.reshape(len(self.factor), -1) * self.factor[:, None]).ravel()
