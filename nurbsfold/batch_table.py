"""The table of a batch: one row per variant of a parametric design, read from CSV or Parquet (or
swept over a grid), every cell checked before anything is built.

Columns (every one optional; an empty cell takes the default):

- ``name``: the row's output folder (default: the design, method, variant and the given values,
  e.g. ``tripod-b-straight-height50``);
- ``design`` (``tripod``), ``method`` (``a``, ``b`` default, ``c``) and ``variant`` (``basic``,
  ``plane``, ``straight``; default the method's own) — the choices of ``nurbsfold tripod``;
- the design's parameters, named as for ``nurbsfold tripod --set NAME=VALUE`` (numbers; a
  parameter of another method than the row's must be empty);
- ``thickness`` (mm, of the STEP solid) and method a's ``resolution``, ``guess`` and ``solver``.

Rows are numbered from 1, the first row below the header.  A malformed table raises one
:class:`~nurbsfold.errors.InputError` naming the row and the column; a well-formed row that the
design refuses (parameters out of range, a variant the method cannot build) is a *refused* row of
the results, not an error of the table.

Examples
--------
>>> rows = table_rows(grid_table(["height=50:60:10", "method=b,c", "variant=basic"]))
>>> [(r.number, r.name) for r in rows]
[(1, 'tripod-b-basic-height50'), (2, 'tripod-c-basic-height50'), (3, 'tripod-b-basic-height60'), (4, 'tripod-c-basic-height60')]
>>> rows[1].variant.method, rows[1].variant.overrides
('c', {'height': 50.0})
>>> import pandas as pd
>>> table_rows(pd.DataFrame({"method": ["b", "c"], "apex_height": ["10", "12"]}))
Traceback (most recent call last):
...
nurbsfold.errors.InputError: table row 2, column apex_height: not a parameter of method c (its parameters: size, height, truncation, radius, leg_angle, tilt, reach)
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, fields
from pathlib import Path

from .export.variant import DEFAULT_VARIANT, DESIGNS, METHODS, SOLVERS, VARIANTS, Variant, parameters_class
from .errors import InputError

#: Columns that are not design parameters.
OPTION_COLUMNS = ("name", "design", "method", "variant", "thickness", "resolution", "guess", "solver")
_METHOD_A_OPTIONS = ("resolution", "guess", "solver")
_NAME = re.compile(r"^[A-Za-z0-9_+=,@%-][A-Za-z0-9_+=,@%.-]{0,119}$")
_RESERVED = {"results.csv", "results.parquet"}
_MAX_GRID = 100_000


def parameter_columns() -> list[str]:
    """The design parameters of every method, in their classes' order (method b's first)."""
    names: list[str] = []
    for method in ("b", "c"):
        names += [f.name for f in fields(parameters_class(method)) if f.name not in names]
    return names


def known_columns() -> list[str]:
    return list(OPTION_COLUMNS) + parameter_columns()


@dataclass
class Row:
    """One checked row: its number in the table (from 1), its output folder name, the variant,
    and the columns it gave (non-empty cells, as parsed)."""

    number: int
    name: str
    variant: Variant
    given: dict

    def parameters(self) -> dict:
        """Every parameter of the row's method: the defaults with the row's values."""
        cls = parameters_class(self.variant.method)
        return {**cls.defaults(self.variant.variant_name).as_dict(), **self.variant.overrides}

    def record(self) -> dict:
        """The row's columns of the results table: what it builds."""
        v = self.variant
        out = {"name": self.name, "design": v.design, "method": v.method, "variant": v.variant_name,
               **self.parameters(), "thickness": v.thickness}
        if v.method == "a":
            from .designs.tripod_isometry import DEFAULT_GUESS, DEFAULT_RESOLUTION

            out.update(resolution=v.resolution or DEFAULT_RESOLUTION,
                       guess=DEFAULT_GUESS if v.guess is None else v.guess, solver=v.solver)
        return out

    def key(self, outputs) -> str:
        """A hash of everything the row's outputs depend on (the resolved parameters, the output
        kinds, the nurbsfold version): equal keys give identical outputs."""
        from . import __version__

        blob = json.dumps({"row": self.record() | {"name": None}, "outputs": list(outputs),
                           "nurbsfold": __version__}, sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:20]


