"""Goals for isometry enforcement (method (a), the paper's method (a)), in the manner of Kangaroo.

A goal is a vector of residuals over a flat coordinate vector ``x``, with its sparse Jacobian,
a weight and a name.  Both backends of :func:`~nurbsfold.methods.isometry.enforcement.solve` use only these:
``newton`` stacks the weighted residuals into one Levenberg–Marquardt system; ``relax`` turns
every residual row into Kangaroo's per-vertex moves, the projection onto its linearised
constraint, ``-r g / |g|²`` (for a :class:`Length` this moves both ends by half the defect along
the edge, exactly Kangaroo's move).

Frames.  ``x`` stacks one or two point sets, the *frames* of a :class:`Layout`: for a
:class:`~nurbsfold.meshes.fold_mesh.FoldMesh` the folded ``"3d"`` vertices then the planar twin's ``"2d"``
vertices; for an ``(n, d)`` array, that array (frame ``"3d"`` or ``"2d"`` by ``d``).  A goal acts on
``frame`` (``None``: the layout's first frame).  **The planar twin lives in 2D coordinates**, so it is
planar by construction and needs no OnPlane goal (one goal and n unknowns fewer, and no
out-of-plane drift to damp); :class:`OnPlane` remains for 3D work such as unfolding by hinges.

Writing a goal.  Subclass :class:`Goal`, set ``units`` (``"length"``: residuals are lengths and are
compared with ``tol`` relative to the mesh size; ``"angle"``: dimensionless), implement
``residuals(x) -> (k,)`` and ``jacobian(x) -> scipy.sparse (k, len(x))`` (list every coordinate a
row depends on, zeros included: ``relax`` counts the weight of a move per listed coordinate), and
optionally ``bind`` (to read the layout or the start coordinates) and ``locate`` (for error
messages).  ``self.points(x)`` and ``self.cols(vertices)`` map vertex indices of the goal's frame
to the vector.

Examples
--------
>>> import numpy as np
>>> from nurbsfold.methods.isometry.enforcement import solve
>>> class Spacing(Goal):                      # a user goal: x-coordinates one unit apart
...     units = "length"
...     def residuals(self, x):
...         p = self.points(x)
...         return p[1:, 0] - p[:-1, 0] - 1.0
...     def jacobian(self, x):
...         k = len(self.points(x)) - 1
...         rows = np.repeat(np.arange(k), 2)
...         cols = self.cols(np.stack([np.arange(k), np.arange(1, k + 1)], 1))[..., 0].ravel()
...         return coo(rows, cols, np.tile([-1.0, 1.0], k), (k, len(x)))
>>> pts = np.array([[0.0, 0.0], [0.5, 0.0], [3.0, 1.0]])
>>> res = solve(pts, [Spacing(), Anchor([0])])
>>> res.points().round(6).tolist(), res.converged
([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]], True)
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ...errors import InputError
from .frames import Frame, Layout


def coo(rows, cols, vals, shape) -> sp.coo_matrix:
    """A COO matrix that keeps explicit zeros (their positions tell ``relax`` what a row touches)."""
    return sp.coo_matrix((np.ravel(vals), (np.ravel(rows), np.ravel(cols))), shape=shape)


class Goal:
    """Base class: residuals, Jacobian, weight, name (see the module docstring to write one).

    Parameters
    ----------
    weight : float
        Relative importance (> 0).  Only :class:`Anchor` accepts ``inf`` (a hard lock).
    name : str, optional
        Used in results and error messages; default the class name in lower case.
    frame : str or Frame, optional
        The point set the goal acts on (``"3d"``, ``"2d"``; default the layout's first frame).
    decay : bool
        Fade the weight linearly to zero over the solver's ``decay_iterations``, so the goal shapes
        the path but leaves no residual (Kangaroo's trick for :class:`Rod` and starting hinges).

    Examples
    --------
    A goal of one's own: the points' centroid at the origin (two residuals, one per coordinate).

    >>> import numpy as np
    >>> from nurbsfold import Goal, Length, solve
    >>> from nurbsfold.methods.isometry.goals import coo
    >>> class Centroid(Goal):
    ...     units = "length"
    ...     def residuals(self, x):
    ...         return self.points(x).mean(axis=0)
    ...     def jacobian(self, x):
    ...         n, d = self.points(x).shape
    ...         rows = np.tile(np.arange(d), n)             # row k: coordinate k of every point
    ...         return coo(rows, self.cols(np.arange(n)).ravel(), np.full(n * d, 1.0 / n), (d, len(x)))
    >>> pts = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 0.0]])
    >>> res = solve(pts, [Centroid(), Length([[0, 1], [1, 2], [0, 2]])])   # moved, not deformed
    >>> res.converged, Centroid(), bool(np.abs(res.points().mean(axis=0)).max() < 1e-12)
    (True, Centroid(name='centroid', weight=1), True)
    >>> (res.points() - res.points()[0]).round(9).tolist()
    [[0.0, 0.0], [2.0, 2.0], [4.0, -2.0]]
    """

    units = "length"

    def __init__(self, weight: float = 1.0, name: str | None = None, frame=None, decay: bool = False):
        weight = float(weight)
        if not weight > 0 or (np.isinf(weight) and not isinstance(self, Anchor)):
            raise InputError(f"{name or type(self).__name__}: weight must be a positive finite number, "
                             f"got {weight} (only Anchor accepts inf)")
        self.weight, self.decay, self.frame = weight, bool(decay), frame
        self.name = name or type(self).__name__.lower()
        self._frame: Frame | None = None
        self._pattern = None

    def bind(self, layout: Layout, x0: np.ndarray) -> None:
        """Called by the solver before the first iteration; resolves the frame."""
        self._frame, self._pattern = layout.frame(self.frame), None

    def points(self, x, frame=None) -> np.ndarray:
        return (self._frame if frame is None else frame).points(x)

    def cols(self, vertices, frame=None) -> np.ndarray:
        return (self._frame if frame is None else frame).cols(vertices)

    def residuals(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def jacobian(self, x: np.ndarray) -> sp.spmatrix:
        if type(self).jacobian_values is Goal.jacobian_values:
            raise NotImplementedError
        return self._sparse(x)

    def jacobian_values(self, x: np.ndarray):
        """The Jacobian's entries in the order of ``jacobian(x).tocoo()``, for goals whose pattern
        never changes (:meth:`pattern`); ``None`` (the default) when not provided, and ``relax``
        rebuilds the sparse Jacobian instead."""
        return None

    def linearised(self, x):
        """``(residuals(x), jacobian_values(x))`` — in one pass where a goal shares the work
        (``relax`` calls it every sweep)."""
        return np.asarray(self.residuals(x), float), self.jacobian_values(x)

    def pattern(self, x):
        """``(rows, cols, shape)`` of the Jacobian's entries, cached (for :meth:`jacobian_values`)."""
        if self._pattern is None or self._pattern[2][1] != len(x):
            self._pattern = self._entries() + ((len(self.residuals(x)), len(x)),)
        return self._pattern

    def _sparse(self, x):
        rows, cols, shape = self.pattern(x)
        return coo(rows, cols, self.jacobian_values(x), shape)

    def locate(self, rows) -> list[str]:
        """Describe residual rows for messages (``"edge (3, 7)"``); default ``"row k"``."""
        return [f"row {int(r)}" for r in rows]

    def weight_at(self, iteration: int, horizon: int) -> float:
        if not self.decay:
            return self.weight
        return self.weight * max(0.0, 1.0 - iteration / max(horizon, 1))

    def fixed(self):
        """Coordinates this goal locks exactly: ``(cols, values)`` or ``None``."""
        return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, weight={self.weight:g})"


