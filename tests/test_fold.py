"""Tests of the FOLD 1.2 exporter (nurbsfold.export.fold).

Files are read back with the independent reader ``tests/fold_reader.py`` (json + numpy); crease
NURBS are re-evaluated with the de Boor algorithm written here; dihedral angles are recomputed
from the folded coordinates with a formula different from the exporter's (magnitude from
atan2(|n1×n2|, n1·n2), sign from which side of face 1 the centroid of face 2 lies on).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from fold_reader import FoldFile, from_dict, read_fold
from nurbsfold import DevelopablePatch, NurbsCurve
from nurbsfold.errors import InputError
from nurbsfold.export.fold import fold_dict, write_fold
from nurbsfold.sheet.tessellation import SAG, _merge, ruling_parameters
from nurbsfold.methods.mirror.reflection import mirror_fold
from nurbsfold.sheet.model import FoldedModel


# ------------------------------------------------------------------------------ models
def _cylinder():
    arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    return mirror_fold(sheet, [([0, 0, 20.0], [0, 0.3, 1.0])])


def _cone():
    cubic = NurbsCurve(3, [0, 0, 0, 0, 0.5, 1, 1, 1, 1],
                       [[0, 0, 0], [30, 10, 0], [60, -10, 0], [90, 15, 0], [120, 0, 0]])
    sheet = FoldedModel.from_patches([DevelopablePatch.cone(cubic, [60, 60, 50.0], 0.7)])
    return mirror_fold(sheet, [([0, 0, 15.0], [0, 0.1, 1.0])])


def _tangent():
    curve = NurbsCurve.polynomial(3, [[0, 0, 0], [40, 0, 0], [80, 30, 10], [100, 70, 40]])
    sheet = FoldedModel.from_patches([DevelopablePatch.tangent_developable(curve, 0.2, 1.0)])
    # the plane fitted through the mid curve (v = 0.5) crosses every ruling
    return mirror_fold(sheet, [([114.656, 67.125, 36.828], [0.4132, -0.6205, 0.6665])])


def _two_patches():
    arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    cyl = DevelopablePatch.cylinder(arc, [0, 0, 40.0])
    u0 = np.array([cyl.domain[0]])
    plane = DevelopablePatch.ruled(NurbsCurve.line([50.0, -30.0, 0.0], cyl.p(u0)[0]),
                                   NurbsCurve.line([50.0, -30.0, 40.0], cyl.q(u0)[0]))
    sheet = FoldedModel.from_patches([plane, cyl])
    return mirror_fold(sheet, [([0, 0, 20.0], [0.1, 0.2, 1.0])])


BUILDERS = {"cylinder": _cylinder, "cone": _cone, "tangent": _tangent, "two_patches": _two_patches}
#: the mirror tripod (the session's): panels meet along seams sampled differently on their two
#: sides (a ruling of one, a boundary curve of the other), which the export must join without
#: T-junctions
SHARED = {"tripod_c": lambda built: built.mirror_tripod("basic").model}
_CACHE: dict = {}


@pytest.fixture(params=sorted({**BUILDERS, **SHARED}), scope="module")
def case(request):
    """(model, FOLD dict, read-back FoldFile) at the default sampling."""
    if request.param not in _CACHE:
        model = (SHARED[request.param](request.getfixturevalue("built")) if request.param in SHARED
                 else BUILDERS[request.param]())
        data = fold_dict(model)
        _CACHE[request.param] = (model, data, from_dict(data))
    return _CACHE[request.param]


# ----------------------------------------------------------------------------- helpers
def de_boor(curve: dict, u) -> np.ndarray:
    """Points of a (rational) clamped B-spline given as a ``curve`` dict, by de Boor."""
    p = int(curve["degree"])
    t = np.asarray(curve["knotVector"], float)
    w = np.asarray(curve["weights"], float)
    h = np.c_[np.asarray(curve["controlPoints"], float) * w[:, None], w]
    out = []
    for x in np.atleast_1d(np.asarray(u, float)):
        k = min(max(int(np.searchsorted(t, x, side="right")) - 1, p), len(t) - p - 2)
        d = [h[j + k - p].copy() for j in range(p + 1)]
        for r in range(1, p + 1):
            for j in range(p, r - 1, -1):
                i = j + k - p
                alpha = (x - t[i]) / (t[i + p + 1 - r] - t[i])
                d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j]
        out.append(d[p][:-1] / d[p][-1])
    return np.array(out)


def edge_faces(f: FoldFile) -> dict:
    """(min, max) vertex pair -> list of (face, a, b) with a -> b the face's direction."""
    out: dict = {}
    for fi, poly in enumerate(f.faces):
        for a, b in zip(poly, poly[1:] + poly[:1]):
            out.setdefault((min(a, b), max(a, b)), []).append((fi, a, b))
    return out


