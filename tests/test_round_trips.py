"""Round trips: every file nurbsfold writes, read back by an independent reader and compared with
the model it was written from.

The expected values are computed from the model in ``round_trip_models.py`` (panel areas by
Gauss–Legendre quadrature of the panels' own points, crease lengths from dense polylines of the
creases, the mesh's areas, boundary and fold signs from its vertices), not taken from the
writers; its session fixtures write every bundle once.  The readers are not
nurbsfold: gmsh (its own OCCT build, ``tests/gmsh_reader.py``) for STEP, ezdxf for DXF,
svgelements (``tests/svg_reader.py``) for SVG, json + numpy (``tests/fold_reader.py``) for FOLD,
matplotlib and PIL for PNG, json for reports, plain text (``tests/obj_reader.py``) for OBJ.

Models: the README's mirror-folded quarter cylinder with a second plane, so that it has a
mountain and a valley (3 panels, 2 creases); the tripod by method (a) at 4 strips (a mesh model,
mountains only); the cylinder's ruling mesh (a mesh model with a mountain and a valley).

Inventory of the writers, the files they write, the reader and the round trip (in this file
unless another is named; ``[...]`` the models of the parametrized tests):

| writer | file | reader | compared with the model | round trip |
|---|---|---|---|---|
| ``export.bundle.write_outputs`` via ``export.step.write_step_solid`` (``_occ_xcaf.write_step_assembly``) | ``NAME.step`` | gmsh | solids = panels, faces = 6 per four-sided panel, volume = area x thickness to t/2R and = the report's, boundary box holds the sheet's and is within the thickness of it; the assembly and panel names and colours (gmsh's label import) | ``test_step_solid[smooth]`` |
| ... via ``export.step.write_step_surface`` | ``NAME-surface.step`` | gmsh | faces = panels, total area = the panels' area, box of gmsh's boundary curves = the sheet's | ``test_step_surface[smooth]`` |
| ... via ``export.dxf.write_dxf`` | ``NAME.dxf`` | ezdxf | audit, layers, units, $EXTMIN/$EXTMAX = the entities' box, outline loop area (ezdxf's flattening) = development area, MOUNTAIN/VALLEY entities = creases by assignment with their lengths, RULINGS count | ``test_dxf[smooth]`` |
| ... via ``export.svg.write_svg`` | ``NAME.svg`` | svgelements | layer groups, shapes per layer, outline area, crease and ruling lengths, size in mm: = the DXF's | ``test_svg[smooth]`` |
| ... via ``export.fold.write_fold`` | ``NAME.fold`` | ``fold_reader`` | V - E + F = 1, closed boundary, M/V edges on the creases and as long, face areas = area, 2D = 3D edge lengths | ``test_fold[smooth]``; edge by edge and frame by frame: ``test_fold.py`` |
| ... via ``export.preview.write_preview`` | ``NAME.png`` | matplotlib, PIL | size = ``_SIZE`` x ``_DPI``, both panes drawn | ``test_png[smooth]`` |
| ... via ``export.bundle.write_report`` | ``NAME.json`` | json | = the returned report; metrics = ``model.metrics()`` recomputed, model counts, files = the folder | ``test_report[smooth]`` |
| ... with shop options (``export.shop.ShopOptions``: tooling with a back side, arcs, polylines, R12, profiles) | ``NAME.dxf``, ``NAME-back.dxf``, ``NAME.svg`` (also for Origami Simulator), the report's ``shop`` entry | ezdxf, shapely, ``origami_reader`` | dashes and bridges by arc length, scores mirrored, distances to the exact curves, G1, closed loops, layers and colours, report figures | ``test_shop.py`` |
| ``export.bundle.write_outputs`` of a mesh model (``_occ.write_step``, ``fold.write_fold_document``, the writers above) | the same seven | the same | the same, from the mesh: facet areas, boundary, fold signs, B/M/V/F edge counts, one prism per facet, volume = area x thickness | the same tests ``[mesh-a]``, ``[mesh-ruling]``; edge by edge: ``test_mesh_outputs.py`` |
| ``mesh.write_obj`` | ``.obj`` (3D and 2D) | ``obj_reader`` | vertices and faces exactly, comments | ``test_obj`` |
| ``analysis.Analysis.write_json`` | ``.json`` | json | = ``Analysis.to_dict()``; crease lengths per assignment and patch areas = the model's | ``test_round_trips_analysis::test_analysis_json[step, fold]`` |
| ``analysis.Analysis.write_png`` | ``.png`` | matplotlib, PIL | drawn, one pane or two with a flat pattern | ``test_round_trips_analysis::test_analysis_png[step, fold]`` |
| ``nurbsfold analyze FILE -o DIR`` (``cli_analysis``) | ``STEM-analysis.json``, ``STEM-analysis.png``; the text on stdout | json, matplotlib; the text parsed | = the API's analysis; printed crease lengths and patch kinds = the JSON's | ``test_round_trips_analysis::test_cli_analyze``, ``test_png[cli-analyze]``; ``test_analysis.py`` |
| ``compare.compare`` | ``comparison.json`` | json | = the returned ``Comparison`` | ``test_round_trips_analysis::test_comparison_json`` |
| | ``comparison.md`` | text, tables by ``test_compare._table`` | rows and their figures, refused variants with reasons, figure links | ``test_round_trips_analysis::test_comparison_md``; the full quick run: ``test_compare.py`` |
| | ``convergence-b.png``, ``resolution-a.png``, ``tripods-3d.png``, ``tripods-flat.png`` | matplotlib, PIL | drawn, each of the three tripods | ``test_round_trips_analysis::test_png[compare]``; ``test_compare.py::test_plots_are_images`` |
| CLI ``nurbsfold tripod``, ``nurbsfold mirror`` | the bundles above | as above | through ``write_outputs`` / ``write_mesh_outputs`` | ``test_cli.py``, ``test_tripod.py``, ``test_tripod_isometry.py``, ``test_tripod_mirror.py`` |

``compare`` runs here with two variants and the smallest studies (``VARIANTS`` and ``_SETTINGS``
patched for the fixture): the files are written by the same code as in the full run, in seconds.

:data:`READERS` maps every file extension to its reader and :data:`ROUND_TRIPS` every (writer,
file) to its test; ``test_every_written_file_has_a_round_trip`` runs the writers (the fixtures,
each into a folder of its own) and fails on a file without either.
"""

