"""Round trips: every file nurbsfold writes, read back by an independent reader and compared with
the model it was written from.

The expected values are computed here from the model (panel areas by Gauss–Legendre quadrature
of the panels' own points, crease lengths from dense polylines of the creases, the mesh's areas,
boundary and fold signs from its vertices), not taken from the writers.  The readers are not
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
| ``analysis.Analysis.write_json`` | ``.json`` | json | = ``Analysis.to_dict()``; crease lengths per assignment and patch areas = the model's | ``test_analysis_json[step, fold]`` |
| ``analysis.Analysis.write_png`` | ``.png`` | matplotlib, PIL | drawn, one pane or two with a flat pattern | ``test_analysis_png[step, fold]`` |
| ``nurbsfold analyze FILE -o DIR`` (``cli_analysis``) | ``STEM-analysis.json``, ``STEM-analysis.png``; the text on stdout | json, matplotlib; the text parsed | = the API's analysis; printed crease lengths and patch kinds = the JSON's | ``test_cli_analyze``, ``test_png[cli-analyze]``; ``test_analysis.py`` |
| ``compare.compare`` | ``comparison.json`` | json | = the returned ``Comparison`` | ``test_comparison_json`` |
| | ``comparison.md`` | text, tables by ``test_compare._table`` | rows and their figures, refused variants with reasons, figure links | ``test_comparison_md``; the full quick run: ``test_compare.py`` |
| | ``convergence-b.png``, ``resolution-a.png``, ``tripods-3d.png``, ``tripods-flat.png`` | matplotlib, PIL | drawn, each of the three tripods | ``test_png[compare]``; ``test_compare.py::test_plots_are_images`` |
| CLI ``nurbsfold tripod``, ``nurbsfold mirror`` | the bundles above | as above | through ``write_outputs`` / ``write_mesh_outputs`` | ``test_cli.py``, ``test_tripod.py``, ``test_tripod_isometry.py``, ``test_tripod_mirror.py`` |

``compare`` runs here with two variants and the smallest studies (``VARIANTS`` and ``_SETTINGS``
patched for the fixture): the files are written by the same code as in the full run, in seconds.

:data:`READERS` maps every file extension to its reader and :data:`ROUND_TRIPS` every (writer,
file) to its test; ``test_every_written_file_has_a_round_trip`` runs the writers (the fixtures,
each into a folder of its own) and fails on a file without either.
"""

from __future__ import annotations

import contextlib
import inspect
import io
import json
import re
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from matplotlib.image import imread
from PIL import Image
from scipy.spatial import cKDTree

from fold_reader import read_fold
from gmsh_reader import boundary_bounds_gmsh, read_step_gmsh, step_labels_gmsh
from obj_reader import read_obj
from svg_reader import read_svg, shape_length, shape_points
from test_compare import _table
from test_mesh_outputs import _areas, _boundary, _fold_signs
from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.advice import compare as C
from nurbsfold.analysis import analyze
from nurbsfold.cli import main
from nurbsfold.designs.tripod_isometry import build_isometry_tripod
from nurbsfold.export import preview
from nurbsfold.export.bundle import write_outputs
from nurbsfold.export.step import KIND_COLOURS
from nurbsfold.export.bundle import write_mesh_outputs
from nurbsfold.meshes.fold_mesh import write_obj
from nurbsfold.meshes.model import ruling_mesh
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel

RADIUS, HEIGHT, THICKNESS = 50.0, 40.0, 1.0
LAYERS = ("OUTLINE", "MOUNTAIN", "VALLEY", "RULINGS")
_C = RADIUS / np.sqrt(2.0)
#: x + y + z = 85 folds the top down (a mountain); the second plane folds the foot back (a valley)
PLANES = [([0.0, 0.0, 85.0], [1.0, 1.0, 1.0]), ([_C, _C, 8.0], [-0.3, -0.3, -1.0])]


def _read_json(path):
    return json.loads(Path(path).read_text(encoding="utf-8"))


def _read_text(path) -> str:
    return Path(path).read_text(encoding="utf-8")


#: Every file extension written, with its independent reader.
READERS = {".step": read_step_gmsh, ".dxf": ezdxf.readfile, ".svg": read_svg, ".fold": read_fold,
           ".png": imread, ".json": _read_json, ".obj": read_obj, ".md": _read_text}


def _extension(name: str) -> str:
    return "." + str(name).rsplit(".", 1)[-1]


def _read(path):
    return READERS[_extension(path)](path)


