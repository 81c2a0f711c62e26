"""Mesh models for method (a): a folded mesh with its planar twin, labelled by panels and creases.

:func:`ruling_mesh` samples a :class:`~nurbsfold.sheet.model.FoldedModel` along its rulings
(the paper's ruling mesh): every curved panel becomes a strip of quads between ``rulings + 1`` rulings, spaced by
equal turning of the sheet plus equal length, each ruling cut into ``segments`` edges; a planar
panel gets ``segments`` strips (it needs no more to be exact).  Panels are welded where their samples coincide in 3D and in the flat pattern, quads that
collapse at a cone's apex become triangles ("cone fans"), and the creases become vertex
polylines.  Samples match across creases (both sides share u) and along seams when every seam
joins rulings or a planar panel's edge to a ruling; a mismatch (a T-junction) is refused.

A :class:`MeshModel` is what method (a) works on and returns: the :class:`~nurbsfold.meshes.fold_mesh.FoldMesh`
(3D and 2D), which panel each face belongs to, the rulings and the creases as vertex lists.
:meth:`MeshModel.metrics` measures it (:mod:`nurbsfold.meshes.metrics`).

Examples
--------
>>> from nurbsfold.designs.tripod import build_tripod
>>> mm = ruling_mesh(build_tripod("plane").model, rulings=8)
>>> mm.mesh.n_vertices, len(mm.creases), len(mm.mesh.boundary_edges) > 0
(58, 9, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import ClassVar

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .._words import count
from ..errors import GeometryError, InputError
from .fold_mesh import FoldMesh

#: How far ruling samples follow the sheet's turning (0: uniform in u, 1: equal turning plus
#: length per strip); halfway keeps tight bends resolved without crowding thin strips.
ADAPT = 0.5
_WELD = 1e-8        # relative to the model size: samples closer than this are one vertex


@dataclass(frozen=True)
class MeshModel:
    """A folded mesh and its planar twin, with the panels, rulings and creases it came from.

    Immutable: new coordinates make a new model (:meth:`with_mesh`); the edge labels, polygons and
    faces derived from it are cached on it.

    Attributes
    ----------
    mesh : FoldMesh
        ``vertices3d``, ``vertices2d`` (the flat pattern), triangles and quads.
    face_panel : (F,) int array
        The panel of every face (index into ``panel_names`` / ``panel_kinds``).
    rulings : list of (panel, int array)
        The vertex indices along every sampled ruling, from the panel's lower to its upper bound.
    creases : list of int arrays
        Every crease as a vertex polyline; ``crease_names`` names them.
    history : dict
        The solver results of the steps that made it (``"flatten"``, ``"equalize"``), if any.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold, ruling_mesh
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> wall = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])        # two cylinder panels, one crease
    >>> mm = ruling_mesh(wall, rulings=8, name="wall")
    >>> mm, mm.panel_names, mm.panel_kinds
    (<MeshModel 'wall': 27 vertices, 16 faces, 2 panels, 1 crease>, ['patch 0.1a', 'patch 0.1b'], ['cylinder', 'cylinder'])
    >>> mm.crease_names, mm.creases[0].tolist() == sorted(mm.creases[0].tolist()), len(mm.rulings)
    (['crease 1 on patch 0'], True, 18)
    >>> len(mm.panel_faces(0)), mm.mesh.vertices2d.shape                # faces of a panel; the twin
    (8, (27, 2))
    """

    mesh: FoldMesh
    name: str
    face_panel: np.ndarray
    panel_names: list
    panel_kinds: list
    rulings: list
    creases: list
    crease_names: list
    history: dict = field(default_factory=dict)

    #: Planar facets, not exact surfaces (see :class:`~nurbsfold.sheet.protocol.SheetModel`).
    exact: ClassVar[bool] = False

    def with_mesh(self, mesh: FoldMesh, **changes) -> "MeshModel":
        """The same labels on new coordinates (same faces)."""
        if len(mesh.faces) != len(self.mesh.faces) or mesh.n_vertices != self.mesh.n_vertices:
            raise InputError("with_mesh: the new mesh must have the same vertices and faces")
        return replace(self, mesh=mesh, **changes)

    @property
    def crease_edges(self) -> np.ndarray:
        """``(k, 2)`` sorted vertex pairs of every crease edge."""
        if not self.creases:
            return np.zeros((0, 2), dtype=np.int64)
        return np.sort(np.concatenate([np.stack([c[:-1], c[1:]], 1) for c in self.creases]), axis=1)

    def panel_faces(self, panel: int) -> np.ndarray:
        return np.flatnonzero(self.face_panel == panel)

    def panel_vertices(self, names) -> np.ndarray:
        """Vertex indices of every face of the panels whose name starts with one of ``names``."""
        names = (names,) if isinstance(names, str) else tuple(names)
        ids = [k for k, n in enumerate(self.panel_names) if n.startswith(names)]
        if not ids:
            raise InputError(f"no panel named {', '.join(map(repr, names))}*; panels: {', '.join(self.panel_names)}")
        faces = np.flatnonzero(np.isin(self.face_panel, ids))
        return np.unique(np.concatenate([self.mesh.faces[f] for f in faces]))

    # --------------------------------------------- the model protocol (nurbsfold.sheet.protocol)
    @property
    def size(self) -> float:
        """Diagonal of the bounding box of the folded mesh, mm."""
        return self.mesh.size

    def metrics(self):
        """Measured accuracy of the mesh (a :class:`~nurbsfold.sheet.metrics.Metrics` with the
        mesh figures, :func:`nurbsfold.meshes.metrics.measure`)."""
        from .metrics import measure

        return measure(self)

    @cached_property
    def edge_labels(self):
        """Every edge with its role in the pattern (:func:`nurbsfold.meshes.pattern.mesh_edges`)."""
        from .pattern import mesh_edges

        return mesh_edges(self)

    @cached_property
    def polygons(self) -> list:
        """The faces as planar polygons (:func:`nurbsfold.meshes.brep.mesh_polygons`)."""
        from .brep import mesh_polygons

        return mesh_polygons(self.mesh)

    @cached_property
    def _faces(self) -> list:
        from .brep import mesh_faces

        return mesh_faces(self, self.polygons)

    def faces(self, *, occ: bool = False) -> list:
        """One planar face per polygon (:attr:`polygons`), normals along the vertex order: build123d
        Faces, or raw OCCT faces with ``occ=True``."""
        from .. import _occ

        return [f if occ else _occ.to_build123d(f) for f in map(_occ.instance, self._faces)]

    def shell(self, *, occ: bool = False):
        """The folded mesh as one sewn shell of planar faces (:func:`nurbsfold.meshes.brep.mesh_shell`;
        a build123d Shell, or the raw OCCT shell with ``occ=True``)."""
        from .. import _occ
        from .brep import mesh_shell

        shell = mesh_shell(self, self._faces)
        return shell if occ else _occ.to_build123d(shell)

    def solid(self, thickness: float, *, fuse: bool = False, offset="mid", occ: bool = False):
        """Every polygon extruded by ``thickness`` into a prism (:func:`nurbsfold.meshes.brep.mesh_solid`;
        its shapes build123d objects, or raw OCCT shapes with ``occ=True``).

        Raises
        ------
        InputError
            If ``fuse`` is asked for (a mesh model's solid is its per-face prisms) or the
            thickness is not a non-zero number.
        """
        from .brep import mesh_solid

        if fuse:
            raise InputError("fuse applies to smooth models (a mesh model's solid is one prism per face)")
        return mesh_solid(self, thickness, self._faces, self.polygons, offset=offset).handed_out(occ=occ)

    def flat_pattern(self):
        """The flat pattern from ``vertices2d`` (:func:`nurbsfold.meshes.pattern.mesh_pattern`)."""
        from .pattern import mesh_pattern

        return mesh_pattern(self, self.edge_labels)

    def fold_data(self):
        """The mesh as it is, every edge with its assignment and fold angle
        (:func:`nurbsfold.meshes.pattern.mesh_fold_data`)."""
        from .pattern import mesh_fold_data

        return mesh_fold_data(self, self.edge_labels)

    def preview(self):
        """The creases as polylines and the facets (:class:`~nurbsfold.sheet.protocol.Preview`)."""
        from ..sheet.protocol import Preview
        from .pattern import crease_runs

        v3 = self.mesh.vertices3d
        return Preview([], [(v3[line], layer) for _, layer, line in crease_runs(self, self.edge_labels)],
                       facets=[v3[p] for p in self.polygons])

    def summary(self) -> dict:
        """The report's ``mesh`` entry: counts of vertices, faces, edges by role, polygons, panels,
        creases; size and areas."""
        from .brep import polygon_areas
        from .pattern import boundary_loops

        m, asg, polygons = self.mesh, self.edge_labels.assignment, self.polygons
        return {"mesh": {
            "vertices": m.n_vertices, "faces": len(m.faces), "triangles": len(m.triangles),
            "quads": len(m.quads), "edges": len(m.edges), "boundary_edges": int(np.sum(asg == "B")),
            "mountain_edges": int(np.sum(asg == "M")), "valley_edges": int(np.sum(asg == "V")),
            "facet_edges": int(np.sum(asg == "F")), "boundary_loops": len(boundary_loops(m)),
            "polygons": len(polygons), "split_quads": len(polygons) - len(m.faces),
            "panels": len(self.panel_names), "creases": len(self.creases), "size_mm": m.size,
            "area_mm2": float(polygon_areas(m.vertices3d, polygons).sum()),
            "area_2d_mm2": float(polygon_areas(m.vertices2d, polygons).sum())}}

    def __repr__(self) -> str:
        return (f"<MeshModel {self.name!r}: {self.mesh.n_vertices} vertices, {len(self.mesh.faces)} faces, "
                f"{count(len(self.panel_names), 'panel')}, {count(len(self.creases), 'crease')}>")


def _crease_groups(model) -> np.ndarray:
    """Group label of every panel: panels joined by creases share their u samples."""
    index = {id(p): k for k, p in enumerate(model.panels)}
    n = len(model.panels)
    pairs = np.array([[index[id(c.panels[0])], index[id(c.panels[1])]] for c in model.creases]).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def _samples(model, rulings: int, segments: int) -> list[np.ndarray]:
    """The u of every panel's rulings: ``rulings + 1`` on curved panels and on any panel creased
    to one, spaced halfway (:data:`ADAPT`) between uniform in u and equal turning of the sheet plus
    equal length (a tight bend gets more strips than a long flat run); ``segments + 1`` uniform
    ones on the other planar panels."""
    groups = _crease_groups(model)
    out: list = [None] * len(model.panels)
    for g in np.unique(groups):
        members = [model.panels[k] for k in np.flatnonzero(groups == g)]
        domain = members[0].domain
        if all(p.patch.kind == "plane" for p in members):
            u = np.linspace(*domain, segments + 1)
        elif any(not np.allclose(p.domain, domain) for p in members):
            u = np.linspace(*domain, rulings + 1)
        else:
            dense = np.linspace(*domain, 16 * rulings + 1)
            measure = np.zeros(len(dense) - 1)
            for p in members:
                n = p.normals(dense)
                mid = p.points3d(dense, np.full(len(dense), 0.5))
                turn = np.arccos(np.clip(np.einsum("ij,ij->i", n[1:], n[:-1]), -1.0, 1.0))
                measure += turn + np.linalg.norm(np.diff(mid, axis=0), axis=1) / max(p.patch.size, 1e-300)
            cum = np.r_[0.0, np.cumsum(measure)]
            u = np.interp(np.linspace(0.0, cum[-1], rulings + 1), cum, dense)
            u = ADAPT * u + (1 - ADAPT) * np.linspace(*domain, rulings + 1)
            u[0], u[-1] = domain
        for k in np.flatnonzero(groups == g):
            out[k] = u
    return out


def _weld(p3: np.ndarray, p2: np.ndarray, size: float) -> np.ndarray:
    """Representative index of every sample (samples within ``_WELD`` in 3D and 2D are one)."""
    pairs = cKDTree(np.hstack([p3, p2]) / size).query_pairs(_WELD, output_type="ndarray")
    n = len(p3)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def _collapse(face) -> list[int]:
    """Drop cyclically repeated vertices (a quad whose two corners met at an apex)."""
    out = [v for k, v in enumerate(face) if v != face[k - 1]]
    return out if len(set(out)) == len(out) else list(dict.fromkeys(out))


def _check_conforming(mesh: FoldMesh) -> None:
    """Refuse T-junctions: a boundary vertex inside another boundary edge."""
    be = mesh.boundary_edges
    if not len(be):
        return
    v, tol = mesh.vertices3d, 1e-9 * mesh.size
    a, b = v[be[:, 0]], v[be[:, 1]]
    on_boundary = np.unique(be)
    tree = cKDTree(v[on_boundary])
    mids, half = (a + b) / 2, np.linalg.norm(b - a, axis=1) / 2
    for e, (m, r) in enumerate(zip(mids, half)):
        for j in tree.query_ball_point(m, r * (1 - 1e-9)):
            w = on_boundary[j]
            if w in be[e]:
                continue
            d = v[w] - a[e]
            t = np.dot(d, b[e] - a[e]) / (4 * r * r)
            if 0 < t < 1 and np.linalg.norm(d - t * (b[e] - a[e])) <= tol:
                raise GeometryError(f"ruling_mesh: vertex {w} lies inside boundary edge {tuple(be[e].tolist())}: "
                                    "the panels' samples do not match along a seam (a T-junction); "
                                    "sample the panels with matching counts")


def ruling_mesh(model, rulings: int = 16, segments: int = 1, name: str | None = None) -> MeshModel:
    """Sample a folded model along its rulings into a welded quad/triangle mesh with its twin.

    Parameters
    ----------
    model : FoldedModel
    rulings : int
        Strips per curved panel (``rulings + 1`` rulings, the panel's end rulings included).
    segments : int
        Edges per ruling (1: every quad spans the whole ruling, so rulings are straight by
        construction); planar panels get ``segments`` strips.
    name : str, optional
        Default: the model's name.

    Examples
    --------
    Sampling is exact on the rulings; the faces are chords of the curved panels, so the mesh is
    isometric to its twin only up to O(h²):

    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold, ruling_mesh
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> wall = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])        # two cylinder panels, one crease
    >>> coarse, fine = ruling_mesh(wall, rulings=8), ruling_mesh(wall, rulings=32)
    >>> coarse.mesh, fine.mesh.n_vertices
    (FoldMesh(27 vertices, 0 triangles, 16 quads, 42 edges, with planar twin), 99)
    >>> f"{coarse.metrics().isometry:.1e}", f"{fine.metrics().isometry:.1e}"
    ('2.0e-04', '3.2e-06')
    """
    for what, val in (("rulings", rulings), ("segments", segments)):
        if int(val) != val or val < 1:
            raise InputError(f"ruling_mesh: {what} must be a positive integer, got {val!r}")
    rulings, segments = int(rulings), int(segments)
    ns = segments + 1
    p3, p2, grids = [], [], []
    offset = 0
    for panel, u in zip(model.panels, _samples(model, rulings, segments)):
        uu, ss = np.meshgrid(u, np.linspace(0.0, 1.0, ns), indexing="ij")
        p3.append(panel.points3d(uu, ss).reshape(-1, 3)); p2.append(panel.points2d(uu, ss).reshape(-1, 2))
        grids.append(offset + np.arange(len(u) * ns).reshape(len(u), ns))
        offset += len(u) * ns
    p3, p2 = np.concatenate(p3), np.concatenate(p2)
    size = model.size
    rep = _weld(p3, p2, size)
    _, first, remap = np.unique(rep, return_index=True, return_inverse=True)
    v3, v2 = p3[first], p2[first]
    faces, face_panel, ruling_rows = [], [], []
    for k, g in enumerate(grids):
        w = remap[g]
        quads = np.stack([w[:-1, :-1], w[1:, :-1], w[1:, 1:], w[:-1, 1:]], -1).reshape(-1, 4)
        a, b, c = (v2[quads[:, i]] for i in range(3))
        d = v2[quads[:, 3]]
        area = (_cross2(b - a, c - a) + _cross2(c - a, d - a)).sum()
        if area < 0:
            quads = quads[:, ::-1]
        for q in quads.tolist():
            f = _collapse(q)
            if len(f) >= 3:
                faces.append(f)
                face_panel.append(k)
        for row in w:
            ruling_rows.append((k, np.array(_dedupe(row.tolist()))))
    index = {id(p): k for k, p in enumerate(model.panels)}
    creases, crease_names = [], []
    for c in model.creases:
        k = index[id(c.panels[0])]
        col = 0 if c.sides[0] == "lower" else ns - 1
        creases.append(np.array(_dedupe(remap[grids[k][:, col]].tolist())))
        crease_names.append(c.name)
    mesh = FoldMesh(v3, faces, v2)
    _check_conforming(mesh)
    return MeshModel(mesh, name or model.name, np.array(face_panel), [p.name for p in model.panels],
                     [p.patch.kind for p in model.panels], ruling_rows, creases, crease_names)


def _dedupe(seq: list) -> list:
    return [v for k, v in enumerate(seq) if k == 0 or v != seq[k - 1]]


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
