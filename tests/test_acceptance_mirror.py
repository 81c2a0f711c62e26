"""Acceptance test of mirror folding: sheets handed over as STEP, every output re-read independently.

Three sheets (a circular cylinder, a circular cone and a "general" developable: the tangent
developable of a helix-like cubic, which loses its regression data through STEP and is developed
by the ODE path) are written to STEP, read back with ``read_sheet`` as another CAD tool would hand
them over, folded by one and by two mirror planes, and every file a CAD/CAM program or a cutter reads is
written (the previews, SVG and PNG, are checked on other models).  Each output is then checked with a reader that is not nurbsfold's own: gmsh for STEP, ezdxf for DXF, the
json+numpy reader of ``fold_reader`` for FOLD, and an area of the flat pattern computed here.
"""

from __future__ import annotations

import ezdxf
import numpy as np
import pytest

from conftest import circular_cone, circular_cylinder, tangent_patch
from fold_reader import read_fold
from gmsh_reader import panel_areas_gmsh, read_step_gmsh
from nurbsfold import NurbsCurve, _occ
from nurbsfold.errors import NotDevelopableError
from nurbsfold.export.bundle import write_outputs
from nurbsfold.sheet.io import read_sheet
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.panel import RigidMotion

SHEETS = ["cylinder", "cone", "general"]
CASES = [(sheet, planes) for sheet in SHEETS for planes in (1, 2)]
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


def _unit(n):
    n = np.asarray(n, float)
    return n / np.linalg.norm(n)


def _plane_through(patch, v: float, tilt: float, sign: float):
    """The plane through the points at v − tilt, v, v + tilt of the first, middle and last ruling
    (on this sheet it crosses every ruling: mirror_fold refuses a plane that does not).  ``sign``
    +1 reflects the v = 1 end, −1 the v = 0 end."""
    u0, u1 = patch.domain
    a, b, c = patch.points([u0, (u0 + u1) / 2, u1], [v - tilt, v, v + tilt])
    n = np.cross(b - a, c - a)
    e = patch.rulings([(u0 + u1) / 2])[1][0][0]
    return b, sign * n * np.sign(n @ e)


# Plane 1 reflects the v = 0 end of the sheet, plane 2 the v = 1 end; both cross every ruling, and
# plane 2 leaves the panel plane 1 reflected wholly on its near side (no crease leaves a panel);
# the two reflected ends stay 12 mm apart (at z = 15 and 45 they passed through each other).
PLANES = {"cylinder": [([0, 0, 10.0], [0.2, 0.2, -1.0]), ([0, 0, 50.0], [0.25, 0.15, 1.0])],
          "cone": [([0, 0, 1.0], [0.05, 0.05, -1.0]), ([0, 0, 3.6], [0.1, 0.05, 1.0])]}


def _sheet_patch(name):
    if name == "cylinder":
        return circular_cylinder(10.0, np.pi / 2, 60.0)
    if name == "cone":                      # apex (0, 0, 8), the patch spans z in [0, 4.8]
        return circular_cone(6.0, 8.0, 1.5, 0.6)
    return tangent_patch(samples=9, t_end=1.0)


@pytest.fixture(scope="module")
def sheets(tmp_path_factory):
    """name -> (sheet read back from STEP, [plane 1, plane 2])."""
    folder = tmp_path_factory.mktemp("sheets")
    out = {}
    for name in SHEETS:
        path = folder / f"{name}.step"
        _occ.write_step(_sheet_patch(name).to_face(), path)
        sheet = read_sheet(path)
        patch = sheet.panels[0].patch
        out[name] = sheet, PLANES.get(name) or [_plane_through(patch, 0.3, 0.1, -1.0),
                                                _plane_through(patch, 0.7, -0.1, 1.0)]
    return out


@pytest.fixture(scope="module")
def folded(sheets, tmp_path_factory):
    """(name, number of planes) -> (model, planes, output folder, report)."""
    out = {}
    for name, k in CASES:
        sheet, planes = sheets[name]
        model = mirror_fold(sheet, planes[:k])
        folder = tmp_path_factory.mktemp(f"{name}{k}")
        report = write_outputs(model, folder, name, thickness=1.0, method="mirror",
                               outputs="step,surface,dxf,fold,json")
        out[name, k] = model, planes[:k], folder, report
    return out


def test_sheets_read_back_as_their_kinds(sheets):
    kinds = {name: sheets[name][0].panels[0].patch.kind for name in SHEETS}
    assert kinds == {"cylinder": "cylinder", "cone": "cone", "general": "general"}


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def test_metrics(folded, case):
    model = folded[case][0]
    assert len(model.panels) == case[1] + 1 and len(model.creases) == case[1]
    m = model.metrics()
    print(f"{case}: isometry {m.isometry:.2e} developability {m.developability:.2e}")
    assert m.isometry <= 1e-10 and m.developability <= 1e-10


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def test_step_read_back_by_gmsh(folded, case):
    model, _, folder, _ = folded[case]
    solid = read_step_gmsh(folder / f"{case[0]}.step")
    assert solid["n_solids"] >= 1 and min(solid["volumes"]) > 0
    assert read_step_gmsh(folder / f"{case[0]}-surface.step")["n_faces"] == len(model.panels)