# ------------------------------------------------------------------------ independent truth
@dataclass
class Truth:
    """What a model's files must hold, computed here from the model."""

    area3d: float
    area2d: float
    bounds: np.ndarray           # (2, 3) box of the folded sheet
    runs: list                   # (layer, 2D length, 3D length) of every MOUNTAIN / VALLEY curve
    crease_points: dict          # layer -> dense 3D points of its creases (smooth models only)
    rulings: int                 # RULINGS curves in the pattern
    surface_faces: int
    solids: int
    solid_faces: int
    volume: tuple                # (low, high) mm³
    area_rel: float              # relative accuracy of chorded areas and lengths in the files
    fold_counts: tuple | None    # (vertices, edges, faces) of a mesh's FOLD
    assignments: dict | None     # B/M/V/F edge counts of a mesh's FOLD
    edge_tol: float              # largest |2D - 3D| FOLD edge length, relative to the edge

    @property
    def size(self) -> float:
        return float(np.linalg.norm(self.bounds[1] - self.bounds[0]))

    def lengths(self, layer: str, dim: int = 2) -> list:
        return sorted(r[1 if dim == 2 else 2] for r in self.runs if r[0] == layer)


def _gauss(a: float, b: float, n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    return (a + b) / 2 + (b - a) / 2 * x, (b - a) / 2 * w


def _panel_areas(panel) -> tuple[float, float]:
    """(3D, 2D) area of a panel: |X_u x X_s| over u in its domain, s in [0, 1], by Gauss–Legendre
    per knot span, with the derivatives as central differences of the panel's own points."""
    u0, u1 = panel.domain
    breaks = np.unique(np.clip(np.r_[u0, panel.patch.p.breakpoints, u1], u0, u1))
    s, ws = _gauss(0.0, 1.0, 12)
    h, k = 1e-6 * (u1 - u0), 1e-6
    a3 = a2 = 0.0
    for a, b in zip(breaks[:-1], breaks[1:]):
        u, wu = _gauss(a, b, 24)
        uu, ss = (g.ravel() for g in np.meshgrid(u, s, indexing="ij"))
        w = np.outer(wu, ws).ravel()
        for dim, f in ((3, panel.points3d), (2, panel.points2d)):
            du = (f(uu + h, ss) - f(uu - h, ss)) / (2 * h)
            ds = (f(uu, ss + k) - f(uu, ss - k)) / (2 * k)
            if dim == 3:
                a3 += float(w @ np.linalg.norm(np.cross(du, ds), axis=1))
            else:
                a2 += float(w @ np.abs(du[:, 0] * ds[:, 1] - du[:, 1] * ds[:, 0]))
    return a3, a2


def _polyline_length(p: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def smooth_truth(model, thickness: float, radius: float) -> Truth:
    areas = np.array([_panel_areas(p) for p in model.panels])
    a3, a2 = areas.sum(axis=0)
    # every ruling is a segment between the two bounds: the sheet's box is that of its bounds
    pts = np.concatenate([p.grid(4001, 2)[2].reshape(-1, 3) for p in model.panels])
    runs, points = [], {"MOUNTAIN": [], "VALLEY": []}
    for crease in model.creases:
        u = np.linspace(*crease.domain, 20001)
        layer = "VALLEY" if crease.assignment == "V" else "MOUNTAIN"
        p3 = crease.points3d(u)
        runs.append((layer, _polyline_length(crease.points2d(u)), _polyline_length(p3)))
        points[layer].append(p3)
    # an offset of a cylinder of radius R by t changes the area by t/R on average over t: t/2R
    volume, spread = a3 * abs(thickness), a3 * thickness ** 2 / (2 * radius) * (1 + 1e-9)
    per_panel = inspect.signature(model.flat_pattern).parameters["rulings"].default
    n = len(model.panels)
    return Truth(area3d=a3, area2d=a2, bounds=np.array([pts.min(axis=0), pts.max(axis=0)]), runs=runs,
                 crease_points={k: np.concatenate(v) for k, v in points.items() if v},
                 rulings=per_panel * n, surface_faces=n, solids=n,
                 solid_faces=6 * n,             # four-sided panels: the panel, its offset, four sides
                 volume=(volume - spread, volume + spread),
                 area_rel=2e-6,                 # the FOLD's chords: sag 1e-6 of the size, over R
                 fold_counts=None, assignments=None, edge_tol=1e-6)


def mesh_truth(mm, thickness: float) -> Truth:
    mesh = mm.mesh
    v3, v2 = mesh.vertices3d, np.c_[mesh.vertices2d, np.zeros(mesh.n_vertices)]
    a3, a2 = _areas(v3, mesh.faces).sum(), _areas(v2, mesh.faces).sum()
    boundary, signs = _boundary(mesh), _fold_signs(mm)
    runs, crease_edges, counts = [], set(), Counter()
    for line in mm.creases:
        edges = [(min(a, b), max(a, b)) for a, b in zip(line[:-1], line[1:])]
        crease_edges |= set(edges)
        inner = [signs[e] for e in edges if e not in boundary]
        prevailing = 1 if inner and np.median(inner) > 0 else -1             # for an edge left flat
        labels = ["B" if e in boundary else ("V" if (signs[e] or prevailing) > 0 else "M") for e in edges]
        counts.update(x for x in labels if x != "B")
        start = 0
        for k in range(1, len(edges) + 1):                                   # runs of one assignment
            if k == len(edges) or labels[k] != labels[start]:
                if labels[start] != "B":
                    piece = np.asarray(line[start:k + 1])
                    runs.append(({"M": "MOUNTAIN", "V": "VALLEY"}[labels[start]],
                                 _polyline_length(mesh.vertices2d[piece]), _polyline_length(v3[piece])))
                start = k
    interior = set(signs)
    counts.update(B=len(boundary), F=len(interior - crease_edges))
    quads = np.array([f for f in mesh.faces if len(f) == 4]).reshape(-1, 4)
    if len(quads):                      # planar quads: one STEP face and one prism each
        p = v3[quads]
        n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        off = np.abs(np.einsum("ij,ij->i", p[:, 3] - p[:, 0], n / np.linalg.norm(n, axis=1, keepdims=True)))
        assert off.max() < 1e-9 * mesh.size
    edges = np.array(sorted(boundary | interior))
    l2 = np.linalg.norm(mesh.vertices2d[edges[:, 0]] - mesh.vertices2d[edges[:, 1]], axis=1)
    l3 = np.linalg.norm(v3[edges[:, 0]] - v3[edges[:, 1]], axis=1)
    volume = a3 * abs(thickness)
    return Truth(area3d=a3, area2d=a2, bounds=np.array([v3.min(axis=0), v3.max(axis=0)]), runs=runs,
                 crease_points={}, rulings=counts["F"], surface_faces=len(mesh.faces), solids=len(mesh.faces),
                 solid_faces=sum(len(f) + 2 for f in mesh.faces),
                 volume=(volume * (1 - 1e-9), volume * (1 + 1e-9)), area_rel=1e-11,
                 fold_counts=(mesh.n_vertices, len(edges), len(mesh.faces)), assignments={k: counts[k] for k in "BMVF"},
                 edge_tol=float(np.max(np.abs(l2 - l3) / l3)) + 1e-12)


# --------------------------------------------------------------------------------- models
@dataclass
class Bundle:
    """One call of a bundle writer: what was written, where, from which model."""

    kind: str
    model: object
    folder: Path
    name: str
    report: dict
    truth: Truth


@pytest.fixture(scope="module")
def smooth_model():
    arc = NurbsCurve.circular_arc([0, 0, 0], RADIUS, 0.0, np.pi / 2)
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, HEIGHT])])
    model = mirror_fold(sheet, PLANES)
    assert sorted(c.assignment for c in model.creases) == ["M", "V"]
    return model


