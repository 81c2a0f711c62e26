"""From method (a)'s mesh to NURBS: 1×n B-spline strips through the converged rulings.

The seed calls this the stepping stone from (a) to (b) and (c): the rulings of a converged ruling
mesh are straight edges, so the curved panels are fitted by ruled surfaces whose two boundary
curves interpolate the rulings' ends — degree 1 along the rulings, cubic across.  A ruling mesh
with planar quads is a *discrete* developable; its interpolating ruled surface is developable
only in the limit, so every strip reports how far it is:

- ``defect``: the largest det[p', q', q − p] / (|q − p| max(|p'|, |q'|)²) over dense rulings —
  the same measure :class:`~nurbsfold.geometry.patch.DevelopablePatch` checks (a sine; 0 if developable);
- ``gaussian``: the largest |K|·L² (OCCT's Gaussian curvature of the fitted face times the size
  squared), the figure :meth:`~nurbsfold.sheet.model.FoldedModel.metrics` reports for smooth models;
- ``facet_distance``: the largest distance between the fitted surface and the mesh's planar
  faces (surface points over each quad against the quad's plane), relative to the mesh size — how
  far the planar-faced mesh is from the smooth surface it stands for.

Examples
--------
>>> from nurbsfold.designs.tripod_isometry import build_isometry_tripod
>>> fit = fit_strips(build_isometry_tripod("plane", resolution=8).mesh_model)
>>> len(fit.strips), fit.defect < 1e-2, fit.facet_distance < 1e-2
(9, True, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import make_interp_spline

from ... import _occ
from ...errors import InputError
from ...geometry.nurbs import NurbsCurve
from ...geometry.patch import DevelopablePatch
from ...tolerances import Tolerance

_ANY = Tolerance(developable=np.inf)
_SHORT = 1e-2        # rulings shorter than this fraction of the panel's longest are left out


@dataclass
class StripFit:
    panel: str
    patch: DevelopablePatch
    rulings: int
    defect: float
    gaussian: float
    facet_distance: float


@dataclass
class StripFits:
    strips: list = field(default_factory=list)
    failures: list = field(default_factory=list)   # panels whose strip could not be fitted, why

    @property
    def defect(self) -> float:
        return max((s.defect for s in self.strips), default=0.0)

    @property
    def gaussian(self) -> float:
        return max((s.gaussian for s in self.strips), default=0.0)

    @property
    def facet_distance(self) -> float:
        return max((s.facet_distance for s in self.strips), default=0.0)

    def as_dict(self) -> dict:
        return {"strips": len(self.strips), "failures": self.failures, "developability_defect": self.defect,
                "gaussian_curvature_KL2": self.gaussian, "facet_distance": self.facet_distance,
                "per_strip": [{"panel": s.panel, "rulings": s.rulings, "defect": s.defect,
                               "gaussian_curvature_KL2": s.gaussian, "facet_distance": s.facet_distance}
                              for s in self.strips]}


def _parameters(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    mid = (p + q) / 2
    step = np.linalg.norm(np.diff(mid, axis=0), axis=1) + np.linalg.norm(np.diff(q - p, axis=0), axis=1)
    u = np.r_[0.0, np.cumsum(step)]
    return u / u[-1]


def _interpolant(u: np.ndarray, pts: np.ndarray, degree: int) -> NurbsCurve:
    spl = make_interp_spline(u, pts, k=min(degree, len(u) - 1))
    return NurbsCurve(spl.k, spl.t, spl.c)


def fit_strip(p: np.ndarray, q: np.ndarray, *, degree: int = 3, name: str = "") -> DevelopablePatch:
    """The ruled surface whose boundary curves interpolate the ruling ends ``p[i]``, ``q[i]``."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    if p.shape != q.shape or p.ndim != 2 or p.shape[1] != 3 or len(p) < 2:
        raise InputError(f"fit_strip {name!r}: expected two (k, 3) arrays of ruling ends with k >= 2")
    u = _parameters(p, q)
    if np.any(np.diff(u) <= 0):
        raise InputError(f"fit_strip {name!r}: two consecutive rulings coincide")
    return DevelopablePatch(_interpolant(u, p, degree), _interpolant(u, q, degree), tolerance=_ANY, name=name)


