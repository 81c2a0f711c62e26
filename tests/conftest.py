"""Shared geometry for the core tests: a few developable patches of every kind.

Each builder returns a fresh patch; the fixtures cache nothing across tests so that a test that
mutates a model (none should) cannot leak into another.
"""

from __future__ import annotations

import fcntl
import os
import pickle
import shutil

import numpy as np
import pytest

from nurbsfold import DevelopablePatch, NurbsCurve

# A cubic plane curve with one interior knot (C2), the directrix of the generalised cylinder/cone.
CUBIC_POLES = np.array([[0, 0, 0], [3, 1, 0], [5, -1, 0], [8, 2, 0], [10, 0, 0]], float)
CUBIC_KNOTS = [0, 0, 0, 0, 0.5, 1, 1, 1, 1]

# Helix x = a cos t, y = a sin t, z = b t; curvature a / (a² + b²).
HELIX_A, HELIX_B, HELIX_T = 3.0, 1.0, 4.0


def cubic_directrix() -> NurbsCurve:
    return NurbsCurve(3, CUBIC_KNOTS, CUBIC_POLES)


def rotation(seed: int = 0) -> np.ndarray:
    """A proper random rotation (det +1)."""
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def helix(samples: int = 41, t_end: float = HELIX_T) -> NurbsCurve:
    """A cubic B-spline fitted to a helix (only approximately a helix; its own curvature is exact)."""
    t = np.linspace(0.0, t_end, samples)
    pts = np.stack([HELIX_A * np.cos(t), HELIX_A * np.sin(t), HELIX_B * t], axis=1)
    return NurbsCurve.interpolate(t, pts)


def circular_cylinder(radius=10.0, sweep=1.5, height=5.0) -> DevelopablePatch:
    return DevelopablePatch.cylinder(NurbsCurve.circular_arc([0, 0, 0], radius, 0.0, sweep),
                                     [0, 0, height])


def cubic_cylinder() -> DevelopablePatch:
    return DevelopablePatch.cylinder(cubic_directrix(), [1.0, 2.0, 5.0])


def circular_cone(base_radius=6.0, height=8.0, sweep=1.5, reach=0.6) -> DevelopablePatch:
    """Part of the right circular cone with apex (0, 0, height) over the circle z = 0."""
    arc = NurbsCurve.circular_arc([0, 0, 0], base_radius, 0.0, sweep)
    return DevelopablePatch.cone(arc, [0, 0, height], reach)


def skew_cone() -> DevelopablePatch:
    """A cone over the cubic directrix rotated, scaled by 2.5 and moved, apex (1, 2, 3)."""
    return DevelopablePatch.cone(cubic_directrix().transformed(2.5 * rotation(0), [4, 5, 6]),
                                 [1.0, 2.0, 3.0], 0.7)


def tangent_patch(start=0.2, stop=1.5, samples=41, t_end=HELIX_T) -> DevelopablePatch:
    return DevelopablePatch.tangent_developable(helix(samples, t_end), start, stop)


def general_patch() -> DevelopablePatch:
    """The helix' tangent developable through an OCCT face: the regression info is lost."""
    return DevelopablePatch.from_face(tangent_patch().to_face())


def plane_patch() -> DevelopablePatch:
    c = cubic_directrix()
    return DevelopablePatch.ruled(c, c.transformed(np.eye(3), [0, 3, 0]))


@pytest.fixture
def cyl():
    return circular_cylinder()


@pytest.fixture
def cone():
    return circular_cone()


@pytest.fixture
def tangent():
    return tangent_patch()


