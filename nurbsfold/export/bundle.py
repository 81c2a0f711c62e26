"""All outputs of one model in one go: STEP solid and surface, DXF, SVG, FOLD, PNG and a JSON
report, staged and moved into the output folder only when every file was written.

One pipeline for every model: :func:`write_outputs` asks the model only what the model protocol
(:class:`~nurbsfold.sheet.protocol.SheetModel`) defines, so a smooth
:class:`~nurbsfold.sheet.model.FoldedModel` (methods (b), (c)) and a mesh
:class:`~nurbsfold.meshes.model.MeshModel` (method (a)) go through the same writers."""

from __future__ import annotations

import contextlib
import json
import platform
import time
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InputError
from ..atomic import atomic_bundle, atomic_write
from ..collector import paused
from .dxf import write_dxf
from .fold import write_fold
from .halves import ForkedHalf, resolve_jobs
from .origami_svg import write_origami_svg
from .preview import write_preview
from .shop import ShopOptions, shop_report
from ..sheet.offset import SheetOffset, crease_shifts
from ..sheet.thickness import check_thickness
from .kinds import OUTPUT_KINDS, OUTPUTS, output_kinds, output_steps  # noqa: F401 (re-exported)
from .svg import write_svg

#: How many steps :func:`write_outputs` reports to its ``progress`` callback (every output).
STEPS = 9
_REPORT_KEYS = {"name", "method", "nurbsfold", "python", "parameters", "metrics", "solid", "model", "mesh",
                "timings_s", "files", "flat_size_mm", "shop", "pattern_reference"}
#: The back-side file written when the tooling asks for one (:mod:`nurbsfold.export.tooling`).
BACK_SIDE = "-back.dxf"


def flat_size(pattern) -> list[float]:
    """Width and height of the flat pattern's bounding box, mm."""
    x0, y0, x1, y1 = pattern.bounds()
    return [x1 - x0, y1 - y0]


def report_header(name: str, method: str, parameters: dict | None) -> dict:
    """The first entries of every JSON report: name, method, versions, parameters."""
    return {"name": name, "method": method, "nurbsfold": __version__,
            "python": platform.python_version(), "parameters": parameters or {}}


def timed_steps(timings: dict, progress=None):
    """A ``step(label, fn)`` that calls ``progress(label)``, runs ``fn()``, stores its wall time
    in ``timings[label]`` (seconds) and returns its result."""
    def step(label, fn):
        if progress:
            progress(label)
        t0 = time.perf_counter()
        out = fn()
        timings[label] = time.perf_counter() - t0
        return out

    return step