# ------------------------------------------------------------------------------ reading
def read_table(source):
    """The table as a pandas DataFrame: a ``.csv`` file (every cell read as text), a
    ``.parquet``/``.pq`` file, a DataFrame, or a list of dicts (one per row)."""
    import pandas as pd

    if isinstance(source, pd.DataFrame):
        return source
    if isinstance(source, (list, tuple)):
        return pd.DataFrame(list(source))
    path = Path(source)
    if not path.is_file():
        raise InputError(f"table {str(path)!r}: no such file")
    suffix = path.suffix.lower()
    try:
        if suffix in (".parquet", ".pq"):
            return pd.read_parquet(path)
        if suffix in (".csv", ".txt", ""):
            return pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (OSError, ValueError, ImportError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"table {str(path)!r}: cannot be read ({first})") from None
    raise InputError(f"table {str(path)!r}: expected a .csv or .parquet file")


def _empty(value) -> bool:
    if value is None:
        return True
    if isinstance(value, float) and math.isnan(value):
        return True
    return isinstance(value, str) and not value.strip()


def _cell_error(number: int, column: str, message: str) -> InputError:
    return InputError(f"table row {number}, column {column}: {message}")


def _number(value, number: int, column: str, kind=float) -> float:
    if isinstance(value, bool):
        raise _cell_error(number, column, f"{value!r} is not a number")
    try:
        parsed = float(value.strip()) if isinstance(value, str) else float(value)
    except (TypeError, ValueError):
        raise _cell_error(number, column, f"{value!r} is not a number") from None
    if not math.isfinite(parsed):
        raise _cell_error(number, column, f"{value!r} is not a finite number")
    if kind is int:
        if parsed != int(parsed):
            raise _cell_error(number, column, f"{value!r} is not a whole number")
        return int(parsed)
    return parsed


def _choice(value, number: int, column: str, choices) -> str:
    text = str(value).strip()
    if text not in choices:
        raise _cell_error(number, column, f"{text!r} must be one of {', '.join(choices)}")
    return text


def _option(column: str, value, number: int):
    if column == "design":
        return _choice(value, number, column, DESIGNS)
    if column == "method":
        return _choice(value, number, column, METHODS)
    if column == "variant":
        return _choice(value, number, column, VARIANTS)
    if column == "solver":
        return _choice(value, number, column, SOLVERS)
    if column == "resolution":
        out = _number(value, number, column, int)
        if out < 2:
            raise _cell_error(number, column, f"must be 2 or more, got {value!r}")
        return out
    out = _number(value, number, column)
    if column == "thickness" and out <= 0:
        raise _cell_error(number, column, f"must be a positive number of mm, got {value!r}")
    if column == "guess" and out < 0:
        raise _cell_error(number, column, f"must be a distance >= 0 mm, got {value!r}")
    return out


