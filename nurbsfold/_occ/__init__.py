"""The OCCT adapter of nurbsfold: the only package that imports OCP and build123d (the latter only to
hand shapes to users).

Everything geometric the rest of the library does runs on :class:`~nurbsfold.geometry.nurbs.NurbsCurve`
and numpy arrays; this package converts those to and from OCCT B-splines and wraps the handful of
OCCT algorithms the library needs (faces on surfaces, sewing, splitting, offsetting to solids,
STEP input and output, mass properties, curvature).

Conventions
-----------
* Knot vectors are *full* (clamped, every knot repeated by its multiplicity) on the numpy side and
  distinct knots + multiplicities on the OCCT side.
* A ruled sheet surface has U along the directrix (degree ``n``) and V along the straight
  rulings (degree 1, ``v`` in ``[0, 1]``).
* Shapes are returned as raw OCCT shapes, downcast to their class (``TopoDS_Face``,
  ``TopoDS_Shell``, ``TopoDS_Solid``, ``TopoDS_Compound``); functions accept those or build123d
  objects.  Nothing here imports build123d except :func:`to_build123d`, which wraps what the
  public API hands to users (``Panel.face()``, ``FoldedModel.faces()``/``shell()``,
  ``SheetSolid.shape``, ``DevelopablePatch.to_face()``): building and writing a model loads OCP only.
Modules, one job each: :mod:`.convert` (B-splines, surfaces and faces to and from OCCT),
:mod:`.step_io` (STEP files), :mod:`.xcaf` (STEP assemblies with names and colours), :mod:`.shapes` (sewing, moving, splitting, offsetting, fusing,
solids, prisms), :mod:`.queries` (what OCCT says about a face: bounds, surface data, curvature,
adjacency, samples, triangulations), :mod:`.collisions` (faces passing through each other), and
:mod:`.common` (what they share: sub-shapes, sewing, validity, area, volume).  This package
re-exports every public function of them, so the rest of the library writes ``_occ.sew(...)``.
"""

from __future__ import annotations

from .common import is_valid, area, volume, faces_of, to_build123d
from .convert import (curve_from_occ, curve_to_occ, surface_to_occ, surface_from_occ, face_from_surface,
                      face_from_wire_on_surface, planar_face)
from .queries import (uv_bounds, face_surface_data, point_in_face, gaussian_curvature, face_info, face_inside,
                      face_properties, face_adjacency, edge_samples, triangulate)
from .shapes import (sew, instance, mirror, transform, split_by_plane, thicken, fuse, compound, solid_from_faces,
                     polygon_face, prism)
from .step_io import read_step_faces, write_step
from .xcaf import write_step_assembly

__all__ = ['is_valid', 'area', 'volume', 'faces_of', 'to_build123d', 'curve_to_occ', 'curve_from_occ', 'surface_to_occ',
           'surface_from_occ', 'face_from_surface', 'face_from_wire_on_surface', 'planar_face', 'uv_bounds',
           'face_surface_data', 'point_in_face', 'gaussian_curvature', 'face_info', 'face_inside',
           'face_properties', 'face_adjacency', 'edge_samples', 'triangulate', 'sew', 'instance', 'mirror',
           'transform', 'split_by_plane', 'thicken', 'fuse', 'compound', 'solid_from_faces',
           'polygon_face', 'prism', 'read_step_faces', 'write_step', 'write_step_assembly']