def write_outputs(model, out_dir, name: str, *, thickness: float = 1.0, fuse: bool = False, method: str = "",
                  parameters: dict | None = None, timings: dict | None = None,
                  progress=None, extra_report: dict | None = None, outputs=None,
                  shop: ShopOptions | None = None, offset="mid", neutral=None, jobs=1) -> dict:
    """Write every output of ``model`` into ``out_dir`` as ``name.*``; return the JSON report.

    ``model`` is any :class:`~nurbsfold.sheet.protocol.SheetModel`: a
    :class:`~nurbsfold.sheet.model.FoldedModel` or a :class:`~nurbsfold.meshes.model.MeshModel`
    (which needs its planar twin, ``mesh.vertices2d``, and takes no ``fuse``).  The files are
    ``name`` + each suffix of :data:`OUTPUTS`; ``thickness`` (mm, non-zero; negative: on the
    sheet's other side) is the STEP solid's, placed by ``offset`` (``inner`` / ``mid`` / ``outer`` /
    a fraction K: between the offsets −K·T and (1 − K)·T of the designed surface, mitred at the
    creases; the report's ``solid`` entry says where, and how far each crease moves on the faces).
    ``neutral`` (the same kinds of value; ``None``: the designed surface) is the surface of the
    sheet the flat pattern develops, its creases where the neighbouring panels' offsets meet
    (:class:`~nurbsfold.sheet.reference.ReferencePattern`; the report's ``pattern_reference``).  ``progress(step_name)`` is called before each of
    the :data:`STEPS` steps (the CLI prints it); ``timings`` (seconds) is extended by them.
    ``extra_report`` is merged into the report's top level (e.g. a construction's figures or
    solver histories); its keys must not be the report's own (:class:`InputError`).  Files appear
    in ``out_dir`` only if all of them were written; a failure leaves the folder as it was.  The
    DXF, SVG and FOLD files are byte-identical for the same model (the DXF is written with fixed
    metadata); the STEP files differ only in their time stamps.  ``outputs`` limits the files to
    some kinds of :data:`OUTPUT_KINDS` (:func:`output_kinds`; default all, :func:`output_steps`
    counts the steps); the report, with the metrics and the flat pattern's size
    (``flat_size_mm``), is returned in any case.

    ``shop`` (:class:`~nurbsfold.export.shop.ShopOptions`) sets the profile, curve mode, DXF
    version and crease tooling of the DXF and SVG; with a back-side tooling it also writes
    ``name-back.dxf``.  The report's ``shop`` entry measures the pattern for a quote
    (:func:`~nurbsfold.export.shop.shop_report`).

    ``jobs`` 2 (or ``"auto"`` where a second CPU is idle) writes the OpenCascade half — the shell, both STEP files and the
    developability (the figure of the metrics that OCCT measures) — in a forked second process
    while this one writes and measures the rest
    (:mod:`nurbsfold.export.halves`; where no fork is possible, or this process has loaded
    OpenCascade already, it runs as ``jobs`` 1 does).  The files and the report are the same;
    ``timings_s`` gives each step's wall time in its own process (the metrics: both parts), and
    the model's faces, shell and solid are then cached in the child only.  The cyclic garbage
    collector is paused while the files are written (:func:`nurbsfold.collector.paused`).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve, mirror_fold, write_outputs
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    >>> wall = mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])
    >>> with tempfile.TemporaryDirectory() as out:
    ...     report = write_outputs(wall, out, "wall", thickness=1.0)
    ...     files = sorted(os.listdir(out))
    >>> files
    ['wall-surface.step', 'wall.dxf', 'wall.fold', 'wall.json', 'wall.png', 'wall.step', 'wall.svg']
    >>> report["model"]["creases"], report["solid"]["solids"], report["metrics"]["isometry"] < 1e-10
    (1, 2, True)

    The tripod of method (a), a mesh model, through the same writers:

    >>> from nurbsfold import build_isometry_tripod
    >>> mm = build_isometry_tripod("plane", resolution=4).mesh_model
    >>> with tempfile.TemporaryDirectory() as out:
    ...     report = write_outputs(mm, out, "tripod-a-plane", method="a")
    ...     files = sorted(os.listdir(out))
    >>> files
    ['tripod-a-plane-surface.step', 'tripod-a-plane.dxf', 'tripod-a-plane.fold', 'tripod-a-plane.json', 'tripod-a-plane.png', 'tripod-a-plane.step', 'tripod-a-plane.svg']
    >>> report["mesh"]["creases"], report["solid"]["construction"], report["metrics"]["isometry"] < 1e-10
    (9, 'per-face prisms', True)
    """
    check_thickness(thickness)
    sheet = SheetOffset(thickness, offset, neutral)
    extra = dict(extra_report or {})
    clash = sorted(set(extra) & _REPORT_KEYS)
    if clash:
        raise InputError(f"extra_report: the keys {clash} are the report's own")
    jobs = resolve_jobs(jobs)
    timings = dict(timings or {})
    report = report_header(name, method, parameters)
    step = timed_steps(timings, progress)
    kinds = output_kinds(outputs)
    with paused(), atomic_bundle(out_dir) as stage:
        occt = _OcctHalf(model, stage, name, kinds, sheet, fuse=fuse, offset=offset)
        with (ForkedHalf(occt.child, progress) if jobs == 2 else contextlib.nullcontext()) as half:
            if half is None:
                report.update(occt.files(step))
            else:
                step = _polling(step, half)
            if sheet.reference and getattr(model, "exact", False):
                from ..sheet.reference import ReferencePattern

                reference = ReferencePattern(model, sheet.reference)
                pattern = step("flat pattern", lambda: model.flat_pattern(reference=reference))
                report["pattern_reference"] = reference.report()
            else:
                pattern = step("flat pattern", model.flat_pattern)
            options = shop or ShopOptions()
            tooled = options.tooled(pattern)
            files = [f"{name}{OUTPUT_KINDS[k]}" for k in kinds]
            if "dxf" in kinds:
                step("dxf", lambda: _write_dxfs(tooled, options, stage, name))
                if tooled.back is not None:
                    files.insert(files.index(f"{name}.dxf") + 1, f"{name}{BACK_SIDE}")
            if "svg" in kinds:
                step("svg", lambda: _write_svg(pattern, tooled, options, stage / f"{name}.svg"))
            if "fold" in kinds:
                step("fold", lambda: write_fold(model, stage / f"{name}.fold"))

            def png():
                picture = model.preview()
                write_preview(stage / f"{name}.png", pattern, picture.panels, picture.creases,
                              title=f"{name} ({method})" if method else name, facets=picture.facets)

            if "png" in kinds:
                step("png", png)
            report.update(occt.measure(step) if half is None else occt.joined(half, step, timings))
        report["flat_size_mm"] = flat_size(pattern)
        report.update(model.summary())
        report["shop"] = shop_report(pattern, tooled, options)
        report["timings_s"] = _in_order(timings)
        report["files"] = files
        report.update(extra)
        if "json" in kinds:
            write_report(report, stage / f"{name}.json")
    return report