# ------------------------------------------------------------------ built once per test session
class Built:
    """The tripods and CLI runs many test modules read, built once per test session instead of
    once per module: the models once per worker under pytest-xdist, the CLI runs and the
    comparison once for all workers (:meth:`_shared`).  Models are immutable values
    (:class:`~nurbsfold.sheet.model.FoldedModel` refuses changes and hands out copies of what it
    caches), so sharing them cannot leak one test's changes into another."""

    def __init__(self, tmp_path_factory):
        self._tmp = tmp_path_factory
        self._cache: dict = {}

    def _get(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def tripod(self, variant: str = "straight"):
        """The tripod by method (b) with default parameters (``build_tripod(variant)``)."""
        from nurbsfold.designs.tripod import build_tripod

        return self._get(("b", variant), lambda: build_tripod(variant))

    def mirror_tripod(self, variant: str = "basic"):
        """The tripod by method (c) with default parameters."""
        from nurbsfold.designs.tripod_mirror import build_mirror_tripod

        return self._get(("c", variant), lambda: build_mirror_tripod(variant))

    def isometry_tripod(self, variant: str = "straight", resolution: int | None = None):
        """The tripod by method (a), at ``resolution`` (None: the default)."""
        from nurbsfold.designs.tripod_isometry import build_isometry_tripod

        kw = {} if resolution is None else {"resolution": resolution}
        return self._get(("a", variant, resolution), lambda: build_isometry_tripod(variant, **kw))

    def _shared(self, name: str, make):
        """``make(folder)`` run once per test session, even under pytest-xdist: the first worker
        that asks runs it into a folder all workers see (the session's base temporary directory)
        while the others wait on a lock, then read its pickled result.  For what a test only
        reads: files written and plain values (models, which hold OCCT shapes, stay per worker)."""
        def own():
            if os.environ.get("PYTEST_XDIST_WORKER") is None:
                return make(self._tmp.mktemp(name))
            root = self._tmp.getbasetemp().parent / "shared"
            root.mkdir(exist_ok=True)
            folder, done = root / name, root / f"{name}.pickle"
            with open(root / f"{name}.lock", "w") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)            # released when the file closes
                if done.exists():
                    return pickle.loads(done.read_bytes())
                shutil.rmtree(folder, ignore_errors=True)   # a run that failed on another worker
                folder.mkdir()
                value = make(folder)
                done.write_bytes(pickle.dumps(value))
                return value

        return self._get(("shared", name), own)

    def tripod_run(self, method: str, variant: str | None = None, *extra: str):
        """The folder of ``nurbsfold tripod --method METHOD --variant VARIANT EXTRA... -q``, run
        once per session in-process (every output file)."""
        from nurbsfold.export.variant import DEFAULT_VARIANT

        # the variant always spelled out, so that ("c") and ("c", "basic") are one run
        args = ["tripod", "--method", method, "--variant", variant or DEFAULT_VARIANT[method], *extra, "-q"]

        def run(out):
            from nurbsfold.cli import main

            assert main([*args, "-o", str(out)]) == 0, args
            return out

        name = "-".join(a.lstrip("-").replace("=", "_") for a in args[1:] if a != "-q")
        return self._shared(f"tripod-{name}", run)

    def comparison(self):
        """``compare(folder, quick=True)`` into a folder that holds a file of the user's
        (``keep.txt``): (folder, the Comparison, the progress labels)."""
        def run(out):
            from nurbsfold.advice import compare

            (out / "keep.txt").write_text("mine")
            labels: list = []
            return out, compare.compare(out, quick=True, progress=labels.append), labels

        return self._shared("compare", run)


@pytest.fixture(scope="session")
def wall():
    """A quarter cylinder wall (radius 50, height 40) mirror-folded by one plane: two panels, one
    crease (immutable, shared by the session)."""
    from nurbsfold import FoldedModel, mirror_fold

    arc = NurbsCurve.circular_arc([0, 0, 0], 50.0, 0.0, np.pi / 2)
    sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 40.0])])
    return mirror_fold(sheet, [([0, 0, 80.0], [1, 1, 1])])


@pytest.fixture(scope="session")
def built(tmp_path_factory) -> Built:
    return Built(tmp_path_factory)


@pytest.fixture(scope="session")
def tripod_models(built) -> dict:
    """Every smooth tripod the library builds, by label (``b-basic`` ... ``c-basic``)."""
    out = {f"b-{v}": built.tripod(v).model for v in ("basic", "plane", "straight")}
    out["c-basic"] = built.mirror_tripod("basic").model
    return out


# ------------------------------------------------------------------- pytest-xdist work units
@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Under ``--dist loadgroup`` (tools/run-tests), keep the tests that share a module- or
    session-scoped fixture of a test module (a model written once, a cluster started once) on one
    worker, so that the fixture is computed once per run, not once per worker that happens to get
    one of its tests.  Modules joined through such a fixture (``round_trip_models`` and the two
    modules that read its bundles) form one group; tests without one are spread one by one.  The
    fixtures of this file are cheap per worker or shared between workers (``Built._shared``)."""
    parent: dict[str, str] = {}

    def root(m: str) -> str:
        while parent.setdefault(m, m) != m:
            m = parent[m]
        return m

    owners = {}
    for item in items:
        info, module = getattr(item, "_fixtureinfo", None), getattr(item, "module", None)
        if info is None or module is None:                  # doctests
            continue
        here = module.__name__
        shared = {d.func.__module__ for defs in info.name2fixturedefs.values() for d in defs
                  if d.scope in ("module", "session") and d.func.__module__ not in ("conftest", __name__)
                  and not d.func.__module__.startswith(("_pytest", "pytest", "xdist", "hypothesis"))}
        if shared:
            owners[item] = here
            for m in shared:
                parent[root(m)] = root(here)
    for item, here in owners.items():
        item.add_marker(pytest.mark.xdist_group(root(here)))
