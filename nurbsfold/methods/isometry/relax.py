"""The ``relax`` backend of :func:`~nurbsfold.methods.isometry.enforcement.solve` (method (a)):
Kangaroo's projective dynamic relaxation over the goals of a :class:`~.problem.Problem`.
"""

from __future__ import annotations

import time

import numpy as np

from .goals import Length
from .problem import Problem

__all__ = ["relax"]


class _Projections:
    """Kangaroo's moves of one goal: every residual row's projection ``-r g / |g|²`` onto its
    linearised constraint, summed per free coordinate.  The Jacobian's pattern is read once; per
    sweep only its values (:meth:`~nurbsfold.methods.goals.Goal.jacobian_values`) are computed."""

    def __init__(self, goal, p: Problem, x):
        self.goal, self.nf, self.p = goal, len(p.free), p
        self.fast = goal.jacobian_values(x) is not None
        # a plain Length (its own residuals and entries): the projection in closed form, the
        # sweep's dearest goal without its Jacobian (measured: Kangaroo's sweeps per second)
        self.edges = None
        if type(goal) is Length:                  # its ends' coordinates, and the moves' buffer
            cols = goal.cols(goal.edges)          # (edge, end, coordinate): the pattern's order
            self.edges = ((np.ascontiguousarray(cols[:, 0]), np.ascontiguousarray(cols[:, 1])),
                          np.empty(cols.shape))
        if self.fast:
            rows, cols, _ = goal.pattern(x)
            self._bind(rows, cols)

    def _bind(self, rows, cols):
        self.rows = np.ravel(rows)
        which, self.c, coef = self.p.spread(cols)
        simple = len(which) == len(self.rows) and np.array_equal(which, np.arange(len(which)))
        self.keep = None if simple else which             # None: every entry is free
        self.coef = None if self.p.dependent is None else coef      # a dependent's move goes to
        self.count = np.bincount(self.c, coef, minlength=self.nf)   # what it follows, weighted
        # rows of one length k, in order (every built-in goal): sums over rows by a reshape
        n_rows = int(self.rows[-1]) + 1 if len(self.rows) else 0
        k = len(self.rows) // max(n_rows, 1)
        self.width = k if n_rows and k * n_rows == len(self.rows) and np.array_equal(
            self.rows, np.repeat(np.arange(n_rows), k)) else None

    def moves(self, x):
        """``(residuals, Σ moves, Σ counts)``, the sums per free coordinate."""
        if self.edges is not None:                # an edge's projection: each end by half its
            ends, move = self.edges               # defect along the edge (Kangaroo's own move)
            d = x.take(ends[0]) - x.take(ends[1])
            n = np.sqrt(np.einsum("ij,ij->i", d, d))
            r = n - self.goal.target
            np.multiply(d, (-0.5 * r / np.where(n > 0, n, 1.0))[:, None], out=move[:, 0])
            np.negative(move[:, 0], out=move[:, 1])
            move = move.reshape(-1) if self.keep is None else move.reshape(-1)[self.keep]
            return r, np.bincount(self.c, move if self.coef is None else move * self.coef, minlength=self.nf), self.count
        if self.fast:
            r, vals = self.goal.linearised(x)
        else:                                               # a goal of one's own: its sparse Jacobian
            r = np.asarray(self.goal.residuals(x), float)
            J = self.goal.jacobian(x).tocoo()
            self._bind(J.row, J.col)
            vals = J.data
        if self.width is not None and len(r) * self.width == len(vals):
            v = vals.reshape(len(r), self.width)
            g2 = np.einsum("ij,ij->i", v, v)
            move = (v * (-r / np.where(g2 > 0, g2, 1.0))[:, None]).ravel()
        else:
            g2 = np.bincount(self.rows, vals * vals, minlength=len(r))
            move = (-r / np.where(g2 > 0, g2, 1.0))[self.rows] * vals
        move = move if self.keep is None else move[self.keep]
        return r, np.bincount(self.c, move if self.coef is None else move * self.coef, minlength=self.nf), self.count


def relax(p: Problem, tol, max_iter, horizon, progress, t0, damping, speed_tol, state):
    """Kangaroo's update: the momentum step, the mean of the goals' projections on top, and the
    velocity damped only in the coordinates where the new move reverses it.  Returns the best
    state met once the decaying goals have faded."""
    x, nf, history = p.x.copy(), len(p.free), []
    free = slice(None) if nf == len(x) else p.free      # a view where nothing is locked
    v = np.zeros(nf)
    goals = [_Projections(g, p, x) for g in p.soft]
    best, it, converged, gained = (np.inf, x.copy()), 0, False, 0
    state["history"] = history
    for it in range(max_iter + 1):
        state.update(x=best[1] if np.isfinite(best[0]) else x, it=it)     # x is a fresh copy each sweep
        w = p.weights(it, horizon)
        xp = x.copy()
        xp[free] += v                                    # the momentum step
        p.settle(xp)
        sum_wm, sum_w, worst = np.zeros(nf), np.zeros(nf), 0.0
        for proj, wg, s in zip(goals, w, p.scale):
            if wg <= 0:
                continue
            r, m, count = proj.moves(xp)
            worst = max(worst, float(np.max(np.abs(r), initial=0.0)) / s)
            sum_wm += wg * m
            sum_w += wg * count
        history.append((worst, time.perf_counter() - t0))
        if progress is not None:
            progress(it, worst)
        settled = not p.decaying(w)
        if settled and worst < best[0]:
            gained = it if worst < (1 - 1e-6) * best[0] else gained
            best = (worst, xp.copy())
        if (worst <= tol and settled) or it == max_iter or not nf or not np.isfinite(worst):
            converged = worst <= tol and settled
            break
        delta = np.divide(sum_wm, sum_w, out=np.zeros(nf), where=sum_w > 0)
        v = np.where(v * delta < 0, damping * v, v) + delta
        x = xp
        x[free] += delta
        p.settle(x)
        if settled and it - gained > 100 and np.mean(v ** 2) / p.size ** 2 < speed_tol:   # at rest, no gain
            break
    if not converged and np.isfinite(best[0]):
        x = best[1]
    elif converged:
        x = xp
    return x, it, np.array(history), converged