def write_step_solid(model, path, thickness: float, **options):
    """:func:`nurbsfold.export.step.write_step_solid`, OpenCascade loaded on the first call (in
    the process that writes the STEP files)."""
    from . import step

    return step.write_step_solid(model, path, thickness, **options)


def write_step_surface(model, path, shell=None):
    """:func:`nurbsfold.export.step.write_step_surface`, OpenCascade loaded on the first call."""
    from . import step

    return step.write_step_surface(model, path, shell)


class _OcctHalf:
    """The outputs made with OpenCascade: the shell, the STEP files (:meth:`files`) and the
    metrics (:meth:`measure`), whose developability OCCT measures on a smooth model's faces.
    In two processes (:mod:`nurbsfold.export.halves`) the forked child makes the files and that
    figure (:meth:`child`), the parent measures the rest and joins them (:meth:`joined`).  Each
    takes a ``step(label, fn)`` and returns entries of the report."""

    def __init__(self, model, stage: Path, name: str, kinds, sheet: SheetOffset, *, fuse: bool, offset):
        self.model, self.stage, self.name, self.kinds, self.sheet = model, stage, name, kinds, sheet
        self.fuse, self.offset = fuse, offset

    def files(self, step) -> dict:
        model, stage, name, kinds, sheet = self.model, self.stage, self.name, self.kinds, self.sheet
        out = {}
        if "surface" in kinds:
            shell = step("shell", lambda: model.shell(occ=True))
        if "step" in kinds:
            solid = step("step solid", lambda: write_step_solid(model, stage / f"{name}.step", sheet.thickness,
                                                                fuse=self.fuse, name=name, offset=self.offset))
            out["solid"] = solid_report(solid, sheet.thickness, sheet, model)
        if "surface" in kinds:
            step("step surface", lambda: write_step_surface(model, stage / f"{name}-surface.step", shell))
        return out

    def measure(self, step) -> dict:
        return {"metrics": step("metrics", self.model.metrics).as_dict()}

    def child(self, step) -> dict:
        out = self.files(step)
        if getattr(self.model, "exact", False):
            t0 = time.perf_counter()
            out[_DEVELOPABILITY] = (self.model.developability(), time.perf_counter() - t0)
        return out

    def joined(self, half, step, timings: dict) -> dict:
        """The parent's metrics with the child's developability, the child's entries and times
        (``timings['metrics']``: both parts)."""
        model, exact = self.model, getattr(self.model, "exact", False)
        metrics = step("metrics", lambda: model.metrics(developability=False) if exact else model.metrics())
        entries, child_timings = half.result()
        timings.update(child_timings)
        if exact:
            metrics.developability, seconds = entries.pop(_DEVELOPABILITY)
            timings["metrics"] += seconds
        return {**entries, "metrics": metrics.as_dict()}


