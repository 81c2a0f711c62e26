"""Round trips of what the analysis and the comparison write: ``Analysis.write_json`` and
``write_png``, ``nurbsfold analyze FILE -o DIR`` and ``compare.compare``, each read back by an
independent reader (json, matplotlib and PIL, the printed text parsed) and compared with the
model analysed or the comparison returned.  The inventory of every writer and its round trip is
in ``test_round_trips.py``; the models are those of ``round_trip_models.py``."""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import asdict

import pytest

from round_trip_models import (_check_png, _plain, _pngs, _read, analysed, cli_analysis, comparison,  # noqa: F401
                               mesh_a, smooth, smooth_model)
from test_compare import _table
from nurbsfold.advice import compare as C


# -------------------------------------------------------------------------------------- PNG
@pytest.mark.parametrize("which", ["cli-analyze", "compare"])
def test_png(request, which):
    for path, panes, claimed in _pngs(request, which):
        _check_png(path, panes, claimed)


def test_analysis_png(analysed):
    _check_png(analysed.folder / "analysis.png", 2 if analysed.result.drawing.flat else 1, None)


# --------------------------------------------------------------------------------- analysis
def _assigned_lengths(creases: list) -> dict:
    out = Counter()
    for c in creases:
        out[c["assignment"]] += c["length"]
    return out


def test_analysis_json(analysed):
    result, t = analysed.result, analysed.truth
    data = _read(analysed.folder / "analysis.json")
    assert data == result.to_dict()
    got = _assigned_lengths(data["creases"])
    for code, layer in (("M", "MOUNTAIN"), ("V", "VALLEY")):
        assert got[code] == pytest.approx(sum(t.lengths(layer, 3)), rel=analysed.rel), code
    assert sum(p["area"] for p in data["patches"]) == pytest.approx(t.area3d, rel=analysed.rel)
    assert sum(data["kinds"].values()) == len(data["patches"])


def test_cli_analyze(cli_analysis):
    folder, stem, text, result = cli_analysis
    assert sorted(p.name for p in folder.iterdir()) == [f"{stem}-analysis.json", f"{stem}-analysis.png"]
    data = _read(folder / f"{stem}-analysis.json")
    want = result.to_dict()
    assert {k: v for k, v in data.items() if k != "timings_s"} == {k: v for k, v in want.items() if k != "timings_s"}
    printed = dict(re.findall(r"^  (crease \d+): length ([\d.e+-]+) mm", text, flags=re.M))
    assert printed.keys() == {c["name"] for c in data["creases"]}
    for c in data["creases"]:
        assert float(printed[c["name"]]) == pytest.approx(c["length"], rel=1e-4)
    kinds = ", ".join(f"{n} {k}" for k, n in data["kinds"].items())
    assert f"Patches: {kinds}\n" in text and f" {len(data['patches'])} patches)" in text


# ---------------------------------------------------------------------------------- compare
def test_comparison_json(comparison):
    folder, result = comparison
    assert sorted(p.name for p in folder.iterdir() if p.name != "keep.txt") == sorted(result.files)
    data = _read(folder / "comparison.json")
    assert data["quick"] is True and data["seconds"] == result.seconds
    assert data["rows"] == _plain([{**asdict(r), "name": r.name, "smooth_error": r.smooth_error} for r in result.rows])
    assert data["refused"] == result.refused and data["ordering"] == _plain(result.ordering)
    assert data["convergence"] == _plain({str(d): {"spans": s, "error": e} for d, (s, e) in result.convergence.items()})
    assert data["resolution"] == _plain(result.resolution)
    assert data["advice"] == _plain({k: a.as_dict() for k, a in result.advice.items()})


def test_comparison_md(comparison):
    folder, result = comparison
    md = _read(folder / "comparison.md")
    rows = _table(md)
    assert [r[0] for r in rows] == [r.name for r in result.rows]
    for cells, row in zip(rows, result.rows):
        for cell, value in zip(cells[2:6], (row.constraint, row.smooth_isometry, row.ruling_defect, row.gaussian)):
            assert float(cell) == pytest.approx(value, rel=0.06)            # printed to two digits
        assert float(cells[7]) == pytest.approx(row.build_time, abs=0.006)
        assert cells[10] == ", ".join(row.applicable)
    refused = md.split("## Refused variants")[1].split("##")[0]
    assert refused.strip().splitlines() == ([f"- tripod-{k}: {v}" for k, v in result.refused.items()] or ["- none"])
    assert set(result.refused) == {"c-straight"}  # every method makes basic and plane
    for name in C.FIGURES:
        assert f"({name})" in md and (folder / name).is_file()
