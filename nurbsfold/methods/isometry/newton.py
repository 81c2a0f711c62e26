"""The ``newton`` backend of :func:`~nurbsfold.methods.isometry.enforcement.solve` (method (a)):
Levenberg–Marquardt on the stacked weighted residuals of a :class:`~.problem.Problem`.

- **Steps.**  ``(JᵀJ + λ(I + c HᵀH)) dy = -Jᵀr`` with the damping ``λ = μ|r|`` (Fan–Yuan: it
  vanishes with the residual, so the convergence stays quadratic where the solution is not
  isolated — rigid motions, the planar twin's free placement) and, on a mesh, how far the step
  bends the sheet in it (``c`` = :data:`FOLD_DAMPING`; ``H``: the turn of the folded hinges'
  angles and, where the sheet is flat, the kink of the step measured on the planar twin, see
  :mod:`~.damping`; a mesh without its twin: the fold angles' Jacobian): a Levenberg–Marquardt
  scaling that makes a step folding or kinking facets dear, not one moving or bending panels as
  a whole.  A mesh along rulings is a mechanism to first order (a vertex moved off its faces
  changes no length at first order), so the plain Gauss–Newton step of a small residual folds
  facets far along those modes: measured on the tripod, the solve then converged to an
  isometric but pleated mesh (facets folding 16° at 1k vertices, 45° and 384 pleats at 10k)
  after a creep of many steps the fold-angle limit cut to 6 % (46 steps at 2.4k vertices, 400
  strips); with the fold angles in the damping 11, 11 and 12 steps, no pleat, facets within 1.2°.  One sparse Cholesky
  factorisation per Jacobian (:mod:`~.sparse_solve`: one symbolic analysis per goal set, the
  pattern being fixed), its solve refined by conjugate gradients to ``η = min(0.1, √r_max)``
  relative (a tiny damping leaves the factor of a nearly singular matrix a few digits short).
  A factor of an *earlier* Jacobian is not reused as a preconditioner: measured on the tripod at
  10k vertices, conjugate gradients need 60 to over 200 steps with it (the soft modes move
  between iterations), dearer than a new factorisation.
- **Line search.**  A step is accepted when the cost falls by a fair part of what the linear model
  predicts; a rejected step raises the damping ``λ`` fourfold (not ``μ``: below the floor
  that leaves ``λ`` where it was for several tries: measured on the tripod at 10k vertices, a
  run of nine rejections, most of which did not move ``λ``) and is re-solved by conjugate
  gradients on the factor of the same Jacobian (one to four steps, no refactorisation).  When
  the decaying goals have faded, ``μ`` starts afresh: the damping they needed is not the settled goals'.
- **Globalisation.**  A step is shortened so that no fold angle of the mesh (the angle between the
  faces at an edge) turns by more than :data:`FOLD_LIMIT` in it: a trust region on the shape that
  lets panels move and turn as a whole, but not the full Gauss–Newton step of a far start, which
  lengthens edges by folding vertex stars nearly flat and through themselves (a crumpled local
  minimum the solve does not leave).  With the fold angles in the damping the limit is a
  safety net that still binds on coarse meshes: at 0.3 rad it keeps the legs' last quads of a
  coarse tripod from folding through (at 0.4 rad and above they do, see the refusal tests), and it
  costs the far start at 1k and 10k vertices no step (11-12; at 0.2 rad 30 at 1k).
"""

from __future__ import annotations

import time

import numpy as np

from .problem import Problem
from .sparse_solve import NormalSolver, pcg

__all__ = ["newton", "FOLD_LIMIT"]

#: the largest change of a fold angle (between the two faces at an edge) in one step, radians
FOLD_LIMIT = 0.3
#: the weight of the bending in the damping: the step solves ``(JᵀJ + λ(I + c HᵀH)) dy = -Jᵀr``
#: with ``H`` the mesh's bending per unit of the size (:meth:`~.problem.Problem.fold_jacobian`)
FOLD_DAMPING = 1e-3
#: conjugate-gradient steps tried on a re-solve before a new factorisation is made instead
CG_STEPS = 12


class _Steps:
    """The Levenberg–Marquardt steps of one solve: one factorisation per Jacobian, its re-solves
    at a larger damping (after a rejected step) by conjugate gradients preconditioned with it,
    and the counts."""

    def __init__(self, p: Problem):
        self.p, self.solver, self.used = p, None, []
        self.J = self.lam = None           # the Jacobian and damping the factor was made for
        self.cg = 0

    def solve(self, J, D, g, lam, eta):
        """``dy`` with ``|(JᵀJ + λ(I + DᵀD)) dy + g| <= η |g|`` (exact when the factor is of this
        λ; ``D`` the damping matrix or ``None``)."""
        if self.solver is None:            # the pattern is fixed: faded goals keep zero rows
            self.solver = NormalSolver(J, self.p.position[self.p.free], damping=D)
        if self.J is not J:
            self.solver.assemble(J, D)
        elif self.lam != lam:
            dy, ok = self._cg(J, D, g, lam, eta)
            if ok:
                return dy
        self.solver.factor(lam)
        self.J, self.lam = J, lam
        if self.solver.backend not in self.used:
            self.used.append(self.solver.backend)
        return self._cg(J, D, g, lam, eta)[0]       # on its own factor: one step and refinement

    def _cg(self, J, D, g, lam, eta):
        if D is None:
            def apply(v):
                return J.T @ (J @ v) + lam * v
        else:
            def apply(v):
                return J.T @ (J @ v) + lam * (v + D.T @ (D @ v))
        dy, steps, ok = pcg(apply, -g, self.solver.solve, eta, CG_STEPS)
        self.cg += steps
        return dy, ok

    @property
    def factorisations(self) -> int:
        return 0 if self.solver is None else self.solver.factorisations


