"""Many variants at once: every row of a table built and exported on a Dask cluster, with a table
of results.

:func:`run` checks the whole table first (:mod:`nurbsfold.batch_table`), then sends one task per
row to the cluster's workers — a :class:`distributed.LocalCluster` of worker processes by default,
or any Dask cluster's client — where each row is built and exported exactly as ``nurbsfold
tripod`` does it (:func:`nurbsfold.export.variant.build_variant`) into ``OUT/<name>/``.  Workers
are long-lived processes, so after their first variant a variant costs its build and export only.

A row the design refuses, or whose build fails, gets that error as its ``status``; the others go
on.  The results — one row per variant: the row's parameters, ``status``, the accuracy figures of
``metrics()`` (relative to the model size, angles in radians), the flat pattern's size, the
folded size, build, export and wall times, the files written — go to ``OUT/results.csv`` and
``OUT/results.parquet``, also when the run is interrupted (then with the rows finished so far).

**Resuming**: each built row leaves ``OUT/<name>/.nurbsfold-batch.json`` with the hash of its
parameters (:meth:`~nurbsfold.batch_table.Row.key`); a later run reuses the row (``resumed``
is true) when the hash is unchanged and all its files exist, and rebuilds it otherwise.

Examples
--------
>>> import tempfile
>>> from distributed import Client, LocalCluster
>>> table = [{"name": "low", "variant": "basic", "height": 50},
...          {"name": "steep", "variant": "basic", "leg_angle": 95}]
>>> with tempfile.TemporaryDirectory() as out, LocalCluster(n_workers=1, processes=False,
...         dashboard_address=None) as cluster, Client(cluster) as client:
...     results = run(table, out, client=client, outputs="dxf")
>>> results[["name", "status", "method", "variant", "height"]].values.tolist()
[['low', 'ok', 'b', 'basic', 50.0], ['steep', 'tripod parameter leg_angle: must be in (0, 90] deg, got 95.0', 'b', 'basic', 60.0]]
>>> bool(results.loc[0, "isometry"] < 1e-10), results.loc[0, "files"]
(True, 'low/tripod-b-basic.dxf')
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import socket
import time
from dataclasses import fields
from pathlib import Path

from .batch_table import OPTION_COLUMNS, Row, parameter_columns, table_rows
from .errors import InputError, NurbsfoldError

#: The status of a variant that was built (otherwise its one-line error).
STATUS_OK = "ok"
MARKER = ".nurbsfold-batch.json"
RESULTS = ("results.csv", "results.parquet")
_TAIL = ("flat_width_mm", "flat_height_mm", "size_mm", "build_s", "export_s", "wall_s", "files", "worker",
         "hash", "resumed")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _figures(report: dict) -> dict:
    m = {k: v for k, v in report["metrics"].items() if isinstance(v, (int, float))}
    width, height = report["flat_size_mm"]
    size = report.get("model", report.get("mesh", {})).get("size_mm")
    timings = report["timings_s"]
    return {**m, "flat_width_mm": width, "flat_height_mm": height, "size_mm": size,
            "build_s": timings.get("build"),
            "export_s": sum(v for k, v in timings.items() if k != "build")}


def build_row(row: Row, out: str, outputs: tuple) -> dict:
    """Build and export one row into ``out/<name>/`` (on a worker); return its results row.
    Never raises for the variant's own errors: they become the row's ``status``."""
    from .export.variant import build_variant
    from .export.bundle import write_report

    t0 = time.perf_counter()
    folder = Path(out) / row.name
    result = {**row.record(), "status": STATUS_OK}
    try:
        built = build_variant(row.variant, folder, outputs=outputs)
    except NurbsfoldError as exc:
        result["status"] = _one_line(exc)
    except Exception as exc:       # a bug, not a refusal: the row says so and the others go on
        result["status"] = _one_line(f"failed: {type(exc).__name__}: {exc}")
    else:
        result.update(_figures(built.report))
        result["files"] = ";".join(f"{row.name}/{f}" for f in built.report["files"])
    result.update(wall_s=time.perf_counter() - t0, worker=f"{socket.gethostname()}:{os.getpid()}",
                  hash=row.key(outputs), resumed=False)
    marker = folder / MARKER
    if result["status"] == STATUS_OK:
        write_report(result, marker)
    else:
        with contextlib.suppress(OSError):
            marker.unlink()        # an older build of this name is no longer this row's
    return result


def resumed_row(row: Row, out: Path, outputs: tuple) -> dict | None:
    """The results row of an earlier run of ``row`` when its hash is unchanged and its files
    exist, else ``None``."""
    try:
        old = json.loads((out / row.name / MARKER).read_text())
    except (OSError, ValueError):
        return None
    if old.get("hash") != row.key(outputs) or old.get("status") != STATUS_OK:
        return None
    if not all((out / f).is_file() for f in str(old.get("files", "")).split(";") if f):
        return None
    return {**old, "resumed": True}


def check_output_folder(out) -> Path:
    """Create ``out`` if needed and make sure files can be written in it (:class:`InputError`)."""
    import tempfile

    path = Path(out)
    try:
        if path.exists() and not path.is_dir():
            raise InputError(f"output folder {str(path)!r}: is a file, not a folder")
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".nurbsfold-probe-"):
            pass
    except OSError as exc:
        raise InputError(f"output folder {str(path)!r}: cannot write there ({exc.strerror or exc})") from None
    return path


def results_frame(results: list[dict]):
    """The results as a DataFrame: name, status, what was built (design, method, variant, the
    parameters, the options), then the figures, times and files."""
    import pandas as pd

    from .sheet.metrics import Metrics

    frame = pd.DataFrame(results)
    if frame.empty:
        return frame
    head = ["name", "status", "design", "method", "variant", *parameter_columns(), *OPTION_COLUMNS]
    figures = [f.name for f in fields(Metrics)]
    order = list(dict.fromkeys(head + figures + sorted(frame.columns) + list(_TAIL)))
    middle = [c for c in order if c in frame.columns and c not in _TAIL]
    return frame[middle + [c for c in _TAIL if c in frame.columns]]


def write_results(frame, out: Path) -> None:
    """``out/results.csv`` and ``out/results.parquet``, each written atomically."""
    from .atomic import atomic_write

    with atomic_write(out / RESULTS[0]) as fh:
        frame.to_csv(fh, index=False)
    with atomic_write(out / RESULTS[1], "wb") as fh:
        frame.to_parquet(fh, index=False)


def _warm_up() -> int:
    """Import what a variant needs, once per worker process."""
    import nurbsfold.designs.tripod  # noqa: F401
    import nurbsfold.designs.tripod_mirror  # noqa: F401
    import nurbsfold.export.variant  # noqa: F401
    return os.getpid()


@contextlib.contextmanager
def _client(client, workers: int | None, scheduler: str | None):
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            remote = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"--scheduler {scheduler!r}: cannot connect ({_one_line(exc)})") from None
        with remote:
            yield remote
        return
    n = workers or os.cpu_count() or 1
    with _sigint_ignored():         # inherited by the worker processes: Ctrl-C is for this one
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    with cluster, Client(cluster) as local:
        yield local


@contextlib.contextmanager
def _sigint_ignored():
    """Ignore SIGINT while worker processes start, so that they inherit the disposition: a Ctrl-C
    in the terminal (sent to every process of the foreground group) then interrupts the client
    only, which cancels the tasks, writes the finished rows and closes the cluster."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run(table, out, client=None, *, workers: int | None = None, scheduler: str | None = None,
        outputs=None, progress=None, resume: bool = True):
    """Build every row of ``table`` on a Dask cluster and write its outputs into ``out/<name>/``;
    return the results table (a pandas DataFrame, also written to ``out/results.csv`` and
    ``out/results.parquet``).

    Parameters
    ----------
    table:
        A CSV or Parquet path, a DataFrame or a list of dicts (see :mod:`nurbsfold.batch_table`).
    out:
        The output folder (created).
    client:
        A :class:`distributed.Client` to run on; by default a ``LocalCluster`` of ``workers``
        processes (default: the number of cores), or the cluster at the ``scheduler`` address.
    outputs:
        The kinds of files per variant (:func:`nurbsfold.export.bundle.output_kinds`; default all).
    progress:
        ``progress(done, total, result)`` after each row (``result`` is its results row).
    resume:
        Reuse rows built by an earlier run with the same parameters (``False``: rebuild all).

    Raises
    ------
    InputError
        For a malformed table or an unwritable folder, before anything is built.
    KeyboardInterrupt
        After writing the results of the rows finished so far.
    """
    from .export.bundle import output_kinds

    rows = table_rows(table)
    kinds = output_kinds(outputs)
    out = check_output_folder(out)
    results: dict[int, dict] = {}
    todo = []
    for row in rows:
        old = resumed_row(row, out, kinds) if resume else None
        if old is None:
            todo.append(row)
        else:
            results[row.number] = old
    done = len(results)
    if progress:
        for row in rows:
            if row.number in results:
                progress(done, len(rows), results[row.number])
    try:
        if todo:
            with _client(client, workers, scheduler) as c:
                done = _run_rows(c, todo, out, kinds, results, done, len(rows), progress)
    finally:
        frame = results_frame([results[r.number] for r in rows if r.number in results])
        if len(frame):
            write_results(frame, out)
    return frame


def _run_rows(client, todo, out, kinds, results, done, total, progress) -> int:
    from distributed import as_completed

    client.run(_warm_up)
    futures = {client.submit(build_row, row, str(out), kinds, pure=False): row for row in todo}
    try:
        for future in as_completed(futures):
            row = futures[future]
            try:
                result = future.result()
            except Exception as exc:       # the worker died or the task could not run
                result = {**row.record(), "status": _one_line(f"failed: {type(exc).__name__}: {exc}"),
                          "hash": row.key(kinds), "resumed": False}
            results[row.number] = result
            done += 1
            if progress:
                progress(done, total, result)
    except BaseException:
        client.cancel(list(futures))
        raise
    return done
