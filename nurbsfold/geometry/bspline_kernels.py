"""scipy's compiled B-spline routines (de Boor evaluation, the least-squares QR steps) without
the rest of ``scipy.interpolate``, and the two calls :class:`~.nurbs.NurbsCurve` and
:func:`~.fitting.fit_curve` make of them: :func:`evaluate` and :func:`make_lsq_spline`.

The routines live in the extension module ``scipy.interpolate._dierckx``, which needs only
numpy; importing it the usual way runs the package's ``__init__`` first, and that imports
``scipy.optimize``, ``scipy.special``, ``scipy.linalg``, ``scipy.sparse`` and ``scipy.fft``
(0.5–1 s, most of the start of a run that only builds and exports a model).  :func:`dierckx`
loads the extension module alone, under its own name (so that the package, imported later by
whatever needs it, finds it and does not load it twice), and falls back to the usual import
wherever that fails.

>>> import numpy as np
>>> k = dierckx()
>>> t = np.array([0.0, 0, 1, 1])                  # the line from 2 to 5, degree 1
>>> k.evaluate_spline(t, np.array([[2.0], [5.0]]), 1, np.array([0.5]), 0, True).ravel().tolist()
[3.5]
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
from dataclasses import dataclass

import numpy as np

NAME = "scipy.interpolate._dierckx"


def dierckx():
    """The module ``scipy.interpolate._dierckx``, loaded alone if ``scipy.interpolate`` is not
    loaded yet."""
    if NAME in sys.modules:
        return sys.modules[NAME]
    if "scipy.interpolate" not in sys.modules:
        try:
            import scipy

            folder = os.path.join(os.path.dirname(scipy.__file__), "interpolate")
            for suffix in importlib.machinery.EXTENSION_SUFFIXES:
                path = os.path.join(folder, "_dierckx" + suffix)
                if os.path.isfile(path):
                    loader = importlib.machinery.ExtensionFileLoader(NAME, path)
                    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(NAME, loader, origin=path))
                    loader.exec_module(module)
                    sys.modules[NAME] = module
                    return module
        except ImportError:       # pragma: no cover - another layout: the usual import below
            pass
    from scipy.interpolate import _dierckx

    return _dierckx


def make_lsq_spline(u, y, knots, k):
    """:func:`scipy.interpolate.make_lsq_spline` (2D ``y``: the coefficients ``c`` have its
    columns), imported on first use.  Sorted parameters inside the clamped knots' domain go
    straight to scipy's compiled QR steps, which that function runs for them (the same
    coefficients without its per-call argument handling, which costs more than the fit for the
    small fits of a rebuild); anything else goes through the function itself and its checks."""
    global _lsq_steps
    if _lsq_steps is None:
        try:               # scipy's private entry points (scipy is pinned); else its public function
            _lsq_steps = dierckx()
            _lsq_steps.data_matrix, _lsq_steps.qr_reduce, _lsq_steps.fpback
        except (ImportError, AttributeError):    # pragma: no cover - another scipy
            _lsq_steps = False
    u, y, t = (np.ascontiguousarray(a, dtype=float) for a in (u, y, knots))
    if (_lsq_steps is False or u.ndim != 1 or y.ndim != 2 or len(y) != len(u) or len(u) < k + 1
            or np.any(np.diff(u) < 0) or np.any(np.diff(t) < 0) or not (t[k] <= u[0] and u[-1] <= t[-k - 1])
            or not (np.all(np.isfinite(y)) and np.all(np.isfinite(u)) and np.all(np.isfinite(t)))):
        from scipy.interpolate import make_lsq_spline as lsq

        return lsq(u, y, t, k=k)
    w = np.ones_like(u)
    y_w = y * w[:, None]
    a, offset, nc = _lsq_steps.data_matrix(u, t, k, w)
    _lsq_steps.qr_reduce(a, offset, nc, y_w)                 # in place, as scipy runs it
    c, _, _ = _lsq_steps.fpback(a, nc, u, y, t, k, w, y_w)
    return _Spline(t, c.reshape(len(t) - k - 1, y.shape[1]))


@dataclass(frozen=True)
class _Spline:
    """Knots and coefficients of a least-squares fit (what :func:`make_lsq_spline` returns)."""

    t: np.ndarray
    c: np.ndarray


_lsq_steps = None


def evaluate(t, c, k, u):
    """The B-spline (knots ``t``, coefficients ``c`` of shape (n, m), degree ``k``) at ``u``,
    extrapolating: scipy's compiled de Boor evaluation called directly (a curve is evaluated in
    many small calls, and :class:`scipy.interpolate.BSpline`'s own per-call work costs more than
    the evaluation there), imported on first use."""
    global _evaluate_spline
    if _evaluate_spline is None:
        try:                   # scipy's private entry point (scipy is pinned); else its public class
            _evaluate_spline = dierckx().evaluate_spline
        except (ImportError, AttributeError):    # pragma: no cover - another scipy
            from scipy.interpolate import BSpline

            def _evaluate_spline(t, c, k, u, nu, extrapolate):
                return BSpline(t, c, k, extrapolate=extrapolate)(u, nu)
    return _evaluate_spline(t, c, k, u, 0, True)


_evaluate_spline = None