_DEVELOPABILITY = "developability (measured by the child)"


#: The steps of :func:`write_outputs` in the order the sequential run takes them (the report's
#: ``timings_s`` keeps it whichever process ran a step).
STEP_ORDER = ("shell", "step solid", "step surface", "flat pattern", "dxf", "svg", "fold", "png", "metrics")


def _in_order(timings: dict) -> dict:
    """``timings`` with the steps of :data:`STEP_ORDER` after the caller's own entries, in that order."""
    own = {k: v for k, v in timings.items() if k not in STEP_ORDER}
    return {**own, **{k: timings[k] for k in STEP_ORDER if k in timings}}


def _polling(step, half):
    """``step`` that passes on the other half's progress after each of its own steps."""
    def polled(label, fn):
        out = step(label, fn)
        half.poll()
        return out

    return polled


def write_mesh_outputs(model, out_dir, name: str, *, method: str = "a", **options) -> dict:
    """:func:`write_outputs` with ``method`` "a" by default, as mesh models of method (a) had it:
    the same pipeline and writers for any model.

    Examples
    --------
    >>> import tempfile
    >>> from nurbsfold import build_isometry_tripod, write_mesh_outputs
    >>> mm = build_isometry_tripod("plane", resolution=4).mesh_model
    >>> with tempfile.TemporaryDirectory() as out:
    ...     report = write_mesh_outputs(mm, out, "tripod-a-plane")
    >>> report["method"], report["mesh"]["creases"], report["solid"]["construction"]
    ('a', 9, 'per-face prisms')
    """
    return write_outputs(model, out_dir, name, method=method, **options)


def _write_dxfs(tooled, options: ShopOptions, stage: Path, name: str) -> None:
    """The DXF of the tooled pattern, and the back-side DXF if there is one."""
    write_dxf(tooled.front, stage / f"{name}.dxf", deterministic=True, **options.dxf_options())
    if tooled.back is not None:
        write_dxf(tooled.back, stage / f"{name}{BACK_SIDE}", deterministic=True, **options.dxf_options())


def _write_svg(pattern, tooled, options: ShopOptions, path: Path) -> None:
    """The SVG: the tooled pattern as a drawing, or the whole creases for Origami Simulator."""
    if options.profile.svg == "origami-simulator":
        write_origami_svg(pattern, path, tolerance=options.tolerance)
    else:
        write_svg(tooled.front, path, profile=options.profile, curves=options.curves,
                  tolerance=options.tolerance)


def solid_report(solid, thickness: float, offset="mid", model=None) -> dict:
    """The ``solid`` entry of a report, from a :class:`~nurbsfold.export.step.SheetSolid`: with
    ``model``, the sheet's offsets and, per crease, how far it moves along the rulings on the
    sheet's inner and outer faces (:func:`nurbsfold.sheet.offset.crease_shifts`)."""
    sheet = offset if isinstance(offset, SheetOffset) else SheetOffset(thickness, offset)
    out = {"thickness_mm": thickness, "offset_k": sheet.k, "inner_offset_mm": sheet.inner,
           "outer_offset_mm": sheet.outer, "construction": solid.how,
           "solids": solid.solids, "volume_mm3": solid.volume}
    if model is not None and getattr(model, "exact", False) and model.creases:
        # where the creases are mitred (the others: the reason in construction)
        out["crease_shift"] = crease_shifts(model, sheet, skip=getattr(solid, "unmitred", ()))
    return out


def _json_default(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.integer):
        return int(value)
    return float(value)


def write_report(report: dict, path) -> Path:
    """Write a JSON report (sorted keys, indented; numpy arrays and scalars as JSON), atomically."""
    with atomic_write(path) as fh:
        json.dump(report, fh, indent=2, sort_keys=True, default=_json_default)
        fh.write("\n")
    return Path(path)


def output_paths(out_dir, name: str, outputs=None) -> list[Path]:
    """The paths :func:`write_outputs` writes (for the kinds ``outputs``, default all)."""
    return [Path(out_dir) / f"{name}{OUTPUT_KINDS[k]}" for k in output_kinds(outputs)]