from __future__ import annotations

import importlib
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gmsh_reader import boundary_bounds_gmsh, step_labels_gmsh
from svg_reader import shape_length, shape_points
from round_trip_models import (LAYERS, PLANES, READERS, THICKNESS, _check_png, _extension, _plain,  # noqa: F401
                               _pngs, _polyline_length, _read, analysed, bundle, cli_analysis, comparison,
                               mesh_a, mesh_ruling, obj_files, smooth, smooth_model)
from nurbsfold.advice import compare as C
from nurbsfold.export.step import KIND_COLOURS


# ------------------------------------------------------------------------------ STEP, gmsh
def test_step_surface(bundle):
    t = bundle.truth
    path = bundle.folder / f"{bundle.name}-surface.step"
    got = _read(path)
    assert got["n_faces"] == t.surface_faces and got["n_solids"] == 0
    assert sum(got["areas"]) == pytest.approx(t.area3d, rel=max(t.area_rel, 1e-9))
    np.testing.assert_allclose(boundary_bounds_gmsh(path), t.bounds, rtol=0, atol=1e-6 * t.size)


def test_step_solid(bundle):
    t = bundle.truth
    path = bundle.folder / f"{bundle.name}.step"
    got = _read(path)
    assert got["n_solids"] == t.solids and got["n_faces"] == t.solid_faces
    volume = sum(got["volumes"])
    assert t.volume[0] <= volume <= t.volume[1]
    solid = bundle.report["solid"]
    assert solid["solids"] == t.solids and solid["thickness_mm"] == THICKNESS
    assert solid["volume_mm3"] == pytest.approx(volume, rel=1e-9)
    box = boundary_bounds_gmsh(path)            # holds the designed surface, and not more than t off it
    tol = 1e-6 * t.size
    assert np.all(box[0] <= t.bounds[0] + tol) and np.all(box[1] >= t.bounds[1] - tol)
    # ... but where two panels meet at a mitre (a fold of angle rho), the corner of the offsets
    # lies |d| / cos(rho / 2) from the crease
    folds = [abs(a) for c in bundle.model.creases for a in
             np.degrees(c.fold_angle(np.linspace(*c.domain, 65)))] if bundle.kind == "smooth" else [0.0]
    reach = THICKNESS / np.cos(np.radians(max(folds, default=0.0)) / 2)
    assert np.all(box[0] >= t.bounds[0] - reach - tol) and np.all(box[1] <= t.bounds[1] + reach + tol)
    if bundle.kind == "smooth":                 # an assembly named after the model, panels named and coloured
        labels = step_labels_gmsh(path)
        kinds = [p.patch.kind for p in bundle.model.panels]
        expected = [f"{bundle.name}/panel {k + 1} ({kind})" for k, kind in enumerate(kinds)]
        assert len(labels) == len(expected)
        for (name, rgba), want, kind in zip(labels, expected, kinds):
            assert name.startswith(f"Shapes/{bundle.name}/") and name.endswith(want), (name, want)
            srgb = np.array(KIND_COLOURS[kind]) * 255
            np.testing.assert_allclose(rgba[:3], srgb, atol=1.0)