def _edge_integral(panel, s: float) -> float:
    """∫ x dy along the panel edge s = const from u0 to u1, x(u), y(u) = panel.points2d(u, s).

    Gauss–Legendre (16 nodes) on 4 sub-intervals of every knot span, where the integrand is
    smooth (the development and a crease bound are analytic within a span); y'(u) by central
    differences at h, h/2, h/4 combined by Richardson (truncation O(h^6), negligible at
    h = 1e-3 of the shortest span; rounding ≈ 1e-16 / 1e-3 ≈ 1e-13 relative on y', which is
    the level the result is good to: 1e-14..1e-13 against the closed forms and between choices
    of h and of the node count).  The outermost nodes lie 1.3e-3 of their span inside it, so no
    difference straddles a knot."""
    bp = panel.patch.p.breakpoints
    fine = np.concatenate([np.linspace(a, b, 5)[:-1] for a, b in zip(bp[:-1], bp[1:])] + [bp[-1:]])
    half, mid = np.diff(fine)[:, None] / 2, (fine[:-1] + fine[1:])[:, None] / 2
    u, w = (mid + half * _GL_X).ravel(), (half * _GL_W).ravel()
    h = 1e-3 * np.diff(bp).min()
    s_ = np.full_like(u, s)

    def dy(step):
        return (panel.points2d(u + step, s_)[:, 1] - panel.points2d(u - step, s_)[:, 1]) / (2 * step)

    d1, d2, d4 = dy(h), dy(h / 2), dy(h / 4)
    y1 = (16 * (4 * d4 - d2) / 3 - (4 * d2 - d1) / 3) / 15
    return float(np.sum(w * panel.points2d(u, s_)[:, 0] * y1))


def _flat_area(panel) -> float:
    """The area of the panel's flat image by Green's theorem, A = |∮ x dy| over its boundary loop
    (lower edge, end ruling, upper edge reversed, start ruling).  The rulings are straight in the
    development, so their ∮ x dy is exact: (x_a + x_b)/2 · (y_b − y_a).  Independent of
    nurbsfold's 2D export: only ``Panel.points2d`` is used, not the fitted B-splines of the DXF.

    Why not the shoelace formula on a dense polygon: its error is ~κL³/(12N²A), measured 3e-10
    (cone, general) at N = 20000 samples per curved edge and 5e-11..1.5e-10 at 40000, where the
    rounding of the long sum (~1e-11 here) starts to dominate — not safely below 1e-10.  Gauss
    quadrature of the smooth integrand per span converges spectrally instead: against the closed
    forms this area is right to ~1e-13 (cylinder, cone)."""
    u0, u1 = panel.domain
    (a0, b0), (a1, b1) = panel.points2d([u0, u0], [0, 1]), panel.points2d([u1, u1], [0, 1])

    def segment(a, b):
        return (a[0] + b[0]) / 2 * (b[1] - a[1])

    loop = _edge_integral(panel, 0.0) + segment(a1, b1) - _edge_integral(panel, 1.0) + segment(b0, a0)
    return abs(loop)


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def test_shell_area_equals_flat_area(folded, case):
    model, _, folder, _ = folded[case]
    shell = sum(panel_areas_gmsh(folder / f"{case[0]}-surface.step", model.panels))
    flat = sum(_flat_area(p) for p in model.panels)
    print(f"{case}: shell {shell!r} flat {flat!r} rel {abs(shell - flat) / flat:.2e}")
    assert shell == pytest.approx(flat, rel=1e-9)
    # and the closed forms: R·θ·H for the cylinder; for the cone the annular sector of slant radii
    # 10 and 4 (reach 0.6) and angle 1.5·6/10 = 0.9
    exact = {"cylinder": 10.0 * np.pi / 2 * 60.0, "cone": 0.5 * 0.9 * (10.0 ** 2 - 4.0 ** 2)}
    if case[0] in exact:
        assert flat == pytest.approx(exact[case[0]], rel=1e-12)


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def test_fold_faces_planar_and_edges_isometric(folded, case):
    model, _, folder, _ = folded[case]
    fold = read_fold(folder / f"{case[0]}.fold")
    v2, v3, edges = fold.vertices2d, fold.vertices3d, fold.edges
    size = np.linalg.norm(np.ptp(v3, axis=0))
    planarity = 0.0
    for face in fold.faces:
        x = v3[face] - v3[face].mean(axis=0)
        planarity = max(planarity, float(np.abs(x @ np.linalg.svd(x)[2][2]).max()) / size)
    l2 = np.linalg.norm(v2[edges[:, 0]] - v2[edges[:, 1]], axis=1)
    l3 = np.linalg.norm(v3[edges[:, 0]] - v3[edges[:, 1]], axis=1)
    print(f"{case}: faces {len(fold.faces)} planarity {planarity:.2e} "
          f"edge |l2-l3|/l3 {np.max(np.abs(l2 - l3) / l3):.2e} /size {np.max(np.abs(l2 - l3)) / size:.2e}")
    assert planarity <= 1e-9
    # relative to the model size (as the FOLD writer's sag bound is): a boundary chord is straight
    # in 2D but a chord of a curve in 3D, so per edge the defect is κ²h²/24 (1.6e-6 of the edge
    # on the cylinder; ~2e-9 of the size)
    assert np.abs(l2 - l3).max() <= 1e-6 * size


