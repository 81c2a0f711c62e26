"""nurbsfold batch: 11 tripod variants (some refused) on a real Dask LocalCluster of 2 worker
processes, checked against single builds of the same rows by ``nurbsfold tripod`` (same figures,
byte-identical DXF and SVG files, the same JSON report up to its timings); resuming,
interrupting, and every kind of bad table refused before anything is built."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pandas as pd
import pytest

from nurbsfold import batch
from nurbsfold.batch_table import grid_table, table_rows
from nurbsfold.cli import main
from nurbsfold.errors import InputError

OUTPUTS = "dxf,svg,json"     # (FOLD, PNG and STEP would triple the time of every variant)
ROOT = Path(__file__).resolve().parents[1]

# name, method, variant, --set values; the last four the design refuses
VARIANTS = [
    ("b-basic", "b", "basic", {}),
    ("b-low", "b", "basic", {"height": 50}),
    ("a-plane", "a", "plane", {"resolution": 4}),               # method a: the mesh model's outputs
    ("b-skew", "b", "plane", {"angle_1": 55, "angle_2": 65, "apex_shift": 5}),
    ("b-apex", "b", "basic", {"apex_height": 10, "tilt": 12}),
    ("c-reach", "c", "basic", {"reach": 0.5}),
    ("c-plane", "c", "plane", {"height": 30}),                  # refused: too tall to reach the ground
    ("c-straight", "c", "straight", {}),                        # refused: ... and not straight
    ("b-steep", "b", "basic", {"leg_angle": 95}),               # refused: leg_angle > 90
    ("b-wide", "b", "basic", {"angle_1": 100, "angle_2": 90}),  # refused: no top triangle
    ("b-cut", "b", "basic", {"truncation": 100}),               # refused: truncation past mid-edge
]
REFUSED = {"c-plane", "c-straight", "b-steep", "b-wide", "b-cut"}
COMPARED = ("b-low", "b-skew", "c-reach")   # built again by `nurbsfold tripod` (and the refused)
FIGURES = ("isometry", "crease_gap", "crease_length_mismatch", "developability", "g1", "seam_gap")


def _tripod_args(sets: dict) -> list[str]:
    """The ``nurbsfold tripod`` arguments of a row's values."""
    options = [f"--{k}={v}" for k, v in sets.items() if k == "resolution"]
    return options + [a for k, v in sets.items() if k != "resolution" for a in ("--set", f"{k}={v}")]


def _write_table(path: Path, variants) -> Path:
    columns = sorted({k for *_, sets in variants for k in sets})
    lines = ["name,method,variant," + ",".join(columns)]
    for name, method, variant, sets in variants:
        lines.append(",".join([name, method, variant] + [str(sets.get(c, "")) for c in columns]))
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def run(client, tmp_path_factory):
    """The 11 variants built once on the cluster."""
    tmp = tmp_path_factory.mktemp("batch")
    table = _write_table(tmp / "variants.csv", VARIANTS)
    seen = []
    results = batch.run(table, tmp / "out", client=client, outputs=OUTPUTS,
                        progress=lambda done, total, row: seen.append((done, total, row["name"])))
    return tmp, table, results, seen


def _single(tmp: Path, name, method, variant, sets, capsys):
    """`nurbsfold tripod` for one row: (exit code, stderr, output folder)."""
    out = tmp / "single" / name
    argv = ["tripod", "--method", method, "--variant", variant, "-o", str(out), "--outputs", OUTPUTS, "-q",
            *_tripod_args(sets)]
    capsys.readouterr()
    code = main(argv)
    return code, capsys.readouterr().err, out


def test_every_row_once_on_both_workers(run):
    tmp, _, results, seen = run
    assert list(results["name"]) == [v[0] for v in VARIANTS]         # in table order
    assert sorted(n for *_, n in seen) == sorted(v[0] for v in VARIANTS)
    assert [d for d, _, _ in seen] == list(range(1, len(VARIANTS) + 1)) and {t for _, t, _ in seen} == {len(VARIANTS)}
    ok = results[results["status"] == "ok"]
    assert set(results.loc[results["status"] != "ok", "name"]) == REFUSED
    assert ok["worker"].nunique() == 2                               # the work was spread
    assert not results["resumed"].any()
    for _, row in ok.iterrows():                                     # parameters as in the report
        report = json.loads((tmp / "out" / row["name"] / f"tripod-{row['method']}-{row['variant']}.json").read_text())
        for key, value in report["parameters"].items():
            if key in results.columns:
                assert row[key] == value, (row["name"], key)
        figures = ("isometry", "planarity") if row["method"] == "a" else FIGURES
        assert max(row[f] for f in figures) < 1e-9, row["name"]
        assert row["flat_width_mm"] > 0 and row["build_s"] > 0 and row["export_s"] > 0


