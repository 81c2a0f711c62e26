"""The problem both backends of :func:`~nurbsfold.methods.isometry.enforcement.solve` work on
(method (a), the paper's section 2(a)): the goals bound to a layout of frames, the hard locks
applied, the free coordinates, the scaling of each goal's residuals, and the stacked weighted
residuals and Jacobian.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.methods.isometry.goals import Anchor, Length
>>> x0, layout, size, _ = layout_of(np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0]]))
>>> p = Problem(x0, layout, [Length([[0, 1], [1, 2], [0, 2]], target=1.0), Anchor([0])], None, size)
>>> len(p.free), p.jacobian(p.x, p.weights(0, 1)).shape     # vertex 0 locked: 6 free coordinates
(6, (3, 6))
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ...errors import InputError
from ...meshes.fold_mesh import FoldMesh
from .frames import Frame, Layout
from .damping import TwinBending
from .goals import Goal, Hinge
from .sparse_solve import group

__all__ = ["Problem", "layout_of"]


def layout_of(data) -> tuple[np.ndarray, Layout, float, FoldMesh | None]:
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


class Problem:
    """Goals bound to a layout, hard locks applied, the free coordinates and the scaling."""

    def __init__(self, x0, layout, goals, fix, size, hinges=None):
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
        self.locked = np.zeros(len(x0), bool)
        for g in self.goals:
            if g.fixed() is not None:
                self.locked[g.fixed()[0]] = True
        # coordinates that follow others linearly (x_c = (1 - t) x_a + t x_b: exact constraints
        # eliminated from the unknowns), then no longer free
        parts = [g.eliminate(~fixed) for g in self.goals if hasattr(g, "eliminate")]
        parts = [q for q in parts if q is not None and len(q[0])]
        self.dependent = None
        if parts:
            c, a, b, t = (np.concatenate(v) for v in zip(*parts))
            fixed[c] = True
            self.dependent = (c, a, b, t)
            self.x = self.settle(self.x)
        self.fixed = fixed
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
        # the rows the newton solve stacks: the soft goals, with rows implied by eliminated
        # coordinates merged (see StraightRulings.merged), and each row's largest residual per
        # unit of it (None: the row's own)
        self.rows = list(self.soft)
        if self.dependent is not None:
            for g in self.goals:
                if hasattr(g, "merged"):
                    self.rows = [g.merged(q) for q in self.rows]
            for q in self.rows:
                if q not in self.soft:
                    q.bind(layout, x0)
        self._report = [getattr(q, "report", None) for q in self.rows]
        self._jac = self._fold = None
        # the mesh's hinges in the first (3D) frame: the newton step's fold-angle limit, and
        # the scaling of its step (the bending measured on the planar twin where there is one)
        self.hinge = self.bending = None
        if hinges is not None and len(hinges) and first.dim == 3:
            self.hinge = Hinge(hinges)
            self.hinge.bind(layout, x0)
            twin = layout.frames.get("2d")
            if twin is not None and twin.count == first.count and first is layout.frames.get("3d"):
                self.bending = TwinBending(hinges)
                self.bending.bind(layout, x0)
        self.fold_angles = None        # (x, the fold angles at x), kept by the newton line search

    def settle(self, x):
        """``x`` with every dependent coordinate set from the ones it follows (in place)."""
        if self.dependent is not None:
            c, a, b, t = self.dependent
            x[c] = (1 - t) * x[a] + t * x[b]
        return x

    def step(self, dy):
        """The change of the full coordinate vector for a step ``dy`` of the free coordinates
        (relative to the size, as the newton step is)."""
        dx = np.zeros(len(self.x))
        dx[self.free] = dy * self.size
        return self.settle(dx)

    def spread(self, cols):
        """Where entries in the full coordinates ``cols`` go among the free ones:
        ``(entry, free column, coefficient)`` (a locked coordinate goes nowhere; a dependent one
        to the free coordinates it follows, with their weights)."""
        cols = np.ravel(cols)
        direct = self.colmap[cols]
        which, to, coef = [np.flatnonzero(direct >= 0)], [direct[direct >= 0]], [np.ones(int(np.sum(direct >= 0)))]
        if self.dependent is not None:
            c, a, b, t = self.dependent
            slot = np.full(len(self.x), -1, np.int64)
            slot[c] = np.arange(len(c))
            k = np.flatnonzero(slot[cols] >= 0)
            d = slot[cols[k]]
            for src, weight in ((a, 1 - t), (b, t)):
                f = self.colmap[src[d]]
                keep = f >= 0
                which.append(k[keep]), to.append(f[keep]), coef.append(weight[d][keep])
        return tuple(np.concatenate(v) for v in (which, to, coef))

    def weights(self, it, horizon):
        return [g.weight_at(it, horizon) for g in self.soft]

    def decaying(self, weights) -> bool:
        return any(g.decay and w > 0 for g, w in zip(self.soft, weights))

    def residuals(self, x, weights):
        """Stacked weighted normalised residuals and the largest relative residual."""
        return self.weigh(self.normalised(x), weights)

    def normalised(self, x):
        """Every soft goal's residuals at ``x`` over its scale, unweighted (:meth:`weigh` them:
        the newton solve keeps them for the next iteration, whose weights may differ)."""
        return [np.asarray(g.residuals(x), float) / s for g, s in zip(self.rows, self.scale)]

    def linearised(self, x):
        """:meth:`normalised` residuals at ``x`` and, computed with them in one pass, the rows'
        Jacobian values for :meth:`jacobian` (``None`` where a goal gives a sparse matrix): the
        newton line search evaluates the goals at a trial point once, and an accepted point's
        Jacobian is then only stacked."""
        if self._jac is None:
            self._jac = _Stack(self, self.rows)
        if not self._jac.fast:
            return self.normalised(x), None
        parts, values = [], []
        for g, s in zip(self.rows, self.scale):
            r, v = g.linearised(x)
            parts.append(np.asarray(r, float) / s)
            values.append(v)
        return parts, values

    def weigh(self, parts, weights):
        """:meth:`residuals` from the goals' :meth:`normalised` residuals."""
        out, worst = [], 0.0
        for r, w, unit in zip(parts, weights, self._report):     # a faded goal keeps its rows (zero):
            out.append(np.sqrt(w) * r)                            # one pattern, one analysis per solve
            if w > 0:
                worst = max(worst, float(np.max(np.abs(r) if unit is None else np.abs(r) * unit, initial=0.0)))
        return (np.concatenate(out) if out else np.zeros(0)), worst

    def jacobian(self, x, weights, values=None):
        """The stacked weighted Jacobian over the free coordinates, CSR (see :class:`_Stack`;
        ``values``: the rows' Jacobian values at ``x`` from :meth:`linearised`)."""
        if self._jac is None:
            self._jac = _Stack(self, self.rows)
        return self._jac(x, weights, self.scale, values)

    def fold_jacobian(self, x, weight: float = 1.0):
        """The Jacobian of the mesh's fold angles over the free coordinates, CSR, times
        ``√weight`` (its rows in radians per unit of the free coordinates relative to the size:
        the units of the newton step); ``None`` without hinges."""
        if self.hinge is None:
            return None
        if self._fold is None:
            self._fold = _Stack(self, [self.hinge if self.bending is None else self.bending])
        return self._fold(x, [weight], [1.0])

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