# ------------------------------------------------------------------------------- DXF, ezdxf
def _dxf_points(entity, sagitta: float) -> np.ndarray:
    kind = entity.dxftype()
    if kind == "LINE":
        return np.array([entity.dxf.start, entity.dxf.end])[:, :2]
    if kind == "LWPOLYLINE":
        pts = np.array(entity.get_points("xy"))
        return np.vstack([pts, pts[:1]]) if entity.closed else pts
    assert kind == "SPLINE", kind
    return np.array([(p.x, p.y) for p in entity.flattening(sagitta)])


def _loops(pieces: list, tol: float) -> list[np.ndarray]:
    """Chain polylines end to end (either way round) into closed loops; fails on an open chain."""
    pieces = [np.asarray(p, dtype=float) for p in pieces]
    loops = []
    while pieces:
        loop = [pieces.pop(0)]
        while np.linalg.norm(loop[-1][-1] - loop[0][0]) > tol:
            end = loop[-1][-1]
            k = next((k for k, p in enumerate(pieces) if min(np.linalg.norm(p[[0, -1]] - end, axis=1)) <= tol), None)
            assert k is not None, f"the outline is open at {end}"
            p = pieces.pop(k)
            loop.append(p if np.linalg.norm(p[0] - end) <= tol else p[::-1])
        loops.append(np.concatenate(loop))
    return loops


def _shoelace(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))


def _dxf_summary(path, size: float) -> dict:
    """What the DXF holds, as ezdxf reads it."""
    doc = _read(path)
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes, (auditor.errors, auditor.fixes)
    msp = doc.modelspace()
    pieces = {layer: [_dxf_points(e, 1e-7 * size) for e in msp.query(f"*[layer=='{layer}']")] for layer in LAYERS}
    loops = _loops(pieces["OUTLINE"], 1e-9 * size)
    everything = np.concatenate([p for v in pieces.values() for p in v])
    return {"layers": {layer.dxf.name for layer in doc.layers},
            "counts": {k: len(v) for k, v in pieces.items()},
            "lengths": {k: sorted(_polyline_length(p) for p in v) for k, v in pieces.items()},
            "loops": len(loops), "area": sum(_shoelace(p) for p in loops),
            "header_box": np.array([doc.header["$EXTMIN"], doc.header["$EXTMAX"]])[:, :2],
            "box": np.array([everything.min(axis=0), everything.max(axis=0)]), "doc": doc}


def test_dxf(bundle):
    t = bundle.truth
    got = _dxf_summary(bundle.folder / f"{bundle.name}.dxf", t.size)
    assert set(LAYERS) <= got["layers"]
    assert got["doc"].header["$INSUNITS"] == 4                            # mm
    np.testing.assert_allclose(got["header_box"], got["box"], rtol=0, atol=1e-6 * t.size)   # $EXTMIN/MAX
    assert got["loops"] == 1                                               # one sheet, no hole
    assert got["area"] == pytest.approx(t.area2d, rel=t.area_rel)
    runs = Counter(r[0] for r in t.runs)
    for layer in ("MOUNTAIN", "VALLEY"):
        assert got["counts"][layer] == runs[layer], layer
        np.testing.assert_allclose(got["lengths"][layer], t.lengths(layer), rtol=max(t.area_rel, 1e-9))
    assert got["counts"]["RULINGS"] == t.rulings


