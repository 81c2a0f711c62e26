"""Polygon meshes: method (a)'s folded mesh with its planar twin, the model made of one, and its
measurements.

- :mod:`.fold_mesh`: :class:`~.fold_mesh.FoldMesh` (a folded mesh and its flat twin) and OBJ files;
- :mod:`.model`: :class:`~.model.MeshModel`, a folded model whose panels are mesh faces;
- :mod:`.metrics`: :class:`~.metrics.MeshMetrics` and the per-edge, per-vertex measurements.
"""