def _motion_after(model, earlier, crease_index: int) -> RigidMotion:
    """The motion the later planes applied to crease ``crease_index`` (built in ``earlier``)."""
    a, b = model.creases[crease_index].panels[0].motion, earlier.creases[crease_index].panels[0].motion
    inv = RigidMotion(b.matrix.T, -b.matrix.T @ b.offset)
    return inv.then(a)


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def test_creases_lie_in_their_planes(folded, case):
    """Crease k is made in plane k; a later plane that reflected its panels would carry it along
    (into the image of plane k).  So plane k is moved by the motion the later planes gave the
    crease's panels — the motion from the k-plane model to this one — before the check.  With
    these planes that motion is the identity (plane 2 reflects only the far end of the sheet), and
    this is asserted too, so that the check is also the plain one."""
    model, planes, folder, _ = folded[case]
    fold = read_fold(folder / f"{case[0]}.fold")
    size = model.size
    for k, (crease, (o, n)) in enumerate(zip(model.creases, planes)):
        later = _motion_after(model, folded[case[0], k + 1][0], k)
        assert np.allclose(later.matrix, np.eye(3), atol=1e-15) and np.allclose(later.offset, 0, atol=1e-12)
        o, n = later(np.asarray(o, float)), later.matrix @ _unit(n)
        u = np.linspace(*crease.domain, 2001)
        heights = [(crease.points3d(u) - o) @ n, (crease.curve3d.poles - o) @ n]
        entry = fold.creases3d[k]
        heights.append((fold.vertices3d[entry["vertices"]] - o) @ n)     # the FOLD crease vertices
        worst = max(float(np.abs(h).max()) for h in heights) / size
        print(f"{case}: crease {k + 1} planarity {worst:.2e}")
        assert worst <= 1e-9


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def test_dxf_audits_clean_with_crease_splines(folded, case):
    model, _, folder, _ = folded[case]
    doc = ezdxf.readfile(folder / f"{case[0]}.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    folds = [e for e in doc.modelspace() if e.dxf.layer in ("MOUNTAIN", "VALLEY")]
    assert len(folds) == len(model.creases) and all(e.dxftype() == "SPLINE" for e in folds)
    layers = sorted(e.dxf.layer for e in folds)
    assert layers == sorted("VALLEY" if c.assignment == "V" else "MOUNTAIN" for c in model.creases)


def test_non_developable_face_refused(tmp_path):
    p = NurbsCurve.line([0, 0, 0], [100, 0, 0])
    q = NurbsCurve.line([0, 0, 50], [100, 60, 50])          # a hyperbolic paraboloid (saddle)
    surface = _occ.surface_to_occ(np.stack([p.poles, q.poles], axis=1), None, p.knots, [0, 0, 1, 1], 1, 1)
    path = tmp_path / "saddle.step"
    _occ.write_step(_occ.face_from_surface(surface), path)
    with pytest.raises(NotDevelopableError, match="u="):
        read_sheet(path)


def test_every_crease_is_mitred(folded):
    """Every crease's panels share a mitre, also where an offset crease runs past the sheet's free
    end rulings (the panels go on there by their tangent planes, nurbsfold.sheet.continuation;
    the cylinder folded twice had its offsets meet past its end before): the construction says
    so and the report gives every crease's shift."""
    for case, (model, _, _, report) in folded.items():
        assert report["solid"]["construction"] == "per-panel solids", case
        assert [s["name"] for s in report["solid"]["crease_shift"]] == [c.name for c in model.creases], case


def test_mitred_neighbours_touch_without_overlap(folded):
    """OCCT's Boolean common and distance of the two solids of the crease whose offsets meet past
    the end ruling of the cylinder folded twice."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape

    model = folded["cylinder", 2][0]
    solid = model.solid(1.0)
    crease = model.creases[1]
    a, b = (solid.parts[model.panels.index(p)].wrapped for p in crease.panels)
    common = BRepAlgoAPI_Common(a, b)
    assert common.IsDone()
    assert abs(_occ.volume(common.Shape())) <= 1e-9 * min(_occ.volume(a), _occ.volume(b))
    dist = BRepExtrema_DistShapeShape(a, b)
    assert dist.IsDone() and dist.Value() < 1e-9
