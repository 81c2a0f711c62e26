"""What the commands of the ``nurbsfold`` command line share: progress display, argument types,
the parser class, the summary line."""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
from pathlib import Path

from .._words import count as counted
from ..errors import InputError
from ..sheet.thickness import RULE

class Progress:
    """A one-line progress display on stderr: ``[k/n] step (elapsed)``."""

    def __init__(self, total: int, quiet: bool = False):
        self.total, self.count, self.quiet = total, 0, quiet
        self.start = time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.before = None            # called before each step (e.g. to end a solver's line)

    def __call__(self, label: str):
        if self.before:
            self.before()
        self.count += 1
        if self.quiet:
            return
        line = f"[{self.count}/{self.total}] {label} ({time.perf_counter() - self.start:.1f} s)"
        if self.tty:
            sys.stderr.write("\r\033[K" + line)
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def done(self):
        if not self.quiet and self.tty:
            sys.stderr.write("\n")


def plane(text: str, index: int):
    parts = text.replace(" ", "").split(",")
    try:
        values = [float(x) for x in parts]
    except ValueError:
        values = []
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise InputError(f"--plane #{index + 1} {text!r}: expected six numbers OX,OY,OZ,NX,NY,NZ")
    if not any(values[3:]):
        raise InputError(f"--plane #{index + 1} {text!r}: the normal NX,NY,NZ is zero")
    return values[:3], values[3:]


def number(kind, accept, rule: str):
    """An argparse type: ``kind(text)`` that ``accept`` takes, else the ``rule`` it breaks."""
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {'a whole number' if kind is int else 'a number'}: {text!r}") from None
        if not (math.isfinite(value) and accept(value)):
            raise argparse.ArgumentTypeError(f"must be {rule}, got {text!r}")
        return value
    return parse


thickness = number(float, lambda v: v != 0, RULE)              # the rule of sheet.thickness


def offset_fraction(text: str) -> float:
    """An argparse type: ``inner`` / ``mid`` / ``outer`` or a fraction K in [0, 1]
    (:func:`nurbsfold.sheet.offset.parse_fraction`)."""
    from ..errors import InputError
    from ..sheet.offset import parse_fraction

    try:
        return parse_fraction(text)
    except InputError:
        raise argparse.ArgumentTypeError(f"expected inner, mid, outer or a fraction K in [0, 1], got {text!r}") from None

count = number(int, lambda v: v >= 2, "2 or more")
distance = number(float, lambda v: v >= 0, "a distance >= 0 mm")
iterations = number(int, lambda v: v >= 1, "1 or more")
tolerance = number(float, lambda v: 0 < v < 1, "a number in (0, 1)")


def add_solver_options(p, tol_default: str) -> None:
    """``--solver``, ``--max-iter`` and ``--tol`` of a method (a) command."""
    p.add_argument("--solver", choices=["newton", "relax"], default="newton",
                   help="method a: newton (sparse Levenberg-Marquardt, default) or relax "
                        "(Kangaroo-style dynamic relaxation)")
    p.add_argument("--max-iter", type=iterations, default=None, metavar="N",
                   help="method a: the equalize step's budget (default 100 newton iterations, 20000 relax "
                        "sweeps); relax stopped by it writes its best state with a warning")
    p.add_argument("--tol", type=tolerance, default=None, metavar="TOL",
                   help=f"method a: largest relative residual to reach (default {tol_default})")


def unconverged(res) -> str:
    """``", stopped above tol at residual r"`` for a solve that returned without converging."""
    return "" if res.converged else f", stopped above tol at residual {res.history[-1, 0]:.1e}"


def overrides(pairs, parameters_class) -> dict:
    out = {}
    for text in pairs or []:
        name, sep, value = text.partition("=")
        if not sep:
            raise InputError(f"--set {text!r}: expected NAME=VALUE")
        try:
            number = float(value)
        except ValueError:
            raise InputError(f"--set {text!r}: {value!r} is not a number") from None
        out[name.strip()] = number
    parameters_class.with_overrides(out)   # validates names and values
    return out


class SolveProgress:
    """Solver iterations on one line of stderr, with a bar of the residual's way down to ``tol``
    (on a log scale, from the step's first residual):
    ``equalize: [########------------] iteration k, largest residual r (tol t, s s)``.

    On a terminal the line is redrawn at most ten times a second; elsewhere (a log) a line is
    written at most once a second.  Ctrl-C ends the solve with its best state (see
    :func:`~nurbsfold.methods.isometry.enforcement.solve`).

    Examples
    --------
    >>> SolveProgress.bar(1e-3, 1e-3, 1e-10), SolveProgress.bar(1e-3, 1e-6, 1e-10, width=7)
    ('[--------------------]', '[###----]')
    """

    def __init__(self, quiet: bool, tol: float = 1e-10):
        self.quiet, self.tty, self.shown, self.tol = quiet, sys.stderr.isatty(), False, tol
        self.start = time.perf_counter()
        self.first, self.last, self.step = None, -math.inf, None

    @staticmethod
    def bar(first: float, residual: float, tol: float, width: int = 20) -> str:
        span = math.log(first / tol) if first > tol > 0 else 0.0
        done = math.log(first / residual) / span if span > 0 and residual > 0 else (1.0 if residual <= tol else 0.0)
        k = int(round(width * min(max(done, 0.0), 1.0)))
        return "[" + "#" * k + "-" * (width - k) + "]"

    def finish(self):
        """End the solver's line on a terminal (once)."""
        if self.shown and self.tty:
            sys.stderr.write("\n")
        self.shown = False

    def __call__(self, step: str, iteration: int, residual: float):
        if self.quiet:
            return
        if step != self.step or iteration == 0 or self.first is None:
            self.step, self.first = step, residual
        now = time.perf_counter()
        if now - self.last < (0.1 if self.tty else 1.0) and residual > self.tol and iteration > 0:
            return
        self.last, self.shown = now, True
        line = (f"{step}: {self.bar(self.first, residual, self.tol)} iteration {iteration}, largest residual "
                f"{residual:.2e} (tol {self.tol:.0e}, {now - self.start:.1f} s)")
        sys.stderr.write(("\r\033[K" + line) if self.tty else line + "\n")
        sys.stderr.flush()


