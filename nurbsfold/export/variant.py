"""One variant of a parametric design — design, method, variant, parameters and export options —
built and exported in one call, the way ``nurbsfold tripod`` does it and ``nurbsfold batch`` does
it for every row of a table.

The tripod (the paper's case study) by the three methods of the paper's comparison: (a) isometry
enforcement on a guessed ruling mesh (:mod:`nurbsfold.designs.tripod_isometry`), (b) the
constructive method (:mod:`nurbsfold.designs.tripod`) and (c) mirror reflection
(:mod:`nurbsfold.designs.tripod_mirror`).

Examples
--------
>>> import os, tempfile
>>> from nurbsfold.export.variant import Variant, build_variant
>>> v = Variant(method="b", variant="basic", overrides={"height": 55.0})
>>> v.name, v.parameters().height
('tripod-b-basic', 55.0)
>>> with tempfile.TemporaryDirectory() as out:
...     built = build_variant(v, out, outputs="dxf,json")
...     files = sorted(os.listdir(out))
>>> files, built.report["metrics"]["isometry"] < 1e-10
(['tripod-b-basic.dxf', 'tripod-b-basic.json'], True)
>>> Variant(method="c", resolution=8).check()
Traceback (most recent call last):
...
nurbsfold.errors.InputError: --resolution, --solver, --max-iter, --tol and --guess apply to --method a only
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..designs.tripod import VARIANTS
from ..errors import InputError
from .bundle import write_outputs

DESIGNS = ("tripod",)
METHODS = ("a", "b", "c")
DEFAULT_VARIANT = {"a": "straight", "b": "straight", "c": "basic"}
METHOD_LABELS = {"a": "a (isometry enforcement)", "b": "b (constructive)", "c": "c (mirror reflection)"}
SOLVERS = ("newton", "relax")


def parameters_class(method: str):
    """The parameter set (:class:`~nurbsfold.designs.parameters.DesignParameters`) of ``method``."""
    from ..designs.tripod_parameters import MirrorTripodParameters, TripodParameters

    return MirrorTripodParameters if method == "c" else TripodParameters


@dataclass
class Variant:
    """What ``nurbsfold tripod`` takes: the method, the variant (``None``: the method's default),
    the parameters changed from their defaults (``--set``), the sheet thickness, ``fuse`` (b and
    c) and method a's ``resolution``, ``guess``, ``solver``, ``tol`` and ``max_iter`` (``None``:
    their defaults)."""

    method: str = "b"
    variant: str | None = None
    overrides: dict = field(default_factory=dict)
    thickness: float = 1.0
    offset: float = 0.5        # where the solid lies around the designed surface (sheet.offset.SheetOffset)
    neutral: float | None = None  # the surface the flat pattern develops (None: the designed one)
    fuse: bool = False
    resolution: int | None = None
    guess: float | None = None
    solver: str = "newton"
    tol: float | None = None
    max_iter: int | None = None
    design: str = "tripod"

    @property
    def variant_name(self) -> str:
        return self.variant or DEFAULT_VARIANT[self.method]

    @property
    def name(self) -> str:
        """The file stem of the outputs: ``tripod-METHOD-VARIANT``."""
        return f"{self.design}-{self.method}-{self.variant_name}"

    def check(self) -> None:
        """Refuse options that do not apply to the method (:class:`InputError`)."""
        if self.design not in DESIGNS:
            raise InputError(f"design {self.design!r}: must be one of {', '.join(DESIGNS)}")
        if self.method not in METHODS:
            raise InputError(f"method {self.method!r}: must be one of {', '.join(METHODS)}")
        if self.method == "a":
            if self.fuse:
                raise InputError("--fuse applies to --method b and c (method a writes one prism per mesh face)")
        elif (self.resolution is not None or self.solver != "newton" or self.guess is not None
              or self.tol is not None or self.max_iter is not None):
            raise InputError("--resolution, --solver, --max-iter, --tol and --guess apply to --method a only")

    def parameters(self):
        """The method's parameter set (the variant's defaults) with the overrides applied (validated)."""
        return parameters_class(self.method).with_overrides(self.overrides, self.variant_name)


@dataclass
class BuiltVariant:
    """What :func:`build_variant` made: the JSON report of the outputs and the built design (a
    :class:`~nurbsfold.designs.tripod.Tripod`, ``MirrorTripod`` or ``IsometryTripod``); method a
    also gives its NURBS strip fit."""

    report: dict
    design: object
    fit: object = None


def build_variant(variant: Variant, out_dir, *, outputs=None, progress=None,
                  solve_progress=None, shop=None, jobs=1) -> BuiltVariant:
    """Build ``variant`` and write its outputs (the kinds ``outputs``, default all) into
    ``out_dir`` as ``tripod-METHOD-VARIANT.*``.

    ``progress(step)`` is called before each export step; ``solve_progress(step, iteration,
    residual)`` during method a's solves; ``shop`` (:class:`~nurbsfold.export.shop.ShopOptions`)
    sets the DXF and SVG for a cutter (default: today's files); ``jobs`` the processes that write
    (:func:`~nurbsfold.export.bundle.write_outputs`).  Raises what the build or the export raises (a
    :class:`~nurbsfold.errors.NurbsfoldError` for a refused variant).
    """
    variant.check()
    params = variant.parameters()
    name, method = variant.name, METHOD_LABELS[variant.method]
    if variant.method == "a":
        return _build_isometry(variant, params, out_dir, outputs, progress, solve_progress, shop, jobs)
    if variant.method == "b":
        from ..designs.tripod import build_tripod

        design = build_tripod(variant.variant_name, params)
        solved = {"solved_radii_mm": design.radii.tolist(), "solved_tilts_deg": design.tilts.tolist(),
                  "closure_residual": design.closure}
    else:
        from ..designs.tripod_mirror import build_mirror_tripod

        design = build_mirror_tripod(variant.variant_name, params)
        solved = {}
    parameters = {"variant": variant.variant_name, **params.as_dict(), **solved}
    report = write_outputs(design.model, out_dir, name, thickness=variant.thickness, offset=variant.offset,
                           neutral=variant.neutral, fuse=variant.fuse,
                           method=method, parameters=parameters, timings={"build": design.build_time},
                           progress=progress, outputs=outputs, shop=shop, jobs=jobs)
    return BuiltVariant(report, design)


def _build_isometry(variant, params, out_dir, outputs, progress, solve_progress, shop, jobs) -> BuiltVariant:
    from ..designs.tripod_isometry import DEFAULT_GUESS, DEFAULT_RESOLUTION, build_isometry_tripod, solve_report
    from ..methods.isometry.strip_fit import fit_strips

    resolution = variant.resolution or DEFAULT_RESOLUTION
    guess = DEFAULT_GUESS if variant.guess is None else variant.guess
    tri = build_isometry_tripod(variant.variant_name, params, resolution=resolution, guess=guess,
                                method=variant.solver, tol=variant.tol or 1e-12, max_iter=variant.max_iter,
                                progress=solve_progress)
    t0 = time.perf_counter()
    fit = fit_strips(tri.mesh_model)
    report = write_outputs(
        tri.mesh_model, out_dir, variant.name, thickness=variant.thickness, offset=variant.offset,
        neutral=variant.neutral,
        method=METHOD_LABELS["a"],
        parameters={"variant": variant.variant_name, **params.as_dict(), "resolution": resolution,
                    "guess_mm": guess, "solver": variant.solver, "tol": variant.tol or 1e-12,
                    "max_iter": variant.max_iter},
        timings={"build": tri.build_time, "nurbs fit": time.perf_counter() - t0}, progress=progress,
        extra_report={"solve": solve_report(tri), "nurbs_fit": fit.as_dict()}, outputs=outputs, shop=shop,
        jobs=jobs)
    return BuiltVariant(report, tri, fit)
