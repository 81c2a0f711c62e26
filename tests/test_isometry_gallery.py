"""Method (a) gallery: the Huffman-style torsion fold and the pleated warning, checked with geometry
of their own (all six distances of every quad, singular values, the fold signs of the grid's edge
classes), plus the pleat criterion of :mod:`nurbsfold.meshes.metrics` on meshes made to fool it.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from nurbsfold.meshes.fold_mesh import FoldMesh
from nurbsfold.meshes.metrics import fold_angles, measure
from nurbsfold.meshes.model import MeshModel

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(module: str):
    spec = importlib.util.spec_from_file_location(f"isometry_gallery_{module}", EXAMPLES / f"{module}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def huffman():
    return _load("huffman_torsion")


@pytest.fixture(scope="module")
def huffman_model(huffman):
    return huffman.build()


@pytest.fixture(scope="module")
def pleated():
    mod = _load("pleated_warning")
    return mod, {name: mod.solve_mesh(name) for name in mod.MESHES}


def face_defects(mesh: FoldMesh):
    """Largest |3D − 2D| over all distances between the corners of every face (a quad's second
    diagonal included, which no goal uses), the largest out-of-plane singular value of every 3D
    quad, and the smallest signed area of the 2D faces (all relative to the size)."""
    size, iso, flat, area = mesh.size, 0.0, 0.0, np.inf
    for f in mesh.faces:
        f = list(f)
        p3, p2 = mesh.vertices3d[f], mesh.vertices2d[f]
        iso = max(iso, float(np.abs(pdist(p3) - pdist(p2)).max()))
        if len(f) == 4:
            flat = max(flat, float(np.linalg.svd(p3 - p3.mean(0), compute_uv=False)[-1]))
        d = np.roll(p2, -1, axis=0)
        area = min(area, 0.5 * float(np.sum(p2[:, 0] * d[:, 1] - p2[:, 1] * d[:, 0])))
    return iso / size, flat / size, area / size ** 2


def plane_distance(points: np.ndarray) -> float:
    c = points - points.mean(0)
    return float(np.abs(c @ np.linalg.svd(c)[2][-1]).max())


# --- Huffman: torsion across a crease between tangent developables ---------------------------
def test_huffman_converges_to_an_exact_isometry(huffman_model):
    eq = huffman_model.history["equalize"]
    assert eq.converged and eq.iterations < 30
    m = huffman_model.metrics()
    assert m.isometry <= 1e-10 and m.planarity <= 1e-10
    iso, flat, area = face_defects(huffman_model.mesh)
    assert iso <= 1e-10 and flat <= 1e-10
    assert area > 1e-4                                   # no 2D face flipped or collapsed
    # the guess was neither: the solve did the work
    guess = huffman_model.history["guess"]
    gm = measure(huffman_model.with_mesh(guess.with_vertices(
        vertices2d=huffman_model.history["flatten"].mesh.vertices2d)))
    assert gm.isometry > 1e-7 and gm.planarity > 1e-6


def test_huffman_crease_keeps_its_torsion(huffman, huffman_model):
    m = huffman_model.metrics()
    line = huffman_model.mesh.vertices3d[huffman_model.creases[0]]
    assert m.creases[0].planarity > 1e-3
    assert plane_distance(line) / huffman_model.mesh.size > 1e-3
    torsion = huffman.discrete_torsion(line)
    *_, tau = huffman.crease_frame()
    assert np.all(torsion > 0.5 * tau) and np.all(torsion < 2 * tau)
    lo, hi = m.creases[0].fold_angle_range_deg
    assert 90 < lo <= hi < 150                            # folded, neither flat nor flat-folded


def test_huffman_rulings_not_aligned_across_the_crease(huffman, huffman_model):
    angles = huffman.ruling_angles(huffman_model)
    assert len(angles) == len(huffman_model.creases[0])
    assert np.all(np.abs(180.0 - angles) > 45.0)
    # as the crease's own curvature, torsion and fold angle predict (smooth curved-fold relation)
    predicted = huffman.predicted_ruling_angles(huffman_model)
    assert np.median(np.abs(predicted - angles[2:-2])) < 3.0


def test_huffman_outline_stays_smooth(huffman_model):
    """The ruling ends (the sheet's long edges) turn in the development about as smoothly as in
    the guess: the solve spread its correction instead of kinking the outline."""
    v2 = huffman_model.mesh.vertices2d
    ends = {}
    for panel, (c, e) in huffman_model.rulings:
        ends.setdefault(panel, []).append(e)
    for row in ends.values():
        t = np.diff(v2[row], axis=0)
        t /= np.linalg.norm(t, axis=1)[:, None]
        turn = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", t[:-1], t[1:]), -1, 1)))
        assert turn.max() < 3.0        # degrees; the guess's 1.9, anchoring a whole face kinks it by 44


def test_huffman_sides_are_neither_cones_nor_cylinders(huffman, huffman_model):
    for panel in (0, 1):
        miss, spread = huffman.side_shape(huffman_model, panel)
        assert miss > 5e-3 and spread > 30.0


def test_planar_crease_control_aligns_the_rulings(huffman, monkeypatch):
    """No pitch: a circular crease with a constant fold is planar, both sides are cones, and the
    rulings run straight across the crease — the measures above are not always 'non-zero'."""
    monkeypatch.setattr(huffman, "PITCH", 0.0)
    mm = huffman.build(16)
    m = mm.metrics()
    assert m.isometry <= 1e-10 and m.planarity <= 1e-10
    assert m.creases[0].planarity < 1e-9
    assert np.all(np.abs(180.0 - huffman.ruling_angles(mm)) < 1e-4)
    assert all(huffman.side_shape(mm, k)[0] < 1e-9 for k in (0, 1))


# --- the pleated warning ----------------------------------------------------------------------
def test_pleated_guess_converges_isometric(pleated):
    _, rows = pleated
    for name, mm in rows.items():
        assert mm.history["equalize"].converged, name
        iso, _, area = face_defects(mm.mesh)
        m = mm.metrics()
        assert iso <= 1e-10 and m.isometry <= 1e-10 and m.angle_defect <= 1e-9, name
        assert area > 0, name


def test_wrong_diagonals_pleat_and_rulings_do_not(pleated):
    mod, rows = pleated
    wrong, diag, ruled = (rows[n].metrics() for n in mod.MESHES)
    assert wrong.pleats >= mod.CELLS ** 2
    assert diag.pleats == 0 and ruled.pleats == 0
    assert wrong.facet_fold_deg > 1.5 * ruled.facet_fold_deg


def test_wrong_diagonals_fold_against_the_grid(pleated):
    """The mechanism, without the pleat criterion: every diagonal across the rulings folds one
    way, every grid edge the other."""
    mod, rows = pleated
    mesh = rows["wrong diagonals"].mesh
    folds = fold_angles(mesh)
    e = np.sort(mesh.interior_edges, axis=1)
    diagonal = (e[:, 1] - e[:, 0]) == mod.CELLS                 # (i+1, j)–(i, j+1)
    assert diagonal.sum() == mod.CELLS ** 2
    s = np.sign(folds[diagonal][0])
    assert np.all(s * folds[diagonal] > np.radians(1.0))
    assert np.all(s * folds[~diagonal] < -np.radians(1.0))


# --- the pleat criterion on its own -----------------------------------------------------------
def strip_model(heights, crease_rulings=()) -> MeshModel:
    """A strip of quads between rulings x = 0..n (y from 0 to 10), ruling k at height heights[k]."""
    h = np.asarray(heights, float)
    n = len(h)
    x = 10.0 * np.arange(n)
    v3 = np.concatenate([np.stack([x, np.zeros(n), h], 1), np.stack([x, np.full(n, 10.0), h], 1)])
    quads = [[k, k + 1, n + k + 1, n + k] for k in range(n - 1)]
    creases = [np.array([k, n + k]) for k in crease_rulings]
    mesh = FoldMesh(v3, quads)
    return MeshModel(mesh, "strip", np.zeros(n - 1, dtype=np.int64), ["strip"], ["cylinder"],
                     [(0, np.array([k, n + k])) for k in range(n)], creases, [f"c{k}" for k in crease_rulings])


def test_pleats_count_alternating_folds():
    zigzag = strip_model([0, 4] * 5)                      # an accordion: 8 inner rulings, alternating
    m = measure(zigzag)
    assert m.pleats == 6                                  # the two next to the ends have one neighbour
    assert m.facet_fold_deg > 40
    # the same folds declared creases are no pleats
    assert measure(strip_model([0, 4] * 5, crease_rulings=range(1, 9))).pleats == 0


def test_pleats_ignore_a_smooth_inflection():
    """An S-shaped (wavy) cylinder folds both ways — smoothly: no pleats, though valleys and
    mountains are both many (a per-panel 'prevailing direction' count would call half of them
    pleats)."""
    t = np.linspace(0, 3 * np.pi, 33)
    mm = strip_model(15.0 * np.sin(t))
    folds = fold_angles(mm.mesh)
    assert np.sum(folds > 1e-3) >= 8 and np.sum(folds < -1e-3) >= 8
    assert measure(mm).pleats == 0
    # one ruling kinked the other way is caught
    h = 15.0 * np.sin(t)
    h[8] -= 6.0
    assert measure(strip_model(h)).pleats >= 1
