"""``compare``: the tripod by (a), (b), (c) at reduced resolution — the report, its
table, the two kinds of accuracy and their ordering, the plots, the refused variants."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nurbsfold.advice import compare as C
from nurbsfold.cli import main

MODELS = ["tripod-a-basic", "tripod-a-plane", "tripod-a-straight", "tripod-b-basic", "tripod-b-plane",
          "tripod-b-straight", "tripod-c-basic", "tripod-c-plane"]


@pytest.fixture(scope="module")
def run(built):
    return built.comparison()


def _table(md: str) -> list[list[str]]:
    lines = md.split("\n\n")[2].splitlines()           # the first table, after the heading and intro
    assert lines[0].startswith("| model |") and set(lines[1]) <= set("|-")
    return [[c.strip() for c in line.strip("|").split("|")] for line in lines[2:]]


def test_report_files(run):
    out, result, labels = run
    assert sorted(p.name for p in out.iterdir()) == sorted(["keep.txt", *result.files])
    assert (out / "keep.txt").read_text() == "mine"           # the folder's other files are kept
    assert not [p for p in out.iterdir() if p.name.startswith(".")]   # no staging left behind
    assert labels[0] == "tripod (a) basic" and labels[-1] == "report"


def test_table_has_a_row_per_model(run):
    out, result, _ = run
    rows = _table((out / "comparison.md").read_text())
    assert [r[0] for r in rows] == MODELS
    assert all(len(r) == 11 for r in rows)
    by = {r[0]: r for r in rows}
    assert by["tripod-a-basic"][1].startswith("mesh") and by["tripod-b-basic"][1].startswith("smooth NURBS")
    assert by["tripod-c-basic"][9] == "basic, plane" and by["tripod-b-plane"][9] == "basic, plane, straight"
    assert by["tripod-c-plane"][10] == "a, b, c"            # its boundary on the ground, still (c)
    assert by["tripod-c-basic"][10] == "a, b, c" and by["tripod-b-straight"][10] == "a, b"
    assert "(+6 solved)" in by["tripod-b-straight"][8] and "coordinates solved" in by["tripod-a-basic"][8]
    for r in rows:                                        # the printed numbers are the measured ones
        row = next(x for x in result.rows if x.name == r[0])
        assert float(r[3]) == pytest.approx(row.smooth_isometry, rel=0.06)
        assert float(r[7]) == pytest.approx(row.build_time, abs=0.006) and row.build_time > 0


def test_two_kinds_of_accuracy_and_their_order(run):
    out, _, _ = run
    data = json.loads((out / "comparison.json").read_text())
    rows = {r["name"]: r for r in data["rows"]}
    err = {m: [r["smooth_error"] for r in rows.values() if r["method"] == m] for m in "abc"}
    # the paper's ordering on the smooth-surface accuracy, on the measured numbers: (c) below (b),
    # or tied with it where both are exact to rounding
    assert (max(err["c"]) < min(err["b"]) or max(err["c"]) <= C.ROUNDING) and max(err["b"]) < min(err["a"])
    assert max(err["c"]) < 1e-12                           # (c): exact to floating point
    assert max(err["b"]) < 1e-12                           # (b): its panels exact too (to rounding) ...
    assert all(rows[f"tripod-b-{v}"]["constraint"] > max(err["c"]) for v in C.VARIANTS)  # ... its crease fit not
    assert min(err["a"]) > 1e-5                            # (a): limited by its faces ...
    for v in C.VARIANTS:
        a = rows[f"tripod-a-{v}"]
        assert a["constraint"] < 1e-12                     # ... although its own residual is tiny
        assert a["g1"] > 0.01                              # a mesh is not G1: its facets fold
    for v in ("basic", "plane"):
        assert rows[f"tripod-c-{v}"]["gaussian"] < 1e-20 and rows[f"tripod-c-{v}"]["g1"] < 1e-12
    assert data["ordering"]["holds"] is True
    md = (out / "comparison.md").read_text()
    assert "ordering holds" in md and "Two kinds of accuracy" in md


def test_convergence_and_resolution_studies(run):
    _, result, _ = run
    spans, err = result.convergence[5]
    assert np.all(np.diff(spans) > 0) and err[-1] < 1e-3 * err[0]
    order = np.log(err[-2] / err[-1]) / np.log(spans[-1] / spans[-2])
    assert 5.0 < order < 7.0                                # h^6 for the quintic fit
    _, err3 = result.convergence[3]
    assert err3[-1] > 10 * err[-1]                          # the cubic fit converges slower
    for variant in ("basic", "plane"):                      # (a) gets better with the resolution
        rec = result.resolution[variant]
        assert rec["resolution"] == [4, 6]
        assert rec["facet_distance"][1] < 0.8 * rec["facet_distance"][0]
        assert max(rec["edge_residual"]) < 1e-12


def test_refused_variants_listed(run):
    out, result, _ = run
    assert set(result.refused) == {"c-straight"}
    md = (out / "comparison.md").read_text()
    section = md.split("## Refused variants")[1].split("##")[0]
    assert "tripod-c-plane" not in section
    assert "tripod-c-straight: " in section and "no curved crease" in section


def test_plots_are_images(run):
    import matplotlib.image as mpimg

    out, _, _ = run
    for name in C.FIGURES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        img = mpimg.imread(out / name)[..., :3]
        assert img.shape[0] > 300 and img.shape[1] > 500
        ink = np.mean(img < 0.85)                            # share of non-white pixel values
        assert img.std() > 0.05 and 0.01 < ink < 0.9, (name, img.std(), ink)
        assert f"({name})" in (out / "comparison.md").read_text()


def test_verdicts_in_report(run):
    out, result, _ = run
    md = (out / "comparison.md").read_text()
    section = md.split("## The advisor's verdicts")[1]
    assert "| tripod-b-basic | yes | yes | change |" in section
    assert "| tripod-b-straight | yes | yes | no |" in section
    assert "| tripod-c-basic | yes | yes | yes | - |" in section
    assert "| tripod-c-plane | yes | yes | yes | - |" in section
    assert "| tripod-b-plane | yes | yes | change |" in section    # planar creases: (c)'s plane variant
    assert set(result.advice) == set(MODELS)              # quick: no gallery


def test_cli_compare(run, monkeypatch, capsys, tmp_path):
    _, result, _ = run
    seen = {}

    def fake(out_dir, quick=False, progress=None):
        seen.update(out=out_dir, quick=quick)
        progress("step")
        return result

    monkeypatch.setattr(C, "compare", fake)
    assert main(["compare", "-o", str(tmp_path), "--quick"]) == 0
    captured = capsys.readouterr()
    assert seen == {"out": str(tmp_path), "quick": True} and "step" in captured.err
    assert "ordering holds" in captured.out and "comparison.md" in captured.out
    with pytest.raises(SystemExit):
        main(["compare"])                                  # -o is required


def test_ordering_ties_only_at_rounding():
    """(c) above (b) is a tie only where (c) is exact to floating point; (b) must stay below (a)."""
    from types import SimpleNamespace

    def rows(c, b, a):
        return [SimpleNamespace(method=m, smooth_error=e) for m, es in zip("cba", (c, b, a)) for e in es]

    assert C._ordering(rows([3e-15], [7e-15, 3e-14], [1e-4]))["holds"]
    tie = C._ordering(rows([7.3e-15], [7.1e-15, 3e-14], [1e-4]))
    assert tie["holds"] and tie["c_b_tied_at_rounding"] and "~" in C.ordering_text(tie)
    assert not C._ordering(rows([5e-12], [1e-12], [1e-4]))["holds"]          # (c) worse, beyond rounding
    assert not C._ordering(rows([3e-15], [7e-15, 2e-4], [1e-4]))["holds"]     # (b) not below (a)