# ------------------------------------------------------------------------- SVG, svgelements
def test_svg(bundle):
    t = bundle.truth
    dxf = _dxf_summary(bundle.folder / f"{bundle.name}.dxf", t.size)
    svg = _read(bundle.folder / f"{bundle.name}.svg")
    assert list(svg.layers) == list(LAYERS)
    assert {k: len(v) for k, v in svg.layers.items()} == dxf["counts"]
    rel = 5e-6          # svgelements' mm (5.4e-7 off), 6 decimals of a mm, chords of rational curves
    loops = _loops([shape_points(s) for s in svg.layers["OUTLINE"]], 1e-5 * t.size)
    assert len(loops) == dxf["loops"]
    assert sum(_shoelace(p) for p in loops) == pytest.approx(dxf["area"], rel=rel)
    for layer in ("MOUNTAIN", "VALLEY", "RULINGS"):
        got = sorted(shape_length(s) for s in svg.layers[layer])
        np.testing.assert_allclose(got, dxf["lengths"][layer], rtol=rel, atol=1e-5)
    np.testing.assert_allclose([svg.width, svg.height], np.diff(dxf["box"], axis=0)[0], rtol=rel)


# ------------------------------------------------------------------------------------- FOLD
def _polygon_area(p: np.ndarray) -> float:
    """Area of a planar polygon in 2D or 3D (Newell)."""
    p = np.c_[p, np.zeros(len(p))] if p.shape[1] == 2 else p
    return 0.5 * float(np.linalg.norm(np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)))


def test_fold(bundle):
    t = bundle.truth
    f = _read(bundle.folder / f"{bundle.name}.fold")
    nv, ne, nf = len(f.vertices2d), len(f.edges), len(f.faces)
    assert len(f.vertices3d) == nv and len(f.assignment) == ne and nv - ne + nf == 1       # a disc
    if t.fold_counts is not None:
        assert (nv, ne, nf) == t.fold_counts
    counts = Counter(f.assignment)
    assert set(counts) <= set("BMVF") and counts["M"] and counts["B"]
    if t.assignments is not None:
        assert dict(counts) == {k: v for k, v in t.assignments.items() if v}
    asg = np.array(f.assignment)
    boundary = f.edges[asg == "B"]
    assert set(Counter(boundary.ravel().tolist()).values()) == {2}                  # closed loops
    l2 = np.linalg.norm(np.diff(f.vertices2d[f.edges], axis=1)[:, 0], axis=1)
    l3 = np.linalg.norm(np.diff(f.vertices3d[f.edges], axis=1)[:, 0], axis=1)
    assert np.max(np.abs(l2 - l3) / l3) <= t.edge_tol
    rel = max(t.area_rel, 1e-9)
    for code, layer in (("M", "MOUNTAIN"), ("V", "VALLEY")):
        on = asg == code
        assert l2[on].sum() == pytest.approx(sum(t.lengths(layer, 2)), rel=rel)
        assert l3[on].sum() == pytest.approx(sum(t.lengths(layer, 3)), rel=rel)
        if layer in t.crease_points:
            ends = f.vertices3d[np.unique(f.edges[on])]
            assert cKDTree(t.crease_points[layer]).query(ends)[0].max() < 1e-4 * t.size
    assert sum(_polygon_area(f.vertices2d[q]) for q in f.faces) == pytest.approx(t.area2d, rel=rel)
    assert sum(_polygon_area(f.vertices3d[q]) for q in f.faces) == pytest.approx(t.area3d, rel=rel)


# ------------------------------------------------------------------------------ JSON report
def test_report(bundle):
    t, model = bundle.truth, bundle.model
    data = _read(bundle.folder / f"{bundle.name}.json")
    assert data == _plain(bundle.report)
    assert sorted(data["files"]) == sorted(p.name for p in bundle.folder.iterdir())
    assert data["name"] == bundle.name
    assert data["parameters"] == ({"planes": len(PLANES)} if bundle.kind == "smooth" else {"kind": bundle.kind})
    assert data["metrics"] == _plain(model.metrics().as_dict())                      # recomputed
    if bundle.kind == "smooth":
        assert data["model"] == {"panels": len(model.panels), "creases": len(model.creases),
                                 "seams": len(model.seams), "size_mm": model.size,
                                 "patch_kinds": sorted({p.kind for p in model.patches})}
        return
    m, a = data["mesh"], t.assignments
    assert (m["vertices"], m["edges"], m["faces"]) == t.fold_counts
    assert (m["boundary_edges"], m["mountain_edges"], m["valley_edges"], m["facet_edges"]) == (a["B"], a["M"], a["V"], a["F"])
    assert m["area_mm2"] == pytest.approx(t.area3d, rel=1e-12)
    assert m["area_2d_mm2"] == pytest.approx(t.area2d, rel=1e-12)
    assert m["creases"] == len(model.creases) and m["panels"] == len(model.panel_names)


