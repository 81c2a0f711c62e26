"""Sparse solves of the Levenberg–Marquardt normal equations ``(JᵀJ + λI) dy = b`` for
:mod:`~nurbsfold.methods.isometry.enforcement`.

:class:`NormalSolver` is bound to one sparsity pattern of ``J`` (the goals acting): it does the
symbolic work once — the pattern of ``JᵀJ`` (and of a damping matrix's ``DᵀD``) — and then, per
Jacobian, assembles ``JᵀJ`` by scipy's sparse product into that pattern and, per ``λ``, factorises
and solves with a well-kept sparse library.  Backends, tried in the order of :data:`BACKENDS`:

- ``"cholmod"``: CHOLMOD through ``cvxopt`` (supernodal LLᵀ on BLAS; the symbolic analysis — the
  fill-reducing order and the supernodes — is done once per pattern, every later factorisation
  is numeric only).
- ``"cholespy"``: CHOLMOD through ``cholespy`` (simplicial LLᵀ; it redoes the analysis on every
  factorisation, several times slower from about 10k unknowns).
- ``"superlu"``: scipy's SuperLU in symmetric mode on a geometric nested-dissection order (the
  pure-scipy fallback).

A backend that fails (not installed, or the matrix not numerically positive definite) is
skipped for the rest of the solve; SuperLU (an LU) is the last resort.

Examples
--------
>>> import scipy.sparse as sp
>>> J = sp.csr_matrix(np.array([[1.0, -1.0, 0.0], [0.0, 1.0, -1.0], [0.0, 0.0, 1.0]]))
>>> for backends in (["cholmod"], ["cholespy"], ["superlu"]):
...     s = NormalSolver(J, np.arange(9.0).reshape(3, 3), backends=backends)
...     s.assemble(J)
...     s.factor(0.0)
...     print(s.backend, bool(np.allclose((J.T @ J) @ s.solve(np.ones(3)), 1.0)))
cholmod True
cholespy True
superlu True
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["NormalSolver", "BACKENDS", "NotPositiveDefinite", "pcg", "serial_blas", "group"]

#: the backends tried, in order (a module-level switch: tests force a fallback by editing it)
BACKENDS = ("cholmod", "cholespy", "superlu")


def serial_blas():
    """A context in which numpy's BLAS runs on one thread (``threadpoolctl``; without it, a
    context that changes nothing).  A solve's BLAS calls are dot products and norms of vectors
    and products of small dense blocks, too short to gain from threads: OpenBLAS's threads then
    spin between calls, and on a machine whose cores are busy they also wait for a core.
    Measured on the tripod at 10k vertices (2 cores, loaded): 2.1-2.6 s of CPU for the newton
    solve with two threads, 1.2-1.3 s with one, and less wall time too.  CHOLMOD's own BLAS
    (cvxopt's) is single-threaded either way.

    >>> with serial_blas():
    ...     float(np.ones(100_000) @ np.ones(100_000))
    100000.0
    """
    global _THREADS
    if _THREADS is None:                  # finding the loaded libraries takes milliseconds: once
        try:
            from threadpoolctl import ThreadpoolController
            _THREADS = ThreadpoolController().select(user_api="blas")
        except ImportError:                               # pragma: no cover - pinned, but optional
            _THREADS = False
    if _THREADS is False or not _THREADS.lib_controllers:
        from contextlib import nullcontext
        return nullcontext()
    return _THREADS.limit(limits=1)


_THREADS = None


def group(key, bound: int):
    """The distinct values of the integers ``key`` (each in ``[0, bound)``) and how the entries
    map onto them: ``(values, inverse, order, start)`` with ``values`` sorted,
    ``values[inverse] == key``, ``order`` the entries listed by value (stably) and
    ``order[start[i]:start[i + 1]]`` the entries of ``values[i]`` — ``np.unique`` with its inverse
    and the grouping that builds a map from the entries to the values as a CSR matrix at once.
    Sorted as one array of value and entry packed into 63 bits where they fit (numpy sorts
    plain integers several times faster than it argsorts them), else by a stable argsort.

    >>> values, inverse, order, start = group(np.array([5, 2, 5, 7]), 8)
    >>> values.tolist(), inverse.tolist(), order.tolist(), start.tolist()
    ([2, 5, 7], [1, 0, 1, 2], [1, 0, 2, 3], [0, 1, 3, 4])
    """
    key = np.asarray(key, np.int64).ravel()
    n = len(key)
    if not n:
        return key, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(1, np.int64)
    bits = max(int(n - 1).bit_length(), 1)
    if int(max(bound, 1) - 1).bit_length() + bits <= 63:
        packed = np.sort((key << bits) | np.arange(n, dtype=np.int64))
        order, sorted_key = packed & ((1 << bits) - 1), packed >> bits
    else:
        order = np.argsort(key, kind="stable")
        sorted_key = key[order]
    new = np.empty(n, bool)
    new[0] = True
    np.not_equal(sorted_key[1:], sorted_key[:-1], out=new[1:])
    inverse = np.empty(n, np.int64)
    inverse[order] = np.cumsum(new) - 1
    start = np.append(np.flatnonzero(new), n)
    return sorted_key[new], inverse, order, start


class NotPositiveDefinite(ArithmeticError):
    """A Cholesky factorisation met a non-positive pivot."""


def _dissect(adj: sp.csr_matrix, pos: np.ndarray, weight: np.ndarray, leaf: float):
    """Geometric nested dissection of a graph: the tree as a postorder list of (nodes, children).

    A set of nodes is split at the median along each of its two principal axes; the nodes of
    one half coupled to the other half are a separator; the smallest of the four (by
    ``weight``: unknowns per node) is the parent, the two rest recursed on.  Sets of total
    weight at most ``leaf`` are leaves."""
    label = np.zeros(adj.shape[0], np.int8)
    tree: list = []

    def split(ids):
        if weight[ids].sum() > leaf and len(ids) > 1:
            p = pos[ids] - pos[ids].mean(0)
            deg = adj.indptr[ids + 1] - adj.indptr[ids]
            row = np.repeat(np.arange(len(ids)), deg)
            nbr = adj.indices[np.arange(len(row)) - np.repeat(np.cumsum(deg) - deg - adj.indptr[ids], deg)]
            best = None
            for axis in np.linalg.eigh(p.T @ p)[1].T[::-1][:2]:
                h = p @ axis
                right = h > np.median(h)
                if not right.any() or right.all():
                    continue
                label[ids] = np.where(right, 2, 1)
                other = label[nbr]
                cross = np.bincount(row, (other != 0) & (other != label[ids][row]), minlength=len(ids)) > 0
                label[ids] = 0
                for half in (~right, right):
                    sep = cross & half
                    size = weight[ids[sep]].sum()
                    if best is None or size < best[0]:
                        best = (size, sep, half)
            if best is not None:
                _, sep, half = best
                kids = [split(part) for part in (ids[~half], ids[half & ~sep]) if len(part)]
                sep = ids[sep]
                if len(sep) > 1:                               # ordered along itself: the
                    q = pos[sep] - pos[sep].mean(0)            # children's updates stay in runs
                    sep = sep[np.argsort(q @ np.linalg.eigh(q.T @ q)[1][:, -1], kind="stable")]
                tree.append((sep, kids))
                return len(tree) - 1
        tree.append((ids, []))
        return len(tree) - 1

    split(np.arange(adj.shape[0]))
    return tree


class NormalSolver:
    """``(JᵀJ + λ(I + DᵀD)) dy = b`` for Jacobians with the pattern of ``J`` (CSR, no duplicates)
    and, optionally, a damping matrix ``D`` of a fixed pattern (``damping``: Levenberg–Marquardt
    with a scaling of the step; without it ``D = 0``).

    ``pos`` (one point per column) drives the nested-dissection order of the SuperLU fallback;
    columns at the same point (the coordinates of a vertex) are kept together.  Use:
    :meth:`assemble` a Jacobian, then :meth:`factor` with a damping and :meth:`solve` as often as
    wanted; the symbolic analysis of a backend is kept for every later :meth:`factor`.
    """

    def __init__(self, J, pos, *, damping=None, leaf: int = 96, backends=None):
        given = [_canonical(J)] + ([] if damping is None else [_canonical(damping)])
        self.patterns = [(M.indptr, M.indices) for M in given]        # compared by identity first
        n = J.shape[1]
        self.n, self.backends = n, list(BACKENDS if backends is None else backends)
        self._pos, self._leaf, self._given = np.asarray(pos, float), leaf, given
        # the pattern of JᵀJ (+ DᵀD) and the identity, upper triangle by rows (CSR) = lower by
        # columns (CSC): the union of the pairs of columns of each row of J and D (where no entry
        # cancels), found with the row groups of the Gram products, which then know their places
        self._grams = [_Gram(indptr, indices, n) for indptr, indices in self.patterns]
        pairs = [g.pairs for g in self._grams] + [np.arange(n, dtype=np.int64) * (n + 1)]
        self.key, place, order, first = group(np.concatenate(pairs), n * n)          # sorted
        start = np.cumsum([0] + [len(q) for q in pairs])
        for k, g in enumerate(self._grams):
            g.place(place, order, first, start[k], start[k + 1])
        self.cols = self.key // max(n, 1)                               # CSR of the upper triangle
        self.rows = self.key % max(n, 1)                                # = CSC of the lower one
        self.indptr = np.searchsorted(self.cols, np.arange(n + 1)).astype(np.int64)
        self.diag = self.indptr[:-1]                      # the diagonal leads every column
        self._lu = self._chol = self._factor = self._symbolic = self._perm = None
        self.backend, self.data, self.damp, self._damping = None, None, 0.0, None
        self.factorisations = 0

    def assemble(self, J, damping=None):
        """Set the matrices ``JᵀJ`` and ``DᵀD`` (``J`` and the damping matrix ``D`` with the
        patterns this solver was made for)."""
        given = [J] if damping is None else [J, damping]
        if len(given) != len(self.patterns):
            raise ValueError("a damping matrix is given if and only if the solver was made with one")
        data = []
        for M, (indptr, indices) in zip(given, self.patterns):
            if not (sp.issparse(M) and M.format == "csr" and M.indptr is indptr and M.indices is indices):
                M = _canonical(M)                             # not a matrix of the same pattern arrays
                if not (np.array_equal(M.indptr, indptr) and np.array_equal(M.indices, indices)):
                    raise ValueError("the Jacobian's sparsity pattern changed")
            data.append(M)
        self.data = self._gram(data[0])
        if len(data) > 1 and damping is not self._damping:      # the same damping matrix: kept
            self.damp, self._damping = self._gram(data[1], 1), damping

    def _gram(self, M, k: int = 0) -> np.ndarray:
        """The entries of ``MᵀM`` in the solver's pattern (``M`` of the ``k``-th pattern: the
        Jacobian's, the damping matrix's)."""
        return self._grams[k](M.data)

    def diagonal_mean(self) -> float:
        return float(self.data[self.diag].mean()) if self.n else 0.0

    def factor(self, lam: float):
        """Factorise ``JᵀJ + λI`` with the first backend that succeeds."""
        while self.backends:
            name = self.backends[0]
            try:
                getattr(self, "_factor_" + name)(lam)
                self.backend = name
                self.factorisations += 1
                return
            except (ImportError, ArithmeticError, ValueError, RuntimeError, np.linalg.LinAlgError):
                if name == "superlu":
                    raise
                self.backends.pop(0)
        raise RuntimeError("no linear solver backend left")

    def solve(self, b) -> np.ndarray:
        b = np.asarray(b, float)
        if self.backend == "cholmod":
            from cvxopt import matrix
            from cvxopt.cholmod import solve
            y = matrix(b.copy())
            solve(self._factor, y)
            return np.asarray(y).ravel()
        if self.backend == "cholespy":
            y = np.zeros(self.n)
            self._chol.solve(np.ascontiguousarray(b), y)
            return y
        x = np.empty(self.n)
        x[self._perm] = self._lu.solve(b[self._perm])
        return x

    def _shifted(self, lam):
        data = self.data + lam * self.damp
        data[self.diag] += lam
        return data

    def _factor_cholmod(self, lam):
        from cvxopt import cholmod, matrix, spmatrix
        if self._symbolic is None:                        # the matrix and its analysis: once per pattern
            self._symbolic = spmatrix(matrix(self._shifted(lam)), matrix(self.rows.astype(np.int64)),
                                      matrix(self.cols.astype(np.int64)), (self.n, self.n))
            cholmod.options["supernodal"] = 2
            self._factor = cholmod.symbolic(self._symbolic, uplo="L")
        else:
            self._symbolic.V = matrix(self._shifted(lam))
        cholmod.numeric(self._symbolic, self._factor)

    def _factor_cholespy(self, lam):
        from cholespy import CholeskySolverD, MatrixType
        self._chol = None
        self._chol = CholeskySolverD(self.n, self.rows.astype(np.int32), self.cols.astype(np.int32),
                                     self._shifted(lam), MatrixType.COO)

    def _factor_superlu(self, lam):
        if self._perm is None:
            self._perm = _nested_dissection(sp.vstack(self._given, format="csr"), self._pos, self._leaf)
        low = sp.csc_matrix((self._shifted(lam), self.rows, self.indptr), shape=(self.n, self.n))
        full = (low + sp.tril(low, -1, format="csc").T).tocsc()[self._perm][:, self._perm].tocsc()
        self._lu = spla.splu(full, permc_spec="NATURAL", diag_pivot_thresh=0.0, options={"SymmetricMode": True})


class _Gram:
    """``MᵀM`` for matrices of one CSR pattern (``indptr``, ``indices``; ``n`` columns), in a
    pattern of the upper triangle.  Rows over the same columns form a group and a group's sum of
    outer products is one dense product ``BᵀB`` (``B`` its rows): after the ruling vertices are
    eliminated many rows share their columns (every edge of a strip between two rulings reaches
    the same four end vertices), so this is several times fewer operations than row by row, and
    batched (groups of one row count and length at a time).  :attr:`pairs` are the ``row * n +
    column`` of the products' entries (row <= column); :meth:`place` them in a pattern before
    use."""

    def __init__(self, indptr, indices, n):
        length = np.diff(indptr)
        self.batches, pairs = [], []
        for k in np.unique(length[length > 0]):
            rows = np.flatnonzero(length == k)
            src = indptr[rows][:, None] + np.arange(k)              # (rows, k) places in data
            cols = indices[src].astype(np.int64)                    # sorted in each row
            label, size = _same_rows(cols)
            order = np.argsort(label, kind="stable")                 # groups contiguous
            grouped = size[label[order]]
            ia, ib = np.triu_indices(k)
            for g in np.unique(size):
                sel = order[grouped == g]
                self.batches.append((src[sel].reshape(-1, g, k), ia, ib))
                head = cols[sel[::g]]                                # each group's columns
                pairs.append((head[:, ia] * n + head[:, ib]).ravel())
        self.pairs = np.concatenate(pairs) if pairs else np.zeros(0, np.int64)
        self.sum = None

    def place(self, inverse, order, first, lo: int, hi: int):
        """Where the :attr:`pairs` go in a pattern: they are the entries ``lo:hi`` of the pairs
        that :func:`group` mapped onto the pattern (``inverse``, ``order``, ``first``); the
        groups' products are summed there by a sparse matrix of ones (one product, twice as fast
        as a bincount), made from that grouping at once."""
        self.size = size = len(first) - 1
        mine = order[(order >= lo) & (order < hi)]                 # by place, then by pair
        indptr = np.zeros(size + 1, np.int64)
        np.cumsum(np.bincount(inverse[mine], minlength=size), out=indptr[1:])
        self.sum = sp.csr_matrix((np.ones(len(mine)), mine - lo, indptr), shape=(size, hi - lo))

    def __call__(self, data) -> np.ndarray:
        if not self.batches:
            return np.zeros(self.size)
        parts = []
        for src, ia, ib in self.batches:
            B = data[src]                                            # (groups, g, k)
            if B.shape[1] == 1:                                      # one row: its products
                parts.append((B[:, 0, ia] * B[:, 0, ib]).ravel())    # (twice as fast)
            else:
                parts.append(np.matmul(B.transpose(0, 2, 1), B)[:, ia, ib].ravel())
        return self.sum @ np.concatenate(parts)


def _same_rows(a: np.ndarray):
    """Labels of the distinct rows of an integer array and their counts (``np.unique(axis=0)``'s
    inverse and counts), by one random linear hash per row, checked (the slow exact way on a
    collision)."""
    h = a @ np.random.default_rng(0).integers(1, 2 ** 61, a.shape[1], dtype=np.int64)   # wraps: fine
    _, first, label, size = np.unique(h, return_index=True, return_inverse=True, return_counts=True)
    if not np.array_equal(a[first[label]], a):
        _, label, size = np.unique(a, axis=0, return_inverse=True, return_counts=True)
    return label.ravel(), size


def pcg(apply, b, precondition, rtol: float, maxiter: int):
    """Preconditioned conjugate gradients for ``A x = b``, ``A`` symmetric positive definite given
    by ``apply(v) = A v``, from ``x = 0`` until ``|b - A x| <= rtol |b|``.

    Returns ``(x, steps, converged)``; ``steps`` counts the applications of ``precondition`` (an
    exact preconditioner converges in one).

    Examples
    --------
    >>> A = np.array([[4.0, 1.0], [1.0, 3.0]])
    >>> x, steps, ok = pcg(lambda v: A @ v, np.array([1.0, 2.0]), lambda r: r / np.diag(A), 1e-12, 10)
    >>> bool(np.allclose(A @ x, [1.0, 2.0])), steps <= 2, ok
    (True, True, True)
    """
    x, r = np.zeros_like(b), np.array(b, float)
    goal = rtol * float(np.linalg.norm(r))
    z = precondition(r)
    d, rz = z.copy(), float(r @ z)
    for steps in range(1, maxiter + 1):
        Ad = apply(d)
        dAd = float(d @ Ad)
        if not dAd > 0:
            return x, steps, False
        a = rz / dAd
        x += a * d
        r -= a * Ad
        if np.linalg.norm(r) <= goal:
            return x, steps, True
        z = precondition(r)
        rz, rz_old = float(r @ z), rz
        d = z + (rz / rz_old) * d
    return x, maxiter, False


def _canonical(M) -> sp.csr_matrix:
    M = sp.csr_matrix(M)
    M.sum_duplicates()
    return M


def _nested_dissection(J: sp.csr_matrix, pos: np.ndarray, leaf: float) -> np.ndarray:
    """A fill-reducing order of the columns of ``J`` for ``JᵀJ``: :func:`_dissect` on the graph
    of the columns grouped by point."""
    _, grp, weight = np.unique(pos, axis=0, return_inverse=True, return_counts=True)
    grp, ng = grp.ravel(), len(weight)
    Jg = sp.csr_matrix((np.ones(len(J.indices)), grp[J.indices], J.indptr.copy()), shape=(J.shape[0], ng))
    Jg.sum_duplicates()
    adj = (Jg.T @ Jg).tocsr()
    gpos = np.zeros((ng, pos.shape[1]))
    gpos[grp] = pos
    tree = _dissect(adj, gpos, weight, leaf)
    members = np.split(np.argsort(grp, kind="stable"), np.cumsum(weight)[:-1])
    perm = [np.concatenate([members[g] for g in nodes]) if len(nodes) else np.zeros(0, np.int64)
            for nodes, _ in tree]
    return np.concatenate(perm).astype(np.int64)