class _Stack:
    """The stacked weighted Jacobian of some goals over the free coordinates of a
    :class:`Problem`, CSR.  Goals with a fixed pattern (:meth:`~.goals.Goal.jacobian_values`) give
    only their values: the map of the entries into the CSR arrays is made once; others give a
    sparse matrix, and the map is cached while their patterns repeat."""

    def __init__(self, p: Problem, goals):
        self.p, self.goals, self.map = p, goals, None
        self.fast = all(type(g).jacobian is Goal.jacobian and type(g).jacobian_values is not Goal.jacobian_values
                        for g in goals)

    def __call__(self, x, weights, scales, values=None):
        p = self.p
        rows, cols, vals, m = [], [], [], 0
        for k, (g, w, s) in enumerate(zip(self.goals, weights, scales)):
            if self.fast:
                r, c, shape = g.pattern(x)
                v = np.asarray(g.jacobian_values(x) if values is None else values[k], float).ravel()
                r, c = (None, None) if self.map is not None else (np.ravel(r), np.ravel(c))
            else:
                J = g.jacobian(x).tocoo()
                r, c, v, shape = J.row, J.col, J.data, J.shape
            if shape[1] != len(x):
                raise InputError(f"{g.name}: jacobian has {shape[1]} columns, expected {len(x)}")
            if r is not None:
                rows.append(r + m)
                cols.append(c)
            vals.append(v * (np.sqrt(w) * p.size / s))
            m += shape[0]
        vals = np.concatenate(vals)
        nf, c = len(p.free), self.map
        if rows:
            rows, cols = np.concatenate(rows), np.concatenate(cols)
        if c is None or (not self.fast and (c[0] != m or not (np.array_equal(c[1], rows) and np.array_equal(c[2], cols)))):
            which, to, coef = p.spread(cols)
            key, _, order, first = group(rows[which].astype(np.int64) * nf + to, m * nf)
            indptr = np.searchsorted(key // max(nf, 1), np.arange(m + 1))
            # the entries' map as a sparse matrix (entry of J <- goal's entries, with the
            # weights of the coordinates followed): one product a Jacobian, twice as fast as a
            # gather and a bincount
            spread = sp.csr_matrix((coef[order], which[order], first), shape=(len(key), len(vals)))
            c = self.map = (m, rows, cols, spread, key % max(nf, 1), indptr)
        data = c[3] @ vals
        J = sp.csr_matrix((data, c[4], c[5]), shape=(m, nf), copy=False)     # shares the fixed
        J.has_sorted_indices = J.has_canonical_format = True                 # pattern: read only
        return J