def _format(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _row(number: int, cells: dict) -> Row:
    given = {}
    for column, value in cells.items():
        if column == "name" or _empty(value):
            continue
        given[column] = _option(column, value, number) if column in OPTION_COLUMNS else None
    method = given.get("method", "b")
    own = [f.name for f in fields(parameters_class(method))]
    for column in cells:
        if column in OPTION_COLUMNS or column not in given:
            continue
        if column not in own:
            raise _cell_error(number, column, f"not a parameter of method {method} "
                                              f"(its parameters: {', '.join(own)})")
        given[column] = _number(cells[column], number, column)
    if method != "a":
        for column in _METHOD_A_OPTIONS:
            if column in given:
                raise _cell_error(number, column, f"applies to method a only (this row is method {method})")
    variant = Variant(method=method, variant=given.get("variant"), design=given.get("design", "tripod"),
                      overrides={k: v for k, v in given.items() if k in own},
                      thickness=given.get("thickness", 1.0), resolution=given.get("resolution"),
                      guess=given.get("guess"), solver=given.get("solver", "newton"))
    name = cells.get("name")
    if _empty(name):
        shown = [k for k in given if k not in ("design", "method", "variant")]
        name = variant.name + "".join(f"-{k}{_format(given[k])}" for k in shown)
    else:
        name = str(name).strip()
    if not _NAME.match(name) or name in _RESERVED:
        raise _cell_error(number, "name", f"{name!r} is not a usable folder name (letters, digits and "
                                          "_+=,@%.- only, not starting with a dot, at most 120 characters)")
    return Row(number, name, variant, given)


def table_rows(table) -> list[Row]:
    """Check every cell of ``table`` (a path or anything :func:`read_table` takes); return its rows.

    Raises
    ------
    InputError
        For an unknown column, a cell that does not parse, a parameter of another method, or two
        rows with the same name: the message names the row and the column.
    """
    frame = read_table(table)
    known = known_columns()
    columns = [str(c).strip() for c in frame.columns]
    for column in columns:
        if column not in known:
            raise InputError(f"table column {column!r}: unknown (known: {', '.join(known)})")
    if len(set(columns)) != len(columns):
        dup = next(c for c in columns if columns.count(c) > 1)
        raise InputError(f"table column {dup!r}: given twice")
    if not len(frame):
        raise InputError("table: no rows")
    rows, seen = [], {}
    for number, values in enumerate(frame.itertuples(index=False, name=None), start=1):
        row = _row(number, dict(zip(columns, values)))
        if row.name in seen:
            raise _cell_error(number, "name", f"{row.name!r} is also the name of row {seen[row.name]} "
                                              "(names must be unique: give a name column)")
        seen[row.name] = number
        rows.append(row)
    return rows


# --------------------------------------------------------------------------------- grid
def _grid_values(spec: str) -> tuple[str, list[str]]:
    name, sep, values = spec.partition("=")
    name = name.strip()
    if not sep or not name or not values.strip():
        raise InputError(f"--grid {spec!r}: expected NAME=START:STOP:STEP or NAME=V1,V2,...")
    if ":" not in values:
        return name, [v.strip() for v in values.split(",")]
    parts = values.split(":")
    try:
        start, stop, step = (float(p) for p in parts) if len(parts) == 3 else (None,) * 3
    except ValueError:
        start = None
    if start is None or not all(math.isfinite(x) for x in (start, stop, step)):
        raise InputError(f"--grid {spec!r}: expected three numbers START:STOP:STEP")
    if step <= 0 or stop < start:
        raise InputError(f"--grid {spec!r}: needs STEP > 0 and STOP >= START")
    count = math.floor((stop - start) / step + 1e-9) + 1
    if count > _MAX_GRID:
        raise InputError(f"--grid {spec!r}: {count} values, more than {_MAX_GRID}")
    return name, [_format(float(f"{start + i * step:.12g}")) for i in range(count)]


def grid_table(specs):
    """The table of every combination of the ``specs`` (``NAME=START:STOP:STEP``, STOP included,
    or ``NAME=V1,V2,...``), the last one varying fastest, as a DataFrame of text cells."""
    import pandas as pd

    axes = [_grid_values(s) for s in specs]
    names = [n for n, _ in axes]
    if len(set(names)) != len(names):
        raise InputError(f"--grid: {next(n for n in names if names.count(n) > 1)!r} is swept twice")
    combos = list(itertools.product(*[v for _, v in axes]))
    if len(combos) > _MAX_GRID:
        raise InputError(f"--grid: {len(combos)} combinations, more than {_MAX_GRID}")
    return pd.DataFrame(combos, columns=names, dtype=str)
