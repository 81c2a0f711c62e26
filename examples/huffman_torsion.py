"""A curved fold whose crease carries torsion between two tangent developables, in the spirit of
David Huffman's models (as the paper's gallery shows them) — a case only method (a) can make.

The crease is a helix arc, a space curve of constant curvature and torsion: no plane holds it, so
the mirror method (c) cannot make it; neither side is a cone or a cylinder (the rulings of each
side neither meet in a point nor run parallel: each side is the tangent developable of its own
edge of regression), so the constructive method (b), which generates a cone or a cylinder across
a crease, cannot either.  Method (a) can, on a mesh along guessed rulings:

1. **Guess.**  Along the crease, the rulings of its rectifying developable (the Darboux vector
   τT + κB, the developable on which the crease is a geodesic), tilted about the tangent by
   ±(90° − ρ/2) to either side for a fold angle ρ.  Only guessed: the developable whose tangent
   planes those are has rulings τT + κ sin(ρ/2)·w, so the guessed quads between consecutive
   rulings are twisted (neither planar nor developable).
2. **Flatten.**  The planar twin, every edge and quad diagonal as long as in the guess (least
   squares).
3. **Equalize, jointly.**  Both frames move until every 3D edge equals its 2D twin (EqualLength),
   with the crease's middle vertex anchored (Anchor: more anchors would also hold the guessed
   distances between them, which are wrong, and the mesh would take up the correction in kinks
   next to them), quads planar (Planarize) and a Rod along the crease that keeps its turning as
   guessed and decays to zero.

The result is exactly isometric with planar quads, and the crease keeps its torsion.  In the
development the rulings of the two sides meet the crease at an angle (Fuchs–Tabachnikov: they
are collinear across a crease exactly when the crease is planar).

    python examples/huffman_torsion.py OUT_DIR
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from nurbsfold.meshes.fold_mesh import FoldMesh, write_obj
from nurbsfold.meshes.metrics import fold_angles
from nurbsfold.meshes.model import MeshModel
from nurbsfold.methods.isometry.goals import Anchor, EqualLength, Planarize, Rod
from nurbsfold.methods.isometry.enforcement import flatten, solve

RADIUS = 80.0          # mm, the helix's radius
PITCH = 48.0           # mm of rise per radian of turn (torsion / curvature = PITCH / RADIUS)
SWEEP = 2.5            # radians of the helix arc
RULING = 60.0          # mm, the length of every guessed ruling
FOLD = 120.0           # degrees, the guessed fold angle (0: flat)
STRIPS = 32            # quads on each side of the crease
TOL = 1e-12            # relative residual of the equalize step
# The Rod's residuals are angles, the lengths' are relative to the size: at a weight near 1 it
# overrules them and pulls crease vertices onto each other (a vanishing edge can point anywhere).
ROD_WEIGHT = 1e-4
PARAMETERS = {"radius": RADIUS, "pitch": PITCH, "sweep_rad": SWEEP, "ruling": RULING, "fold_deg": FOLD,
              "strips": STRIPS, "rod_weight": ROD_WEIGHT}


def crease_frame(strips: int = STRIPS):
    """Points, unit tangent, principal normal and binormal of the helix arc, and its κ and τ."""
    t = np.linspace(0.0, SWEEP, strips + 1)
    c, s = np.cos(t), np.sin(t)
    points = np.stack([RADIUS * c, RADIUS * s, PITCH * t], 1)
    speed = np.hypot(RADIUS, PITCH)
    tangent = np.stack([-RADIUS * s, RADIUS * c, np.full_like(t, PITCH)], 1) / speed
    normal = np.stack([-c, -s, np.zeros_like(t)], 1)
    binormal = np.cross(tangent, normal)
    kappa, tau = RADIUS / speed ** 2, PITCH / speed ** 2
    return points, tangent, normal, binormal, kappa, tau


def guess(strips: int = STRIPS):
    """The guessed folded mesh: the crease (vertices 0..n), the ruling ends of side A (n+1..2n+1)
    and of side B (2n+2..3n+2); quads between consecutive rulings, both sides sharing the crease."""
    points, T, N, B, kappa, tau = crease_frame(strips)
    half = np.radians(FOLD) / 2
    rulings = []
    for side in (1.0, -1.0):      # Darboux vector tilted about T by ±(90° − ρ/2)
        d = tau * T + kappa * (np.sin(half) * B + side * np.cos(half) * N)
        rulings.append(points + RULING * d / np.linalg.norm(d, axis=1)[:, None])
    n1 = strips + 1
    crease, a, b = np.arange(n1), n1 + np.arange(n1), 2 * n1 + np.arange(n1)
    faces = np.concatenate([np.stack([crease[:-1], crease[1:], a[1:], a[:-1]], 1),
                            np.stack([crease[1:], crease[:-1], b[:-1], b[1:]], 1)])
    return FoldMesh(np.concatenate([points, *rulings]), faces), (crease, a, b)


def build(strips: int = STRIPS) -> MeshModel:
    """Guess, flatten, equalize (jointly); the result as a MeshModel with its solver histories."""
    mesh, (crease, a, b) = guess(strips)
    flat = flatten(mesh)
    k = strips // 2
    goals = [EqualLength(flat.mesh.bracing_edges),
             Anchor([crease[k]], name="anchor"),
             Planarize(flat.mesh.quads),
             Rod([crease], rest="start", weight=ROD_WEIGHT, name="rod crease")]
    eq = solve(flat.mesh, goals, tol=TOL, fix=None)
    rulings = [(0, np.array([crease[i], a[i]])) for i in range(strips + 1)] + \
              [(1, np.array([crease[i], b[i]])) for i in range(strips + 1)]
    face_panel = np.repeat([0, 1], strips)
    return MeshModel(eq.mesh, "huffman-torsion", face_panel, ["side A", "side B"], ["tangent", "tangent"],
                     rulings, [crease], ["crease"], history={"guess": mesh, "flatten": flat, "equalize": eq})


def discrete_torsion(points: np.ndarray) -> np.ndarray:
    """Per inner edge of a polyline: the signed angle between the binormals at its two ends
    (planes of consecutive vertex triples) over the edge length (1/mm); zero for a planar polyline."""
    e = np.diff(points, axis=0)
    b = np.cross(e[:-1], e[1:])
    b /= np.linalg.norm(b, axis=1)[:, None]
    mid = e[1:-1] / np.linalg.norm(e[1:-1], axis=1)[:, None]
    angle = np.arctan2(np.einsum("ij,ij->i", np.cross(b[:-1], b[1:]), mid), np.einsum("ij,ij->i", b[:-1], b[1:]))
    return angle / np.linalg.norm(e[1:-1], axis=1)


def ruling_angles(mm: MeshModel) -> np.ndarray:
    """Per crease vertex: the angle (degrees) in the development between the ruling edges that meet
    it from side A and from side B — 180 when the rulings run straight across the crease."""
    v2 = mm.mesh.vertices2d
    ends = {}
    for panel, (c, e) in mm.rulings:
        ends.setdefault(panel, {})[int(c)] = int(e)
    crease = mm.creases[0]
    da = v2[[ends[0][int(c)] for c in crease]] - v2[crease]
    db = v2[[ends[1][int(c)] for c in crease]] - v2[crease]
    cos = np.einsum("ij,ij->i", da, db) / (np.linalg.norm(da, axis=1) * np.linalg.norm(db, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def predicted_ruling_angles(mm: MeshModel) -> np.ndarray:
    """The same angle predicted from the crease alone, at its inner vertices 2..n-2: a curved fold
    of fold angle ρ along a crease of curvature κ and torsion τ has its rulings at β from the
    tangent on both sides, cot β = τ / (κ sin(ρ/2)) (for a slowly varying ρ), so they meet at 2β in
    the development — 180° exactly when τ = 0 (Fuchs–Tabachnikov)."""
    m, c = mm.mesh, mm.creases[0]
    p = m.vertices3d[c]
    e = np.diff(p, axis=0)
    length = np.linalg.norm(e, axis=1)
    t = e / length[:, None]
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", t[:-1], t[1:]), -1.0, 1.0))
    kappa = 2 * np.sin(turn / 2) / ((length[:-1] + length[1:]) / 2)      # at vertices 1..n-1
    tau = discrete_torsion(p)                                             # on edges 1..n-2
    n = m.n_vertices
    key = np.sort(m.interior_edges, axis=1) @ [n, 1]
    pairs = np.sort(np.stack([c[:-1], c[1:]], 1), axis=1) @ [n, 1]
    rho = fold_angles(m)[np.searchsorted(key, pairs)]                    # on edges 0..n-1
    beta = np.arctan2(kappa[1:-1] * np.sin((rho[1:-2] + rho[2:-1]) / 4),
                      (tau[:-1] + tau[1:]) / 2)
    return np.degrees(2 * beta)


def side_shape(mm: MeshModel, panel: int) -> tuple[float, float]:
    """How far a side is from a cone and from a cylinder: the largest distance of its ruling lines
    from the point nearest to all of them (relative to the size; 0 for a cone), and the largest
    angle between two of its ruling directions (degrees; 0 for a cylinder)."""
    v3 = mm.mesh.vertices3d
    rows = np.array([r for p, r in mm.rulings if p == panel])
    o, d = v3[rows[:, 0]], v3[rows[:, 1]] - v3[rows[:, 0]]
    d /= np.linalg.norm(d, axis=1)[:, None]
    P = np.eye(3)[None] - d[:, :, None] * d[:, None, :]            # projectors off each ruling
    x = np.linalg.solve(P.sum(0), np.einsum("kij,kj->i", P, o))
    miss = np.linalg.norm(np.einsum("kij,kj->ki", P, x - o), axis=1).max() / mm.mesh.size
    spread = np.degrees(np.arccos(np.clip(d @ d.T, -1.0, 1.0))).max()
    return float(miss), float(spread)


def write(mm: MeshModel, out_dir, name: str) -> list[Path]:
    """All the mesh outputs (STEP, DXF, SVG, FOLD, PNG, JSON) or, without
    :func:`nurbsfold.export.bundle.write_outputs`, the folded mesh and its planar twin as OBJ."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    try:
        from nurbsfold.export.bundle import write_outputs
    except ImportError:
        paths = [out / f"{name}.obj", out / f"{name}-flat.obj"]
        write_obj(paths[0], mm.mesh.vertices3d, mm.mesh.faces, comment=f"{name}: folded mesh (method a)")
        write_obj(paths[1], mm.mesh.vertices2d, mm.mesh.faces, comment=f"{name}: planar twin (method a)")
        return paths
    report = write_outputs(mm, out, name, method="a", parameters=PARAMETERS)
    return [out / f for f in report["files"]]


