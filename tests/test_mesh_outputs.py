"""Tests of the outputs of a mesh model (nurbsfold.export.bundle with a MeshModel; nurbsfold.meshes.pattern, nurbsfold.meshes.brep).

Every file is read back with a reader that is not nurbsfold: gmsh (its own OCCT build) for both
STEP files, ezdxf for the DXF, xml.etree for the SVG, ``tests/fold_reader.py`` (json + numpy)
for the FOLD and json for the report.  The expected values come from the mesh itself, computed
here: face areas from cross products, the boundary from the edges used by one face, and the fold
sign of an edge from which side of one face the other face's centroid lies on.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET

import ezdxf
import numpy as np
import pytest
from matplotlib.image import imread
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from fold_reader import read_fold
from gmsh_reader import _opened, read_step_gmsh
from nurbsfold import _occ
from nurbsfold.designs.tripod import build_tripod
from nurbsfold.errors import ExportError, GeometryError, InputError
from nurbsfold.export import bundle
from nurbsfold.export.bundle import OUTPUTS
from nurbsfold.export.bundle import write_mesh_outputs
from nurbsfold.meshes.brep import mesh_polygons
from nurbsfold.meshes.pattern import boundary_loops, mesh_edges
from nurbsfold.meshes.fold_mesh import FoldMesh
from nurbsfold.meshes.model import MeshModel, ruling_mesh

SVG_NS = "{http://www.w3.org/2000/svg}"
THICKNESS = 1.5


# ------------------------------------------------------------------------------ models
def _strip(bump: float = 0.0) -> MeshModel:
    """Four unit quads along x folded at x = 1 (valley 60°) and x = 2 (mountain 45°), flat at x = 3;
    ``bump`` lifts the corner (4, 1) out of the last quad's plane."""
    x = np.arange(5.0)
    v2 = np.array([[xi, y] for y in (0.0, 1.0) for xi in x])
    theta = np.radians([0.0, 60.0, 15.0, 15.0])            # direction of each quad in the xz-plane
    along = np.vstack([[0.0, 0.0], np.cumsum(np.stack([np.cos(theta), np.sin(theta)], 1), axis=0)])
    v3 = np.array([[along[i, 0] * 10, y * 10, along[i, 1] * 10] for y in (0.0, 1.0) for i in range(5)])
    v3[9, 2] += bump
    faces = [[i, i + 1, i + 6, i + 5] for i in range(4)]
    mesh = FoldMesh(v3, faces, v2 * 10)
    return MeshModel(mesh, "strip", np.arange(4), [f"p{i}" for i in range(4)], ["plane"] * 4,
                     [(min(i, 3), np.array([i, i + 5])) for i in range(5)],
                     [np.array([1, 6]), np.array([2, 7])], ["valley", "mountain"])


@pytest.fixture(scope="module")
def tripod(built):
    return ruling_mesh(built.tripod("plane").model, rulings=6)


@pytest.fixture(scope="module")
def written(tripod, tmp_path_factory):
    out = tmp_path_factory.mktemp("mesh")
    steps = []
    report = write_mesh_outputs(tripod, out, "tri", thickness=THICKNESS, parameters={"rulings": 6},
                                timings={"solve": 1.25}, progress=steps.append,
                                extra_report={"history": {"residual": np.array([1.0, 1e-3])}})
    return out, report, steps


# ------------------------------------------------------------------------ independent truth
def _areas(v3, faces) -> np.ndarray:
    """Face areas as a fan of triangles from the first corner."""
    out = []
    for f in faces:
        p = v3[list(f)]
        out.append(sum(np.linalg.norm(np.cross(p[k] - p[0], p[k + 1] - p[0])) / 2 for k in range(1, len(f) - 1)))
    return np.array(out)


def _boundary(mesh) -> set:
    count: dict = {}
    for f in mesh.faces:
        for a, b in zip(f, f[1:] + f[:1]):
            count[(min(a, b), max(a, b))] = count.get((min(a, b), max(a, b)), 0) + 1
    return {e for e, c in count.items() if c == 1}


