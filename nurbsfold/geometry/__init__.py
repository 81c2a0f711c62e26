"""Geometry: the curves and surfaces every design is made of, and their developments.

Layer 1 of the library (above :mod:`nurbsfold.errors`, :mod:`nurbsfold.tolerances`,
:mod:`nurbsfold.atomic` and the OCCT adapter :mod:`nurbsfold._occ`):

- :mod:`.nurbs`: :class:`~.nurbs.NurbsCurve`, clamped (rational) B-spline curves, and their algebra;
- :mod:`.fitting`: fitting a B-spline to a curve given as a function of its parameter;
- :mod:`.patch`: :class:`~.patch.DevelopablePatch`, the ruled 1×n patch X(u, v) = p(u) + v·e(u);
- :mod:`.develop`: :class:`~.develop.Development`, a patch's isometric flat image;
- :mod:`.strain`: how far a development is from an isometry;
- :mod:`.graph`: chains of edges (crease polylines of meshes and B-reps).
- :mod:`.grid_boxes`: box hierarchies of grid meshes (which triangles of two meshes may meet).
"""
