"""FOLD 1.2 export: a model as a planar-faced mesh in two frames, plus exact NURBS creases.

Layout of the file (JSON, lengths in mm):

* the key frame (top level) is the crease pattern: ``frame_classes ["creasePattern"]``,
  ``frame_attributes ["2D"]``, 2D ``vertices_coords``, ``faces_vertices`` (counter-clockwise in
  2D), ``edges_vertices``, ``edges_assignment`` and ``edges_foldAngle``;
* ``file_frames[0]`` is the folded form: ``frame_parent 0``, ``frame_inherit true`` and only its
  own 3D ``vertices_coords`` (the topology, assignments and angles are inherited).

Edges: ``"B"`` on the boundary (angle 0); ``"M"``/``"V"`` on creases, with the crease's analytic
fold angle at the edge's mid parameter (:meth:`Crease.fold_angle`, in degrees: valley > 0,
mountain < 0, ±180 fully folded); ``"F"`` for interior rulings, triangle diagonals and seams,
with the signed dihedral of the two folded faces (same sign convention, relative to the +z side
of the crease pattern).  The FOLD text says flat edges carry angle 0; here the ``"F"`` angles
record the small discrete bending of the smooth surface (zero them for a strict reader).

Custom field ``nurbsfold:creases`` (FOLD namespaced property): one entry per crease with
``name``, ``assignment``, ``edges`` (edge ids in order along the crease), ``vertices`` (their
vertex ids), ``parameters`` (the patch parameter u of each vertex) and ``curve`` = ``{degree,
knotVector (full, clamped), controlPoints, weights}`` (the NURBS of edemaine/fold issue 15,
evaluated at ``parameters`` it gives the vertices).  The curve is stored *per frame*: 2D
(``Crease.curve2d``) in the key frame and 3D (``Crease.curve3d``, exact) in the folded frame,
which overrides the inherited one, just as ``vertices_coords`` does.

Output is deterministic (same model, same bytes) and floats are written with full ``repr``.

The faces, edges, assignments and angles come from the model
(:meth:`~nurbsfold.sheet.protocol.SheetModel.fold_data`): a smooth model cuts its panels along
their rulings (:mod:`nurbsfold.sheet.tessellation`), a mesh model gives its own faces
(:mod:`nurbsfold.meshes.pattern`).
"""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..atomic import atomic_write


def fold_dict(model, **options) -> dict:
    """The FOLD 1.2 object of any model (a :class:`~nurbsfold.sheet.protocol.SheetModel`):
    :func:`fold_document` of its :meth:`~nurbsfold.sheet.protocol.SheetModel.fold_data`
    (``options``, e.g. a smooth model's ``rulings_per_panel``, go to it).

    Returns
    -------
    dict
        JSON-ready: only dicts, lists, strings, ints and finite floats.

    Raises
    ------
    GeometryError
        If a crease edge does not end up between two faces (panels that do not meet).
    """
    data = model.fold_data(**options)       # its fields as they are (no deep copy: written, not kept)
    return fold_document(**{f.name: getattr(data, f.name) for f in fields(data)})


def fold_document(title: str, vertices2d, vertices3d, faces, edges, assignment, angles, *,
                  pattern_extra: dict | None = None, folded_extra: dict | None = None) -> dict:
    """A two-frame FOLD 1.2 object: the crease pattern (key frame) and the folded form.

    Parameters
    ----------
    title : str
        ``file_title``.
    vertices2d : (V, 2) array_like
        The crease pattern's ``vertices_coords`` (mm).
    vertices3d : (V, 3) array_like
        The folded form's ``vertices_coords`` (mm), same vertex order.
    faces : list of lists of int
        ``faces_vertices``, counter-clockwise in 2D.
    edges : (E, 2) array_like of int
        ``edges_vertices``.
    assignment : sequence of str
        ``edges_assignment`` (``"B"``, ``"M"``, ``"V"``, ``"F"`` ...), one per edge.
    angles : (E,) array_like
        ``edges_foldAngle`` in degrees (valley > 0).
    pattern_extra, folded_extra : dict, optional
        Further (namespaced) properties of the key frame, written after ``edges_foldAngle``,
        and of the folded frame, written after its ``vertices_coords``.

    Returns
    -------
    dict
        JSON-ready; the folded frame has ``frame_parent 0`` and ``frame_inherit true``.
    """
    return {
        "file_spec": 1.2,
        "file_creator": "nurbsfold",
        "file_title": title,
        "file_classes": ["singleModel"],
        "frame_classes": ["creasePattern"],
        "frame_attributes": ["2D"],
        "frame_unit": "mm",
        "vertices_coords": _float_list(vertices2d),
        "faces_vertices": [[int(v) for v in f] for f in faces],
        "edges_vertices": np.asarray(edges, dtype=int).reshape(-1, 2).tolist(),
        "edges_assignment": [str(a) for a in assignment],
        "edges_foldAngle": _float_list(angles),
        **(pattern_extra or {}),
        "file_frames": [{
            "frame_classes": ["foldedForm"],
            "frame_attributes": ["3D"],
            "frame_unit": "mm",
            "frame_parent": 0,
            "frame_inherit": True,
            "vertices_coords": _float_list(vertices3d),
            **(folded_extra or {}),
        }],
    }


def _float_list(a) -> list:
    return (np.asarray(a, dtype=float) + 0.0).tolist()      # + 0.0 turns -0.0 into 0.0


_ENCODER = json.JSONEncoder(allow_nan=False)       # json.dumps(allow_nan=False) builds one per call


def _dumps(value, indent: int = 0) -> str:
    """JSON with one key per line, one item per line for lists of lists, nested dicts expanded."""
    pad, inner = " " * indent, " " * (indent + 1)
    if isinstance(value, dict):
        items = [f"{inner}{json.dumps(k)}: {_dumps(v, indent + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and all(isinstance(v, list) for v in value):
        # lists of flat lists without strings (coordinates, indices): encoded at once, then one
        # item a line (the same text as item by item)
        text = _ENCODER.encode(value)
        if '"' not in text and text.count("[") == len(value) + 1:
            return "[\n" + inner + text[1:-1].replace("], [", "],\n" + inner + "[") + "\n" + pad + "]"
    if isinstance(value, list) and value and all(isinstance(v, (list, dict)) for v in value):
        items = [inner + _dumps(v, indent + 1) if isinstance(v, dict)
                 else inner + _ENCODER.encode(v) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return _ENCODER.encode(value)


def write_fold(model, path, **options) -> Path:
    """Write ``model`` (any :class:`~nurbsfold.sheet.protocol.SheetModel`) as a FOLD 1.2 file,
    atomically.

    Parameters
    ----------
    model:
        A :class:`~nurbsfold.sheet.model.FoldedModel` or a :class:`~nurbsfold.meshes.model.MeshModel`.
    path:
        The output file (conventionally ``*.fold``).
    options:
        For the model's ``fold_data`` (a smooth model's ``rulings_per_panel``: see
        :func:`nurbsfold.sheet.tessellation.ruling_parameters`).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ExportError
        If the file cannot be written.
    """
    return write_fold_document(fold_dict(model, **options), path)


def fold_text(data: dict) -> str:
    """The text of a FOLD object: one key per line, lists of lists one item per line, floats in
    full ``repr``; deterministic (same object, same text)."""
    return _dumps(data) + "\n"


def write_fold_document(data: dict, path) -> Path:
    """Write a FOLD object (e.g. from :func:`fold_document`) to ``path``, atomically.

    Raises
    ------
    ExportError
        If the file cannot be written.
    """
    text = fold_text(data)
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)