def face_normal(f: FoldFile, fi: int) -> np.ndarray:
    """Newell's normal: robust for polygons with collinear runs (faces with T-junctions closed)."""
    p = f.vertices3d[f.faces[fi]]
    q = np.roll(p, -1, axis=0)
    n = np.array([np.sum((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])),
                  np.sum((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])),
                  np.sum((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1]))])
    return n / np.linalg.norm(n)


def dihedral(f: FoldFile, faces) -> float:
    """Signed fold angle in degrees: valley (> 0) when face 2 lies on face 1's normal side."""
    (f1, a, b), (f2, _, _) = faces
    n1, n2 = face_normal(f, f1), face_normal(f, f2)
    mag = np.degrees(np.arctan2(np.linalg.norm(np.cross(n1, n2)), n1 @ n2))
    into = f.vertices3d[f.faces[f2]].mean(axis=0) - (f.vertices3d[a] + f.vertices3d[b]) / 2
    return float(mag if n1 @ into > 0 else -mag)


def wrap(deg):
    return (np.asarray(deg) + 180.0) % 360.0 - 180.0


# ------------------------------------------------------------------------------- tests
def test_header_and_frames(case):
    model, data, f = case
    assert data["file_spec"] == 1.2 and data["file_creator"] == "nurbsfold"
    assert data["file_classes"] == ["singleModel"]
    assert data["frame_classes"] == ["creasePattern"] and data["frame_attributes"] == ["2D"]
    assert data["frame_unit"] == "mm"
    (frame,) = data["file_frames"]
    assert frame["frame_classes"] == ["foldedForm"] and frame["frame_attributes"] == ["3D"]
    assert frame["frame_parent"] == 0 and frame["frame_inherit"] is True
    # topology is inherited, not repeated
    assert not any(k.startswith(("edges_", "faces_")) for k in frame)
    assert f.vertices2d.shape[1] == 2 and f.vertices3d.shape == (len(f.vertices2d), 3)
    assert f.folded["edges_vertices"] is data["edges_vertices"]


def _assert_planar(f: FoldFile, size: float):
    # triangles, quads, and (where T-junctions were closed) polygons with collinear runs
    assert min(len(p) for p in f.faces) >= 3
    for poly in f.faces:
        p = f.vertices3d[poly]
        centred = p - p.mean(axis=0)
        normal = np.linalg.svd(centred)[2][2]
        assert np.abs(centred @ normal).max() <= 1e-9 * size
        assert len(set(poly)) == len(poly)


def test_faces_planar(case):
    model, _, f = case
    _assert_planar(f, model.size)


@pytest.mark.parametrize("name", sorted(BUILDERS))
def test_faces_planar_coarse(name):
    """Coarse strips: a quad on a tangent developable would bend out of plane by far more."""
    model = BUILDERS[name]()
    _assert_planar(from_dict(fold_dict(model, rulings_per_panel=16)), model.size)


def test_faces_counterclockwise_in_2d(case):
    _, _, f = case
    for poly in f.faces:
        x, y = f.vertices2d[poly].T
        assert np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) > 0