def test_results_files_are_the_returned_table(run):
    tmp, _, results, _ = run
    csv = pd.read_csv(tmp / "out" / "results.csv", keep_default_na=False, na_values=[""])
    parquet = pd.read_parquet(tmp / "out" / "results.parquet")
    pd.testing.assert_frame_equal(parquet, results)
    assert list(csv.columns) == list(results.columns)
    for column in ("status", "files", "hash"):
        assert list(csv[column].fillna("")) == list(results[column].fillna(""))
    for column in FIGURES + ("flat_width_mm", "size_mm"):
        assert all(a == b or (math.isnan(a) and math.isnan(b))
                   for a, b in zip(csv[column], results[column]))     # CSV keeps every digit


@pytest.mark.parametrize("name", COMPARED + tuple(sorted(REFUSED)))
def test_row_equals_single_build(run, name, capsys):
    tmp, _, results, _ = run
    _, method, variant, sets = next(v for v in VARIANTS if v[0] == name)
    row = results.set_index("name").loc[name]
    code, err, single = _single(tmp, name, method, variant, sets, capsys)
    if name in REFUSED:
        assert code == 2 and err == f"nurbsfold: error: {row['status']}\n"
        assert not (tmp / "out" / name).exists()
        return
    assert code == 0 and row["status"] == "ok"
    stem = f"tripod-{method}-{variant}"
    report = json.loads((single / f"{stem}.json").read_text())
    for f in FIGURES:
        assert row[f] == report["metrics"][f], f
    assert [row["flat_width_mm"], row["flat_height_mm"]] == report["flat_size_mm"]
    assert row["size_mm"] == report["model"]["size_mm"]
    files = row["files"].split(";")
    assert files == [f"{name}/{stem}{s}" for s in (".dxf", ".svg", ".json")]
    for suffix in (".dxf", ".svg"):                                    # byte for byte
        assert (tmp / "out" / name / f"{stem}{suffix}").read_bytes() == (single / f"{stem}{suffix}").read_bytes()
    batch_report = json.loads((tmp / "out" / name / f"{stem}.json").read_text())
    assert set(batch_report["timings_s"]) == set(report["timings_s"])
    for r in (batch_report, report):
        del r["timings_s"]
    assert batch_report == report


def test_second_run_resumes_and_rebuilds_only_what_changed(run, client):
    tmp, table, first, _ = run
    out = tmp / "out"
    stamp = {p: p.stat().st_mtime_ns for p in out.rglob("tripod-*")}
    again = batch.run(table, out, client=client, outputs=OUTPUTS)
    ok = again["status"] == "ok"
    assert again.loc[ok, "resumed"].all() and not again.loc[~ok, "resumed"].any()
    assert list(again["status"]) == list(first["status"])
    assert {p: p.stat().st_mtime_ns for p in out.rglob("tripod-*")} == stamp   # nothing rewritten
    changed = [(n, m, v, {**s, "height": 52}) if n == "b-low" else (n, m, v, s) for n, m, v, s in VARIANTS]
    third = batch.run(_write_table(tmp / "changed.csv", changed), out, client=client, outputs=OUTPUTS)
    rebuilt = third.loc[third["status"] == "ok"].set_index("name")["resumed"]
    assert not rebuilt["b-low"] and rebuilt.drop("b-low").all()
    assert third.set_index("name").loc["b-low", "height"] == 52
    low = first.set_index("name").loc["b-low"]
    assert third.set_index("name").loc["b-low", "flat_width_mm"] != low["flat_width_mm"]


def test_interrupt_writes_the_finished_rows(client, tmp_path):
    table = [{"name": "first", "variant": "basic", "leg_angle": 95},
             {"name": "second", "variant": "basic", "truncation": 100}]

    def stop(done, total, row):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        batch.run(table, tmp_path, client=client, outputs="json", progress=stop)
    written = pd.read_csv(tmp_path / "results.csv")
    assert len(written) == 1 and written["name"][0] in ("first", "second")
    assert written["status"][0].startswith("tripod")


