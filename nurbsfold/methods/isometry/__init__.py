"""Method (a): isometry enforcement on meshes (the paper, section 2(a)).

- :mod:`.enforcement`: the solver (Newton / dynamic relaxation), :func:`~.enforcement.flatten`,
  :func:`~.enforcement.equalize`;
- :mod:`.problem`: the goals bound to the coordinate vector (its :mod:`.frames`), what both backends
  work on; :mod:`.newton` and :mod:`.relax`: the two backends;
- :mod:`.goals`: the goals it satisfies, in the manner of Kangaroo (lengths, anchors, planarity...);
- :mod:`.sparse_solve`: the sparse normal-equation solvers behind Newton's steps;
- :mod:`.on_mesh`: method (a) on a user's own mesh (creases found by fold angle);
- :mod:`.strip_fit`: smooth NURBS strips fitted to a solved ruling mesh.

The names of :mod:`.enforcement` are re-exported here (``nurbsfold.methods.isometry.solve``); the
others are imported from their modules (so that ``solve`` does not load OpenCascade).
"""

from .enforcement import SolveResult, equalize, flatten, solve

__all__ = ["SolveResult", "solve", "flatten", "equalize"]