@pytest.fixture(scope="module")
def smooth(smooth_model, tmp_path_factory):
    folder = tmp_path_factory.mktemp("smooth")
    report = write_outputs(smooth_model, folder, "arc", thickness=THICKNESS, method="c",
                           parameters={"planes": len(PLANES)})
    truth = smooth_truth(smooth_model, THICKNESS, RADIUS)
    assert truth.area3d == pytest.approx(truth.area2d, rel=1e-9)        # the panels are isometric
    return Bundle("smooth", smooth_model, folder, "arc", report, truth)


def _mesh_bundle(mm, folder: Path, name: str, kind: str) -> Bundle:
    report = write_mesh_outputs(mm, folder, name, thickness=THICKNESS, parameters={"kind": kind})
    return Bundle(kind, mm, folder, name, report, mesh_truth(mm, THICKNESS))


@pytest.fixture(scope="module")
def mesh_a(tmp_path_factory):
    mm = build_isometry_tripod("basic", resolution=4).mesh_model
    return _mesh_bundle(mm, tmp_path_factory.mktemp("mesh-a"), "tri", "mesh-a")


@pytest.fixture(scope="module")
def mesh_ruling(smooth_model, tmp_path_factory):
    mm = ruling_mesh(smooth_model, rulings=6)
    return _mesh_bundle(mm, tmp_path_factory.mktemp("mesh-ruling"), "arcmesh", "mesh-ruling")


