"""Method (a): isometry enforcement on meshes (the paper's method (a)).

:func:`solve` drives a set of :mod:`~nurbsfold.methods.isometry.goals` to zero residual with one of two
backends over the same goals:

- ``"newton"`` (default, :mod:`~nurbsfold.methods.isometry.newton`): Levenberg–Marquardt on the
  stacked weighted residuals, each goal's residuals normalised (lengths by the mesh size), one
  sparse Cholesky factorisation of the normal equations per step
  (:mod:`~nurbsfold.methods.isometry.sparse_solve`; symbolic analysis once per pattern), damping
  ``λ = μ|r|`` (Fan–Yuan) adapted by the gain ratio, a rejected step re-solved on the same factor,
  and on a mesh every step limited to a small turn of each fold angle (far starts).  The damping
  vanishes with the residual, so the convergence is quadratic, also where the solution is not
  isolated (rigid motions, the planar twin's free placement).
- ``"relax"`` (:mod:`~nurbsfold.methods.isometry.relax`): Kangaroo's projective dynamic
  relaxation.  Every residual row proposes the move onto its linearised constraint; a
  coordinate moves by its velocity and ``Σ w·m / Σ w`` on top, and its velocity is damped only
  where the move reverses it; it stops at ``tol``, at its budget (then with its best state and a
  warning) or when the mean squared speed falls below a threshold.  Linear convergence.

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
from .goals import Anchor, EqualLength, Goal, Layout, Length, Planarize, Rod
from .newton import newton
from .problem import Problem, layout_of
from .relax import relax
from .sparse_solve import NormalSolver, serial_blas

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
    factorisations, cg_steps : int
        ``newton``: the sparse Cholesky factorisations made, and the conjugate-gradient steps
        taken with a factor as preconditioner (the cost of the solve is about
        ``factorisations`` times a factorisation plus ``cg_steps`` times two triangular solves).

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
    factorisations: int = 0
    cg_steps: int = 0

    def points(self, frame=None) -> np.ndarray:
        """The solved points of one frame (``"3d"``, ``"2d"``; default the first)."""
        return self.layout.frame(frame).points(self.x).copy()

    def as_dict(self) -> dict:
        """The solver figures for a JSON report: method, iterations, converged, message (the
        warning of a relaxation stopped at its budget), residuals per goal, history."""
        return {"method": self.method, "iterations": self.iterations, "converged": self.converged,
                "message": self.message, "residuals": self.residuals, "history": self.history.tolist()}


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
    x0, layout, size, mesh = layout_of(mesh_or_coordinates)
    t0, state, interrupted = time.perf_counter(), {}, False
    try:
        with serial_blas():                    # vector-sized BLAS calls: threads only cost (see there)
            p = Problem(x0, layout, goals, fix, size, None if mesh is None else mesh.hinges)
            if method == "newton":
                x, it, hist, ok, linear = newton(p, tol, int(max_iter), decay_iterations, progress, t0, state)
            else:
                x, it, hist, ok = relax(p, tol, int(max_iter), decay_iterations, progress, t0, damping, speed_tol,
                                         state)
                linear = ""
    except KeyboardInterrupt:                  # Ctrl-C: the last accepted (relax: best) state is kept
        if "x" not in state:
            raise
        x, it, hist, ok, interrupted = state["x"], state["it"], np.array(state["history"]), False, True
        linear = "+".join(state["steps"].used) if "steps" in state else ""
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
        try:
            out_mesh = mesh.with_vertices(layout.frames["3d"].points(x), None if f2 is None else f2.points(x))
        except InputError as err:              # e.g. two vertices collapsed onto each other
            raise GeometryError(f"{method} solve: the solved mesh is degenerate after {it} iterations "
                                f"(residual {final:.3g}): {err}") from None
    steps = state.get("steps")
    return SolveResult(x, layout, method, it, hist, res, meas, ok, message, out_mesh, p.goals, linear,
                       steps.factorisations if steps else 0, steps.cg if steps else 0)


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
