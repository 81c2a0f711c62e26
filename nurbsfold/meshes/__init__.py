"""Polygon meshes: method (a)'s folded mesh with its planar twin, the model made of one, and its
measurements.

- :mod:`.fold_mesh`: :class:`~.fold_mesh.FoldMesh` (a folded mesh and its flat twin) and OBJ files;
- :mod:`.model`: :class:`~.model.MeshModel`, a folded model whose panels are mesh faces;
- :mod:`.metrics`: the measurements of a mesh model (its figures of :class:`~nurbsfold.sheet.metrics.Metrics`),
  per edge and per vertex;
- :mod:`.pattern`: its flat pattern and FOLD data, every edge labelled by its role;
- :mod:`.brep`: its planar OCCT faces, shell and per-face prisms.
"""