def _facet_distance(patch: DevelopablePatch, quads: np.ndarray, v3: np.ndarray, u: np.ndarray) -> float:
    """Surface points over each strip quad against the quad's plane."""
    if not len(quads):
        return 0.0
    t = np.linspace(0.0, 1.0, 5)
    uu = (u[:-1, None] * (1 - t) + u[1:, None] * t)                   # (strips, 5)
    pts = patch.points(np.repeat(uu, 5, axis=1).ravel(), np.tile(t, uu.size)).reshape(len(u) - 1, 25, 3)
    a, b, c, d = (v3[quads[:, k]] for k in range(4))
    n = np.cross(c - a, d - b)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    centre = (a + b + c + d) / 4
    return float(np.abs(np.einsum("ijk,ik->ij", pts - centre[:, None], n)).max())


def fit_strips(mm, *, degree: int = 3, curvature_samples: int = 7) -> StripFits:
    """Fit every curved panel of a ruling mesh model with a 1×n B-spline strip and measure it.

    Planar panels need no fit (they are exact as they are).  Rulings shorter than 1 % of the
    panel's longest (a leg's tip, where they shrink to a point) are left out of the fit; a panel
    whose interpolating strip would have crossing rulings is listed in ``failures`` with the
    reason.

    Examples
    --------
    The strips through a fine ruling mesh of a folded cylinder wall: developable to rounding,
    the mesh's faces within 2e-4 of the mesh size from them.

    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold, ruling_mesh
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> wall = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])        # two cylinder panels, one crease
    >>> from nurbsfold import fit_strips
    >>> fit = fit_strips(ruling_mesh(wall, rulings=32))
    >>> [(s.panel, s.rulings, s.patch.kind) for s in fit.strips], fit.failures
    ([('patch 0.1a', 33, 'cylinder'), ('patch 0.1b', 33, 'cylinder')], [])
    >>> fit.defect < 1e-12, fit.gaussian < 1e-12, f"{fit.facet_distance:.1e}"
    (True, True, '1.9e-04')
    """
    v3 = mm.mesh.vertices3d
    size = mm.mesh.size
    out = StripFits()
    for k, (name, kind) in enumerate(zip(mm.panel_names, mm.panel_kinds)):
        if kind == "plane":
            continue
        rows = [r for panel, r in mm.rulings if panel == k]
        length = np.array([np.linalg.norm(v3[r[-1]] - v3[r[0]]) for r in rows])
        rows = [r for r, n in zip(rows, length) if n > _SHORT * length.max()]
        if len(rows) < 2:
            continue
        p = np.array([v3[r[0]] for r in rows])
        q = np.array([v3[r[-1]] for r in rows])
        try:
            patch = fit_strip(p, q, degree=degree, name=f"{name} fit")
        except InputError as exc:            # the interpolants' rulings cross: no smooth strip
            out.failures.append(f"{name}: {exc}")
            continue
        u = _parameters(p, q)
        quads = np.array([[rows[i][0], rows[i + 1][0], rows[i + 1][-1], rows[i][-1]] for i in range(len(rows) - 1)])
        g = np.linspace(0.02, 0.98, curvature_samples)
        uv = np.stack(np.meshgrid(g, np.linspace(0.02, 0.98, 5), indexing="ij"), -1).reshape(-1, 2)
        curvature = _occ.gaussian_curvature(patch.to_face(occ=True), uv)
        out.strips.append(StripFit(name, patch, len(rows), patch.defect,
                                   float(np.abs(curvature).max()) * patch.size ** 2,
                                   _facet_distance(patch, quads, v3, u) / size))
    return out
