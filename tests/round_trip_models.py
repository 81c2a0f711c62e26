"""The models, their writers' folders and the independent truths that the round-trip tests
(``test_round_trips.py``: the bundle writers; ``test_round_trips_analysis.py``: analysis and
compare) read.  The fixtures are session-scoped: each writer runs once per test session (per
worker under pytest-xdist), whichever module asks first.

The expected values are computed here from the model (panel areas by Gauss–Legendre quadrature
of the panels' own points, crease lengths from dense polylines of the creases, the mesh's areas,
boundary and fold signs from its vertices), not taken from the writers."""

from __future__ import annotations

import contextlib
import inspect
import io
import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from matplotlib.image import imread
from PIL import Image

from fold_reader import read_fold
from gmsh_reader import read_step_gmsh
from obj_reader import read_obj
from svg_reader import read_svg
from test_mesh_outputs import _areas, _boundary, _fold_signs
from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.advice import compare as C
from nurbsfold.analysis import analyze
from nurbsfold.cli import main
from nurbsfold.designs.tripod_isometry import build_isometry_tripod
from nurbsfold.export import preview
from nurbsfold.export.bundle import write_mesh_outputs, write_outputs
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


@pytest.fixture(scope="session")
def smooth_model():
    arc = NurbsCurve.circular_arc([0, 0, 0], RADIUS, 0.0, np.pi / 2)
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, HEIGHT])])
    model = mirror_fold(sheet, PLANES)
    assert sorted(c.assignment for c in model.creases) == ["M", "V"]
    return model


@pytest.fixture(scope="session")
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


@pytest.fixture(scope="session")
def mesh_a(tmp_path_factory):
    mm = build_isometry_tripod("basic", resolution=4).mesh_model
    return _mesh_bundle(mm, tmp_path_factory.mktemp("mesh-a"), "tri", "mesh-a")


@pytest.fixture(scope="session")
def mesh_ruling(smooth_model, tmp_path_factory):
    mm = ruling_mesh(smooth_model, rulings=6)
    return _mesh_bundle(mm, tmp_path_factory.mktemp("mesh-ruling"), "arcmesh", "mesh-ruling")


@pytest.fixture(scope="session", params=["smooth", "mesh-a", "mesh-ruling"])
def bundle(request) -> Bundle:
    return request.getfixturevalue(request.param.replace("-", "_"))


@pytest.fixture(scope="session")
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


@pytest.fixture(scope="session", params=["step", "fold"])
def analysed(request, smooth, mesh_a, tmp_path_factory) -> Analysed:
    # a B-rep crease is measured as the chord length of 4 x 15 + 1 samples of its edges: about
    # 1e-4 short on the cylinder's creases; a mesh's crease is its polyline, exactly
    b, suffix, rel = {"step": (smooth, "-surface.step", 2e-4), "fold": (mesh_a, ".fold", 1e-9)}[request.param]
    result = analyze(str(b.folder / f"{b.name}{suffix}"))
    folder = tmp_path_factory.mktemp(f"analysis-{request.param}")
    result.write_json(folder / "analysis.json")
    result.write_png(folder / "analysis.png")
    return Analysed(result, folder, b.truth, rel)


@pytest.fixture(scope="session")
def cli_analysis(smooth, tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli-analysis")
    path = str(smooth.folder / f"{smooth.name}-surface.step")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["analyze", path, "-o", str(folder)]) == 0
    return folder, f"{smooth.name}-surface", out.getvalue(), analyze(path)


@pytest.fixture(scope="session")
def comparison(built):
    """The session's quick comparison (its folder also holds the user's ``keep.txt``)."""
    folder, result, _ = built.comparison()
    return folder, result


# ------------------------------------------------------------------------------ shared checks
def _plain(value):
    """``value`` as JSON gives it back (numpy arrays and scalars as lists and numbers)."""
    return json.loads(json.dumps(value, default=lambda a: a.tolist()))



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
