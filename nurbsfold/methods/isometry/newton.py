"""The ``newton`` backend of :func:`~nurbsfold.methods.isometry.enforcement.solve` (method (a)):
Levenberg–Marquardt on the stacked weighted residuals of a :class:`~.problem.Problem`.
"""

from __future__ import annotations

import time

import numpy as np

from .problem import Problem
from .sparse_solve import NormalSolver

__all__ = ["newton"]


def newton(p: Problem, tol, max_iter, horizon, progress, t0, state):
    x, history, mu, slow = p.x.copy(), [], 1e-3, 0
    it, converged, stalled, solver, used, known = 0, False, False, None, [], None
    state["history"] = history
    for it in range(max_iter + 1):
        state.update(x=x, it=it)                  # an accepted state: x is replaced, never changed
        w = p.weights(it, horizon)
        r, worst = known[1] if known is not None and known[0] == w else p.residuals(x, w)
        history.append((worst, time.perf_counter() - t0))
        if progress is not None:
            progress(it, worst)
        if worst <= tol and not p.decaying(w):
            converged = True
            break
        if it == max_iter or stalled or not len(p.free):       # every coordinate locked: nothing to move
            break
        J = p.jacobian(x, w)
        if solver is None:                          # the pattern is fixed: faded goals keep zero rows
            solver = NormalSolver(J, p.position[p.free])
        solver.assemble(J)
        g, cost = J.T @ r, float(r @ r)
        floor = 1e-12 * max(solver.diagonal_mean(), 1e-300)
        for _ in range(40):
            lam = mu * np.sqrt(cost) + floor
            solver.factor(lam)
            if solver.backend not in used:
                used.append(solver.backend)
            dy = solver.solve(-g)
            step = _line_search(p, x, w, r, J @ dy, dy, cost, 1 if p.decaying(w) else 3)
            if step is not None:
                alpha, actual, pred, x, known = step
                known = (w, known)                          # the next iteration's residuals, if w stays
                if alpha < 1:                               # the model overshot: trust it less
                    mu *= 2
                else:
                    mu = max(mu / 4, 1e-9) if actual > 0.75 * pred else (mu if actual > 0.25 * pred else 2 * mu)
                dy = alpha * dy
                break
            mu *= 4
        else:
            stalled = True
            continue
        slow = slow + 1 if actual <= 1e-10 * cost or np.max(np.abs(dy), initial=0) <= 1e-14 else 0
        stalled = slow >= 3 and not p.decaying(w)
    return x, it, np.array(history), converged, "+".join(used)


def _line_search(p: Problem, x, w, r, Jdy, dy, cost, tries: int = 3):
    """The Levenberg–Marquardt step ``dy``, or a fraction ``α = 1, 1/2, 1/4`` of it, accepted when
    the cost falls by a fair part of what the linear model predicts for it (no refactorisation
    for the shorter steps).  Returns ``(α, actual, predicted, x, (r, worst))`` or ``None``.
    The solver uses one try while decaying goals act: there a larger damping, not a shorter
    step, spreads the correction (shorter Gauss–Newton steps kink a mesh's outline)."""
    alpha = 1.0
    for _ in range(tries):
        x_try = x.copy()
        x_try[p.free] += alpha * dy * p.size
        r_try, worst_try = p.residuals(x_try, w)
        actual, pred = cost - float(r_try @ r_try), cost - float(np.sum((r + alpha * Jdy) ** 2))
        if actual > 0 and (pred <= 0 or actual > 1e-4 * pred):
            return alpha, actual, pred, x_try, (r_try, worst_try)
        alpha /= 2
    return None
