"""The paper's warning about pleats: isometry enforcement on a dense triangulation whose edges do not
follow the rulings converges — to a pleated "developable".

One surface, a circular cylinder over a square (its axis along the square's diagonal), meshed
three ways, each flattened and equalized by method (a) (``flatten``, then ``equalize`` of both
frames):

- **wrong diagonals**: a regular triangulated grid whose diagonals cross the rulings.  Each
  diagonal is a chord below the ruling through the other two corners of its cell, so it folds
  against the cylinder's curvature: the result is exactly isometric and exactly developable (no
  angle defect), yet corrugated — a valley at every diagonal between mountains;
- **ruling diagonals**: the same grid with the other diagonals, which lie on rulings;
- **ruling mesh**: quads between the surface's true rulings (the paper's ruling mesh), triangles at the two
  corners where the rulings shrink to points.

:func:`nurbsfold.meshes.metrics.measure` tells them apart although the residuals do not: the
isometry and the angle defect are at round-off for all three, the pleats (facet edges folding
against most of their neighbours) are many for the wrong diagonals and none for the others, and
the largest facet fold is much larger.

    python examples/pleated_warning.py OUT_DIR
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from nurbsfold.meshes.fold_mesh import FoldMesh, write_obj
from nurbsfold.meshes.metrics import fold_angles
from nurbsfold.meshes.model import MeshModel
from nurbsfold.methods.isometry.enforcement import equalize, flatten

RADIUS = 80.0      # mm, the cylinder's radius
SIDE = 100.0       # mm, the square's side (the cylinder's axis runs along its diagonal)
CELLS = 12         # grid cells per side of the square; the ruling mesh has 2 * CELLS strips
MESHES = ("wrong diagonals", "ruling diagonals", "ruling mesh")


def lift(x, y) -> np.ndarray:
    """The cylinder over the point (x, y) of the square: rulings along x = y."""
    u = (np.asarray(x) - np.asarray(y)) / np.sqrt(2)
    return np.stack(np.broadcast_arrays(x, y, np.sqrt(RADIUS ** 2 - u ** 2) - RADIUS), -1)


def grid_mesh(along_rulings: bool, cells: int = CELLS) -> tuple[FoldMesh, list]:
    """The regular grid over the square, every cell split by a diagonal: across the rulings
    (``(i+1, j)–(i, j+1)``) or along them (``(i, j)–(i+1, j+1)``)."""
    g = np.linspace(0.0, SIDE, cells + 1)
    x, y = np.meshgrid(g, g, indexing="ij")
    idx = np.arange((cells + 1) ** 2).reshape(cells + 1, cells + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    halves = [(a, b, c), (a, c, d)] if along_rulings else [(a, b, d), (b, c, d)]
    tris = np.concatenate([np.stack(t, -1).reshape(-1, 3) for t in halves])
    return FoldMesh(lift(x, y).reshape(-1, 3), tris), []


def ruling_mesh(strips: int = 2 * CELLS) -> tuple[FoldMesh, list]:
    """Quads between ``strips + 1`` rulings of the cylinder clipped to the square (the end rulings
    are the square's corners (SIDE, 0) and (0, SIDE): the end strips are triangles)."""
    s2 = np.sqrt(2)
    u = np.linspace(-SIDE / s2, SIDE / s2, strips + 1)
    x0, x1 = np.maximum(0.0, s2 * u), np.minimum(SIDE, SIDE + s2 * u)
    points, rows = [], []
    for xa, xb, uk in zip(x0, x1, u):
        ends = [lift(xa, xa - s2 * uk)] + ([lift(xb, xb - s2 * uk)] if xb - xa > 1e-9 * SIDE else [])
        rows.append(np.arange(len(points), len(points) + len(ends)))
        points += ends
    faces = []
    for r0, r1 in zip(rows[:-1], rows[1:]):
        face = [r0[0], r1[0], r1[-1], r0[-1]]
        faces.append([v for k, v in enumerate(face) if v != face[k - 1]])
    return FoldMesh(np.array(points), faces), [(0, r) for r in rows if len(r) == 2]


def solve_mesh(name: str) -> MeshModel:
    """Guess → flatten → equalize (both frames) → MeshModel (one panel, no crease)."""
    guess, rulings = {"wrong diagonals": lambda: grid_mesh(False), "ruling diagonals": lambda: grid_mesh(True),
                      "ruling mesh": ruling_mesh}[name]()
    flat = flatten(guess)
    eq = equalize(flat.mesh, anchors=[0], joint=True, tol=1e-12)       # as the tripod build
    return MeshModel(eq.mesh, name, np.zeros(len(guess.faces), dtype=np.int64), ["cylinder"], ["cylinder"],
                     rulings, [], [], history={"guess": guess, "flatten": flat, "equalize": eq})


def write(mm: MeshModel, out_dir, name: str, bundle: bool = True) -> list[Path]:
    """All the mesh outputs (STEP, DXF, SVG, FOLD, PNG, JSON) or, with ``bundle=False`` or without
    :func:`nurbsfold.export.bundle.write_outputs`, the folded mesh and its planar twin as OBJ."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    try:
        if not bundle:
            raise ImportError
        from nurbsfold.export.bundle import write_outputs
    except ImportError:
        paths = [out / f"{name}.obj", out / f"{name}-flat.obj"]
        write_obj(paths[0], mm.mesh.vertices3d, mm.mesh.faces, comment=f"{name}: folded mesh (method a)")
        write_obj(paths[1], mm.mesh.vertices2d, mm.mesh.faces, comment=f"{name}: planar twin (method a)")
        return paths
    report = write_outputs(mm, out, name, method="a")
    return [out / f for f in report["files"]]


def main(out_dir=".") -> dict:
    rows = {}
    for name in MESHES:
        t0 = time.perf_counter()
        mm = solve_mesh(name)
        seconds = time.perf_counter() - t0
        m = mm.metrics()
        guess_defect = float(mm.with_mesh(mm.history["guess"].with_vertices(
            vertices2d=mm.history["flatten"].mesh.vertices2d)).metrics().angle_defect)
        folds = np.degrees(fold_angles(mm.mesh))
        rows[name] = {"model": mm, "metrics": m, "seconds": seconds, "iterations": mm.history["equalize"].iterations,
                      "guess_defect": guess_defect, "facet_edges": len(folds),
                      "valleys": int(np.sum(folds > 0.1)), "mountains": int(np.sum(folds < -0.1))}
        write(mm, out_dir, name.replace(" ", "-"), bundle=name != "ruling diagonals")   # the control: OBJ only
    for r in rows.values():
        m = r["metrics"]
        assert r["model"].history["equalize"].converged, r["model"].history["equalize"].message
        assert m.isometry <= 1e-10 and m.planarity <= 1e-10 and m.angle_defect <= 1e-9, m
    wrong, diag, ruled = (rows[n]["metrics"] for n in MESHES)
    assert rows["wrong diagonals"]["guess_defect"] > 1e-4      # the wrong guess was not developable ...
    assert wrong.pleats >= CELLS ** 2, wrong.pleats            # ... and is pleated: every diagonal at least
    assert diag.pleats == 0 and ruled.pleats == 0, (diag.pleats, ruled.pleats)
    assert wrong.facet_fold_deg > 1.5 * ruled.facet_fold_deg, (wrong.facet_fold_deg, ruled.facet_fold_deg)
    width = 18
    print("pleated warning: one cylinder, three meshes, flatten + equalize (method a)")
    print(" " * 22 + "".join(f"{n:>{width}}" for n in MESHES))
    table = [("vertices / faces", lambda r: f"{r['metrics'].vertices} / {r['metrics'].faces}"),
             ("Newton steps, time", lambda r: f"{r['iterations']}, {r['seconds']:.2f} s"),
             ("guess angle defect", lambda r: f"{r['guess_defect']:.1e} rad"),
             ("isometry", lambda r: f"{r['metrics'].isometry:.1e}"),
             ("angle defect", lambda r: f"{r['metrics'].angle_defect:.1e} rad"),
             ("valleys / mountains", lambda r: f"{r['valleys']} / {r['mountains']}"),
             ("pleats", lambda r: f"{r['metrics'].pleats} of {r['facet_edges']}"),
             ("largest facet fold", lambda r: f"{r['metrics'].facet_fold_deg:.2f} deg")]
    for label, cell in table:
        print(f"  {label:<20}" + "".join(f"{cell(rows[n]):>{width}}" for n in MESHES))
    return rows


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