@pytest.fixture(scope="module", params=["smooth", "mesh-a", "mesh-ruling"])
def bundle(request) -> Bundle:
    return request.getfixturevalue(request.param.replace("-", "_"))


@pytest.fixture(scope="module")
def obj_files(mesh_a, tmp_path_factory):
    folder = tmp_path_factory.mktemp("obj")
    m = mesh_a.model.mesh
    write_obj(folder / "tri.obj", m.vertices3d, m.faces, comment="folded\nmethod (a)")
    write_obj(folder / "tri-flat.obj", m.vertices2d, m.faces)
    return folder, m


@dataclass
class Analysed:
    result: object
    folder: Path
    truth: Truth
    rel: float              # how close its lengths and areas are to the model's


@pytest.fixture(scope="module", params=["step", "fold"])
def analysed(request, smooth, mesh_a, tmp_path_factory) -> Analysed:
    # a B-rep crease is measured as the chord length of 4 x 15 + 1 samples of its edges: about
    # 1e-4 short on the cylinder's creases; a mesh's crease is its polyline, exactly
    b, suffix, rel = {"step": (smooth, "-surface.step", 2e-4), "fold": (mesh_a, ".fold", 1e-9)}[request.param]
    result = analyze(str(b.folder / f"{b.name}{suffix}"))
    folder = tmp_path_factory.mktemp(f"analysis-{request.param}")
    result.write_json(folder / "analysis.json")
    result.write_png(folder / "analysis.png")
    return Analysed(result, folder, b.truth, rel)


@pytest.fixture(scope="module")
def cli_analysis(smooth, tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli-analysis")
    path = str(smooth.folder / f"{smooth.name}-surface.step")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["analyze", path, "-o", str(folder)]) == 0
    return folder, f"{smooth.name}-surface", out.getvalue(), analyze(path)


@pytest.fixture(scope="module")
def comparison(built):
    """The session's quick comparison (its folder also holds the user's ``keep.txt``)."""
    folder, result, _ = built.comparison()
    return folder, result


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
def _plain(value):
    """``value`` as JSON gives it back (numpy arrays and scalars as lists and numbers)."""
    return json.loads(json.dumps(value, default=lambda a: a.tolist()))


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
def _pngs(request, which: str) -> list:
    """(path, panes, claimed (height, width) or None) of every PNG a writer wrote."""
    claimed = (round(preview._SIZE[1] * preview._DPI), round(preview._SIZE[0] * preview._DPI))
    if which in ("smooth", "mesh-a", "mesh-ruling"):
        b = request.getfixturevalue(which.replace("-", "_"))
        return [(b.folder / f"{b.name}.png", 2, claimed)]
    if which == "cli-analyze":
        folder, stem, _, result = request.getfixturevalue("cli_analysis")
        return [(folder / f"{stem}-analysis.png", 2 if result.drawing.flat else 1, None)]
    folder, _ = request.getfixturevalue("comparison")
    return [(folder / name, 3 if name.startswith("tripods") else 1, None) for name in C.FIGURES]


def _check_png(path, panes: int, claimed) -> None:
    img = _read(path)
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size == (img.shape[1], img.shape[0])
    if claimed is not None:
        assert img.shape[:2] == claimed
    rgb = img[..., :3]
    assert rgb.var() > 1e-4, path.name
    for strip in np.array_split(rgb, panes, axis=1):            # every pane carries a drawing
        assert strip.var() > 1e-5, path.name


@pytest.mark.parametrize("which", ["smooth", "mesh-a", "mesh-ruling", "cli-analyze", "compare"])
def test_png(request, which):
    for path, panes, claimed in _pngs(request, which):
        _check_png(path, panes, claimed)


def test_analysis_png(analysed):
    _check_png(analysed.folder / "analysis.png", 2 if analysed.result.drawing.flat else 1, None)


# -------------------------------------------------------------------------------------- OBJ
def test_obj(obj_files):
    folder, m = obj_files
    v, faces, comments = _read(folder / "tri.obj")
    np.testing.assert_array_equal(v, m.vertices3d)                    # 17 digits: exactly
    assert faces == [list(map(int, f)) for f in m.faces] and comments == ["folded", "method (a)"]
    v, faces, comments = _read(folder / "tri-flat.obj")
    np.testing.assert_array_equal(v, np.c_[m.vertices2d, np.zeros(len(v))])
    assert faces == [list(map(int, f)) for f in m.faces] and comments == []


# --------------------------------------------------------------------------------- analysis
def _assigned_lengths(creases: list) -> dict:
    out = Counter()
    for c in creases:
        out[c["assignment"]] += c["length"]
    return out


