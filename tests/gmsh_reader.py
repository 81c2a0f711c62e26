"""An independent STEP reader for tests: gmsh carries its own OCCT build.

Reading back what nurbsfold wrote with a different program (rather than with OCP) is what makes
the STEP tests meaningful.
"""

from __future__ import annotations

import gmsh


def read_step_gmsh(path) -> dict:
    """Read a STEP file with gmsh and return its mass properties.

    Returns
    -------
    dict
        ``volumes`` (one per solid), ``areas`` (one per face), ``n_faces``, ``n_solids``.
    """
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("read_step")
        # highestDimOnly=False: keep loose faces next to solids (the default drops them)
        gmsh.model.occ.importShapes(str(path), highestDimOnly=False)
        gmsh.model.occ.synchronize()
        volumes = [gmsh.model.occ.getMass(3, tag) for _, tag in gmsh.model.getEntities(3)]
        areas = [gmsh.model.occ.getMass(2, tag) for _, tag in gmsh.model.getEntities(2)]
    finally:
        gmsh.finalize()
    return dict(volumes=volumes, areas=areas, n_faces=len(areas), n_solids=len(volumes))
