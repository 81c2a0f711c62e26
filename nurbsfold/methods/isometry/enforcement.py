"""Method (a): isometry enforcement on meshes (the paper's method (a)).

:func:`solve` drives a set of :mod:`~nurbsfold.methods.isometry.goals` to zero residual with one of two
backends over the same goals:

- ``"newton"`` (default): Levenberg–Marquardt on the stacked weighted residuals, each goal's
  residuals normalised (lengths by the mesh size), normal equations factorised by a sparse
  Cholesky (:mod:`~nurbsfold.methods.isometry.sparse_solve`; symbolic analysis once per pattern), damping
  ``λ = μ|r|`` (Fan–Yuan) adapted by the gain ratio.  The damping vanishes with the residual, so the
  convergence is quadratic, also where the solution is not isolated (rigid motions, the planar
  twin's free placement).
- ``"relax"``: Kangaroo's projective dynamic relaxation.  Every residual row proposes the move
  onto its linearised constraint; a coordinate moves by its velocity and ``Σ w·m / Σ w`` on top,
  and its velocity is damped only where the move reverses it; it stops at ``tol``, at its
  budget (then with its best state and a warning) or when the mean squared speed falls below a
  threshold.  Linear convergence.

The steps of method (a): :func:`flatten` makes the planar twin of a folded mesh, :func:`equalize` moves
the folded mesh (or both) until every edge equals its twin.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.meshes.fold_mesh import FoldMesh
>>> th, z = np.meshgrid(np.linspace(0, 2, 7), [0.0, 1.0, 2.0], indexing="ij")   # a cylinder strip
>>> v3 = np.stack([np.cos(th), np.sin(th), z], -1).reshape(-1, 3)
>>> quads = [[3 * i + j, 3 * i + 3 + j, 3 * i + 4 + j, 3 * i + 1 + j] for i in range(6) for j in range(2)]
>>> mesh = flatten(FoldMesh(v3, quads)).mesh                    # the planar twin, by LSCM + Newton
>>> bumped = mesh.with_vertices(v3 + 0.01 * np.sin(np.arange(63.0)).reshape(21, 3))
>>> res = equalize(bumped, anchors=[0])                         # back to an isometry of the twin
>>> res.converged, res.iterations < 10, res.residuals["equallength"] < 1e-10
(True, True, True)
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ...errors import GeometryError, InputError, SolveWarning
from ...meshes.fold_mesh import FoldMesh, conformal_map
from .goals import Anchor, EqualLength, Frame, Goal, Layout, Length, Planarize, Rod
from .sparse_solve import NormalSolver

__all__ = ["solve", "SolveResult", "flatten", "equalize"]


@dataclass
class SolveResult:
    """The outcome of :func:`solve`.

    Attributes
    ----------
    x : ndarray
        The final flat coordinate vector; :meth:`points` reshapes one frame.
    iterations : int
        Iterations done (Newton steps or relaxation sweeps).
    history : ndarray, shape (iterations + 1, 2)
        Per iteration: the largest relative residual of the goals then acting, and the elapsed
        seconds (``relax`` adds a last row for the returned coordinates, which it moved after
        evaluating them).
    residuals : dict
        Per goal (by name): the largest relative residual left in the objective at the end; a goal
        whose weight decayed to zero (a :class:`Rod`) leaves none, so it reports 0.
    measures : dict
        Per goal: the largest relative residual of its geometry, also for decayed goals (for a Rod,
        its remaining turning).
    converged : bool
        Whether every acting goal is within ``tol``.
    mesh : FoldMesh or None
        For a mesh input: the mesh with the solved coordinates.
    linear_solver : str
        ``newton``: the backend(s) of :class:`~nurbsfold.methods.isometry.sparse_solve.NormalSolver`
        that factorised the normal equations (``"cholmod"``, ``"superlu"``;
        joined by ``+`` after a fallback).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import Anchor, Length, solve
    >>> tri = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0]])
    >>> res = solve(tri, [Length([[0, 1], [1, 2], [0, 2]], target=1.0), Anchor([0])])
    >>> res.converged, res.method, res.message, sorted(res.residuals)
    (True, 'newton', 'converged', ['anchor', 'length'])
    >>> res.history.shape == (res.iterations + 1, 2), bool(res.history[-1, 0] < 1e-10)   # residual, time
    (True, True)
    >>> p = res.points()                               # the solved triangle: equilateral, vertex 0 held
    >>> np.round(np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1), 9).tolist(), p[0].tolist()
    ([1.0, 1.0, 1.0], [0.0, 0.0, 0.0])
    """

    x: np.ndarray
    layout: Layout
    method: str
    iterations: int
    history: np.ndarray
    residuals: dict
    measures: dict
    converged: bool
    message: str = ""
    mesh: FoldMesh | None = None
    goals: list = field(default_factory=list, repr=False)
    linear_solver: str = ""

    def points(self, frame=None) -> np.ndarray:
        """The solved points of one frame (``"3d"``, ``"2d"``; default the first)."""
        return self.layout.frame(frame).points(self.x).copy()

    def as_dict(self) -> dict:
        """The solver figures for a JSON report: method, iterations, converged, message (the
        warning of a relaxation stopped at its budget), residuals per goal, history."""
        return {"method": self.method, "iterations": self.iterations, "converged": self.converged,
                "message": self.message, "residuals": self.residuals, "history": self.history.tolist()}


def _layout(data) -> tuple[np.ndarray, Layout, float, FoldMesh | None]:
    if isinstance(data, FoldMesh):
        n = data.n_vertices
        frames = {"3d": Frame(0, 3, n)}
        parts = [data.vertices3d.ravel()]
        if data.vertices2d is not None:
            frames["2d"] = Frame(3 * n, 2, n)
            parts.append(data.vertices2d.ravel())
        return np.concatenate(parts), Layout(frames), data.size, data
    arr = np.array(data, dtype=float)
    if arr.ndim != 2 or arr.shape[1] not in (2, 3) or not np.all(np.isfinite(arr)):
        raise InputError(f"coordinates: expected a FoldMesh or a finite (n, 2) or (n, 3) array, got shape {arr.shape}")
    size = float(np.linalg.norm(arr.max(0) - arr.min(0))) if len(arr) else 0.0
    frame = Frame(0, arr.shape[1], len(arr))
    return arr.ravel(), Layout({f"{arr.shape[1]}d": frame}), size or 1.0, None


class _Problem:
    """Goals bound to a layout, hard locks applied, the free coordinates and the scaling."""

    def __init__(self, x0, layout, goals, fix, size):
        self.layout, self.size, self.goals = layout, size, list(goals)
        if not self.goals or not all(isinstance(g, Goal) for g in self.goals):
            raise InputError("goals: expected a non-empty list of Goal instances")
        seen: dict[str, int] = {}
        for g in self.goals:
            seen[g.name] = seen.get(g.name, 0) + 1
            if seen[g.name] > 1:
                g.name = f"{g.name}#{seen[g.name]}"
        self.x = x0.copy()
        fixed = np.zeros(len(x0), bool)
        for name in [fix] if isinstance(fix, str) else (fix or []):
            f = layout.frame(name)
            fixed[f.offset:f.offset + f.dim * f.count] = True
        for g in self.goals:
            g.bind(layout, x0)
            lock = g.fixed()
            if lock is not None:
                self.x[lock[0]] = lock[1]
                fixed[lock[0]] = True
        self.fixed = fixed
        self.locked = np.zeros(len(x0), bool)
        for g in self.goals:
            if g.fixed() is not None:
                self.locked[g.fixed()[0]] = True
        self.free = np.flatnonzero(~fixed)
        self.colmap = np.full(len(x0), -1, np.int64)
        self.colmap[self.free] = np.arange(len(self.free))
        # a point per coordinate (for the fill-reducing order): its vertex in the first frame
        first = next(iter(layout.frames.values()))
        self.position = np.zeros((len(x0), 3))
        for f in layout.frames.values():
            pts = (first if f.count == first.count else f).points(x0)
            pts = np.pad(pts, ((0, 0), (0, 3 - pts.shape[1])))
            self.position[f.offset:f.offset + f.dim * f.count] = np.repeat(pts, f.dim, axis=0)
        self.soft = [g for g in self.goals if g.fixed() is None]
        self.scale = [size if g.units == "length" else 1.0 for g in self.soft]
        self._jac = None

    def weights(self, it, horizon):
        return [g.weight_at(it, horizon) for g in self.soft]

    def decaying(self, weights) -> bool:
        return any(g.decay and w > 0 for g, w in zip(self.soft, weights))

    def residuals(self, x, weights):
        """Stacked weighted normalised residuals and the largest relative residual."""
        parts, worst = [], 0.0
        for g, w, s in zip(self.soft, weights, self.scale):       # a faded goal keeps its rows (zero):
            r = np.asarray(g.residuals(x), float) / s              # one pattern, one analysis per solve
            parts.append(np.sqrt(w) * r)
            if w > 0:
                worst = max(worst, float(np.max(np.abs(r), initial=0.0)))
        return (np.concatenate(parts) if parts else np.zeros(0)), worst

    def jacobian(self, x, weights):
        """The stacked weighted Jacobian over the free coordinates, CSR; the conversion is
        cached while the goals' patterns repeat."""
        rows, cols, vals, m = [], [], [], 0
        for g, w, s in zip(self.soft, weights, self.scale):
            J = g.jacobian(x).tocoo()
            if J.shape[1] != len(x):
                raise InputError(f"{g.name}: jacobian has {J.shape[1]} columns, expected {len(x)}")
            rows.append(J.row + m)
            cols.append(J.col)
            vals.append(J.data * (np.sqrt(w) * self.size / s))
            m += J.shape[0]
        rows, cols, vals = (np.concatenate(a) for a in (rows, cols, vals))
        nf, c = len(self.free), self._jac
        if c is None or c[0] != m or not (np.array_equal(c[1], rows) and np.array_equal(c[2], cols)):
            keep = self.colmap[cols] >= 0
            key, where = np.unique(rows[keep].astype(np.int64) * nf + self.colmap[cols[keep]], return_inverse=True)
            indptr = np.searchsorted(key // max(nf, 1), np.arange(m + 1))
            c = self._jac = (m, rows, cols, keep, where, key % max(nf, 1), indptr)
        data = np.bincount(c[4], vals[c[3]], minlength=len(c[5]))
        return sp.csr_matrix((data, c[5].copy(), c[6].copy()), shape=(m, nf))

    def report(self, x, weights):
        res, meas = {}, {}
        for g, w, s in zip(self.soft, weights, self.scale):
            m = float(np.max(np.abs(g.residuals(x)), initial=0.0)) / s
            meas[g.name], res[g.name] = m, (m if w > 0 else 0.0)
        for g in self.goals:
            if g.fixed() is not None:
                m = float(np.max(np.abs(g.residuals(x)), initial=0.0)) / self.size
                meas[g.name] = res[g.name] = m
        return res, meas

    def stall_message(self, x, weights, tol, method, it, budget) -> str:
        res, _ = self.report(x, weights)
        worst = max(res.values())
        stop = ("stopped at its budget" if method == "relax" and it >= budget else "stalled")
        lines = [f"{method} solve {stop} at max relative residual {worst:.3g} (tol {tol:g}) after {it} iterations;"
                 " largest residuals:"]
        for g, s in sorted(zip(self.soft, self.scale), key=lambda gs: -res[gs[0].name])[:3]:
            if res[g.name] <= tol:
                continue
            r = np.abs(g.residuals(x)) / s
            rows = np.argsort(-r)[:3]
            where = []
            J = g.jacobian(x).tocsr()
            for row, loc in zip(rows, g.locate(rows)):
                locked = [self._vertex(c) for c in J.indices[J.indptr[row]:J.indptr[row + 1]] if self.locked[c]]
                tag = f" [locked: {', '.join(sorted(set(locked)))}]" if locked else ""
                where.append(f"{loc} {r[row]:.3g}{tag}")
            lines.append(f"{g.name}: " + "; ".join(where))
        return " ".join(lines)

    def _vertex(self, col) -> str:
        for name, f in self.layout.frames.items():
            if f.offset <= col < f.offset + f.dim * f.count:
                return f"{name} vertex {(col - f.offset) // f.dim}"
        return f"coordinate {col}"


def _newton(p: _Problem, tol, max_iter, horizon, progress, t0, state):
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


def _line_search(p: _Problem, x, w, r, Jdy, dy, cost, tries: int = 3):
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


class _Projections:
    """Kangaroo's moves of one goal: every residual row's projection ``-r g / |g|²`` onto its
    linearised constraint, summed per free coordinate.  The Jacobian's pattern is read once; per
    sweep only its values (:meth:`~nurbsfold.methods.goals.Goal.jacobian_values`) are computed."""

    def __init__(self, goal, p: _Problem, x):
        self.goal, self.nf, self.colmap = goal, len(p.free), p.colmap
        self.fast = goal.jacobian_values(x) is not None
        if self.fast:
            rows, cols, _ = goal.pattern(x)
            self._bind(rows, cols)

    def _bind(self, rows, cols):
        self.rows, c = rows, self.colmap[cols]
        self.keep = np.flatnonzero(c >= 0)
        self.c = c[self.keep]
        self.count = np.bincount(self.c, minlength=self.nf).astype(float)

    def moves(self, x, r):
        """``(Σ moves, Σ counts)`` per free coordinate."""
        if self.fast:
            vals = self.goal.jacobian_values(x)
        else:                                               # a goal of one's own: its sparse Jacobian
            J = self.goal.jacobian(x).tocoo()
            self._bind(J.row, J.col)
            vals = J.data
        g2 = np.bincount(self.rows, vals * vals, minlength=len(r))
        move = (-r / np.where(g2 > 0, g2, 1.0))[self.rows] * vals
        return np.bincount(self.c, move[self.keep], minlength=self.nf), self.count


def _relax(p: _Problem, tol, max_iter, horizon, progress, t0, damping, speed_tol, state):
    """Kangaroo's update: the momentum step, the mean of the goals' projections on top, and the
    velocity damped only in the coordinates where the new move reverses it.  Returns the best
    state met once the decaying goals have faded."""
    x, nf, history = p.x.copy(), len(p.free), []
    v = np.zeros(nf)
    goals = [_Projections(g, p, x) for g in p.soft]
    best, it, converged, gained = (np.inf, x.copy()), 0, False, 0
    state["history"] = history
    for it in range(max_iter + 1):
        state.update(x=best[1] if np.isfinite(best[0]) else x, it=it)     # x is a fresh copy each sweep
        w = p.weights(it, horizon)
        xp = x.copy()
        xp[p.free] += v                                    # the momentum step
        sum_wm, sum_w, worst = np.zeros(nf), np.zeros(nf), 0.0
        for proj, wg, s in zip(goals, w, p.scale):
            if wg <= 0:
                continue
            r = np.asarray(proj.goal.residuals(xp), float)
            worst = max(worst, float(np.max(np.abs(r), initial=0.0)) / s)
            m, count = proj.moves(xp, r)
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
        x[p.free] += delta
        if settled and it - gained > 100 and np.mean(v ** 2) / p.size ** 2 < speed_tol:   # at rest, no gain
            break
    if not converged and np.isfinite(best[0]):
        x = best[1]
    elif converged:
        x = xp
    return x, it, np.array(history), converged


def solve(mesh_or_coordinates, goals, method: str = "newton", *, tol: float = 1e-10, max_iter: int | None = None,
          progress=None, fix=None, check: bool = True, decay_iterations: int | None = None,
          damping: float = 0.9, speed_tol: float = 1e-24) -> SolveResult:
    """Drive ``goals`` to zero residual.

    Parameters
    ----------
    mesh_or_coordinates : FoldMesh or (n, 2) / (n, 3) array
        A mesh gives frames ``"3d"`` (and ``"2d"`` if it has its planar twin); an array one frame.
    goals : list of Goal
    method : {"newton", "relax"}
    tol : float
        Converged when every acting goal's largest residual is ≤ ``tol`` (lengths relative to the
        mesh size: the 3D bounding-box diagonal).
    max_iter : int, optional
        Default 100 (newton) or 20000 (relax).
    progress : callable, optional
        Called as ``progress(iteration, max_residual)`` every iteration.  A ``KeyboardInterrupt``
        (Ctrl-C, or raised by ``progress``) ends the solve with its last accepted state (``relax``:
        its best) and a :class:`~nurbsfold.errors.SolveWarning`; ``converged`` is ``False``.
    fix : str or list of str, optional
        Frames held still (``fix="2d"``: move only the folded mesh).
    check : bool
        Raise :class:`GeometryError` when the solve stalls above ``tol``; but ``relax`` stopped
        by its budget ``max_iter`` above ``tol`` warns (:class:`~nurbsfold.errors.SolveWarning`)
        and returns its best state.  ``False``: return the result with
        ``converged=False``, silently.
    decay_iterations : int, optional
        Over how many iterations decaying goals fade out; default 8 (newton), 400 or
        ``max_iter // 4`` if less (relax).
    damping, speed_tol : float
        ``relax`` only: the fraction of a coordinate's velocity kept when its new move reverses
        it (Kangaroo's rule: no damping otherwise), and the mean squared speed (relative to the
        size squared) below which it stops as stalled, once its residual has not fallen for 100
        sweeps.

    Returns
    -------
    SolveResult

    Raises
    ------
    GeometryError
        If ``check`` and the solve stalls above ``tol``: names the goals with the largest residuals
        and where (edges, vertices, and which of them are locked).
    InputError
        On a malformed goal (index out of range, wrong Jacobian shape) or argument.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold.methods.isometry.goals import Anchor, Length
    >>> tri = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0]])
    >>> res = solve(tri, [Length([[0, 1], [1, 2], [0, 2]], target=1.0), Anchor([0])])
    >>> res.converged, bool(np.allclose(np.linalg.norm(res.points()[1] - res.points()[2]), 1.0))
    (True, True)
    """
    if method not in ("newton", "relax"):
        raise InputError(f"method: expected 'newton' or 'relax', got {method!r}")
    if not (tol > 0 and np.isfinite(tol)):
        raise InputError(f"tol: expected a positive number, got {tol}")
    if max_iter is None:
        max_iter = 100 if method == "newton" else 20000
    if decay_iterations is None:
        decay_iterations = 8 if method == "newton" else max(min(400, max_iter // 4), 1)
    if not 0 <= damping < 1:
        raise InputError(f"damping: expected a number in [0, 1), got {damping}")
    x0, layout, size, mesh = _layout(mesh_or_coordinates)
    p = _Problem(x0, layout, goals, fix, size)
    t0, state, interrupted = time.perf_counter(), {}, False
    try:
        if method == "newton":
            x, it, hist, ok, linear = _newton(p, tol, int(max_iter), decay_iterations, progress, t0, state)
        else:
            x, it, hist, ok = _relax(p, tol, int(max_iter), decay_iterations, progress, t0, damping, speed_tol,
                                     state)
            linear = ""
    except KeyboardInterrupt:                  # Ctrl-C: the last accepted (relax: best) state is kept
        if "x" not in state:
            raise
        x, it, hist, ok, linear, interrupted = state["x"], state["it"], np.array(state["history"]), False, "", True
        hist = hist[:it + 1] if len(hist) else np.zeros((0, 2))
    w = p.weights(it, decay_iterations)
    final = p.residuals(x, w)[1]
    if not ok and final <= tol and not p.decaying(w):      # relax: settled on the manifold
        ok = True
    if not len(hist) or final != hist[-1, 0]:
        hist = np.vstack([hist, [final, time.perf_counter() - t0]])
    res, meas = p.report(x, w)
    message = "converged" if ok else p.stall_message(x, w, tol, method, it, max_iter)
    if interrupted:
        message = message.replace(" stalled ", " interrupted ", 1)
    if not ok and check:
        if not interrupted and (method != "relax" or not np.isfinite(final) or it < max_iter):   # stalled
            raise GeometryError(message)
        warnings.warn(message + " (returned its best state)", SolveWarning, stacklevel=2)
    out_mesh = None
    if mesh is not None:
        f2 = layout.frames.get("2d")
        out_mesh = mesh.with_vertices(layout.frames["3d"].points(x), None if f2 is None else f2.points(x))
    return SolveResult(x, layout, method, it, hist, res, meas, ok, message, out_mesh, p.goals, linear)


def flatten(mesh: FoldMesh, *, method: str = "newton", unfold: bool = False, tol: float = 1e-10,
            max_iter: int | None = None, progress=None, strict: bool = False):
    """The planar twin of a folded mesh: every bracing edge (edges and quad diagonals) of the
    twin as long as in 3D, solved in 2D coordinates.

    The start is a least-squares conformal map (exact up to a similarity for a developable mesh,
    scaled to the 3D edge lengths), or with ``unfold=True`` the mesh unfolded in 3D by
    :class:`~nurbsfold.methods.isometry.goals.Hinge` goals → 0 with the lengths kept, then laid in its
    plane.  The 2D :class:`Length` goals are elastic: a non-developable mesh gets the
    least-squares twin, ``converged=False`` and its residuals (``strict=True`` raises instead).

    Returns
    -------
    SolveResult
        ``.mesh`` is ``mesh`` with ``vertices2d`` set.

    Examples
    --------
    >>> import numpy as np
    >>> m = FoldMesh([[0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 1], [0, 2, 0], [1, 2, 0]],
    ...              [[0, 1, 2, 3], [3, 2, 5, 4]])                  # two planar quads, a fold
    >>> twin = flatten(m).mesh.vertices2d
    >>> round(float(np.linalg.norm(twin[4] - twin[0])), 12)           # 1 + sqrt(2) + ... unfolded
    2.828427124746
    """
    if connected_components(_adjacency(mesh), directed=False)[0] != 1:
        raise InputError("flatten: the mesh is not connected; flatten each component on its own")
    edges = mesh.bracing_edges
    lengths = np.linalg.norm(mesh.vertices3d[edges[:, 0]] - mesh.vertices3d[edges[:, 1]], axis=1)
    if unfold:
        from .goals import Hinge
        goals3 = [Length(edges, target=lengths), Hinge(mesh.hinges, 0.0)]
        if len(mesh.quads):
            goals3.append(Planarize(mesh.quads))
        v3 = solve(mesh.vertices3d, goals3, tol=tol, max_iter=200, check=False).points()
        c = v3 - v3.mean(0)
        start = c @ np.linalg.svd(c, full_matrices=False)[2][:2].T
    else:
        tris = np.concatenate([mesh.triangles, mesh.quads[:, [0, 1, 2]], mesh.quads[:, [0, 2, 3]]])
        start = conformal_map(mesh.vertices3d, tris, NormalSolver)
    l2 = np.linalg.norm(start[edges[:, 0]] - start[edges[:, 1]], axis=1)
    start = start * (lengths @ l2) / (l2 @ l2)
    tri = np.concatenate([mesh.triangles, mesh.quads[:, :3]])
    a, b, c = (start[tri[:, k]] for k in range(3))
    if np.sum((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) < 0:
        start[:, 1] *= -1                                   # keep the faces counter-clockwise
    res = solve(start, [Length(edges, target=lengths)], method, tol=tol, max_iter=max_iter,
                progress=progress, check=strict)
    res.mesh = FoldMesh(mesh.vertices3d, mesh.faces, res.points())
    return res


def _adjacency(mesh: FoldMesh):
    e, n = mesh.edges, mesh.n_vertices
    return sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))


def equalize(mesh: FoldMesh, anchors=None, rods=None, *, joint: bool = False, planarize: bool | None = None,
             method: str = "newton", tol: float = 1e-10, max_iter: int | None = None, progress=None,
             check: bool = True, **options) -> SolveResult:
    """Make the folded mesh isometric to its planar twin.

    Goals: :class:`EqualLength` on every bracing edge (edges and one diagonal per quad),
    :class:`Anchor` on ``anchors`` (3D vertex indices, locked exactly where they are),
    :class:`Rod` on ``rods`` (vertex polylines, decayed to zero: they keep creases smooth on the
    way), :class:`Planarize` on the quads (default: when there are quads).  Four edges, a diagonal
    and planarity fix a quad's shape: an isometry of every face.

    ``joint=False`` (default) keeps the planar twin still and moves the folded mesh: the flat
    pattern is what gets cut, so it stays as the user approved it.  ``joint=True`` solves both
    frames together (the twin moves too, where it is free: rigid motions and any edge mismatch
    split between the two), for a guessed 3D mesh that is not yet developable.

    Returns
    -------
    SolveResult
        ``.mesh`` has the solved coordinates.  ``**options`` go to :func:`solve`.

    Examples
    --------
    A strip of a cylinder, flattened, then pushed off its twin and equalized back:

    >>> import numpy as np
    >>> from nurbsfold import FoldMesh, equalize, flatten
    >>> th, z = np.meshgrid(np.linspace(0, 2, 7), [0.0, 1.0, 2.0], indexing="ij")
    >>> v3 = np.stack([np.cos(th), np.sin(th), z], -1).reshape(-1, 3)
    >>> quads = [[3 * i + j, 3 * i + 3 + j, 3 * i + 4 + j, 3 * i + 1 + j] for i in range(6) for j in range(2)]
    >>> mesh = flatten(FoldMesh(v3, quads)).mesh
    >>> bumped = mesh.with_vertices(v3 + 0.01 * np.sin(np.arange(63.0)).reshape(21, 3))
    >>> res = equalize(bumped, anchors=[0])            # the twin stays, the 3D mesh moves
    >>> res.converged, sorted(res.residuals), res.residuals["equallength"] < 1e-10
    (True, ['anchor', 'equallength', 'planarize'], True)
    >>> bool(np.array_equal(res.mesh.vertices2d, mesh.vertices2d)), bool(np.allclose(res.mesh.vertices3d[0], bumped.vertices3d[0]))
    (True, True)
    """
    if mesh.vertices2d is None:
        raise InputError("equalize: the mesh has no planar twin (vertices2d); make one with flatten()")
    goals: list[Goal] = [EqualLength(mesh.bracing_edges)]
    if anchors is not None and len(np.atleast_1d(anchors)):
        goals.append(Anchor(anchors))
    if rods:
        goals.append(Rod(rods))
    if planarize or (planarize is None and len(mesh.quads)):
        goals.append(Planarize(mesh.quads))
    return solve(mesh, goals, method, tol=tol, max_iter=max_iter, progress=progress,
                 fix=None if joint else "2d", check=check, **options)