def test_analysis_json(analysed):
    result, t = analysed.result, analysed.truth
    data = _read(analysed.folder / "analysis.json")
    assert data == result.to_dict()
    got = _assigned_lengths(data["creases"])
    for code, layer in (("M", "MOUNTAIN"), ("V", "VALLEY")):
        assert got[code] == pytest.approx(sum(t.lengths(layer, 3)), rel=analysed.rel), code
    assert sum(p["area"] for p in data["patches"]) == pytest.approx(t.area3d, rel=analysed.rel)
    assert sum(data["kinds"].values()) == len(data["patches"])


def test_cli_analyze(cli_analysis):
    folder, stem, text, result = cli_analysis
    assert sorted(p.name for p in folder.iterdir()) == [f"{stem}-analysis.json", f"{stem}-analysis.png"]
    data = _read(folder / f"{stem}-analysis.json")
    want = result.to_dict()
    assert {k: v for k, v in data.items() if k != "timings_s"} == {k: v for k, v in want.items() if k != "timings_s"}
    printed = dict(re.findall(r"^  (crease \d+): length ([\d.e+-]+) mm", text, flags=re.M))
    assert printed.keys() == {c["name"] for c in data["creases"]}
    for c in data["creases"]:
        assert float(printed[c["name"]]) == pytest.approx(c["length"], rel=1e-4)
    kinds = ", ".join(f"{n} {k}" for k, n in data["kinds"].items())
    assert f"Patches: {kinds}\n" in text and f" {len(data['patches'])} patches)" in text


# ---------------------------------------------------------------------------------- compare
def test_comparison_json(comparison):
    folder, result = comparison
    assert sorted(p.name for p in folder.iterdir() if p.name != "keep.txt") == sorted(result.files)
    data = _read(folder / "comparison.json")
    assert data["quick"] is True and data["seconds"] == result.seconds
    assert data["rows"] == _plain([{**asdict(r), "name": r.name, "smooth_error": r.smooth_error} for r in result.rows])
    assert data["refused"] == result.refused and data["ordering"] == _plain(result.ordering)
    assert data["convergence"] == _plain({str(d): {"spans": s, "error": e} for d, (s, e) in result.convergence.items()})
    assert data["resolution"] == _plain(result.resolution)
    assert data["advice"] == _plain({k: a.as_dict() for k, a in result.advice.items()})


def test_comparison_md(comparison):
    folder, result = comparison
    md = _read(folder / "comparison.md")
    rows = _table(md)
    assert [r[0] for r in rows] == [r.name for r in result.rows]
    for cells, row in zip(rows, result.rows):
        for cell, value in zip(cells[2:6], (row.constraint, row.smooth_isometry, row.ruling_defect, row.gaussian)):
            assert float(cell) == pytest.approx(value, rel=0.06)            # printed to two digits
        assert float(cells[7]) == pytest.approx(row.build_time, abs=0.006)
        assert cells[10] == ", ".join(row.applicable)
    refused = md.split("## Refused variants")[1].split("##")[0]
    assert refused.strip().splitlines() == ([f"- tripod-{k}: {v}" for k, v in result.refused.items()] or ["- none"])
    assert set(result.refused) == {"c-straight"}  # every method makes basic and plane
    for name in C.FIGURES:
        assert f"({name})" in md and (folder / name).is_file()


# --------------------------------------------------------------------------------- coverage
#: (writer, file name after the stem it was given) -> the round trip that reads it back.
_BUNDLE = ((".step", "test_step_solid"), ("-surface.step", "test_step_surface"), (".dxf", "test_dxf"),
           (".svg", "test_svg"), (".fold", "test_fold"), (".png", "test_png"), (".json", "test_report"))
ROUND_TRIPS = {
    **{("write_outputs", s): f for s, f in _BUNDLE},
    **{("write_mesh_outputs", s): f for s, f in _BUNDLE},
    ("write_obj", ".obj"): "test_obj",
    ("write_obj", "-flat.obj"): "test_obj",
    ("Analysis.write_json", ".json"): "test_analysis_json",
    ("Analysis.write_png", ".png"): "test_analysis_png",
    ("analyze -o", "-analysis.json"): "test_cli_analyze",
    ("analyze -o", "-analysis.png"): "test_png",
    ("compare", "comparison.json"): "test_comparison_json",
    ("compare", "comparison.md"): "test_comparison_md",
    **{("compare", name): "test_png" for name in C.FIGURES},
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
        assert callable(globals().get(test)), test