def _fold_signs(mm) -> dict:
    """Sorted edge -> +1 valley / -1 mountain / 0 flat, from face 2's centroid against face 1's plane."""
    mesh, v = mm.mesh, mm.mesh.vertices3d
    out = {}
    for (a, b), (f1, f2) in zip(mesh.interior_edges.tolist(), mesh.interior_edge_faces.tolist()):
        p, q = v[list(mesh.faces[f1])], v[list(mesh.faces[f2])]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        n /= np.linalg.norm(n)
        d = float(np.dot(q.mean(axis=0) - v[a], n))
        out[(a, b)] = 0 if abs(d) < 1e-9 * mesh.size else int(np.sign(d))
    return out


def _crease_sets(mm) -> tuple[set, set, set]:
    """(mountain, valley, other interior) sorted edges."""
    signs = _fold_signs(mm)
    crease = {(min(a, b), max(a, b)) for c in mm.creases for a, b in zip(c[:-1], c[1:])}
    mountain = {e for e in crease if signs[e] < 0}
    valley = {e for e in crease if signs[e] > 0}
    return mountain, valley, set(signs) - crease


def _segments(points, tree) -> set:
    ids = tree.query(np.asarray(points)[:, :2])[1]
    return {(min(a, b), max(a, b)) for a, b in zip(ids[:-1], ids[1:])}


# ---------------------------------------------------------------------------------- bundle
def test_bundle_files_report_and_progress(written, tripod):
    out, report, steps = written
    assert sorted(p.name for p in out.iterdir()) == sorted(f"tri{s}" for s in OUTPUTS)
    on_disk = json.loads((out / "tri.json").read_text())
    assert on_disk == json.loads(json.dumps(report, default=lambda a: a.tolist()))
    assert on_disk["files"] == [f"tri{s}" for s in OUTPUTS]
    assert on_disk["history"] == {"residual": [1.0, 1e-3]}
    assert on_disk["parameters"] == {"rulings": 6} and on_disk["method"] == "a"
    assert list(report["timings_s"]) == ["solve"] + steps and on_disk["timings_s"]["solve"] == 1.25
    metrics = tripod.metrics()
    assert on_disk["metrics"]["isometry"] == pytest.approx(metrics.isometry, rel=1e-12)
    assert len(on_disk["metrics"]["creases"]) == len(tripod.creases)
    m = tripod.mesh
    assert on_disk["mesh"]["faces"] == len(m.faces) and on_disk["mesh"]["edges"] == len(m.edges)
    assert on_disk["mesh"]["boundary_edges"] == len(_boundary(m)) and on_disk["mesh"]["split_quads"] == 0
    assert on_disk["mesh"]["area_mm2"] == pytest.approx(_areas(m.vertices3d, m.faces).sum(), rel=1e-12)
    assert on_disk["solid"]["construction"] == "per-face prisms" and on_disk["solid"]["solids"] == len(m.faces)
    img = imread(out / "tri.png")
    assert img.shape[0] > 500 and img.shape[1] > 1000 and img[..., :3].std() > 0.05


def test_surface_step_read_by_gmsh(written, tripod):
    out, _, _ = written
    got = read_step_gmsh(out / "tri-surface.step")
    m = tripod.mesh
    expected = _areas(m.vertices3d, m.faces)
    assert got["n_solids"] == 0 and got["n_faces"] == len(m.faces)
    assert sum(got["areas"]) == pytest.approx(expected.sum(), rel=1e-9)
    np.testing.assert_allclose(np.sort(got["areas"]), np.sort(expected), rtol=1e-9)


def test_solid_step_read_by_gmsh(written, tripod):
    out, report, _ = written
    got = read_step_gmsh(out / "tri.step")
    m = tripod.mesh
    expected = _areas(m.vertices3d, m.faces) * THICKNESS
    assert got["n_solids"] == len(m.faces)
    assert sum(got["volumes"]) == pytest.approx(expected.sum(), rel=1e-9)
    np.testing.assert_allclose(np.sort(got["volumes"]), np.sort(expected), rtol=1e-9)
    assert report["solid"]["volume_mm3"] == pytest.approx(expected.sum(), rel=1e-9)