def newton(p: Problem, tol, max_iter, horizon, progress, t0, state):
    x, history, mu, slow = p.x.copy(), [], 1e-3, 0
    it, converged, stalled, known, was_decaying = 0, False, False, None, False
    D = None
    steps = state["steps"] = _Steps(p)
    state["history"] = history
    for it in range(max_iter + 1):
        state.update(x=x, it=it)                  # an accepted state: x is replaced, never changed
        w = p.weights(it, horizon)
        if known is None:                         # the goals at x: residuals and Jacobian values
            known = p.linearised(x)
        r, worst = p.weigh(known[0], w)
        history.append((worst, time.perf_counter() - t0))
        if progress is not None:
            progress(it, worst)
        if worst <= tol and not p.decaying(w):
            converged = True
            break
        if it == max_iter or stalled or not len(p.free):       # every coordinate locked: nothing to move
            break
        if was_decaying and not p.decaying(w):
            mu = 1e-3               # the goals just settled: the damping raised on the way is not theirs
        was_decaying = p.decaying(w)
        J = p.jacobian(x, w, known[1])
        if D is None and FOLD_DAMPING > 0:        # the bending's metric of the start: a scaling
            D = p.fold_jacobian(x, FOLD_DAMPING)  # of the step need not follow the iterate
        g, cost = J.T @ r, float(r @ r)
        floor = 1e-12 * max(float(J.data @ J.data) / max(J.shape[1], 1), 1e-300)   # of the diagonal's mean
        eta = min(0.1, np.sqrt(worst))
        for _ in range(40):
            lam = mu * np.sqrt(cost) + floor
            dy = steps.solve(J, D, g, lam, eta)
            step = _line_search(p, x, w, r, J @ dy, dy, cost, 1 if p.decaying(w) else 3)
            if step is not None:
                alpha, actual, pred, x, known, capped = step    # known: the goals at x
                if alpha < capped:                          # the model overshot: trust it less
                    mu *= 2
                elif actual > 0.75 * pred:
                    mu = max(mu / 4, 1e-9)
                elif actual <= 0.25 * pred:
                    mu *= 2
                dy = alpha * dy
                break
            mu = 4 * lam / np.sqrt(max(cost, 1e-300))       # λ itself fourfold (see the module docstring)
        else:
            stalled = True
            continue
        slow = slow + 1 if actual <= 1e-10 * cost or np.max(np.abs(dy), initial=0) <= 1e-14 else 0
        stalled = slow >= 3 and not p.decaying(w)
    return x, it, np.array(history), converged, "+".join(steps.used)


def _fold_cap(p: Problem, x, dx):
    """The largest ``α <= 1`` with which no hinge of the mesh turns by more than
    :data:`FOLD_LIMIT` (one evaluation of the fold angles at the full step, scaled down), and the
    fold angles at the full step (``None`` without hinges).  The angles at ``x`` are those of the
    last full step taken when ``x`` is its result (``p.fold_angles``)."""
    if p.hinge is None:
        return 1.0, None
    known = p.fold_angles
    before = known[1] if known is not None and known[0] is x else p.hinge.angles(x)
    after = p.hinge.angles(x + dx)
    turn = np.abs(np.mod(after - before + np.pi, 2 * np.pi) - np.pi)
    most = float(np.max(turn, initial=0.0))
    return (min(1.0, FOLD_LIMIT / most) if most > 0 else 1.0), after


def _line_search(p: Problem, x, w, r, Jdy, dy, cost, tries: int = 3):
    """The Levenberg–Marquardt step ``dy``, shortened to the strain limit, or a fraction
    ``α = 1, 1/2, 1/4`` of that, accepted when the cost falls by a fair part of what the linear
    model predicts for it (no refactorisation for the shorter steps).  Returns
    ``(α, actual, predicted, x, the goals at x (:meth:`~.problem.Problem.linearised`), α_cap)``
    or ``None``.  The solver uses one try while
    decaying goals act: there a larger damping, not a shorter step, spreads the correction
    (shorter Gauss–Newton steps kink a mesh's outline)."""
    dx = p.step(dy)
    cap, after = _fold_cap(p, x, dx)
    alpha = cap
    for _ in range(tries):
        x_try = p.settle(x + alpha * dx)
        parts = p.linearised(x_try)            # the Jacobian's values too: the next step's, if accepted
        r_try = p.weigh(parts[0], w)[0]
        actual, pred = cost - float(r_try @ r_try), cost - float(np.sum((r + alpha * Jdy) ** 2))
        if actual > 0 and (pred <= 0 or actual > 1e-4 * pred):
            if alpha == 1.0 and after is not None:
                p.fold_angles = (x_try, after)          # x_try is x + dx (settled: to rounding)
            return alpha, actual, pred, x_try, parts, cap
        alpha /= 2
    return None
