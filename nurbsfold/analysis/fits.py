"""Least-squares fits used by the analysis (numpy only, vectorised).

Every fit returns its parameters and the largest residual as a distance (mm) or a sine, so the
caller can make it relative to the size it cares about.

- :func:`plane_fit`, :func:`line_fit`, :func:`circle_fit`, :func:`conic_fit`: point sets;
- :func:`common_direction`: the direction all normals are perpendicular to (a cylinder);
- :func:`common_point`: the point all tangent planes pass through (a cone's apex);
- :func:`ruling_regression`: where consecutive ruling lines meet (a developable's edge of regression).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def unit(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to unit length (zero rows stay zero)."""
    v = np.asarray(v, float)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def extent(points: np.ndarray) -> float:
    """Diagonal of the bounding box of ``points`` (0 for fewer than two)."""
    p = np.asarray(points, float).reshape(-1, np.shape(points)[-1])
    return float(np.linalg.norm(p.max(axis=0) - p.min(axis=0))) if len(p) > 1 else 0.0


def plane_fit(points) -> tuple[np.ndarray, np.ndarray, float]:
    """Best plane (centroid, unit normal) and the largest distance of a point from it."""
    p = np.asarray(points, float)
    c = p.mean(axis=0)
    if len(p) < 3:
        return c, np.array([0.0, 0.0, 1.0]), 0.0
    normal = np.linalg.svd(p - c, full_matrices=False)[2][-1]
    return c, normal, float(np.abs((p - c) @ normal).max())


def line_fit(points) -> tuple[np.ndarray, np.ndarray, float]:
    """Best line (centroid, unit direction) and the largest distance of a point from it."""
    p = np.asarray(points, float)
    c = p.mean(axis=0)
    d = np.linalg.svd(p - c, full_matrices=False)[2][0]
    r = (p - c) - np.outer((p - c) @ d, d)
    return c, d, float(np.linalg.norm(r, axis=1).max())


def _plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = np.eye(3)[int(np.argmin(np.abs(normal)))]
    e1 = unit(np.cross(normal, a))
    return e1, np.cross(normal, e1)


@dataclass(frozen=True)
class Circle:
    centre: np.ndarray
    normal: np.ndarray
    radius: float
    error: float          # largest distance of a point from the circle (mm)


def circle_fit(points) -> Circle:
    """Best circle in 3D: the best plane, then an algebraic (Kåsa) circle in it, refined by a few
    Gauss–Newton steps on the geometric distances."""
    p = np.asarray(points, float)
    c, n, off = plane_fit(p)
    e1, e2 = _plane_basis(n)
    xy = np.stack([(p - c) @ e1, (p - c) @ e2], axis=1)
    a = np.column_stack([xy, np.ones(len(xy))])
    sol, *_ = np.linalg.lstsq(a, np.sum(xy ** 2, axis=1), rcond=None)
    m = sol[:2] / 2
    r = float(np.sqrt(max(sol[2] + m @ m, 0.0)))
    for _ in range(3):
        d = xy - m
        dist = np.linalg.norm(d, axis=1)
        if np.any(dist == 0):
            break
        jac = np.column_stack([-d / dist[:, None], -np.ones(len(d))])
        step, *_ = np.linalg.lstsq(jac, -(dist - r), rcond=None)
        m, r = m + step[:2], r + step[2]
    radial = np.linalg.norm(xy - m, axis=1) - r
    height = (p - c) @ n
    err = float(np.sqrt(radial ** 2 + height ** 2).max()) if len(p) else 0.0
    return Circle(c + m[0] * e1 + m[1] * e2, n, abs(float(r)), err if np.isfinite(err) else np.inf)


@dataclass(frozen=True)
class Conic:
    kind: str             # "ellipse", "parabola", "hyperbola"
    coefficients: np.ndarray   # a x² + b xy + c y² + d x + e y + f = 0 in the plane's (e1, e2) frame
    origin: np.ndarray
    normal: np.ndarray
    error: float          # largest (first-order, Sampson) distance of a point from the conic (mm)


def conic_fit(points) -> Conic:
    """Best conic in the best plane of ``points`` (algebraic fit, Sampson distance as the error;
    the out-of-plane distance counts too)."""
    p = np.asarray(points, float)
    c, n, off = plane_fit(p)
    e1, e2 = _plane_basis(n)
    s = max(extent(p), 1e-300)
    x, y = ((p - c) @ e1) / s, ((p - c) @ e2) / s
    design = np.column_stack([x * x, x * y, y * y, x, y, np.ones(len(x))])
    coef = np.linalg.svd(design, full_matrices=False)[2][-1]
    a, b, cc, d, e, _ = coef
    gx, gy = 2 * a * x + b * y + d, b * x + 2 * cc * y + e
    grad = np.sqrt(gx ** 2 + gy ** 2)
    sampson = np.abs(design @ coef) / np.where(grad > 0, grad, np.inf) * s
    disc = b * b - 4 * a * cc
    scale = max(abs(a), abs(b), abs(cc), 1e-300)
    kind = "parabola" if abs(disc) <= 1e-9 * scale ** 2 else ("ellipse" if disc < 0 else "hyperbola")
    return Conic(kind, coef, c, n, float(max(sampson.max(initial=0.0), off)))


def common_direction(normals) -> tuple[np.ndarray, float]:
    """The unit direction d most nearly perpendicular to every normal, and max |n·d| (a sine)."""
    nrm = unit(np.asarray(normals, float))
    d = np.linalg.svd(nrm, full_matrices=False)[2][-1]
    return d, float(np.abs(nrm @ d).max())


def common_point(points, normals) -> tuple[np.ndarray, float]:
    """The point A nearest to every tangent plane (point, normal) in the least-squares sense, and
    the largest distance max |n·(A − p)|.  ``inf`` when the planes do not pin a point (all
    normals perpendicular to one direction: a cylinder or a plane)."""
    p, nrm = np.asarray(points, float), unit(np.asarray(normals, float))
    a = nrm.T @ nrm
    w = np.linalg.eigvalsh(a)
    if w[0] <= 1e-10 * max(w[-1], 1e-300):
        return np.full(3, np.nan), np.inf
    apex = np.linalg.solve(a, nrm.T @ np.einsum("ij,ij->i", nrm, p))
    return apex, float(np.abs(np.einsum("ij,ij->i", nrm, apex - p)).max())


def ruling_regression(points, directions) -> np.ndarray:
    """Points where consecutive ruling lines (point, direction), ordered along the surface, come
    closest to each other: samples of the edge of regression (NaN where two are parallel)."""
    p, d = np.asarray(points, float), unit(np.asarray(directions, float))
    p0, p1, d0, d1 = p[:-1], p[1:], d[:-1], d[1:]
    w = p0 - p1
    b = np.einsum("ij,ij->i", d0, d1)
    den = 1 - b * b
    dd, ee = np.einsum("ij,ij->i", d0, w), np.einsum("ij,ij->i", d1, w)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 1e-14, (b * ee - dd) / den, np.nan)
        t = np.where(den > 1e-14, (ee - b * dd) / den, np.nan)
    return ((p0 + s[:, None] * d0) + (p1 + t[:, None] * d1)) / 2