def test_prisms_on_the_sheet_normal_side(tmp_path):
    """The strip's first quad lies in z = 0 with its normal +z: with ``offset="inner"`` the solid
    spans z in [0, t], by default (``mid``) z in [−t/2, t/2]."""
    for t, offset, low in ((2.0, "inner", 0.0), (-2.0, "inner", -2.0), (2.0, "mid", -1.0), (2.0, 0.25, -0.5)):
        folder = tmp_path / f"{t}-{offset}"
        write_mesh_outputs(_strip(), folder, "s", thickness=t, offset=offset)
        with _opened(folder / "s.step", "bbox"):
            import gmsh

            box = gmsh.model.getBoundingBox(-1, -1)
        assert box[2] == pytest.approx(low, abs=1e-6)


def test_dxf_read_by_ezdxf(written, tripod):
    out, _, _ = written
    doc = ezdxf.readfile(out / "tri.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes, (auditor.errors, auditor.fixes)
    m = tripod.mesh
    tree = cKDTree(m.vertices2d)
    msp = doc.modelspace()
    outline = msp.query("*[layer=='OUTLINE']")
    assert outline and all(e.dxftype() == "LWPOLYLINE" and e.closed for e in outline)
    seg, length = set(), 0.0
    for e in outline:
        pts = np.array(e.get_points("xy"))
        closed = np.vstack([pts, pts[:1]])
        length += np.linalg.norm(np.diff(closed, axis=0), axis=1).sum()
        seg |= _segments(closed, tree)
        assert tree.query(pts)[0].max() < 1e-9 * m.size
    boundary = _boundary(m)
    assert seg == boundary and sum(len(e) for e in outline) == len(boundary)
    v2 = m.vertices2d
    assert length == pytest.approx(sum(np.linalg.norm(v2[a] - v2[b]) for a, b in boundary), rel=1e-12)
    mountain, valley, other = _crease_sets(tripod)
    for layer, want in (("MOUNTAIN", mountain), ("VALLEY", valley)):
        got, count = set(), 0
        for e in msp.query(f"*[layer=='{layer}']"):
            pts = np.array(e.get_points("xy")) if e.dxftype() == "LWPOLYLINE" else \
                np.array([e.dxf.start, e.dxf.end])[:, :2]
            got |= _segments(pts, tree)
            count += len(pts) - 1
        assert got == want and count == len(want)
    assert len(mountain) == len(tripod.crease_edges) and not valley    # the tripod only has mountains
    rulings = msp.query("*[layer=='RULINGS']")
    assert all(e.dxftype() == "LINE" for e in rulings) and len(rulings) == len(other)
    assert set().union(*(_segments(np.array([e.dxf.start, e.dxf.end]), tree) for e in rulings)) == other


def test_svg_read_by_etree(written, tripod):
    out, _, _ = written
    root = ET.parse(out / "tri.svg").getroot()
    groups = {g.get("id"): g.findall(f"{SVG_NS}path") for g in root.iter(f"{SVG_NS}g")}
    m = tripod.mesh
    be = np.array(sorted(_boundary(m)))
    n_loops = connected_components(coo_matrix((np.ones(len(be)), (be[:, 0], be[:, 1])),
                                              shape=(m.n_vertices,) * 2), directed=False)[0] - \
        (m.n_vertices - len(np.unique(be)))
    assert len(groups["OUTLINE"]) == n_loops
    mountain, valley, other = _crease_sets(tripod)
    for layer, want in (("MOUNTAIN", mountain), ("VALLEY", valley)):
        assert sum(p.get("d").count(" L ") for p in groups[layer]) == len(want)
    assert len(groups["RULINGS"]) == len(other)
    tree = cKDTree(m.vertices2d * [1, -1])
    for paths in groups.values():
        for p in paths:
            pts = np.array([[float(t) for t in xy.split(",")] for xy in re.findall(r"-?[\d.]+,-?[\d.]+", p.get("d"))])
            assert tree.query(pts)[0].max() < 1e-5


def test_fold_read_back(written, tripod):
    out, _, _ = written
    f = read_fold(out / "tri.fold")
    m = tripod.mesh
    assert len(f.edges) == len(m.edges)
    assert {tuple(sorted(e)) for e in f.edges.tolist()} == {tuple(e) for e in m.edges.tolist()}
    np.testing.assert_array_equal(f.vertices2d, m.vertices2d)
    np.testing.assert_array_equal(f.vertices3d, m.vertices3d)
    assert [tuple(x) for x in f.faces] == [tuple(x) for x in m.faces]
    mountain, valley, other = _crease_sets(tripod)
    boundary = _boundary(m)
    want = {**{e: "B" for e in boundary}, **{e: "M" for e in mountain}, **{e: "V" for e in valley},
            **{e: "F" for e in other}}
    edges = [tuple(sorted(e)) for e in f.edges.tolist()]
    assert [want[e] for e in edges] == f.assignment
    # angles: 0 on the boundary; elsewhere |angle| from the two faces' normals, sign as assigned
    faces_of: dict = {}
    for k, face in enumerate(f.faces):
        for a, b in zip(face, face[1:] + face[:1]):
            faces_of.setdefault((min(a, b), max(a, b)), []).append(k)
    v3 = f.vertices3d
    for e, asg, ang in zip(edges, f.assignment, f.angle):
        if asg == "B":
            assert ang == 0.0
            continue
        n1, n2 = (np.cross(*(v3[f.faces[k][1:3]] - v3[f.faces[k][0]])) for k in faces_of[e])
        between = np.degrees(np.arctan2(np.linalg.norm(np.cross(n1, n2)), np.dot(n1, n2)))
        assert abs(ang) == pytest.approx(between, abs=1e-9)
        if asg in "MV":
            assert (ang > 0) == (asg == "V")
    # lengths: the rulings are straight in both states, so exactly isometric; every edge within
    # the mesh's measured isometry
    l2 = np.linalg.norm(np.diff(f.vertices2d[f.edges], axis=1)[:, 0], axis=1)
    l3 = np.linalg.norm(np.diff(f.vertices3d[f.edges], axis=1)[:, 0], axis=1)
    index = {e: k for k, e in enumerate(edges)}
    ruling = [index[(min(a, b), max(a, b))] for _, r in tripod.rulings for a, b in zip(r[:-1], r[1:])]
    np.testing.assert_allclose(l2[ruling], l3[ruling], rtol=1e-9)
    assert np.abs(l3 - l2).max() <= tripod.metrics().isometry * m.size * (1 + 1e-9)
    crease = f.pattern["nurbsfold:creases"]
    assert [c["name"] for c in crease] == tripod.crease_names
    assert all(c["vertices"] == list(map(int, line)) for c, line in zip(crease, tripod.creases))


def test_deterministic(written, tripod, tmp_path):
    out, _, _ = written
    write_mesh_outputs(tripod, tmp_path, "tri", thickness=THICKNESS)
    for suffix in (".dxf", ".fold", ".svg"):
        assert (tmp_path / f"tri{suffix}").read_bytes() == (out / f"tri{suffix}").read_bytes(), suffix


# ------------------------------------------------------------------ valleys, splits, failures
def test_strip_valley_mountain_and_flat_edges(tmp_path):
    mm = _strip()
    labels = mesh_edges(mm)
    asg = dict(zip(map(tuple, labels.edges.tolist()), labels.assignment))
    assert asg[(1, 6)] == "V" and asg[(2, 7)] == "M" and asg[(3, 8)] == "F"
    angle = dict(zip(map(tuple, labels.edges.tolist()), np.degrees(labels.angle)))
    assert angle[(1, 6)] == pytest.approx(60.0) and angle[(2, 7)] == pytest.approx(-45.0)
    assert angle[(3, 8)] == pytest.approx(0.0, abs=1e-9)
    write_mesh_outputs(mm, tmp_path, "s", thickness=0.5)
    msp = ezdxf.readfile(tmp_path / "s.dxf").modelspace()
    assert [len(msp.query(f"*[layer=='{k}']")) for k in ("OUTLINE", "MOUNTAIN", "VALLEY", "RULINGS")] == [1, 1, 1, 1]
    f = read_fold(tmp_path / "s.fold")
    assert sorted(f.assignment) == sorted("B" * 10 + "MVF")
    got = read_step_gmsh(tmp_path / "s-surface.step")
    assert got["n_faces"] == 4 and sum(got["areas"]) == pytest.approx(400.0, rel=1e-12)
    assert sum(read_step_gmsh(tmp_path / "s.step")["volumes"]) == pytest.approx(200.0, rel=1e-12)


def test_non_planar_quad_is_split_into_triangles(tmp_path):
    mm = _strip(bump=1e-3)                        # 1e-4 of the quad's size, far above 1e-7
    polys = mesh_polygons(mm.mesh)
    assert [len(p) for p in polys] == [4, 4, 4, 3, 3]
    assert [len(p) for p in mesh_polygons(_strip(bump=1e-10).mesh)] == [4, 4, 4, 4]
    report = write_mesh_outputs(mm, tmp_path, "s", thickness=1.0)
    assert report["mesh"]["split_quads"] == 1 and report["solid"]["solids"] == 5
    v = mm.mesh.vertices3d
    tri_area = _areas(v, [[3, 4, 9], [3, 9, 8]]).sum()
    got = read_step_gmsh(tmp_path / "s-surface.step")
    assert got["n_faces"] == 5
    assert sum(got["areas"]) == pytest.approx(300.0 + tri_area, rel=1e-12)
    assert sum(read_step_gmsh(tmp_path / "s.step")["volumes"]) == pytest.approx(300.0 + tri_area, rel=1e-12)


def test_boundary_loops_orientation_with_a_hole():
    g = np.array([[x, y] for y in range(4) for x in range(4)], float)
    quads = [[4 * j + i, 4 * j + i + 1, 4 * j + i + 5, 4 * j + i + 4] for j in range(3) for i in range(3)
             if (i, j) != (1, 1)]
    mesh = FoldMesh(np.c_[g, np.zeros(16)], quads, g)
    loops = boundary_loops(mesh)
    assert sorted(len(lp) for lp in loops) == [4, 12]

    def signed(lp):
        p = g[lp]
        return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])

    assert sorted(signed(lp) for lp in loops) == [-1.0, 9.0]       # hole clockwise, outside ccw


