"""Acceptance test of method (c) in general position: the example ``examples/boundary_mirror.py``
(a generalised cylinder, cubic directrix, rulings 100 mm, handed over as STEP; a plane across every
ruling and a second one nearly along the rulings, meeting the wall in two separate creases that
enter and leave through its boundary curves) folded by ``nurbsfold mirror``, every output re-read by a reader that is not
nurbsfold's own: gmsh (areas and principal curvatures of the surface STEP), ezdxf (the outline's
area), the json+numpy FOLD reader (2D/3D edge lengths, planar faces, crease vertices in their planes).
"""

from __future__ import annotations

import sys
from pathlib import Path

import ezdxf
import gmsh
import numpy as np
import pytest

from fold_reader import read_fold
from gmsh_reader import _opened, panel_areas_gmsh, read_step_gmsh
from nurbsfold.cli import main
from nurbsfold.sheet.io import read_sheet
from nurbsfold.methods.mirror import mirror_fold
from nurbsfold.sheet.panel import RigidMotion
from test_cli_methods import _outline_area

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import boundary_mirror  # noqa: E402


def _planes():
    return [(np.array(p[:3]), np.array(p[3:])) for p in
            (np.array(text.split(","), float) for text in boundary_mirror.PLANES)]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("boundary")
    step = boundary_mirror.write_sheet(out)
    args = ["mirror", str(step), "-o", str(out), "-q"]
    for plane in boundary_mirror.PLANES:
        args += ["--plane", plane]
    assert main(args) == 0
    model = mirror_fold(read_sheet(step), _planes())
    return out, model


def test_panels_split_where_the_crease_meets_the_boundary(run):
    _, model = run
    assert len(model.panels) == 10 and len(model.creases) == 6
    spans = sorted({p.domain for p in model.panels})
    assert len(spans) == 4 and spans[0][0] == 0.0 and spans[-1][1] == 1.0    # split at three rulings
    # at each split the crease of plane 2 meets the bottom boundary curve v = 0, on plane 2
    (o, n), size = _planes()[1], model.size
    for u in [a for a, _ in spans[1:]]:
        bottom = model.panels[0].patch.points([u], [0.0])[0]
        assert abs((bottom - o) @ n) / np.linalg.norm(n) <= 1e-12 * size


def test_surface_area_and_curvature_by_gmsh(run):
    """gmsh's surfaces: the panels' areas sum to the development's (arc length of the directrix
    times the ruling), and the Gaussian curvature k1·k2 vanishes on every face."""
    out, model = run
    path = out / "wall-surface.step"
    assert read_step_gmsh(path)["n_faces"] == len(model.panels)
    area = sum(panel_areas_gmsh(path, model.panels))
    flat = boundary_mirror.wall().p.length() * boundary_mirror.RULING
    assert area == pytest.approx(flat, rel=1e-9)
    doc = ezdxf.readfile(out / "wall.dxf")
    assert not doc.audit().has_errors
    assert _outline_area(doc) == pytest.approx(area, rel=1e-9)
    worst = 0.0
    with _opened(path, "curvature"):
        for _, tag in gmsh.model.getEntities(2):
            (umin, vmin), (umax, vmax) = gmsh.model.getParametrizationBounds(2, tag)
            uu, vv = np.meshgrid(np.linspace(umin, umax, 7)[1:-1], np.linspace(vmin, vmax, 7)[1:-1])
            uv = np.ravel(np.column_stack([uu.ravel(), vv.ravel()]))
            k1, k2, _, _ = gmsh.model.getPrincipalCurvatures(tag, list(uv))
            worst = max(worst, float(np.abs(np.asarray(k1) * np.asarray(k2)).max()) * model.size ** 2)
    assert worst <= 1e-9


def test_fold_edges_isometric_and_creases_in_their_planes(run):
    out, model = run
    fold = read_fold(out / "wall.fold")
    v2, v3, edges = fold.vertices2d, fold.vertices3d, fold.edges
    size = np.linalg.norm(np.ptp(v3, axis=0))
    l2 = np.linalg.norm(v2[edges[:, 0]] - v2[edges[:, 1]], axis=1)
    l3 = np.linalg.norm(v3[edges[:, 0]] - v3[edges[:, 1]], axis=1)
    assert np.abs(l2 - l3).max() <= 1e-6 * size          # boundary chords: κ²h²/24 of the edge
    for face in fold.faces:
        x = v3[face] - v3[face].mean(axis=0)
        assert np.abs(x @ np.linalg.svd(x)[2][2]).max() <= 1e-9 * size
    # every crease vertex of the FOLD file lies in the plane that made its crease, moved as the
    # later plane moved the crease: X made = M_cut · M_now⁻¹ · X now
    for k, crease in enumerate(model.creases):
        cut, now = crease.cut, crease.panels[0].motion
        back = RigidMotion(now.matrix.T, -now.matrix.T @ now.offset).then(cut.motion)
        for points in (fold.vertices3d[fold.creases3d[k]["vertices"]], crease.points3d(np.linspace(*crease.domain, 65))):
            assert np.abs((back(points) - cut.origin) @ cut.normal).max() <= 1e-9 * size, crease.name