def test_edge_lengths_equal_in_both_frames(case):
    model, _, f = case
    e = f.edges
    l2 = np.linalg.norm(f.vertices2d[e[:, 0]] - f.vertices2d[e[:, 1]], axis=1)
    l3 = np.linalg.norm(f.vertices3d[e[:, 0]] - f.vertices3d[e[:, 1]], axis=1)
    assert l3.min() > 0
    # chords of a curved boundary differ in the two frames by about κ·size·3e-7 (module docstring
    # of nurbsfold.export.fold): the tripod's legs bend tighter than the other sheets
    assert np.max(np.abs(l2 - l3) / l3) <= max(1e-6, 3e-7 * _curvature_size(model))


def _curvature_size(model) -> float:
    """Largest curvature of the panels' boundary curves in 3D, times the model size."""
    worst = 0.0
    for panel in model.panels:
        u = np.linspace(*panel.domain, 257)
        for side in ("lower", "upper"):
            _, d1, d2 = panel.edge_curve3d(side).derivatives(u, 2)
            speed = np.linalg.norm(d1, axis=1)
            ok = speed > 1e-12 * model.size
            if not ok.any():
                continue                        # an edge shrunk to a point (a cone's apex)
            worst = max(worst, float(np.max(np.linalg.norm(np.cross(d1, d2), axis=1)[ok] / speed[ok] ** 3)))
    return worst * model.size


def test_topology_consistent(case):
    _, _, f = case
    ef = edge_faces(f)
    listed = {(min(a, b), max(a, b)) for a, b in f.edges.tolist()}
    assert len(listed) == len(f.edges)                 # no duplicate edges
    assert set(ef) == listed                           # face sides are exactly the edges
    for users in ef.values():
        assert len(users) in (1, 2)
        if len(users) == 2:                            # consistently oriented manifold
            assert users[0][1] == users[1][2] and users[0][2] == users[1][1]
    assert len(f.vertices2d) - len(f.edges) + len(f.faces) == 1     # a disk
    used = np.zeros(len(f.vertices2d), bool)
    used[f.edges.ravel()] = True
    assert used.all()


def test_no_t_junctions(case):
    """No vertex lies inside an edge it does not end (so every edge is shared where faces meet)."""
    model, _, f = case
    tol = 1e-9 * model.size
    a, b = f.vertices3d[f.edges[:, 0]], f.vertices3d[f.edges[:, 1]]
    for k in range(len(f.edges)):
        d = b[k] - a[k]
        t = (f.vertices3d - a[k]) @ d / (d @ d)
        off = np.linalg.norm(f.vertices3d - a[k] - t[:, None] * d, axis=1)
        inside = (t > 1e-9) & (t < 1 - 1e-9) & (off <= tol)
        assert not inside.any(), f"edge {k} {f.edges[k].tolist()} passes through vertices {np.flatnonzero(inside)}"


def test_boundary_edges(case):
    _, _, f = case
    ef = edge_faces(f)
    for k, (a, b) in enumerate(f.edges.tolist()):
        one = len(ef[(min(a, b), max(a, b))]) == 1
        assert (f.assignment[k] == "B") == one
        if one:
            assert f.angle[k] == 0.0


def test_crease_edges_match_creases(case):
    model, _, f = case
    assert [c["name"] for c in f.creases2d] == [c.name for c in model.creases]
    crease_edges = set()
    for entry, crease in zip(f.creases2d, model.creases):
        assert entry["assignment"] == crease.assignment
        edges = entry["edges"]
        assert len(edges) == len(entry["vertices"]) - 1 == len(entry["parameters"]) - 1
        for k, (a, b) in zip(edges, zip(entry["vertices"][:-1], entry["vertices"][1:])):
            assert sorted(f.edges[k].tolist()) == sorted([a, b])
            assert f.assignment[k] == crease.assignment
            assert np.sign(f.angle[k]) == (1 if crease.assignment == "V" else -1)
        crease_edges |= set(edges)
    assert crease_edges == {k for k, a in enumerate(f.assignment) if a in "MV"}
    assert set(f.assignment) <= {"B", "F", "M", "V"}