def main(out_dir=".") -> dict:
    t0 = time.perf_counter()
    mm = build()
    seconds = time.perf_counter() - t0
    m = mm.metrics()
    eq, guessed = mm.history["equalize"], mm.history["guess"]
    c = mm.creases[0]
    assert eq.converged, eq.message
    assert m.isometry <= 1e-10 and m.planarity <= 1e-10, m
    crease = m.creases[0]
    assert crease.planarity > 1e-3, crease                 # the crease is not planar ...
    torsion = discrete_torsion(mm.mesh.vertices3d[c])
    assert np.all(torsion > 1e-3), torsion                 # ... and twists the same way all along
    angles = ruling_angles(mm)
    assert np.all(np.abs(180.0 - angles) > 30.0), angles   # rulings not aligned across the crease
    predicted = predicted_ruling_angles(mm)
    deviation = float(np.median(np.abs(predicted - angles[2:-2])))
    assert deviation < 3.0, (predicted, angles)            # ... as the crease's torsion predicts
    shapes = [side_shape(mm, k) for k in (0, 1)]
    assert all(miss > 5e-3 and spread > 30.0 for miss, spread in shapes), shapes   # neither cone nor cylinder
    assert 0 < crease.fold_angle_range_deg[0] <= crease.fold_angle_range_deg[1] < 180, crease
    assert m.pleats == 0, m.pleats
    guess_metrics = mm.with_mesh(guessed.with_vertices(vertices2d=mm.history["flatten"].mesh.vertices2d)).metrics()
    paths = write(mm, out_dir, "huffman-torsion")
    tau = crease_frame()[-1]
    print(f"huffman torsion: {m.vertices} vertices, {m.faces} quads; guess: isometry {guess_metrics.isometry:.1e}, "
          f"planarity {guess_metrics.planarity:.1e}; equalize: {eq.iterations} Newton steps, {seconds:.2f} s, "
          f"isometry {m.isometry:.1e}, planarity {m.planarity:.1e}")
    print(f"  crease: torsion {torsion.min():.5f}..{torsion.max():.5f} /mm (helix guess {tau:.5f}), "
          f"planarity {crease.planarity:.4f} of the size, fold {crease.fold_angle_range_deg[0]:.1f}..{crease.fold_angle_range_deg[1]:.1f} deg")
    print(f"  rulings across the crease in the development: {angles.min():.1f}..{angles.max():.1f} deg "
          f"(180 = aligned), predicted from the crease's κ, τ and fold to {deviation:.2f} deg (median)")
    print(f"  sides: ruling lines miss a common point by >= {min(s[0] for s in shapes):.3f} of the size "
          f"(no cone), their directions spread >= {min(s[1] for s in shapes):.0f} deg (no cylinder)")
    return {"metrics": m, "iterations": eq.iterations, "seconds": seconds, "torsion": torsion,
            "ruling_angles": angles, "deviation": deviation, "sides": shapes, "paths": paths}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
