"""How far a development is from an isometry: the largest strain between a patch and its flat
image, measured on its rulings (the first fundamental forms of the two)."""

from __future__ import annotations

import numpy as np


def interior_samples(breakpoints: np.ndarray, count: int, margin: float = 0.02):
    """About ``count`` parameters spread over the knot spans, each a small margin inside its span
    (so that difference stencils never straddle a knot, where the curve may be only C^k), and for
    each a difference step that keeps its stencil inside its span."""
    bp = np.asarray(breakpoints, dtype=float)
    spans = len(bp) - 1
    per = max(2, int(np.ceil(count / spans)))
    out, steps = [], []
    for a, b in zip(bp[:-1], bp[1:]):
        m = margin * (b - a)
        out.append(np.linspace(a + m, b - m, per))
        steps.append(np.full(per, 0.4 * margin * (b - a)))
    return np.concatenate(out), np.concatenate(steps)


def metric_strain(f3, f2, u: np.ndarray, v: np.ndarray, du, dv: float = 5e-3) -> float:
    """Largest relative difference of the first fundamental forms of two parametrisations.

    ``f3(u, v)`` and ``f2(u, v)`` give points (3D and 2D) for arrays of one shape.  At every
    sample (u_i, v_j) the tangent vectors X_u, X_v of both maps are taken by Richardson-
    extrapolated central differences of steps ``du`` and ``dv`` (error O(h⁶), never crossing a knot
    when ``u`` and ``du`` come from :func:`interior_samples`), and the strain is ‖g₃ − g₂‖ / ‖g₃‖ with g = [[E, F], [F, G]] — the
    intrinsic measure of how far the flat pattern is from isometric (0 for an exact development).
    Unlike comparing chords, it does not mistake the sag of a curved surface for an error.
    """
    uu, vv = np.meshgrid(u, v, indexing="ij")
    du = np.broadcast_to(np.asarray(du, float).reshape(-1, 1) if np.ndim(du) else du, uu.shape)

    def tangents(f):
        def d(hu, hv):
            return (f(uu + hu, vv + hv) - f(uu - hu, vv - hv))[..., :] / (2 * (hu + hv))[..., None]
        zero = np.zeros_like(du)
        return (_richardson(d(du, zero), d(du / 2, zero), d(du / 4, zero)),
                _richardson(*(d(zero, np.full_like(du, dv / k)) for k in (1, 2, 4))))

    return _largest_strain(_first_form(*tangents(f3)), _first_form(*tangents(f2)))


def _richardson(d1, d2, d4):
    """Central differences at steps h, h/2, h/4 combined to error O(h⁶)."""
    return (16 * (4 * d4 - d2) / 3 - (4 * d2 - d1) / 3) / 15


def _first_form(xu, xv) -> np.ndarray:
    """(E, F, G) of tangents ``xu``, ``xv`` (same shape, coordinates last)."""
    return np.stack([np.sum(xu * xu, -1), np.sum(xu * xv, -1), np.sum(xv * xv, -1)], -1)


def _largest_strain(g3: np.ndarray, g2: np.ndarray) -> float:
    """max ‖g₃ − g₂‖ / ‖g₃‖ over the samples, with F counted twice (it appears twice in g)."""
    weights = np.array([1.0, 2.0, 1.0])
    diff = np.sqrt(np.sum(weights * (g3 - g2) ** 2, -1))
    norm = np.sqrt(np.sum(weights * g3 ** 2, -1))
    return float(np.max(diff / norm))


def ruled_strain(patch, development, u: np.ndarray, v: np.ndarray, du) -> float:
    """Largest relative difference ‖g₃ − g₂‖ / ‖g₃‖ of the first fundamental forms of a ruled
    patch X = p + v·e and its development X̃ = p̃ + v·ẽ, in the patch's own (u, v), at the points
    (u_i, v_ij) (``v`` of shape ``(len(u), k)``: e.g. across a trimmed panel).

    The 3D tangents are exact (X_u = p′ + v·e′ from the B-spline derivatives, X_v = e), and so
    is X̃_v = ẽ; p̃′ and ẽ′ are the development's closed forms
    (:meth:`Development.ruling_derivatives`: planes, cylinders, cones), else Richardson-
    extrapolated central differences of step ``du`` along u (error O(h⁶), inside the knot span
    when ``u`` and ``du`` come from :func:`interior_samples`; the quadrature's rounding, divided
    by the step, leaves about 1e-10).  Unlike :func:`metric_strain` of a trimmed panel's (u, s) map, no
    derivative of the trimming curves enters, so a sliver of a panel (its width going to zero) is
    measured as accurately as the rest.
    """
    u = np.asarray(u, float)
    v = np.asarray(v, float).reshape(len(u), -1)
    du = np.broadcast_to(np.asarray(du, float), u.shape)
    (_, dp), (e, de) = patch.rulings(u, 1)

    def d(h):
        (pa, ea), (pb, eb) = development.rulings(u + h), development.rulings(u - h)
        return (pa - pb) / (2 * h[:, None]), (ea - eb) / (2 * h[:, None])

    exact = development.ruling_derivatives(u)
    if exact is not None:
        dp2, de2 = exact
    else:
        (d1p, d1e), (d2p, d2e), (d4p, d4e) = d(du), d(du / 2), d(du / 4)
        dp2, de2 = _richardson(d1p, d2p, d4p), _richardson(d1e, d2e, d4e)
    _, e2 = development.rulings(u)

    def form(dp, de, e):       # X_u = p' + v e' on (n, k) points, X_v = e along each ruling
        xu = dp[:, None, :] + v[..., None] * de[:, None, :]
        return _first_form(xu, np.broadcast_to(e[:, None, :], xu.shape))

    return _largest_strain(form(dp, de, e), form(dp2, de2, e2))
