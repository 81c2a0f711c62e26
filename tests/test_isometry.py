"""Method (a): meshes, goals, both solvers, flatten/equalize, OBJ.

Oracles are independent of the goals: ruling-sampled developable meshes (a generalised cylinder
and a cone) whose planar twins are built in closed form, quad congruence checked on all six
distances (including the diagonal no goal uses), planarity by the smallest singular value.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from nurbsfold.errors import FileFormatError, GeometryError, InputError
from nurbsfold.meshes.fold_mesh import FoldMesh, read_obj, write_obj
from nurbsfold.methods.isometry.goals import (Anchor, EqualLength, Goal, Hinge, Length, OnPlane, Planarize,
                                              Rod, coo)
from nurbsfold.methods.isometry.enforcement import equalize, flatten, solve
from nurbsfold.methods.isometry.problem import layout_of as _layout


def grid_quads(nu, nv):
    i, j = np.meshgrid(np.arange(nu - 1), np.arange(nv - 1), indexing="ij")
    a = (i * nv + j).ravel()
    return np.stack([a, a + nv, a + nv + 1, a + 1], 1)


def cylinder(nu=16, nv=8, r=10.0, sweep=3.0, h=8.0):
    """Generalised cylinder over a non-circular section; twin: cumulative chord length x height."""
    th, z = np.meshgrid(np.linspace(0, sweep, nu), np.linspace(0, h, nv), indexing="ij")
    v3 = np.stack([r * np.cos(th), r * np.sin(th) + 0.3 * r * np.cos(2 * th), z], -1).reshape(-1, 3)
    sec = v3.reshape(nu, nv, 3)[:, 0, :2]
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(sec, axis=0), axis=1))])
    v2 = np.stack(np.broadcast_arrays(s[:, None], np.linspace(0, h, nv)[None]), -1).reshape(-1, 2)
    return v3, grid_quads(nu, nv), v2


def cone(nu=14, nv=7):
    """Cone with apex A over a wavy curve of directions; twin: polar (radius, turned angle)."""
    phi = np.linspace(0, 2.5, nu)
    d = np.stack([np.cos(phi), np.sin(phi), 1.5 + 0.2 * np.sin(3 * phi)], 1)
    d /= np.linalg.norm(d, axis=1)[:, None]
    t = np.linspace(2.0, 6.0, nv)
    apex = np.array([1.0, -2.0, 3.0])
    v3 = (apex + t[None, :, None] * d[:, None, :]).reshape(-1, 3)
    turn = np.arctan2(np.linalg.norm(np.cross(d[:-1], d[1:]), axis=1), np.sum(d[:-1] * d[1:], 1))
    psi = np.concatenate([[0], np.cumsum(turn)])
    v2 = (t[None, :, None] * np.stack([np.cos(psi), np.sin(psi)], 1)[:, None, :]).reshape(-1, 2)
    return v3, grid_quads(nu, nv), v2


def smooth_bump(v3, amp):
    c = v3 - v3.mean(0)
    size = np.linalg.norm(np.ptp(v3, axis=0))
    return v3 + amp * size * np.stack([np.sin(c[:, 1] / size * 5), np.cos(c[:, 2] / size * 4),
                                       np.sin(c[:, 0] / size * 6)], 1)


def quad_defects(v3, v2, quads):
    """Largest |3D − 2D| over all six distances of every quad, and the largest out-of-plane
    singular value of every 3D quad (both relative to the size)."""
    size = np.linalg.norm(np.ptp(v3, axis=0))
    pairs = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3)]
    dist = max(np.max(np.abs(np.linalg.norm(v3[quads[:, a]] - v3[quads[:, b]], axis=1)
                             - np.linalg.norm(v2[quads[:, a]] - v2[quads[:, b]], axis=1))) for a, b in pairs)
    q = v3[quads] - v3[quads].mean(1, keepdims=True)
    flat = np.linalg.svd(q, compute_uv=False)[:, 2].max()
    return dist / size, flat / size


@pytest.mark.parametrize("make", [cylinder, cone])
def test_developable_mesh_stays_put(make):
    v3, quads, v2 = make()
    mesh = FoldMesh(v3, quads, v2)
    res = equalize(mesh, anchors=[0])
    assert res.converged and res.iterations == 0
    assert np.array_equal(res.mesh.vertices3d, v3) and np.array_equal(res.mesh.vertices2d, v2)


@pytest.mark.parametrize("make", [cylinder, cone])
@pytest.mark.parametrize("unfold", [False, True])
def test_flatten_recovers_the_development(make, unfold):
    v3, quads, v2 = make()
    res = flatten(FoldMesh(v3, quads), unfold=unfold, strict=True)
    size = np.linalg.norm(np.ptp(v3, axis=0))
    assert np.max(np.abs(pdist(res.mesh.vertices2d) - pdist(v2))) < 1e-9 * size   # congruent to the oracle


@pytest.mark.parametrize("make", [cylinder, cone])
def test_perturbed_mesh_driven_back_to_isometry(make):
    v3, quads, v2 = make()
    bumped = FoldMesh(smooth_bump(v3, 0.01), quads, v2)
    assert quad_defects(bumped.vertices3d, v2, quads)[0] > 1e-4
    res = equalize(bumped, anchors=[0])
    dist, flat = quad_defects(res.mesh.vertices3d, v2, quads)
    assert res.converged and dist < 1e-10 and flat < 1e-10
    assert np.array_equal(res.mesh.vertices2d, v2)            # the twin held still (joint=False)


def test_joint_equalize_moves_both_frames():
    v3, quads, v2 = cylinder()
    rng = np.random.default_rng(3)
    mesh = FoldMesh(smooth_bump(v3, 0.01), quads, v2 + 1e-3 * rng.normal(size=v2.shape))
    res = equalize(mesh, anchors=[0], joint=True)
    dist, flat = quad_defects(res.mesh.vertices3d, res.mesh.vertices2d, quads)
    assert dist < 1e-10 and flat < 1e-10 and not np.array_equal(res.mesh.vertices2d, mesh.vertices2d)


def test_newton_converges_quadratically():
    v3, quads, v2 = cone(20, 10)
    res = equalize(FoldMesh(smooth_bump(v3, 0.005), quads, v2), anchors=[0])
    e = res.history[:, 0]
    tail = [(a, b) for a, b in zip(e[:-1], e[1:]) if a < 1e-3 and b > 1e-14]
    assert len(tail) >= 2
    for a, b in tail:
        assert b <= 1e3 * a * a                                # e_{k+1} <= C e_k^2
        assert np.log(b) / np.log(a) > 1.6                     # order of convergence near 2


def test_relax_is_monotone_ish_and_slower_than_newton():
    v3, quads, v2 = cylinder(24, 12)                           # 288 vertices
    mesh = FoldMesh(smooth_bump(v3, 0.005), quads, v2)
    newton = equalize(mesh, anchors=[0])
    same = equalize(mesh, anchors=[0], method="relax", max_iter=newton.iterations, check=False)
    assert newton.converged and not same.converged
    assert same.history[-1, 0] > 1e4 * newton.history[-1, 0]
    long = equalize(mesh, anchors=[0], method="relax", max_iter=1000, check=False)
    e = long.history[:, 0]
    assert e[-1] < 0.2 * e[0] and e[-1] > 1e-6             # linear, slow on smooth errors
    blocks = e[: len(e) // 100 * 100].reshape(-1, 100).max(1)
    assert np.all(blocks[1:] <= blocks[:-1] * 1.05)          # decreasing up to small wobbles


@pytest.mark.parametrize("method", ["newton", "relax"])
def test_anchors_do_not_move(method):
    v3, quads, v2 = cylinder()
    mesh = FoldMesh(smooth_bump(v3, 0.005), quads, v2)
    anchors = [0, 5, 17, 40, 77]
    res = equalize(mesh, anchors=anchors, method=method, max_iter=None if method == "newton" else 50, check=False)
    assert np.array_equal(res.mesh.vertices3d[anchors], mesh.vertices3d[anchors])
    assert not np.array_equal(res.mesh.vertices3d, mesh.vertices3d)
    moved = Anchor([1, 2], targets=[[0, 0, 0], [1, 1, 1]])
    out = solve(mesh, [moved, EqualLength(mesh.bracing_edges)], fix="2d", check=False, max_iter=2)
    assert np.array_equal(out.points()[[1, 2]], [[0, 0, 0], [1, 1, 1]])   # locked at the targets


def test_planarize_makes_quads_planar():
    v3, quads, _ = cylinder()
    rng = np.random.default_rng(1)
    noisy = v3 + 0.02 * rng.normal(size=v3.shape)
    assert quad_defects(noisy, noisy[:, :2], quads)[1] > 1e-3
    res = solve(FoldMesh(noisy, quads), [Planarize(quads), Anchor([0, 1, 8])])
    assert quad_defects(res.points(), res.points()[:, :2], quads)[1] < 1e-10


def test_rod_decays_and_leaves_no_residual():
    v3, quads, v2 = cylinder()
    mesh = FoldMesh(smooth_bump(v3, 0.01), quads, v2)
    rod = [np.arange(16) * 8 + 4]                              # the middle row across the rulings
    with_rod = equalize(mesh, anchors=[0], rods=rod)
    plain = equalize(mesh, anchors=[0])
    assert with_rod.converged and with_rod.residuals["rod"] == 0.0 and with_rod.measures["rod"] > 0
    assert with_rod.iterations >= 8                            # the default decay horizon
    assert quad_defects(with_rod.mesh.vertices3d, v2, quads)[0] < 1e-10
    assert np.max(np.abs(with_rod.mesh.vertices3d - plain.mesh.vertices3d)) > 1e-6   # it steered the path


@pytest.mark.parametrize("method", ["newton", "relax"])
def test_conflicting_goals_raise_naming_them(method):
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1, 0]])
    goals = [Anchor([0, 1]), Length([[0, 1]], target=2.0, weight=1e8, name="strut"), Length([[0, 2], [1, 2]])]
    with pytest.raises(GeometryError, match=r"strut: edge \(0, 1\) 0.707 \[locked: 3d vertex 0, 3d vertex 1"):
        solve(pts, goals, method, max_iter=300)


def test_mesh_validation_names_the_index():
    tri = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]]
    with pytest.raises(InputError, match=r"non-manifold edge \(0, 1\) is in 3 faces \[0, 1, 2\]"):
        FoldMesh(tri, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(InputError, match="vertices 1 and 4 coincide"):
        FoldMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 1e-14]], [[0, 1, 2], [1, 3, 2]])
    with pytest.raises(InputError, match="vertices2d has 3 vertices but vertices3d has 5"):
        FoldMesh(tri, [[0, 1, 2]], np.zeros((3, 2)))
    with pytest.raises(InputError, match="face 1 .* degenerate"):
        FoldMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], [[0, 1, 2], [0, 3, 1]])
    with pytest.raises(InputError, match="vertex 2 has a non-finite"):
        FoldMesh([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]])
    with pytest.raises(InputError, match="face 1: vertex index out of range"):
        FoldMesh(tri, [[0, 1, 2], [0, 1, 9]])
    with pytest.raises(InputError, match="inconsistent face orientation"):
        FoldMesh(tri, [[0, 1, 2], [0, 1, 3]])
    # the faces are read as arrays at once; the first bad one is still the one named
    for faces, message in (([[0, 1, 2], [1, 3, 3]], r"face 1 is degenerate: repeated vertex in \[1, 3, 3\]"),
                           ([[0, 1, 2], "ab"], "face 1: expected a sequence of vertex indices, got 'ab'"),
                           ([[0, 1, 2], [0, 1, 2, 3, 4]], "face 1: 5 vertices; only triangles and quads"),
                           (np.array([[0, 1, 2], [0, -1, 3]]), r"face 1: vertex index out of range 0..4 in \[0, -1, 3\]")):
        with pytest.raises(InputError, match=message):
            FoldMesh(tri, faces)
    assert FoldMesh(tri, np.array([[0, 1, 2], [1, 0, 3]])).faces == FoldMesh(tri, [(0, 1, 2), [1, 0, 3]]).faces \
        == ((0, 1, 2), (1, 0, 3))


def test_mesh_topology():
    m = FoldMesh(*cylinder(4, 3)[:2])
    assert len(m.edges) == 3 * 3 + 4 * 2 and len(m.interior_edges) == (4 * 6 - 10) // 2   # 17 and 7
    assert len(m.boundary_edges) + len(m.interior_edges) == len(m.edges) == 17
    assert np.all(m.edges[:, 0] < m.edges[:, 1]) and len(np.unique(m.edges, axis=0)) == len(m.edges)
    assert np.all(m.interior_edge_faces >= 0) and len(m.bracing_edges) == 17 + 6


def test_obj_round_trip_and_errors(tmp_path):
    v3, quads, v2 = cone()
    write_obj(tmp_path / "c.obj", v3, quads, comment="cone")
    write_obj(tmp_path / "c2.obj", v2, quads)
    v, f = read_obj(tmp_path / "c.obj")
    assert np.array_equal(v, v3) and f == quads.tolist()
    m = FoldMesh.from_obj(tmp_path / "c.obj", tmp_path / "c2.obj")
    assert np.array_equal(m.vertices2d, v2)
    (tmp_path / "h.obj").write_text("# hand\nv 0 0 0\nv 1 0 0  # x\nvt 0 0\nvn 0 0 1\nv 0 1 0\ng a\n"
                                    "f 1/1/1 2/1/1 3/1/1\nf -3//1 -1//1 -2//1\n")
    v, f = read_obj(tmp_path / "h.obj")
    assert v.shape == (3, 3) and f == [[0, 1, 2], [0, 2, 1]]
    (tmp_path / "g.obj").write_text("v 0 0 0\nv 1 0 0\nthis is not obj\n")
    with pytest.raises(FileFormatError, match="line 3"):
        read_obj(tmp_path / "g.obj")
    (tmp_path / "b.obj").write_text("v 0 0 0\nv 1 0 x\n")
    with pytest.raises(FileFormatError, match="line 2"):
        read_obj(tmp_path / "b.obj")
    (tmp_path / "i.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 7\n")
    with pytest.raises(FileFormatError, match="line 5: vertex index 7"):
        read_obj(tmp_path / "i.obj")


class OnSphere(Goal):
    """A user goal: points on the sphere of radius R around the origin."""

    def __init__(self, radius, **kw):
        super().__init__(**kw)
        self.radius = radius

    def residuals(self, x):
        return np.linalg.norm(self.points(x), axis=1) - self.radius

    def jacobian(self, x):
        p = self.points(x)
        u = p / np.linalg.norm(p, axis=1)[:, None]
        n = len(p)
        return coo(np.repeat(np.arange(n), 3), self.cols(np.arange(n)), u, (n, len(x)))


@pytest.mark.parametrize("method", ["newton", "relax"])
def test_user_goal_with_both_backends(method):
    rng = np.random.default_rng(5)
    pts = rng.normal(size=(30, 3))
    res = solve(pts, [OnSphere(2.0), Anchor([0], targets=[[2.0, 0, 0]])], method, tol=1e-9)
    assert res.converged and res.residuals["onsphere"] <= 1e-9
    assert np.max(np.abs(np.linalg.norm(res.points(), axis=1) - 2.0)) < 1e-8


def test_goal_jacobians_match_finite_differences():
    rng = np.random.default_rng(1)
    v3, quads, _ = cylinder(5, 3)
    v3 = v3 + 0.3 * rng.normal(size=v3.shape)
    mesh = FoldMesh(v3, quads, rng.normal(size=(15, 2)))
    x, layout, _, _ = _layout(mesh)
    for g in [Length(mesh.edges), EqualLength(mesh.bracing_edges), Hinge(mesh.hinges), Planarize(mesh.quads),
              Rod([[0, 3, 6, 9, 12]]), OnPlane(), Anchor([1, 2], weight=2.0), Length([[0, 1]], frame="2d")]:
        g.bind(layout, x)
        h = 1e-6
        fd = np.array([(g.residuals(x + h * e) - g.residuals(x - h * e)) / (2 * h) for e in np.eye(len(x))]).T
        assert np.max(np.abs(g.jacobian(x).toarray() - fd)) < 1e-7, g.name


def test_hinge_angle_of_a_right_fold():
    pts = np.array([[0.0, 0, 0], [0, 1, 0], [1, 0, 0], [0, 0, 1.0]])   # faces (0,1,2)? and (1,0,3)
    m = FoldMesh(pts, [[1, 0, 2], [0, 1, 3]])
    g = Hinge(m.hinges)
    x, layout, _, _ = _layout(m)
    g.bind(layout, x)
    assert np.allclose(np.abs(g.angles(x)), np.pi / 2)
    flat = FoldMesh([[0.0, 0, 0], [0, 1, 0], [1, 0, 0], [-1, 0, 0]], [[1, 0, 2], [0, 1, 3]])
    g.bind(_layout(flat)[1], _layout(flat)[0])
    assert np.allclose(g.angles(_layout(flat)[0]), 0.0)


def test_bad_inputs():
    pts = np.zeros((3, 3)) + np.arange(3)[:, None]
    with pytest.raises(InputError, match="out of range"):
        solve(pts, [Length([[0, 5]])])
    with pytest.raises(InputError, match="weight"):
        Length([[0, 1]], weight=np.inf)
    with pytest.raises(InputError, match="method"):
        solve(pts, [Length([[0, 1]])], method="magic")
    v3, quads, _ = cylinder()
    with pytest.raises(InputError, match="no planar twin"):
        equalize(FoldMesh(v3, quads))


def test_linear_solver_backends_agree(monkeypatch):
    """CHOLMOD (cvxopt, supernodal; cholespy, simplicial) and the SuperLU fallback reach the same
    converged mesh along the same iterations; a failing factorisation falls back to the next."""
    from nurbsfold.methods.isometry import sparse_solve

    v3, quads, v2 = cylinder(12, 9)
    mesh = FoldMesh(smooth_bump(v3, 0.01) + 1e-3 * np.random.default_rng(5).normal(size=v3.shape), quads, v2)
    size = np.linalg.norm(np.ptp(v3, axis=0))
    results = {}
    for backends in [("cholmod", "superlu"), ("cholespy", "superlu"), ("superlu",)]:
        pytest.importorskip({"cholmod": "cvxopt"}.get(backends[0], backends[0]).replace("superlu", "scipy"))
        monkeypatch.setattr(sparse_solve, "BACKENDS", backends)
        res = equalize(mesh, anchors=[0])
        assert res.converged and res.linear_solver == backends[0]
        results[backends[0]] = res
    ref = results["superlu"]
    for name, res in results.items():
        assert res.iterations == ref.iterations, name
        assert np.max(np.abs(res.mesh.vertices3d - ref.mesh.vertices3d)) < 1e-9 * size, name
        assert quad_defects(res.mesh.vertices3d, v2, quads)[0] < 1e-10

    def not_positive(self, lam):
        raise sparse_solve.NotPositiveDefinite("forced")

    monkeypatch.setattr(sparse_solve, "BACKENDS", ("cholmod", "superlu"))
    monkeypatch.setattr(sparse_solve.NormalSolver, "_factor_cholmod", not_positive)
    res = equalize(mesh, anchors=[0])
    assert res.converged and res.linear_solver == "superlu"
    assert np.max(np.abs(res.mesh.vertices3d - ref.mesh.vertices3d)) < 1e-9 * size


@pytest.mark.parametrize("seed", range(6))
def test_normal_solver_matches_dense(seed):
    """(JᵀJ + λ(I + DᵀD)) dy = b by every backend against numpy, on random sparse Jacobians with 3
    columns per point, rows repeating the columns of others (the grouped products), coincident
    points, unused columns and two uncoupled clusters (empty separators); without and with a
    damping matrix D."""
    import scipy.sparse as sp
    from nurbsfold.methods.isometry.sparse_solve import NormalSolver

    rng = np.random.default_rng(seed)
    npts = int(rng.integers(20, 160))
    pts = np.concatenate([rng.normal(size=(npts // 2, 3)), 10 + rng.normal(size=(npts - npts // 2, 3))])
    pts[1] = pts[0]

    def jacobian(m):
        rows, cols, vals = [], [], []
        for r in range(m):
            if r and rng.random() < 0.4:                  # the columns of an earlier row again
                cs = last
            else:
                a = int(rng.integers(npts))
                near = np.argsort(np.linalg.norm(pts - pts[a], axis=1))[1:5]
                cs = np.unique(np.r_[3 * a + rng.choice(3, 2), 3 * rng.choice(near) + rng.choice(3, 2)])
            last = cs
            rows += [r] * len(cs)
            cols += list(cs)
            vals += list(rng.normal(size=len(cs)))
        return sp.csr_matrix((vals, (rows, cols)), shape=(m, 3 * npts + 2))   # two columns unused

    J, D = jacobian(2 * npts), jacobian(npts)
    pos = np.concatenate([np.repeat(pts, 3, axis=0), [[0.0, 0, 0], [0, 0, 0]]])
    b = rng.normal(size=J.shape[1])
    for backends in [("cholmod",), ("cholespy",), ("superlu",)]:
        pytest.importorskip({"cholmod": "cvxopt"}.get(backends[0], backends[0]).replace("superlu", "scipy"))
        for damping in (None, D):
            A = (J.T @ J).toarray() + 0.05 * np.eye(len(b))
            if damping is not None:
                A += 0.05 * (D.T @ D).toarray()
            s = NormalSolver(J, pos, damping=damping, leaf=int(rng.integers(2, 30)), backends=backends)
            s.assemble(J, damping)
            s.factor(0.05)
            assert s.backend == backends[0]
            x = s.solve(b)
            assert np.max(np.abs(A @ x - b)) < 1e-9 * np.max(np.abs(b))


@pytest.mark.parametrize("method", ["newton", "relax"])
def test_interrupt_keeps_the_last_state(method):
    """Ctrl-C during a solve (here raised by the progress callback at iteration 1): the solve
    returns the state whose residual it reported last, with a warning, not converged."""
    from nurbsfold.errors import SolveWarning

    v3, quads, v2 = cylinder(12, 9)
    mesh = FoldMesh(smooth_bump(v3, 0.01), quads, v2)
    seen = []

    def progress(it, residual):
        seen.append(residual)
        if it == 1:
            raise KeyboardInterrupt

    with pytest.warns(SolveWarning, match=f"{method} solve interrupted .* after 1 iterations"):
        res = equalize(mesh, anchors=[0], method=method, progress=progress, decay_iterations=0)
    assert not res.converged and res.iterations == 1 and len(seen) == 2 and seen[-1] > 1e-10
    state = res.history[-1, 0]
    assert state == pytest.approx(seen[-1] if method == "newton" else seen[0], rel=1e-12)   # relax: its best
    e = mesh.bracing_edges
    l3 = np.linalg.norm(np.diff(res.mesh.vertices3d[e], axis=1)[:, 0], axis=1)
    l2 = np.linalg.norm(np.diff(res.mesh.vertices2d[e], axis=1)[:, 0], axis=1)
    assert np.abs(l3 - l2).max() / mesh.size == pytest.approx(res.residuals["equallength"], rel=1e-9)


@pytest.mark.parametrize("method", ["newton", "relax"])
def test_straight_rulings_are_exact_and_eliminated(method):
    """A cylinder strip with its 16 rulings cut into 7 segments each, bumped in 3D, solved in both
    frames with StraightRulings: every inner vertex of a ruling lies on the chord of its ruling's
    ends at the fraction of the ruling's 3D length it started at, in both frames, to rounding
    (also for relax, stopped early: the constraint is not a residual); the unknowns are the
    rulings' end vertices and one locked inner vertex, which keeps the constraint as residual
    rows, met too.  Newton reaches the isometry of every quad (all six distances)."""
    from nurbsfold.methods.isometry.problem import Problem
    from nurbsfold.methods.isometry.rulings import StraightRulings

    nu, nv = 16, 8
    v3, quads, v2 = cylinder(nu, nv)
    start = FoldMesh(smooth_bump(v3, 0.01), quads, v2)
    rows = np.arange(nu * nv).reshape(nu, nv)
    goals = [EqualLength(start.bracing_edges), Planarize(start.quads), Anchor([0, nv - 1, nv * nu - 1]),
             Anchor([3 * nv + 2], name="locked inner"), StraightRulings(rows)]
    x0, layout, size, _ = _layout(start)
    p = Problem(x0, layout, goals, None, size)
    eliminated = nu * (nv - 2) - 1                        # all inner vertices but the locked one
    assert len(p.free) == 5 * (nu * nv - eliminated) - 3 * 4
    res = solve(start, goals, method, tol=1e-10, max_iter=None if method == "newton" else 300, check=False)
    seg = np.linalg.norm(np.diff(start.vertices3d[rows], axis=1), axis=2)
    arc = np.concatenate([np.zeros((nu, 1)), np.cumsum(seg, axis=1)], axis=1)
    t = (arc / arc[:, -1:])[:, 1:-1, None]                # fractions along each ruling at the start
    for v in (res.mesh.vertices3d, res.mesh.vertices2d):
        chord = (1 - t) * v[rows[:, :1]] + t * v[rows[:, -1:]]
        off = np.linalg.norm(v[rows[:, 1:-1]] - chord, axis=2)
        assert np.delete(off.ravel(), 3 * (nv - 2) + 1).max() < 1e-12 * size
        if method == "newton":
            assert off.max() < 1e-10 * size
    if method == "newton":
        assert res.converged
        assert quad_defects(res.mesh.vertices3d, res.mesh.vertices2d, quads)[0] < 1e-9


def test_rows_along_eliminated_rulings_merge_exactly():
    """The newton solve stacks the EqualLength edges along an eliminated ruling as one row (the
    ruling's end-to-end edge times the root sum of squares of the edges' fractions): on the
    bumped cylinder strip, off the solution, that goal's sum of squares, JᵀJ and Jᵀr over the free
    coordinates equal the unmerged goal's (its own sparse Jacobian by the chain rule of the
    eliminated coordinates) to rounding, and its largest residual is the goal's own.  Rows at the
    locked inner vertex stay (they are not along an eliminated ruling)."""
    import scipy.sparse as sp
    from nurbsfold.methods.isometry.problem import Problem
    from nurbsfold.methods.isometry.rulings import AlongRulings, StraightRulings

    nu, nv = 16, 8
    v3, quads, v2 = cylinder(nu, nv)
    start = FoldMesh(smooth_bump(v3, 0.01), quads, v2)
    rows = np.arange(nu * nv).reshape(nu, nv)
    lengths = EqualLength(start.bracing_edges)
    goals = [lengths, Anchor([0]), Anchor([3 * nv + 2], name="locked inner"), StraightRulings(rows)]
    x0, layout, size, _ = _layout(start)
    p = Problem(x0, layout, goals, None, size)
    merged = p.rows[p.soft.index(lengths)]
    assert isinstance(merged, AlongRulings)
    assert len(merged.edges) == len(lengths.edges) - (nu * (nv - 1) - 2) + nu
    c, a, b, t = p.dependent                              # the chain rule: full <- free coordinates
    E = sp.lil_matrix((len(x0), len(p.free)))
    E[p.free, np.arange(len(p.free))] = 1.0
    E = E.tocsr()
    for end, weight in ((a, 1 - t), (b, t)):             # an end locked (vertex 0): no column
        keep = p.colmap[end] >= 0
        E = E + sp.csr_matrix((weight[keep], (c[keep], p.colmap[end][keep])), E.shape)
    x = p.settle(x0 + 1e-3 * size * np.random.default_rng(3).standard_normal(len(x0)))
    r0, r1 = lengths.residuals(x), merged.residuals(x)
    J0, J1 = lengths.jacobian(x) @ E, merged.jacobian(x) @ E
    assert r1 @ r1 == pytest.approx(r0 @ r0, rel=1e-12)
    A0, A1 = (J0.T @ J0).toarray(), (J1.T @ J1).toarray()
    assert np.abs(A1 - A0).max() < 1e-12 * np.abs(A0).max()
    assert np.abs(J1.T @ r1 - J0.T @ r0).max() < 1e-12 * np.abs(J0.T @ r0).max()
    assert np.max(np.abs(r1) * merged.report) == pytest.approx(np.max(np.abs(r0)), rel=1e-12)


def test_a_degenerate_solved_mesh_is_a_geometry_error():
    """Goals that put two vertices of a mesh onto each other (a vertex locked onto another): the
    solved mesh (two coincident vertices) is refused with a GeometryError naming them."""
    m = FoldMesh([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])
    with pytest.raises(GeometryError, match=r"newton solve: the solved mesh is degenerate after \d+ iterations "
                                            r"\(residual .*\): .*vertices 1 and 2 coincide"):
        solve(m, [Anchor([2], targets=[[1.0, 0, 0]]), Length([[0, 3]], target=2.0), Anchor([0, 1])])


def test_relax_length_projection_in_closed_form_is_the_generic_one():
    """relax moves a plain Length's edge ends by half the defect along the edge without its
    Jacobian; the generic projection ``-r g / |g|²`` of the same rows (a subclass takes that
    path) gives the same sums per coordinate, also with a locked vertex and a zero-length edge."""
    from nurbsfold.methods.isometry.problem import Problem
    from nurbsfold.methods.isometry.relax import _Projections

    class Generic(Length):
        pass

    rng = np.random.default_rng(3)
    pts = rng.normal(size=(6, 3))
    pts[5] = pts[4]                                          # edge (4, 5) of zero length
    edges = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [4, 5], [1, 4]]
    x0, layout, size, _ = _layout(pts)
    target = rng.uniform(0.5, 1.5, len(edges))
    moves = []
    for cls in (Length, Generic):
        goal = cls(edges, target=target)
        p = Problem(x0, layout, [goal, Anchor([3])], None, size)
        proj = _Projections(goal, p, p.x)
        assert (proj.edges is not None) == (cls is Length)
        moves.append(proj.moves(p.x))
    for a, b in zip(*moves):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-15)
    assert np.abs(moves[0][1]).max() > 0.1                   # the moves are not all zero