# -------------------------------------------------------------------------------------- PNG
@pytest.mark.parametrize("which", ["smooth", "mesh-a", "mesh-ruling"])
def test_png(request, which):
    for path, panes, claimed in _pngs(request, which):
        _check_png(path, panes, claimed)


# -------------------------------------------------------------------------------------- OBJ
def test_obj(obj_files):
    folder, m = obj_files
    v, faces, comments = _read(folder / "tri.obj")
    np.testing.assert_array_equal(v, m.vertices3d)                    # 17 digits: exactly
    assert faces == [list(map(int, f)) for f in m.faces] and comments == ["folded", "method (a)"]
    v, faces, comments = _read(folder / "tri-flat.obj")
    np.testing.assert_array_equal(v, np.c_[m.vertices2d, np.zeros(len(v))])
    assert faces == [list(map(int, f)) for f in m.faces] and comments == []


# --------------------------------------------------------------------------------- coverage
#: (writer, file name after the stem it was given) -> the round trip that reads it back.
_BUNDLE = ((".step", "test_step_solid"), ("-surface.step", "test_step_surface"), (".dxf", "test_dxf"),
           (".svg", "test_svg"), (".fold", "test_fold"), (".png", "test_png"), (".json", "test_report"))
_ANALYSIS = "test_round_trips_analysis::"
ROUND_TRIPS = {
    **{("write_outputs", s): f for s, f in _BUNDLE},
    **{("write_mesh_outputs", s): f for s, f in _BUNDLE},
    ("write_obj", ".obj"): "test_obj",
    ("write_obj", "-flat.obj"): "test_obj",
    ("Analysis.write_json", ".json"): _ANALYSIS + "test_analysis_json",
    ("Analysis.write_png", ".png"): _ANALYSIS + "test_analysis_png",
    ("analyze -o", "-analysis.json"): _ANALYSIS + "test_cli_analyze",
    ("analyze -o", "-analysis.png"): _ANALYSIS + "test_png",
    ("compare", "comparison.json"): _ANALYSIS + "test_comparison_json",
    ("compare", "comparison.md"): _ANALYSIS + "test_comparison_md",
    **{("compare", name): _ANALYSIS + "test_png" for name in C.FIGURES},
}


def _suffixes(folder: Path, stem: str) -> set:
    return {p.name[len(stem):] if p.name.startswith(stem) else p.name for p in folder.iterdir()}


def test_every_written_file_has_a_round_trip(smooth, mesh_a, mesh_ruling, obj_files, analysed, cli_analysis,
                                             comparison):
    """Every writer, run into a folder of its own: each file it wrote has a reader and a round trip."""
    produced = {("write_outputs", s) for s in _suffixes(smooth.folder, smooth.name)}
    for b in (mesh_a, mesh_ruling):
        produced |= {("write_mesh_outputs", s) for s in _suffixes(b.folder, b.name)}
    produced |= {("write_obj", s) for s in _suffixes(obj_files[0], "tri")}
    writers = {"analysis.json": "Analysis.write_json", "analysis.png": "Analysis.write_png"}
    produced |= {(writers[p.name], p.suffix) for p in analysed.folder.iterdir()}
    produced |= {("analyze -o", s) for s in _suffixes(cli_analysis[0], cli_analysis[1])}
    produced |= {("compare", s) for s in _suffixes(comparison[0], "") if s != "keep.txt"}   # the user's file
    assert produced == set(ROUND_TRIPS)
    for writer, suffix in produced:
        assert _extension(suffix) in READERS, (writer, suffix)
    for test in set(ROUND_TRIPS.values()):
        module, _, name = test.rpartition("::")
        assert callable(getattr(importlib.import_module(module or __name__), name, None)), test