def test_failure_leaves_the_folder_untouched(tmp_path, monkeypatch):
    mm = _strip()
    out = tmp_path / "out"
    out.mkdir()
    (out / "s.dxf").write_text("old drawing")
    (out / "keep.txt").write_text("keep")
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kwargs):
        raise ExportError("svg writer broke")

    monkeypatch.setattr(bundle, "write_svg", broken)
    with pytest.raises(ExportError, match="svg writer broke"):
        write_mesh_outputs(mm, out, "s")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    with pytest.raises(ExportError):
        write_mesh_outputs(mm, tmp_path / "new", "s")
    assert not (tmp_path / "new").exists()


def test_refusals(tmp_path):
    mm = _strip()
    with pytest.raises(InputError, match="report's own"):
        write_mesh_outputs(mm, tmp_path / "a", "s", extra_report={"metrics": {}})
    with pytest.raises(InputError, match="thickness"):
        write_mesh_outputs(mm, tmp_path / "a", "s", thickness=0.0)
    flat = mm.with_mesh(FoldMesh(mm.mesh.vertices3d, mm.mesh.faces))
    with pytest.raises(InputError, match="planar twin"):
        write_mesh_outputs(flat, tmp_path / "a", "s")
    assert not (tmp_path / "a").exists()
    bad = MeshModel(mm.mesh, "bad", mm.face_panel, mm.panel_names, mm.panel_kinds, mm.rulings,
                    [np.array([1, 7])], ["diagonal"])
    with pytest.raises(GeometryError, match="not joined"):
        mesh_edges(bad)


def test_polygon_face_and_prism():
    square = np.array([[0, 0, 0], [2, 0, 0], [2, 3, 0], [0, 3, 0]], float)
    face = _occ.polygon_face(square)
    assert _occ.is_valid(face) and _occ.area(face) == pytest.approx(6.0, rel=1e-14)
    for d in ([0, 0, 0.5], [0, 0, -0.5]):
        solid = _occ.prism(face, d)
        assert _occ.is_valid(solid) and _occ.volume(solid) == pytest.approx(3.0, rel=1e-14)
    with pytest.raises(GeometryError, match="planar"):
        _occ.polygon_face(square + [[0, 0, 0], [0, 0, 0], [0, 0, 1e-2], [0, 0, 0]])
    with pytest.raises(InputError):
        _occ.polygon_face(square[:2])
    with pytest.raises(InputError):
        _occ.prism(face, [0, 0, 0])