def test_flat_edge_angles_are_folded_dihedrals(case):
    _, _, f = case
    ef = edge_faces(f)
    for k, (a, b) in enumerate(f.edges.tolist()):
        if f.assignment[k] == "F":
            assert abs(wrap(dihedral(f, ef[(min(a, b), max(a, b))]) - f.angle[k])) <= 1e-6


def test_crease_angles_agree_with_folded_dihedrals(case):
    """Analytic ρ(u_mid) vs the dihedral of the two facets along each crease edge.

    Each facet's normal is the surface normal at some point of its strip (mean value theorem on
    the chord), so the two differ by at most the turning θ of the panel normal across the strip:
    |dihedral − ρ(u_mid)| <= θ_below + θ_above.  (Measured errors are ~1e-4 deg, second order in
    the strip width; see the convergence test.)
    """
    model, _, f = case
    ef = edge_faces(f)
    for entry, crease in zip(f.creases2d, model.creases):
        u = np.asarray(entry["parameters"])
        turn = 0.0
        for panel in crease.panels:
            n = panel.normals(u)
            turn = turn + np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n[:-1], n[1:]), -1, 1)))
        for j, k in enumerate(entry["edges"]):
            a, b = f.edges[k]
            err = abs(wrap(dihedral(f, ef[(min(a, b), max(a, b))]) - f.angle[k]))
            assert err <= max(turn[j], 1e-6)
            assert err <= 1e-3


@pytest.mark.parametrize("name", sorted(BUILDERS))
def test_crease_angle_error_converges_second_order(name):
    model = BUILDERS[name]()
    worst = []
    for n in (40, 80):
        f = from_dict(fold_dict(model, rulings_per_panel=n))
        ef = edge_faces(f)
        worst.append(max(abs(wrap(dihedral(f, ef[tuple(sorted(f.edges[k].tolist()))]) - f.angle[k]))
                         for c in f.creases2d for k in c["edges"]))
    assert worst[1] <= 0.3 * worst[0]         # halving the strips quarters the error


def test_crease_nurbs_through_crease_vertices(case):
    model, _, f = case
    size = model.size
    assert len(f.creases3d) == len(f.creases2d) == len(model.creases)
    for c2, c3 in zip(f.creases2d, f.creases3d):
        assert c2["vertices"] == c3["vertices"] and c2["edges"] == c3["edges"]
        for c, coords, dim in ((c2, f.vertices2d, 2), (c3, f.vertices3d, 3)):
            curve = c["curve"]
            assert np.asarray(curve["controlPoints"]).shape[1] == dim
            assert len(curve["knotVector"]) == len(curve["controlPoints"]) + curve["degree"] + 1
            pts = de_boor(curve, c["parameters"])
            assert np.abs(pts - coords[c["vertices"]]).max() <= 1e-9 * size


def test_vertices_are_the_model_development(case):
    model, _, f = case
    size = model.size
    tree = cKDTree(np.hstack([f.vertices2d, f.vertices3d]))
    hit = np.zeros(len(f.vertices2d), bool)
    for panel, u in zip(model.panels, ruling_parameters(model)):
        for s in (0.0, 1.0):
            s_arr = np.full(len(u), s)
            x = np.hstack([panel.points2d(u, s_arr), panel.points3d(u, s_arr)])
            dist, idx = tree.query(x)
            assert dist.max() <= 1e-12 * size
            hit[idx] = True
    assert hit.all()