# ------------------------------------------------------------------- bad input, no cluster
BAD_TABLES = [
    ("name,heigth\nx,50\n", "table column 'heigth': unknown"),
    ("name,height\nx,50\ny,abc\n", "table row 2, column height: 'abc' is not a number"),
    ("name,height\nx,50\ny,inf\n", "table row 2, column height: 'inf' is not a finite number"),
    ("name,height\nx,50\ny,55\nx,60\n", "table row 3, column name: 'x' is also the name of row 1"),
    ("height\n50\n60\n50\n", "table row 3, column name: 'tripod-b-straight-height50' is also the name of row 1"),
    ("name,method,reach\nx,b,0.5\n", "table row 1, column reach: not a parameter of method b"),
    ("name,method\nx,b\ny,d\n", "table row 2, column method: 'd' must be one of a, b, c"),
    ("name,variant\nx,wavy\n", "table row 1, column variant: 'wavy' must be one of basic, plane, straight"),
    ("name,resolution\nx,8\n", "table row 1, column resolution: applies to method a only"),
    ("name,method,resolution\nx,a,2.5\n", "table row 1, column resolution: '2.5' is not a whole number"),
    ("name,thickness\nx,-1\n", "table row 1, column thickness: must be a positive number of mm"),
    ("name,height\n../up,50\n", "table row 1, column name: '../up' is not a usable folder name"),
    ("name,height\n", "table: no rows"),
]


@pytest.mark.parametrize("text,message", BAD_TABLES)
def test_bad_table_is_one_line_exit_2_and_builds_nothing(tmp_path, capsys, text, message):
    table = tmp_path / "bad.csv"
    table.write_text(text)
    out = tmp_path / "out"
    assert main(["batch", str(table), "-o", str(out), "-q"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert captured.err.startswith(f"nurbsfold: error: {message}")
    assert not out.exists()


def test_unwritable_folder_and_bad_options(tmp_path, capsys):
    table = tmp_path / "ok.csv"
    table.write_text("name,height\nx,50\n")
    blocker = tmp_path / "file"
    blocker.write_text("")
    cases = [(["batch", str(table), "-o", str(blocker)], "output folder"),
             (["batch", str(table), "-o", str(blocker / "sub")], "output folder"),
             (["batch", "-o", str(tmp_path / "o"), "--grid", "height=80:40:10"], "needs STEP > 0 and STOP >= START"),
             (["batch", "-o", str(tmp_path / "o"), "--grid", "height"], "expected NAME=START:STOP:STEP"),
             (["batch", str(table), "-o", str(tmp_path / "o"), "--grid", "height=1,2"], "either a TABLE"),
             (["batch", str(tmp_path / "none.csv"), "-o", str(tmp_path / "o")], "no such file"),
             (["batch", str(table), "-o", str(tmp_path / "o"), "--outputs", "dxf,stl"], "unknown kind 'stl'"),
             (["batch", str(table), "-o", str(tmp_path / "o"), "--workers", "0"], "must be 1 or more")]
    for argv, message in cases:
        try:
            code = main(argv)
        except SystemExit as exc:             # argparse's usage errors
            code = exc.code
        err = capsys.readouterr().err
        assert code == 2 and message in err and err.count("\n") == 1, (argv, err)
    assert not (tmp_path / "o").exists()


def test_grid_sweeps_every_combination_with_clean_values():
    frame = grid_table(["tilt=0:0.3:0.1", "method=b,c"])
    assert list(frame["tilt"]) == ["0", "0", "0.1", "0.1", "0.2", "0.2", "0.3", "0.3"]
    assert list(frame["method"]) == ["b", "c"] * 4
    rows = table_rows(frame)
    assert [r.variant.overrides["tilt"] for r in rows] == [0, 0, 0.1, 0.1, 0.2, 0.2, 0.3, 0.3]
    assert rows[3].name == "tripod-c-basic-tilt0.1"
    with pytest.raises(InputError, match="swept twice"):
        grid_table(["tilt=1,2", "tilt=3"])


def test_parquet_table_reads_as_the_csv(tmp_path):
    csv = _write_table(tmp_path / "t.csv", VARIANTS)
    frame = pd.read_csv(csv)                       # numbers as numbers, empty cells as NaN
    frame.to_parquet(tmp_path / "t.parquet")
    a, b = table_rows(csv), table_rows(tmp_path / "t.parquet")
    assert [(r.name, r.variant) for r in a] == [(r.name, r.variant) for r in b]
    keys = {r.key(("dxf",)) for r in a}
    assert len(keys) == len(a)                     # every row hashes differently
    assert a[0].key(("dxf",)) != a[0].key(("dxf", "svg"))
