"""A mesh model as B-rep: planar OCCT faces, their sewn shell and the per-face prisms of its solid.

* the shell: one planar face per mesh face, sewn.  A quad that is not planar to :data:`PLANARITY`
  of its size (and to OCCT's 1e-7 mm, the plane tolerance of a polygon face) is split into two
  triangles along its 0-2 diagonal (:func:`mesh_polygons`);
* the solid: every such polygon extruded by the thickness along its unit normal, a compound of
  per-face prisms, each checked with BRepCheck.  The normal is the right-hand normal of the face's
  vertex order, i.e. the sheet's +z side when the faces are counter-clockwise in the flat pattern
  (as :func:`~nurbsfold.meshes.model.ruling_mesh` makes them), the side the smooth models thicken
  to; a negative thickness goes to the other side.  The volume is the 3D area times the thickness
  (prisms of neighbouring faces overlap inside a fold and leave a wedge outside it).
"""

from __future__ import annotations

import numpy as np

from .. import _occ
from ..errors import GeometryError
from ..geometry.polygons import newell_vectors
from ..sheet.solid import SheetSolid
from ..sheet.offset import SheetOffset
from ..sheet.thickness import check_thickness
from .metrics import quad_planarity


#: A quad whose diagonals miss each other by more than this fraction of its longer diagonal is
#: written as two triangles.
PLANARITY = 1e-7
_OCC_PLANE = 1e-7     # mm: what a polygon face takes for planar at OCCT's default tolerance


def mesh_polygons(mesh, planarity: float = PLANARITY) -> list[np.ndarray]:
    """The faces of ``mesh`` as planar polygons (vertex index arrays, in face order).

    Triangles are kept; a quad is kept when the distance of its diagonals (times the sine of their
    angle, :func:`~nurbsfold.meshes.metrics.quad_planarity`) is at most ``planarity`` of its longer
    diagonal and at most 1e-7 mm, and is split into the triangles (0, 1, 2), (0, 2, 3) otherwise.
    """
    split = set()
    q = mesh.quads
    if len(q):
        v = mesh.vertices3d
        diag = np.maximum(np.linalg.norm(v[q[:, 2]] - v[q[:, 0]], axis=1),
                          np.linalg.norm(v[q[:, 3]] - v[q[:, 1]], axis=1))
        split = set(mesh.quad_ids[quad_planarity(v, q) > np.minimum(planarity * diag, _OCC_PLANE)].tolist())
    out = []
    for f, face in enumerate(mesh.faces):
        face = np.array(face)
        out += [face[[0, 1, 2]], face[[0, 2, 3]]] if f in split else [face]
    return out


def polygon_areas(points: np.ndarray, polygons: list[np.ndarray]) -> np.ndarray:
    """Areas of planar polygons (vertex index arrays into 3D or 2D ``points``), ``(P,)``."""
    return np.linalg.norm(newell_vectors(points, polygons), axis=1) / 2


def mesh_faces(mm, polygons: list[np.ndarray] | None = None) -> list:
    """One planar OCCT face per polygon (:func:`mesh_polygons`), normals along the vertex order."""
    polygons = polygons if polygons is not None else mesh_polygons(mm.mesh)
    v = mm.mesh.vertices3d
    return [_occ.polygon_face(v[p]) for p in polygons]


def mesh_shell(mm, faces: list | None = None):
    """The folded mesh as one sewn shell of planar faces (a compound of shells if it falls apart).

    Raises
    ------
    GeometryError
        If sewing loses or merges faces.
    """
    faces = faces if faces is not None else mesh_faces(mm)
    shell = _occ.sew(faces, allow_many=True)
    got = len(_occ.faces_of(shell))
    if got != len(faces):
        raise GeometryError(f"mesh shell: sewing {len(faces)} planar faces gave {got} faces")
    return shell


def mesh_solid(mm, thickness: float, faces: list | None = None,
               polygons: list[np.ndarray] | None = None, *, offset="mid") -> SheetSolid:
    """The sheet as per-face prisms: every polygon extruded by ``thickness`` along its unit normal,
    from its offset −K·T to (1 − K)·T (``offset``: ``inner`` K = 0, ``mid`` 0.5, ``outer`` 1, or K;
    the prisms of a mesh are not mitred).

    ``faces`` (from :func:`mesh_faces`) must belong to ``polygons`` when both are given.

    Raises
    ------
    InputError
        If ``thickness`` is zero or not a number.
    ExportError
        If a prism is not a valid solid (BRepCheck).
    """
    check_thickness(thickness)
    polygons = polygons if polygons is not None else mesh_polygons(mm.mesh)
    faces = faces if faces is not None else mesh_faces(mm, polygons)
    normals = newell_vectors(mm.mesh.vertices3d, polygons)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    sheet = SheetOffset(thickness, offset)
    if sheet.inner:
        faces = [_occ.transform(f, np.eye(3), sheet.inner * n) for f, n in zip(faces, normals)]
    solids = [_occ.prism(f, thickness * n) for f, n in zip(faces, normals)]
    return SheetSolid(_occ.compound(solids), "per-face prisms", float(sum(_occ.volume(s) for s in solids)),
                      len(solids), checked=True)
