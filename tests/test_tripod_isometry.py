"""The tripod by method (a): guess, flatten, equalize — and its outputs re-read independently."""

from __future__ import annotations

import json

import ezdxf
import numpy as np
import pytest

from nurbsfold.cli import main
from nurbsfold.designs.tripod_isometry import DEFAULT_RESOLUTION, build_isometry_tripod, guess_mesh
from nurbsfold.errors import InputError, SolveWarning
from nurbsfold.meshes.metrics import angle_defects
from nurbsfold.methods.isometry.strip_fit import fit_strip, fit_strips

from fold_reader import read_fold
from gmsh_reader import read_step_gmsh


@pytest.fixture(scope="module", params=["basic", "plane", "straight"])
def tripod(request):
    return build_isometry_tripod(request.param)


def _face_sides(points, faces):
    """Every pairwise vertex distance within each face (also the quad diagonal no goal uses)."""
    out = []
    for f in faces:
        p = points[list(f)]
        out.append(np.linalg.norm(p[:, None] - p[None], axis=2)[np.triu_indices(len(f), 1)])
    return np.concatenate(out)


def test_default_resolution_reaches_the_bounds(tripod):
    mm = tripod.mesh_model
    m = mm.metrics()
    assert tripod.equalize.converged and tripod.equalize.method == "newton"
    assert tripod.resolution == DEFAULT_RESOLUTION
    assert m.isometry <= 1e-10 and m.planarity <= 1e-10
    # no facet folding against its neighbours (the basic tripod had 6 pleats of 0.07-0.12° while
    # the damping measured every hinge by its fold angle's turn)
    assert m.pleats == 0
    # independent of the goals' own residuals: every face congruent in 3D and 2D
    mesh = mm.mesh
    gap = np.abs(_face_sides(mesh.vertices3d, mesh.faces) - _face_sides(mesh.vertices2d, mesh.faces))
    assert gap.max() <= 1e-10 * mesh.size
    # quads flat by their smallest singular value
    q = mesh.vertices3d[mesh.quads] - mesh.vertices3d[mesh.quads].mean(axis=1, keepdims=True)
    assert np.linalg.svd(q, compute_uv=False)[:, 2].max() <= 1e-10 * mesh.size
    assert angle_defects(mesh).max() <= 1e-9


def test_the_guess_was_not_developable_and_the_solve_did_the_work(tripod):
    assert tripod.guess_defect > 1e-3
    assert tripod.equalize.iterations >= 3
    hist = tripod.equalize.history[:, 0]
    assert hist[-1] < 1e-12 < hist[0]


def test_rod_decays_to_zero_and_the_top_stays_anchored(tripod):
    res = tripod.equalize
    assert res.residuals["rod creases"] == 0.0
    guess = guess_mesh(tripod.variant, tripod.parameters)
    top = guess.panel_vertices("top")
    assert np.array_equal(tripod.mesh_model.mesh.vertices3d[top], guess.mesh.vertices3d[top])


def test_boundary_on_the_ground_and_straight_sheet_edges(tripod):
    mesh = tripod.mesh_model.mesh
    b = np.unique(mesh.boundary_edges)
    z = mesh.vertices3d[b, 2]
    if tripod.variant == "basic":                 # the legs stand on the ground, the apices above it
        assert np.sum(z > 1.0) == 3 and np.abs(z[z <= 1.0]).max() <= 1e-10 * mesh.size
        return
    assert np.abs(z).max() <= 1e-10 * mesh.size
    if tripod.variant == "straight":
        # corners of the 2D outline: exactly three turns, the sheet is a triangle
        loop = _loop(mesh.boundary_edges)
        p = mesh.vertices2d[loop]
        d1, d2 = p - np.roll(p, 1, axis=0), np.roll(p, -1, axis=0) - p
        cross = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / (np.linalg.norm(d1, axis=1) * np.linalg.norm(d2, axis=1))
        assert np.sum(np.abs(cross) > 1e-8) == 3


def _loop(edges):
    nxt = {}
    for a, b in edges.tolist():
        nxt.setdefault(a, []).append(b)
        nxt.setdefault(b, []).append(a)
    loop, prev = [int(edges[0, 0])], None
    while len(loop) < len(nxt):
        cur = loop[-1]
        step = [w for w in nxt[cur] if w != prev][0]
        prev = cur
        loop.append(step)
    return np.array(loop)


