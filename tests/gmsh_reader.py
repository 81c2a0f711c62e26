"""An independent STEP reader for tests: gmsh carries its own OCCT build.

Reading back what nurbsfold wrote with a different program (rather than with OCP) is what makes
the STEP tests meaningful.
"""

from __future__ import annotations

import contextlib

import gmsh


@contextlib.contextmanager
def _opened(path, name: str):
    """gmsh with the STEP file at ``path`` imported (loose faces kept next to solids)."""
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(name)
        # highestDimOnly=False: keep loose faces next to solids (the default drops them)
        gmsh.model.occ.importShapes(str(path), highestDimOnly=False)
        gmsh.model.occ.synchronize()
        yield
    finally:
        gmsh.finalize()


def read_step_gmsh(path) -> dict:
    """Read a STEP file with gmsh and return its mass properties.

    Returns
    -------
    dict
        ``volumes`` (one per solid), ``areas`` (one per face), ``n_faces``, ``n_solids``.
    """
    with _opened(path, "read_step"):
        volumes = [gmsh.model.occ.getMass(3, tag) for _, tag in gmsh.model.getEntities(3)]
        areas = [gmsh.model.occ.getMass(2, tag) for _, tag in gmsh.model.getEntities(2)]
    return dict(volumes=volumes, areas=areas, n_faces=len(areas), n_solids=len(volumes))


def panel_areas_gmsh(path, panels, order: int = 24) -> list[float]:
    """The area of each panel of a model, integrated over the surfaces *as gmsh reads them*.

    gmsh's ``getMass`` uses OCCT's default surface integration, which is only good to about 1e-4
    on B-spline faces.  Here each panel's face is found among the file's surfaces (by evaluating
    gmsh's surface at the panel's middle parameters), and |X_u × X_v| from gmsh's own derivatives
    is integrated by Gauss–Legendre over the panel's region u0 <= u <= u1,
    lower(u) <= v <= upper(u), per knot span — so the geometry comes from the file, the region from
    the model.
    """
    import numpy as np

    x, w = np.polynomial.legendre.leggauss(order)
    with _opened(path, "areas"):
        tags = [tag for _, tag in gmsh.model.getEntities(2)]
        out = []
        for panel in panels:
            uc = float(np.mean(panel.domain))
            vc = float(panel.v([uc], [0.5])[0])
            target = panel.points3d([uc], [0.5])[0]
            tag = min(tags, key=lambda t: np.linalg.norm(np.array(gmsh.model.getValue(2, t, [uc, vc])) - target))
            bp = panel.basis.breakpoints
            us = np.concatenate([(a + b) / 2 + (b - a) / 2 * x for a, b in zip(bp[:-1], bp[1:])])
            wu = np.concatenate([(b - a) / 2 * w for a, b in zip(bp[:-1], bp[1:])])
            lo = panel.v(us, np.zeros_like(us))
            hi = panel.v(us, np.ones_like(us))
            total = 0.0
            for ui, wi, a, b in zip(us, wu, lo, hi):
                vs = (a + b) / 2 + (b - a) / 2 * x
                uv = np.ravel(np.column_stack([np.full_like(vs, ui), vs]))
                d = np.array(gmsh.model.getDerivative(2, tag, list(uv))).reshape(-1, 6)
                jac = np.linalg.norm(np.cross(d[:, :3], d[:, 3:]), axis=1)
                total += wi * (b - a) / 2 * float(np.dot(w, jac))
            out.append(total)
    return out


def boundary_bounds_gmsh(path, samples: int = 257):
    """Bounding box ``(2, 3)`` of every curve of the file, sampled through gmsh's own evaluation.

    gmsh's ``getBoundingBox`` is that of the control nets (loose on B-spline faces); the curves
    evaluated over their exact parameter ranges give the box of the boundary, which is the box of
    a ruled sheet (every ruling is a segment between two boundary curves).
    """
    import numpy as np

    with _opened(path, "bounds"):
        points = []
        for _, tag in gmsh.model.getEntities(1):
            lo, hi = gmsh.model.getParametrizationBounds(1, tag)
            t = np.linspace(lo[0], hi[0], samples)
            points.append(np.array(gmsh.model.getValue(1, tag, list(t))).reshape(-1, 3))
    points = np.concatenate(points)
    return np.array([points.min(axis=0), points.max(axis=0)])


def step_labels_gmsh(path) -> list[tuple[str, tuple]]:
    """The name and colour (r, g, b, a in 0..255) gmsh reads for every solid of a STEP file
    (``Geometry.OCCImportLabels``: the names of the STEP products, the colours of their styles)."""
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("Geometry.OCCImportLabels", 1)
        gmsh.model.add("labels")
        gmsh.model.occ.importShapes(str(path))
        gmsh.model.occ.synchronize()
        return [(gmsh.model.getEntityName(3, tag), tuple(gmsh.model.getColor(3, tag)))
                for _, tag in gmsh.model.getEntities(3)]
    finally:
        gmsh.finalize()
