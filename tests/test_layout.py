"""The package layout, read from the source with ``ast``: no import cycle inside nurbsfold (between
modules, and between the packages that form its layers), and OCP / build123d imported only by
the OCCT adapter :mod:`nurbsfold._occ` (see docs/architecture.md).

Every import statement counts, at module level or inside a function (a lazy import is still a
dependency), and importing ``a.b.c`` also runs the packages ``a`` and ``a.b`` above it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import nurbsfold

PACKAGE = Path(nurbsfold.__file__).resolve().parent
ADAPTER = "nurbsfold._occ"
OCCT = {"OCP", "build123d"}


def _modules() -> dict[str, tuple[Path, bool]]:
    """Every module of nurbsfold: dotted name -> (file, is a package)."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = ("nurbsfold",) + path.relative_to(PACKAGE).with_suffix("").parts
        is_package = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return out


MODULES = _modules()


def _imports(name: str) -> list[tuple[str, int]]:
    """(imported module, line) of every import statement of module ``name``, resolved to the
    modules of nurbsfold (or to the top-level name of an outside package)."""
    path, is_package = MODULES[name]
    here = name.split(".") if is_package else name.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(here[:len(here) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                out.append((sub if sub in MODULES else base, node.lineno))
    return out


def _ancestors(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:k]) for k in range(1, len(parts))]


def _graph() -> dict[str, set[str]]:
    """Module -> the nurbsfold modules its imports run: the imported module itself and the
    packages above it that are not already above the importer (those are running already)."""
    graph = {}
    for name in MODULES:
        edges = set()
        mine = set(_ancestors(name)) | {name}
        for target, _ in _imports(name):
            if target not in MODULES or target == name:
                continue
            edges.add(target)
            edges.update(a for a in _ancestors(target) if a not in mine and a in MODULES)
        graph[name] = edges
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (as the list of its nodes, first repeated at the end), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        state[node] = 2
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def _layer(name: str) -> str:
    """The layer of a module: the package (or module) right below nurbsfold it belongs to."""
    parts = name.split(".")
    return ".".join(parts[:2])


def test_cycle_finder_finds_cycles():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_the_graph_is_read_from_the_source():
    graph = _graph()
    assert len(graph) == len(MODULES) > 40
    # a lazy import inside a function counts, and so does the package above the imported module
    assert "nurbsfold._occ" in graph["nurbsfold.geometry.patch"]
    assert {"nurbsfold.methods.isometry", "nurbsfold.methods.isometry.goals"} <= \
        graph["nurbsfold.designs.tripod_isometry"]


def test_no_import_cycle_between_modules():
    cycle = _cycle(_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_import_cycle_between_layers():
    layers: dict[str, set[str]] = {}
    for name, edges in _graph().items():
        layers.setdefault(_layer(name), set()).update(_layer(e) for e in edges if _layer(e) != _layer(name))
    cycle = _cycle(layers)
    assert cycle is None, "packages import each other: " + " -> ".join(cycle)


def test_occt_only_in_the_adapter():
    outside = sorted({f"{name}:{line} imports {target}" for name in MODULES
               if name != ADAPTER and not name.startswith(ADAPTER + ".")
               for target, line in _imports(name) if target.split(".")[0] in OCCT})
    assert not outside, "OCP/build123d outside nurbsfold._occ: " + "; ".join(outside)
    inside = [t for name in MODULES if name.startswith(ADAPTER) for t, _ in _imports(name)]
    assert any(t.split(".")[0] in OCCT for t in inside)        # the check can see such imports