def test_relax_returns_its_best_state_at_its_budget():
    """relax stopped by --max-iter above tol: a warning, its best state (the least residual met
    once the decaying goals faded), the residual in the result; newton converges on the same goals."""
    a = build_isometry_tripod("plane", resolution=4)
    with pytest.warns(SolveWarning, match=r"relax solve stopped at its budget at max relative residual .* "
                                          r"after 300 iterations"):
        b = build_isometry_tripod("plane", resolution=4, method="relax", max_iter=300)
    assert a.equalize.converged and not b.equalize.converged
    h = b.equalize.history[:, 0]
    assert h[-1] == pytest.approx(h[300 // 4:].min(), rel=1e-12) and h[-1] < 1e-4     # decay: 75 sweeps
    # the residual reported is the returned mesh's, measured here from its edges and its twin's
    mesh = b.mesh_model.mesh
    e = mesh.bracing_edges
    mismatch = np.abs(np.linalg.norm(np.diff(mesh.vertices3d[e], axis=1)[:, 0], axis=1)
                      - np.linalg.norm(np.diff(mesh.vertices2d[e], axis=1)[:, 0], axis=1))
    size = b.flatten.mesh.size                    # the solver's length unit: the start's size
    assert mismatch.max() / size == pytest.approx(b.equalize.residuals["equallength"], rel=1e-9)
    assert b.equalize.message.startswith("relax solve stopped at its budget")


def test_nurbs_fit_converges_with_resolution():
    coarse = fit_strips(build_isometry_tripod("plane", resolution=8, guess=0).mesh_model)
    fine = fit_strips(build_isometry_tripod("plane", resolution=32, guess=0).mesh_model)
    assert len(coarse.strips) == len(fine.strips) == 9
    assert fine.gaussian < coarse.gaussian / 10
    assert fine.facet_distance < coarse.facet_distance / 4
    assert fine.defect < coarse.defect


def test_fit_strip_interpolates_the_ruling_ends():
    t = np.linspace(0, 1.5, 9)
    p = np.stack([np.cos(t), np.sin(t), 0 * t], 1) * 10
    q = p + [0, 0, 5.0]
    patch = fit_strip(p, q)
    u = np.r_[0.0, np.cumsum(2 * np.linalg.norm(np.diff(p, axis=0), axis=1) / 2)]
    u /= u[-1]
    assert np.allclose(patch.points(u, np.zeros_like(u)), p, atol=1e-12)
    assert np.allclose(patch.points(u, np.ones_like(u)), q, atol=1e-12)
    assert patch.defect < 1e-12                    # a cylinder through cylinder rulings
    with pytest.raises(InputError, match="coincide"):
        fit_strip(np.r_[p[:1], p], np.r_[q[:1], q])


def test_bad_parameters():
    with pytest.raises(InputError, match="resolution"):
        build_isometry_tripod("plane", resolution=1)
    with pytest.raises(InputError, match="guess"):
        build_isometry_tripod("plane", guess=float("nan"))
    with pytest.raises(InputError, match="variant"):
        build_isometry_tripod("flat")


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("tripod-a")
    assert main(["tripod", "--method", "a", "--variant", "straight", "--resolution", "8", "-q", "-o", str(out)]) == 0
    return out


def test_cli_outputs_reread(written):
    name = "tripod-a-straight"
    report = json.loads((written / f"{name}.json").read_text())
    assert report["metrics"]["isometry"] <= 1e-10
    assert report["solve"]["equalize"]["converged"] and report["nurbs_fit"]["strips"] == 9
    # the folded surface (gmsh) has the area of the flat pattern (ezdxf): an isometry
    surf = read_step_gmsh(written / f"{name}-surface.step")
    doc = ezdxf.readfile(written / f"{name}.dxf")
    outline = [e for e in doc.modelspace() if e.dxf.layer == "OUTLINE"]
    assert len(outline) == 1
    xy = np.array([p[:2] for p in outline[0].get_points("xy")])
    area2d = 0.5 * abs(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - xy[:, 1] * np.roll(xy[:, 0], -1)))
    assert sum(surf["areas"]) == pytest.approx(area2d, rel=1e-9)
    # FOLD: every edge as long in the crease pattern as in the folded form
    fold = read_fold(written / f"{name}.fold")
    e = fold.edges
    l2 = np.linalg.norm(fold.vertices2d[e[:, 0], :2] - fold.vertices2d[e[:, 1], :2], axis=1)
    l3 = np.linalg.norm(fold.vertices3d[e[:, 0]] - fold.vertices3d[e[:, 1]], axis=1)
    assert np.abs(l2 - l3).max() <= 1e-9 * l3.max()
    assert fold.assignment.count("B") == len(xy) and set(fold.assignment) <= {"B", "M", "V", "F"}


def test_cli_refuses_method_a_options_elsewhere(capsys):
    assert main(["tripod", "--method", "b", "--resolution", "8"]) == 2
    assert "method a" in capsys.readouterr().err


@pytest.fixture(scope="module")
def solved_1k():
    """The plane tripod at about 1k vertices (the benchmark's smallest mesh), solved by newton."""
    from nurbsfold.designs.tripod_isometry import equalize_goals, straighten_twin
    from nurbsfold.methods.isometry.enforcement import flatten, solve

    guessed = guess_mesh("plane", resolution=164)
    mesh = straighten_twin(guessed, flatten(guessed.mesh, max_iter=0).mesh)
    return solve(mesh, equalize_goals(guessed, mesh, "plane"), tol=1e-10).mesh


@pytest.mark.parametrize("limit", ["on", "off"])
def test_far_start_reaches_the_isometry(solved_1k, limit, monkeypatch):
    """From the solved tripod with its planar twin grown by 6 % (every 3D edge 6 % short), the
    top vertex anchored, newton reaches an isometry of the grown twin: every distance within each face
    equal in 3D and 2D, measured outside the solver (also the quad diagonal no goal uses), one
    factorisation a step.  The fold angles in the step's damping keep the first steps from
    folding vertex stars through themselves, with or without the step's fold-angle limit."""
    from nurbsfold.methods.isometry import newton
    from nurbsfold.methods.isometry.enforcement import equalize

    if limit == "off":
        monkeypatch.setattr(newton, "FOLD_LIMIT", np.inf)
    top = int(np.argmax(solved_1k.vertices3d[:, 2]))
    start = solved_1k.with_vertices(solved_1k.vertices3d, solved_1k.vertices2d * 1.06)
    res = equalize(start, anchors=[top], tol=1e-10, max_iter=40, check=False)
    assert res.converged and res.factorisations == res.iterations        # one factorisation a step
    m = res.mesh                       # every pairwise distance in each face, the unused diagonal too
    flat = np.pad(m.vertices2d, ((0, 0), (0, 1)))
    assert np.abs(_face_sides(m.vertices3d, m.faces) - _face_sides(flat, m.faces)).max() < 1e-8 * m.size
    assert np.allclose(m.vertices3d[top], solved_1k.vertices3d[top])


def test_a_solve_that_folds_quads_through_is_refused(monkeypatch):
    """A guess 40 mm off (the crease bumped by about a strip's width), solved without the fold
    angles in the step's damping: the equalize step converges, but to a twin in which quads of a
    leg are bow-ties (the two halves of the quad, split along the diagonal that the goals keep,
    face opposite ways in the pattern and the same way in 3D).  The build refuses it, naming a
    quad, which is folded in the solved mesh handed to the check, measured here from its own
    triangles' normals.  With the damping the build refuses that guess too."""
    import re

    from nurbsfold.designs import tripod_isometry
    from nurbsfold.errors import GeometryError
    from nurbsfold.methods.isometry import newton

    with pytest.raises(GeometryError, match=r"folded quad \[\d+, \d+, \d+, \d+\] of 'leg \d'|solved mesh is degenerate"):
        build_isometry_tripod("plane", resolution=6, guess=40)
    monkeypatch.setattr(newton, "FOLD_DAMPING", 0.0)
    seen = []
    refuse = tripod_isometry._refuse_folded_quads
    monkeypatch.setattr(tripod_isometry, "_refuse_folded_quads",
                        lambda mm, variant: (seen.append(mm), refuse(mm, variant)))
    with pytest.raises(GeometryError, match=r"the solve folded quad \[\d+, \d+, \d+, \d+\] of 'leg \d' through "
                                            r"itself along its diagonal \(\d+ such quads\)") as err:
        build_isometry_tripod("plane", resolution=6, guess=40)
    (mm,) = seen
    assert mm.history["equalize"].converged
    a, b, c, d = (int(v) for v in re.search(r"quad \[([\d, ]+)\]", str(err.value)).group(1).split(", "))

    def turn(v):                                   # the halves (a, b, c) and (a, c, d): same way > 0
        v = np.pad(v, ((0, 0), (0, 3 - v.shape[1])))
        return float(np.cross(v[b] - v[a], v[c] - v[a]) @ np.cross(v[c] - v[a], v[d] - v[a]))

    assert turn(mm.mesh.vertices3d) * turn(mm.mesh.vertices2d) < 0