def summary(report: dict, out_dir) -> None:
    m = report["metrics"]
    s = report.get("solid")
    solid = (f"; {s['thickness_mm']:g} mm sheet: {s['construction']} ({counted(s['solids'], 'part')}), "
             f"{s['volume_mm3']:.6g} mm3" if s else "")
    print(f"{report['name']}: {counted(report['model']['panels'], 'panel')}, {counted(report['model']['creases'], 'crease')}; "
          f"isometry {m['isometry']:.1e}, developability {m['developability']:.1e}, "
          f"G1 {m['g1']:.1e} rad{solid}")
    print(f"wrote {counted(len(report['files']), 'file')} to {out_dir}: {', '.join(report['files'])}")


def _output_list(text: str) -> tuple:
    from ..export.kinds import output_kinds

    try:
        return output_kinds(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("outputs: ")) from None


def add_output_kinds(parser) -> None:
    """``--outputs LIST``: the kinds of output files to write (default all)."""
    from ..export.kinds import OUTPUT_KINDS

    parser.add_argument("--outputs", type=_output_list, default=None, metavar="LIST",
                        help=f"write only these outputs, comma-separated from {','.join(OUTPUT_KINDS)} "
                             "(default all; the metrics are measured in any case)")


def jobs(text: str):
    """An argparse type: 1, 2 or ``auto``, the processes that write the outputs."""
    if text.strip() in ("1", "2"):
        return int(text)
    if text.strip() == "auto":
        return "auto"
    raise argparse.ArgumentTypeError(f"must be 1, 2 or auto, got {text!r}")


def add_jobs(parser) -> None:
    """``--jobs 1|2|auto``: how many processes write the outputs (``write_outputs(jobs=...)``)."""
    parser.add_argument("--jobs", type=jobs, default="auto", metavar="1|2|auto",
                        help="processes writing the outputs: 2 writes the STEP files and the metrics "
                             "in a second process while the first writes the rest; 1 writes them in "
                             "turn (default auto: 2 where the system can fork and a second CPU is idle)")


class Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line and exit code 2, like every other error; a value
    that starts with a minus and a digit (``--plane -5,0,0,1,0,0``) is a value, not an option."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        # argparse's own test takes only single numbers (-5, -.5) for values
        self._negative_number_matcher = re.compile(r"^-\.?\d[\d.,eE+-]*$")

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


_WORDS = {2: "two", 3: "three"}


def numbers(text: str, option: str, counts=(3,), names: str = "X,Y,Z") -> list[float]:
    """Comma-separated finite numbers, as many as one of ``counts``."""
    try:
        values = [float(x) for x in text.replace(" ", "").split(",")]
    except ValueError:
        values = []
    if len(values) not in counts or not all(math.isfinite(v) for v in values):
        want = " or ".join(_WORDS[c] for c in counts)
        raise InputError(f"{option} {text!r}: expected {want} finite numbers {names}")
    return values


def indices(texts) -> list[int]:
    out = []
    for text in texts or []:
        for part in text.replace(" ", "").split(","):
            try:
                out.append(int(part))
            except ValueError:
                raise InputError(f"--anchor {text!r}: expected vertex indices I,J,... (whole numbers "
                                 "counted from 0)") from None
    return out


def add_outputs(p) -> None:
    p.add_argument("--thickness", type=thickness, default=1.0, metavar="T",
                   help="sheet thickness of the STEP solid in mm (default 1.0)")
    add_offset(p)
    p.add_argument("-o", "--output", default="out", metavar="DIR", help="output folder (default: out)")
    p.add_argument("--name", default=None, help="name of the output files (default: the input's stem)")
    add_output_kinds(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress display")

def add_offset(p) -> None:
    """``--offset inner|mid|outer|K``: where the STEP solid lies around the designed surface."""
    p.add_argument("--offset", type=offset_fraction, default=0.5, metavar="inner|mid|outer|K",
                   help="where the sheet lies around the designed surface: between its offsets -K*T and "
                        "(1-K)*T (inner: K=0, the designed surface is the solid's inner face; mid: 0.5, "
                        "the default; outer: 1), mitred at the creases")
    p.add_argument("--neutral", type=offset_fraction, default=None, metavar="inner|mid|outer|K",
                   help="the surface of the sheet the flat pattern develops, K*T above its inner face "
                        "(default: the designed surface); its creases are where the panels' offsets meet")


def output_name(args) -> str:
    name = args.name if args.name is not None else Path(args.input).stem
    if not name or name in (".", "..") or any(c in name for c in "/\\\0"):
        raise InputError(f"--name {name!r}: expected a file name without folders")
    return name
