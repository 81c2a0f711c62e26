"""Reading a folded model: patch and crease analysis.

:func:`analyze` takes a STEP file of faces, an OBJ mesh, a FOLD file, a
:class:`~nurbsfold.sheet.model.FoldedModel`, a :class:`~nurbsfold.meshes.model.MeshModel` or a
:class:`~nurbsfold.meshes.fold_mesh.FoldMesh` and returns an :class:`Analysis`:

- **patches** (:class:`PatchReport`): B-rep faces or mesh regions by kind — plane, cylinder
  (common ruling direction), cone (apex), tangent developable, general developable,
  non-developable — with rulings, max |K|·L² and where, and the warped regions located;
- **creases** (:class:`CreaseReport`): chains of edges with a fold angle — curvature, torsion,
  inflections, the split into lines / circular arcs / conics / free-form pieces, planarity, fold
  angle and M/V, and the Fuchs–Tabachnikov check (rulings aligned across a crease in the
  development iff the crease is planar, compared through the angles the rulings make with the
  crease tangent);
- a **verdict**: is a developable digital twin plausible?

``Analysis.text()`` is the terminal report, ``Analysis.to_dict()`` / ``write_json`` the JSON,
``write_png`` the picture.  The thresholds are an :class:`AnalysisOptions` (defaults
:data:`EXACT` for B-reps, :data:`MESH` for meshes).

Examples
--------
>>> import numpy as np
>>> from nurbsfold import DevelopablePatch, NurbsCurve
>>> from nurbsfold.sheet.model import FoldedModel
>>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
>>> report = analyze(FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])]))
>>> report.kinds(), report.verdict["developable"], np.round(report.patches[0].direction, 12).tolist()
({'cylinder': 1}, True, [0.0, 0.0, 1.0])

The package: :mod:`.fits` (least-squares fits), :mod:`.curves` (curvature, inflections, split),
:mod:`.surfaces` (patch kinds, B-rep faces), :mod:`.brep` (creases and seams of B-rep faces),
:mod:`.meshes` (mesh regions and crease polylines), :mod:`.creases` (crease reports),
:mod:`.sources` (reading inputs), :mod:`.report` (:class:`Analysis`), :mod:`.plot` (the picture).
"""

from __future__ import annotations

import os
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .creases import CreaseReport
from .options import EXACT, MESH, AnalysisOptions
from .report import Analysis, verdict
from .surfaces import KINDS, PatchReport, WarpedRegion

__all__ = ["analyze", "Analysis", "AnalysisOptions", "PatchReport", "CreaseReport", "WarpedRegion", "KINDS",
           "EXACT", "MESH"]


def analyze(source, options: AnalysisOptions | None = None, *, name: str | None = None, **changes) -> Analysis:
    """Analyse a folded sheet: its patches, its creases and whether it has a developable twin.

    Parameters
    ----------
    source:
        A path to a STEP (``.step``/``.stp``), OBJ or FOLD file (other suffixes are recognised by
        their content), or a FoldedModel, MeshModel or FoldMesh.
    options:
        Thresholds; default :data:`EXACT` for B-rep input and :data:`MESH` for meshes.
    name:
        Name of the report (default: the file's stem or the model's name).
    **changes:
        Single thresholds to change, e.g. ``crease_angle=np.radians(10)``.

    Raises
    ------
    FileFormatError
        The file is missing, empty, not STEP/OBJ/FOLD, or broken.
    InputError
        A mesh is invalid (non-manifold edge, inconsistent orientation, degenerate face), an
        option is invalid, or ``source`` is of an unknown type.
    GeometryError
        A face too degenerate to sample.

    Examples
    --------
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> wall = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])        # two cylinder panels, one crease
    >>> from nurbsfold import analyze
    >>> report = analyze(wall, name="wall")
    >>> report.kinds(), report.verdict["developable"], report.verdict["twin_plausible"]
    ({'cylinder': 2}, True, True)
    >>> crease = report.creases[0]
    >>> crease.assignment, crease.planar, crease.pieces[0]["conic"], crease.fuchs_tabachnikov["aligned"]
    ('M', True, 'ellipse', True)
    >>> print(report.text().splitlines()[0])
    nurbsfold analysis of wall (FoldedModel, 2 patches), size 86.7948 mm
    """
    from .sources import BrepInput, file_kind, from_object, read_input

    if isinstance(source, (str, os.PathLike)) and Path(source).is_file() and file_kind(source) == "step":
        from .. import _occ  # noqa: F401  (load OCCT before the clock starts)
    t0 = time.perf_counter()
    if isinstance(source, (str, os.PathLike)):
        path = Path(os.fspath(source))
        src = read_input(path)
        label = name or path.stem
    else:
        path = None
        src = from_object(source)
        label = name or getattr(source, "name", None) or type(source).__name__
    t_read = time.perf_counter() - t0
    if options is None:
        options = EXACT if isinstance(src, BrepInput) else MESH
    if changes:
        options = options.with_(**changes)
    if isinstance(src, BrepInput):
        result = _analyse_brep(src, options)
    else:
        result = _analyse_mesh(src, options)
    patches, creases, seams, drawing, warnings, size = result
    t_analysis = time.perf_counter() - t0 - t_read
    return Analysis(name=label, source=src.kind, path=None if path is None else str(path), size=size,
                    patches=patches, creases=creases, seams=seams, verdict=verdict(patches, options),
                    options=asdict(options), timings={"read": t_read, "analysis": t_analysis},
                    warnings=warnings, drawing=drawing)


def _analyse_brep(src, options):
    from .brep import analyze_brep
    from .plot import brep_drawing

    result = analyze_brep(src.faces, src.names, options, src.declared)
    pts = np.vstack([d.props["points"] for d in result.face_data])
    size = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
    drawing = brep_drawing(result, src, size)
    return result.patches, result.creases, result.seams, drawing, result.warnings, size


def _analyse_mesh(src, options):
    from .meshes import analyze_mesh
    from .plot import mesh_drawing

    result = analyze_mesh(src.mesh, options, crease_pairs=src.crease_pairs, crease_lines=src.crease_lines,
                          crease_names=src.crease_names, declared=src.declared)
    drawing = mesh_drawing(result, src.mesh, result.lines)
    return (result.patches, result.creases, {}, drawing, list(src.warnings) + result.warnings,
            float(src.mesh.size))