def test_default_sampling_sag(case):
    """Boundary curves of every panel (crease and edges) sag below 1e-6·size between rulings
    (5% slack: the adaptive count uses the second-order sag estimate κ|c'|²Δu²/8)."""
    model, _, f = case
    size = model.size
    for panel, u in zip(model.panels, ruling_parameters(model)):
        straight = panel.patch.kind == "plane" and _curvature_size(FoldedModel([panel], [], [])) == 0.0
        assert len(u) == 2 if straight else len(u) >= 16   # a planar panel between straight edges: one face
        mid = (u[:-1] + u[1:]) / 2
        for s in (0.0, 1.0):
            a, b = panel.points3d(u[:-1], np.full(len(mid), s)), panel.points3d(u[1:], np.full(len(mid), s))
            m = panel.points3d(mid, np.full(len(mid), s))
            chord = np.linalg.norm(b - a, axis=1, keepdims=True)
            t = (b - a) / np.where(chord > 0, chord, 1.0)       # an edge shrunk to a point: no sag
            r = m - a
            sag = np.linalg.norm(r - np.einsum("ij,ij->i", r, t)[:, None] * t, axis=1)
            assert sag.max() <= 1.05 * SAG * size


def test_write_read_back_and_deterministic(tmp_path):
    p1, p2 = tmp_path / "a.fold", tmp_path / "b.fold"
    write_fold(_two_patches(), p1)
    write_fold(_two_patches(), p2)                    # rebuilt from scratch
    assert p1.read_bytes() == p2.read_bytes()
    f = read_fold(p1)
    ref = from_dict(fold_dict(_two_patches()))
    assert np.array_equal(f.vertices2d, ref.vertices2d) and np.array_equal(f.vertices3d, ref.vertices3d)
    assert f.faces == ref.faces and f.assignment == ref.assignment
    assert np.array_equal(f.angle, ref.angle)
    assert not list(tmp_path.glob(".*"))              # no temporary files left


def test_explicit_ruling_count():
    model = _cylinder()
    f = from_dict(fold_dict(model, rulings_per_panel=5))
    # two panels x 5 rulings x 2 ends, the 5 crease vertices shared
    assert len(f.vertices2d) == 15 and len(f.faces) == 8
    assert sum(a in "MV" for a in f.assignment) == 4
    for bad in (1, 2.5, 0):
        with pytest.raises(InputError):
            fold_dict(model, rulings_per_panel=bad)


def test_merge_needs_coincidence_in_both_frames():
    x3 = np.array([[0.0, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 1e-12]])
    x2 = np.array([[0.0, 0], [5, 0], [1, 0], [1, 1e-12]])
    ids, reps = _merge(x3, x2, 1e-9)
    assert ids.tolist() == [0, 1, 2, 2]               # 0/1 touch only when folded: kept apart
    assert reps.tolist() == [0, 1, 2]


def test_face_edges_as_a_walk_round_the_faces():
    """The vectorised edge table (first traversal, left face, right face = the last other one)
    against a walk round the faces with a dictionary, on random polygons sharing edges."""
    from nurbsfold.sheet.tessellation import face_edges

    rng = np.random.default_rng(11)
    faces = []
    for _ in range(60):
        n = int(rng.integers(3, 6))
        faces.append([int(v) for v in rng.choice(12, n, replace=False)])
    edge_of, edges, left, right = {}, [], [], []
    for f, poly in enumerate(faces):
        for a, b in zip(poly, poly[1:] + poly[:1]):
            key = (min(a, b), max(a, b))
            if key not in edge_of:
                edge_of[key] = len(edges)
                edges.append([a, b])
                left.append(f)
                right.append(-1)
            else:
                right[edge_of[key]] = f
    got_edges, got_left, got_right, index = face_edges(faces, 12)
    assert got_edges.tolist() == edges and got_left.tolist() == left and got_right.tolist() == right
    pairs = np.array(list(edge_of))
    assert index(pairs[:, 1], pairs[:, 0]).tolist() == list(edge_of.values())
    missing = [(a, b) for a in range(12) for b in range(a + 1, 12) if (a, b) not in edge_of][:3]
    if missing:
        assert (index(*np.array(missing).T) == -1).all()
