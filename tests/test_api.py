"""The public API: every name of ``nurbsfold.__all__`` resolves, is documented with a runnable
example that passes, docs/api.md is current, and ``import nurbsfold`` stays light (no OCP)."""

from __future__ import annotations

import doctest
import importlib
import importlib.machinery
import importlib.util
import inspect
import io
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import nurbsfold

ROOT = Path(__file__).resolve().parent.parent
PUBLIC = list(nurbsfold.__all__)

#: Public names without an example of their own, and why.
NO_EXAMPLE = {
    "DEFAULT_TOLERANCE": "a constant: an instance of Tolerance, whose docstring shows it in use",
}
#: Public names whose examples may be skipped (``# doctest: +SKIP``), and why.
SKIPPED = {
    "compare_methods": "even the quick comparison builds seven tripods (about 20 s); "
                       "tests/test_compare.py runs it",
}
#: The errors: their examples show the error raised (and caught) by a real call.
ERRORS = ["NurbsfoldError", "InputError", "NotDevelopableError", "GeometryError", "FileFormatError",
          "ExportError"]


def _load_api_doc():
    path = ROOT / "tools" / "api-doc"
    loader = importlib.machinery.SourceFileLoader("nurbsfold_api_doc", str(path))
    spec = importlib.util.spec_from_loader(loader.name, loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def _doctests(name: str) -> list[doctest.DocTest]:
    obj = getattr(nurbsfold, name)
    module = inspect.getmodule(obj)
    finder = doctest.DocTestFinder(exclude_empty=True)
    return finder.find(obj, f"nurbsfold.{name}", module=module, globs={})


# ------------------------------------------------------------------------------ (a) resolving
def test_all_is_unique_and_grouped():
    assert len(PUBLIC) == len(set(PUBLIC))
    grouped = [n for group in nurbsfold._PUBLIC.values() for n in group]
    assert sorted(grouped) == sorted(PUBLIC) and len(grouped) == len(set(grouped))
    assert set(ERRORS) <= set(PUBLIC)


@pytest.mark.parametrize("name", PUBLIC)
def test_name_resolves(name):
    obj = getattr(nurbsfold, name)
    namespace: dict = {}
    exec(f"from nurbsfold import {name}", namespace)
    assert namespace[name] is obj
    module, attr = nurbsfold._TARGETS[name].split(":")
    assert getattr(importlib.import_module(f"nurbsfold.{module}"), attr) is obj
    if callable(obj):          # it lives where the table (and docs/api.md) says
        assert obj.__module__ == f"nurbsfold.{module}"
    assert name in dir(nurbsfold)


def test_no_public_name_is_a_submodule():
    """Importing a submodule rebinds the package attribute of its name to the module: a public name
    equal to a submodule's name would resolve to either, depending on what was imported before."""
    submodules = {m.name for m in pkgutil.iter_modules(nurbsfold.__path__)}
    assert not submodules & set(PUBLIC)
    assert inspect.ismodule(importlib.import_module("nurbsfold.advice.compare"))


def test_unknown_name_raises_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        nurbsfold.no_such_name
    with pytest.raises(ImportError):
        exec("from nurbsfold import no_such_name", {})


# ------------------------------------------------------------------------ (b) documented
@pytest.mark.parametrize("name", PUBLIC)
def test_docstring_has_an_example(name):
    obj = getattr(nurbsfold, name)
    if name in NO_EXAMPLE:
        assert not (callable(obj) or inspect.isclass(obj)), f"{name}: only constants may go without"
        return
    doc = obj.__doc__ or ""
    first = doc.strip().splitlines()[0] if doc.strip() else ""
    assert first, f"{name}: no docstring"
    assert "Examples\n" in inspect.cleandoc(doc), f"{name}: no Examples section in its docstring"
    assert ">>>" in doc, f"{name}: no >>> example in its own docstring"


# --------------------------------------------------------------------------- (c) they pass
@pytest.mark.parametrize("name", [n for n in PUBLIC if n not in NO_EXAMPLE])
def test_examples_pass(name):
    tests = _doctests(name)
    module = inspect.getmodule(getattr(nurbsfold, name))
    assert tests, f"{name}: no doctests found"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    out = io.StringIO()
    attempted = 0
    for test in tests:
        test.globs = dict(vars(module))          # each docstring on a fresh module namespace
        skipped = [ex for ex in test.examples if ex.options.get(doctest.SKIP)]
        if skipped:
            assert name in SKIPPED, f"{test.name}: skips {len(skipped)} example(s); run them or list why"
        result = runner.run(test, out=out.write)
        attempted += result.attempted
    assert runner.failures == 0, f"{name}: doctest failures\n{out.getvalue()}"
    assert attempted > 0


# ---------------------------------------------------------------------------- (d) api.md
def test_api_doc_is_current():
    api_doc = _load_api_doc()
    expected = api_doc.render()
    current = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    assert current == expected, "docs/api.md is stale: run tools/api-doc"
    for name in PUBLIC:
        assert f"\n### {name}\n" in current


def test_api_doc_signatures_are_stable():
    """No default shown by its repr when that is long or holds an address (it would differ
    between runs): those are named (DEFAULT_TOLERANCE, IDENTITY) instead."""
    text = _load_api_doc().render()
    assert " at 0x" not in text
    assert "Tolerance = DEFAULT_TOLERANCE" in text and "motion: RigidMotion = IDENTITY" in text


# -------------------------------------------------------------------------- (e) light import
def _modules_after(*steps: str) -> list[set[str]]:
    """The top-level modules loaded after each of ``steps``, run one after the other in one fresh
    interpreter."""
    show = "\nprint(' '.join(sorted({m.split('.')[0] for m in sys.modules})))\n"
    probe = "import sys\n" + "".join(step + show for step in steps)
    out = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True,
                         cwd=ROOT).stdout
    return [set(line.split()) for line in out.splitlines()[-len(steps):]]


def test_import_does_not_load_occ():
    bare, light, lazy = _modules_after("import nurbsfold",
                                       "from nurbsfold import construct, mirror_fold, solve, FoldMesh",
                                       "nurbsfold.read_sheet")
    assert not bare & {"OCP", "build123d", "matplotlib", "ezdxf"}, sorted(bare)
    assert "nurbsfold" in bare                         # the listing is what it claims
    # the lazy names still load OCCT when they need it, and only then
    assert "OCP" not in light and "OCP" in lazy