def _index_array(values, width: int, what: str) -> np.ndarray:
    arr = np.asarray(values, dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != width or not len(arr):
        raise InputError(f"{what}: expected a non-empty ({'k' if width else ''}, {width}) array of vertex indices, "
                         f"got shape {arr.shape}")
    return arr


def _check_range(goal: Goal, idx: np.ndarray) -> None:
    bad = np.flatnonzero((idx < 0) | (idx >= goal._frame.count))
    if bad.size:
        raise InputError(f"{goal.name}: vertex index {idx.ravel()[bad[0]]} out of range 0..{goal._frame.count - 1}")


def _unit(v):
    n = np.sqrt(np.einsum("...i,...i->...", v, v))
    return v / np.where(n > 0, n, 1.0)[..., None], n


class Length(Goal):
    """Edges ``(i, j)`` to target lengths: ``r = |p_i - p_j| - L`` (elastic when soft).

    ``target``: scalar or ``(k,)``; ``None`` keeps the lengths at the start of the solve.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import Anchor, Length, solve
    >>> chain = np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 1.0]])
    >>> res = solve(chain, [Length([[0, 1], [1, 2]], target=[1.0, 3.0]), Anchor([0])])
    >>> p = res.points()
    >>> np.round(np.linalg.norm(p[1:] - p[:-1], axis=1), 9).tolist()
    [1.0, 3.0]
    """

    def __init__(self, edges, target=None, **kw):
        super().__init__(**kw)
        self.edges = _index_array(edges, 2, f"{self.name}: edges")
        self.target = None if target is None else np.broadcast_to(np.asarray(target, float), len(self.edges))

    def bind(self, layout, x0):
        super().bind(layout, x0)
        _check_range(self, self.edges)
        if self.target is None:
            p = self.points(x0)
            self.target = np.linalg.norm(p[self.edges[:, 0]] - p[self.edges[:, 1]], axis=1)

    def residuals(self, x):
        p = self.points(x)
        return np.linalg.norm(p[self.edges[:, 0]] - p[self.edges[:, 1]], axis=1) - self.target

    def jacobian_values(self, x):
        return self.linearised(x)[1]

    def linearised(self, x):
        p = self.points(x)
        u, n = _unit(p[self.edges[:, 0]] - p[self.edges[:, 1]])
        return n - self.target, np.concatenate([u, -u], 1).ravel()


    def _entries(self):
        k, d = len(self.edges), self._frame.dim
        return np.repeat(np.arange(k), 2 * d), self.cols(self.edges).reshape(-1)

    def locate(self, rows):
        return [f"edge ({self.edges[r, 0]}, {self.edges[r, 1]})" for r in rows]


class EqualLength(Goal):
    """Each edge of one frame as long as its twin in the other: ``r = |a_i - a_j| - |b_i - b_j|``.

    ``frames=("3d", "2d")`` couples the folded mesh and its planar twin; keep one frame still
    (``solve(..., fix="2d")``) to move only the other.

    Examples
    --------
    Two folded quads stretched off their planar twin, pulled back to it (the twin kept still):

    >>> import numpy as np
    >>> from nurbsfold import Anchor, EqualLength, FoldMesh, Planarize, flatten, solve
    >>> m = FoldMesh([[0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 1], [0, 2, 0], [1, 2, 0]],
    ...              [[0, 1, 2, 3], [3, 2, 5, 4]])
    >>> twin = flatten(m).mesh
    >>> stretched = twin.with_vertices(twin.vertices3d * [1, 1, 1.2])
    >>> e = stretched.bracing_edges
    >>> res = solve(stretched, [EqualLength(e), Anchor([0, 1]), Planarize(stretched.quads)], fix="2d")
    >>> v3, v2 = res.mesh.vertices3d, res.mesh.vertices2d
    >>> lengths = [np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1) for v in (v3, v2)]
    >>> res.converged, float(np.abs(lengths[0] - lengths[1]).max()) < 1e-9
    (True, True)
    """

    def __init__(self, edges, frames=("3d", "2d"), **kw):
        super().__init__(**kw)
        self.edges = _index_array(edges, 2, f"{self.name}: edges")
        self.frames = tuple(frames)

    def bind(self, layout, x0):
        self._frame, self._twin = (layout.frame(f) for f in self.frames)
        self._pattern = None
        if self._frame.count != self._twin.count:
            raise InputError(f"{self.name}: frames {self.frames} have different vertex counts")
        _check_range(self, self.edges)

    def residuals(self, x):
        a, b = self.points(x), self.points(x, self._twin)
        e = self.edges
        return np.linalg.norm(a[e[:, 0]] - a[e[:, 1]], axis=1) - np.linalg.norm(b[e[:, 0]] - b[e[:, 1]], axis=1)

    def jacobian_values(self, x):
        return self.linearised(x)[1]

    def linearised(self, x):
        a, b = self.points(x), self.points(x, self._twin)
        e = self.edges
        ua, na = _unit(a[e[:, 0]] - a[e[:, 1]])
        ub, nb = _unit(b[e[:, 0]] - b[e[:, 1]])
        return na - nb, np.concatenate([ua, -ua, -ub, ub], 1).ravel()


    def _entries(self):
        e, k = self.edges, len(self.edges)
        cols = np.concatenate([self.cols(e).reshape(k, -1), self.cols(e, self._twin).reshape(k, -1)], 1)
        return np.repeat(np.arange(k), cols.shape[1]), cols.ravel()

    locate = Length.locate


class Anchor(Goal):
    """Vertices held at targets (default: where they start).  ``weight=inf`` (default) locks them
    exactly: the solvers remove their coordinates from the unknowns; a finite weight makes a soft
    spring ``r = p - t`` (one row per coordinate).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import Anchor, Length, solve
    >>> pts = np.array([[0.0, 0.0], [3.0, 0.0]])
    >>> solve(pts, [Anchor([1], targets=[[2.0, 0.0]])]).points().tolist()     # moved to its target
    [[0.0, 0.0], [2.0, 0.0]]
    >>> goals = [Length([[0, 1]], target=1.0), Anchor([0]), Anchor([1], targets=[[2.0, 0.0]], weight=1.0)]
    >>> res = solve(pts, goals, check=False)       # a soft spring against a length: they meet halfway
    >>> res.converged, res.points().round(6).tolist()
    (False, [[0.0, 0.0], [1.5, 0.0]])
    """

    def __init__(self, vertices, targets=None, weight: float = np.inf, **kw):
        super().__init__(weight=weight, **kw)
        self.vertices = np.atleast_1d(np.asarray(vertices, dtype=np.int64))
        self.targets = None if targets is None else np.array(targets, dtype=float)

    def bind(self, layout, x0):
        super().bind(layout, x0)
        _check_range(self, self.vertices)
        if self.targets is None:
            self.targets = self.points(x0)[self.vertices].copy()
        self.targets = np.broadcast_to(self.targets, (len(self.vertices), self._frame.dim))

    def residuals(self, x):
        return (self.points(x)[self.vertices] - self.targets).ravel()

    def jacobian_values(self, x):
        return np.ones(self.vertices.size * self._frame.dim)


    def _entries(self):
        cols = self.cols(self.vertices).ravel()
        return np.arange(len(cols)), cols

    def fixed(self):
        return (self.cols(self.vertices).ravel(), self.targets.ravel()) if np.isinf(self.weight) else None

    def locate(self, rows):
        d = self._frame.dim
        return [f"vertex {self.vertices[r // d]} coordinate {'xyz'[r % d]}" for r in rows]


class OnPlane(Goal):
    """3D vertices onto the plane ``n·(p - o) = 0`` (default all vertices, ``z = 0``).

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import OnPlane, solve
    >>> pts = np.array([[0.0, 0, 1], [1, 0, 2], [0, 1, 3]])
    >>> solve(pts, [OnPlane()]).points().round(9).tolist()                    # onto z = 0
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    >>> res = solve(pts, [OnPlane([1, 2], origin=(0, 0, 1), normal=(1, 1, 1))])
    >>> bool(np.allclose((res.points()[1:] - [0, 0, 1]) @ [1, 1, 1], 0)), res.points()[0].tolist()
    (True, [0.0, 0.0, 1.0])
    """

    def __init__(self, vertices=None, origin=(0, 0, 0), normal=(0, 0, 1), **kw):
        super().__init__(**kw)
        self.vertices = None if vertices is None else np.atleast_1d(np.asarray(vertices, dtype=np.int64))
        self.origin = np.asarray(origin, float)
        self.normal, n = _unit(np.asarray(normal, float))
        if n == 0:
            raise InputError(f"{self.name}: the normal has zero length")

    def bind(self, layout, x0):
        super().bind(layout, x0)
        if self._frame.dim != 3:
            raise InputError(f"{self.name}: OnPlane acts on 3D points (a 2D frame is planar already)")
        if self.vertices is None:
            self.vertices = np.arange(self._frame.count)
        _check_range(self, self.vertices)

    def residuals(self, x):
        return (self.points(x)[self.vertices] - self.origin) @ self.normal

    def jacobian_values(self, x):
        return np.tile(self.normal, len(self.vertices))


    def _entries(self):
        return np.repeat(np.arange(len(self.vertices)), 3), self.cols(self.vertices).ravel()

    def locate(self, rows):
        return [f"vertex {self.vertices[r]}" for r in rows]


class Hinge(Goal):
    """Fold angle of interior edges to a target (radians, 0 = flat; signed by the face orientation).

    ``hinges``: ``(k, 4)`` rows ``(i, j, k, l)`` — the edge, a vertex of the face that walks
    ``i -> j`` and one of the other face (:attr:`FoldMesh.hinges`).  The angle is the torsion
    angle of ``k, i, j, l`` minus π, with its analytic gradient.

    Examples
    --------
    Unfolding two quads along their hinge: the fold angle to 0, edges and planarity kept.

    >>> import numpy as np
    >>> from nurbsfold import Anchor, FoldMesh, Hinge, Length, Planarize, solve
    >>> m = FoldMesh([[0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 1], [0, 2, 0], [1, 2, 0]],
    ...              [[0, 1, 2, 3], [3, 2, 5, 4]])
    >>> hinge = Hinge(m.hinges, target=0.0)
    >>> res = solve(m.vertices3d, [hinge, Length(m.bracing_edges), Planarize(m.quads), Anchor([0, 1, 2, 3])])
    >>> res.converged, (res.points()[4:].round(9) + 0.0).tolist()             # the second quad, unfolded
    (True, [[0.0, 2.0, 2.0], [1.0, 2.0, 2.0]])
    >>> round(float(np.degrees(np.abs(hinge.angles(m.vertices3d.ravel()))[0])), 6)   # the fold it had
    90.0
    """

    units = "angle"

    def __init__(self, hinges, target=0.0, **kw):
        super().__init__(**kw)
        self.hinges = _index_array(hinges, 4, f"{self.name}: hinges")
        self.target = np.broadcast_to(np.asarray(target, float), len(self.hinges))

    def bind(self, layout, x0):
        super().bind(layout, x0)
        if self._frame.dim != 3:
            raise InputError(f"{self.name}: Hinge acts on 3D points")
        _check_range(self, self.hinges)

    def _parts(self, x):
        p = self.points(x)
        i, j, k, l = (p[self.hinges[:, c]] for c in range(4))
        F, G, H = k - i, i - j, l - j
        A, B = np.cross(F, G), np.cross(H, G)
        return F, G, H, A, B

    def angles(self, x) -> np.ndarray:
        """The fold angle of every hinge, in (-π, π]."""
        _, G, _, A, B = self._parts(x)
        g = np.linalg.norm(G, axis=1)
        phi = np.arctan2(np.einsum("ij,ij->i", np.cross(B, A), G) / g, np.einsum("ij,ij->i", A, B))
        return np.mod(phi, 2 * np.pi) - np.pi

    def residuals(self, x):
        return np.mod(self.angles(x) - self.target + np.pi, 2 * np.pi) - np.pi

    def jacobian_values(self, x):
        F, G, H, A, B = self._parts(x)
        g = np.linalg.norm(G, axis=1)[:, None]
        a2 = np.sum(A * A, 1)[:, None]
        b2 = np.sum(B * B, 1)[:, None]
        fg = np.sum(F * G, 1)[:, None] / (a2 * g)
        hg = np.sum(H * G, 1)[:, None] / (b2 * g)
        dk, dl = -g / a2 * A, g / b2 * B
        di = -dk + fg * A - hg * B
        dj = -dl - fg * A + hg * B
        return np.concatenate([di, dj, dk, dl], 1).ravel()

    def _entries(self):
        return np.repeat(np.arange(len(self.hinges)), 12), self.cols(self.hinges).reshape(-1)

    def locate(self, rows):
        return [f"edge ({self.hinges[r, 0]}, {self.hinges[r, 1]})" for r in rows]


class Planarize(Goal):
    """Quads ``(a, b, c, d)`` planar: ``r = det[b - a, c - a, d - a] / (|c - a| |d - b|)``.

    The residual is the distance between the two diagonals' lines times the sine of their angle:
    a length, zero exactly when the quad is planar, smooth, scale-covariant.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import Anchor, Planarize, solve
    >>> quad = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0.2], [0, 1, 0]])      # one corner lifted
    >>> res = solve(quad, [Planarize([[0, 1, 2, 3]]), Anchor([0, 1, 3])])
    >>> res.converged, round(float(res.points()[2, 2]), 9)                   # back in the plane z = 0
    (True, 0.0)
    """

    def __init__(self, quads, **kw):
        super().__init__(**kw)
        self.quads = _index_array(quads, 4, f"{self.name}: quads")

    def bind(self, layout, x0):
        super().bind(layout, x0)
        if self._frame.dim != 3:
            raise InputError(f"{self.name}: Planarize acts on 3D points")
        _check_range(self, self.quads)

    def _parts(self, x):
        p = self.points(x)
        a, b, c, d = (p[self.quads[:, k]] for k in range(4))
        u, v, w = b - a, c - a, d - a
        det = np.einsum("ij,ij->i", u, np.cross(v, w))
        (ph, pn), (qh, qn) = _unit(c - a), _unit(d - b)
        return u, v, w, det, ph, pn, qh, qn

    def residuals(self, x):
        _, _, _, det, _, pn, _, qn = self._parts(x)
        return det / (pn * qn)

    def jacobian_values(self, x):
        return self.linearised(x)[1]

    def linearised(self, x):
        u, v, w, det, ph, pn, qh, qn = self._parts(x)
        N = (pn * qn)[:, None]
        db, dc, dd = np.cross(v, w), np.cross(w, u), np.cross(u, v)
        dN = {"a": -ph * qn[:, None], "b": -qh * pn[:, None], "c": ph * qn[:, None], "d": qh * pn[:, None]}
        D = {"a": -(db + dc + dd), "b": db, "c": dc, "d": dd}
        r = det / (pn * qn)
        return r, np.concatenate([D[k] / N - r[:, None] * dN[k] / N for k in "abcd"], 1).ravel()


    def _entries(self):
        return np.repeat(np.arange(len(self.quads)), 12), self.cols(self.quads).reshape(-1)

    def locate(self, rows):
        return [f"quad {tuple(self.quads[r].tolist())}" for r in rows]


class Rod(Goal):
    """Bending stiffness along vertex polylines: the turning vector ``t_i - t_(i-1)`` of the unit
    edge tangents at every interior vertex → its rest value.  Decays by default (``decay=True``):
    it steers the solve and its weight reaches zero before the end, so it leaves no residual.

    ``rest="straight"`` (default) bends the polylines towards straight lines (with
    ``decay=False``: keeps them straight); ``rest="start"`` resists any change of their turning
    from the start, which keeps a guessed crease fair without pulling it straight.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import Anchor, Rod, solve
    >>> line = np.array([[0.0, 0], [1, 0.3], [2, -0.2], [3, 0]])
    >>> res = solve(line, [Rod([[0, 1, 2, 3]], decay=False), Anchor([0, 3])])   # kept straight
    >>> res.converged, bool(np.abs(res.points()[:, 1]).max() < 1e-9)
    (True, True)
    """

    units = "angle"

    def __init__(self, polylines, decay: bool = True, rest: str = "straight", **kw):
        super().__init__(decay=decay, **kw)
        if rest not in ("straight", "start"):
            raise InputError(f"{self.name}: rest must be 'straight' or 'start', got {rest!r}")
        self.rest = rest
        self._rest = 0.0
        triples = []
        for n_line, line in enumerate(polylines):
            line = np.asarray(line, dtype=np.int64).ravel()
            if len(line) < 3:
                raise InputError(f"{self.name}: polyline {n_line} needs three or more vertices")
            triples.append(np.stack([line[:-2], line[1:-1], line[2:], np.full(len(line) - 2, n_line)], 1))
        if not triples:
            raise InputError(f"{self.name}: no polylines")
        self.triples = np.concatenate(triples)

    def bind(self, layout, x0):
        super().bind(layout, x0)
        _check_range(self, self.triples[:, :3])
        self._rest = 0.0
        if self.rest == "start":
            t0, _, t1, _ = self._tangents(x0)
            self._rest = (t1 - t0).ravel()

    def _tangents(self, x):
        p = self.points(x)
        t0, n0 = _unit(p[self.triples[:, 1]] - p[self.triples[:, 0]])
        t1, n1 = _unit(p[self.triples[:, 2]] - p[self.triples[:, 1]])
        return t0, n0, t1, n1

    def residuals(self, x):
        t0, _, t1, _ = self._tangents(x)
        return (t1 - t0).ravel() - self._rest

    def jacobian_values(self, x):
        return self.linearised(x)[1]

    def linearised(self, x):
        t0, n0, t1, n1 = self._tangents(x)
        eye = np.eye(t0.shape[1])
        P0 = (eye - t0[:, :, None] * t0[:, None, :]) / n0[:, None, None]
        P1 = (eye - t1[:, :, None] * t1[:, None, :]) / n1[:, None, None]
        r = (t1 - t0).ravel() - self._rest
        return r, np.concatenate([P0, -P0 - P1, P1], axis=2).ravel()      # (k, d, 3d): prev, cur, next


    def _entries(self):
        k, d = len(self.triples), self._frame.dim
        cols = np.broadcast_to(self.cols(self.triples[:, :3]).reshape(k, 1, 3 * d), (k, d, 3 * d))
        rows = np.broadcast_to(np.arange(k * d).reshape(k, d, 1), (k, d, 3 * d))
        return rows.ravel(), cols.ravel()

    def locate(self, rows):
        d = self._frame.dim
        return [f"vertex {self.triples[r // d, 1]} of polyline {self.triples[r // d, 3]}" for r in rows]
