"""The model protocol: what every folded model offers, whatever it is made of.

Two kinds of model implement :class:`SheetModel`: the smooth
:class:`~nurbsfold.sheet.model.FoldedModel` (B-spline panels: methods (b) and (c)) and the
:class:`~nurbsfold.meshes.model.MeshModel` (planar facets: method (a)).  The exporters
(:func:`nurbsfold.export.bundle.write_outputs` and the writers it calls), the analysis, the
advisor and the comparison take any :class:`SheetModel` and ask it only what this protocol
defines; docs/architecture.md says how a new kind of model or a new exporter plugs in.

A model gives, on demand:

- its ``name``, ``size`` (the diagonal of its folded bounding box, mm), whether it is ``exact``
  (B-spline panels: it also has ``panels``, ``creases``, ``seams``) or faceted (a mesh: it also has
  ``mesh``, ``face_panel``, ``creases`` as vertex polylines and ``crease_names``), and the names and
  patch kinds of its panels (``panel_names``, ``panel_kinds``);
- :meth:`~SheetModel.metrics`: one :class:`~nurbsfold.sheet.metrics.Metrics`;
- :meth:`~SheetModel.flat_pattern`: the :class:`~nurbsfold.sheet.pattern.FlatPattern`
  (outline, mountain and valley creases, rulings) for DXF and SVG;
- :meth:`~SheetModel.faces` and :meth:`~SheetModel.shell`: its B-rep (OCCT faces, sewn), as
  build123d objects, or with ``occ=True`` as raw OCCT shapes (what the library's own code uses, so
  that it never imports build123d);
- :meth:`~SheetModel.solid`: the sheet thickened (:class:`~nurbsfold.sheet.solid.SheetSolid`);
- :meth:`~SheetModel.fold_data`: vertices, faces and edges with assignment and fold angle
  (:class:`FoldData`, what a FOLD file holds);
- :meth:`~SheetModel.preview`: what a picture of it draws (:class:`Preview`);
- :meth:`~SheetModel.summary`: its own entries of a report (``{"model": {...}}`` or
  ``{"mesh": {...}}``).

Examples
--------
>>> import numpy as np
>>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold, ruling_mesh
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
>>> wall = mirror_fold(FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])]),
...                    [([0, 0, 80.0], [1, 1, 1])])
>>> mesh = ruling_mesh(wall, rulings=8)
>>> [isinstance(m, SheetModel) for m in (wall, mesh)], [m.exact for m in (wall, mesh)]
([True, True], [True, False])
>>> [len(m.fold_data().faces) > 0 for m in (wall, mesh)]
[True, True]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class FoldData:
    """A model as vertices, faces and edges: the crease pattern (2D) and the folded form (3D).

    ``edges`` are vertex pairs; ``assignment`` per edge ``"B"`` (boundary), ``"M"`` / ``"V"``
    (mountain / valley crease), ``"F"`` (any other interior edge); ``angles`` the signed fold
    angle per edge in degrees (valley > 0, 0 on the boundary).  ``pattern_extra`` and
    ``folded_extra`` are extra entries of the two frames (e.g. the creases as curves).
    """

    title: str
    vertices2d: np.ndarray
    vertices3d: np.ndarray
    faces: list
    edges: list
    assignment: list
    angles: list
    pattern_extra: dict = field(default_factory=dict)
    folded_extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Preview:
    """What a picture of a model draws: ``panels`` as (n, m, 3) point grids (smooth panels),
    ``creases`` as ``(points (k, 3), layer)`` polylines (layer ``MOUNTAIN`` or ``VALLEY``) and
    ``facets`` as (k, 3) polygons (mesh faces)."""

    panels: list
    creases: list
    facets: list = field(default_factory=list)


@runtime_checkable
class SheetModel(Protocol):
    """A folded sheet: see the module docstring.  (``size`` is part of the protocol too, but not
    of the ``isinstance`` check: on a smooth model it is measured, not stored.)"""

    name: str
    exact: ClassVar[bool]
    panel_names: list
    panel_kinds: list

    def metrics(self): ...

    def flat_pattern(self): ...

    def faces(self, *, occ: bool = False) -> list: ...

    def shell(self, *, occ: bool = False): ...

    def solid(self, thickness: float, *, fuse: bool = False, offset="mid", occ: bool = False): ...

    def fold_data(self) -> FoldData: ...

    def preview(self) -> Preview: ...

    def summary(self) -> dict: ...
