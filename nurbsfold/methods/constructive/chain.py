"""Chains of constructive steps (method (b)): each generated patch the input of the next.

:class:`Step` names a step (its generator, its parent panel, the crease inputs) and
:func:`build_chain` runs a list of them in dependency order with
:func:`nurbsfold.methods.constructive.construction.construct`, refusing a cycle of patches.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...sheet.crease import Crease
from ...errors import GeometryError, InputError
from ...sheet.panel import Panel
from .construction import Cone, Cylinder, construct


@dataclass(frozen=True)
class Step:
    """One step of a chain: generate ``generator`` on the panel called ``parent``.

    ``through``, ``tangent`` and ``choose`` are :func:`construct`'s; ``name`` names the generated
    panel (the parent of later steps).

    Examples
    --------
    >>> from nurbsfold import Cone, Cylinder, Step
    >>> chain = [Step("cone", "patch 0", Cone([0, 0, 130.0]), through=[(0.2, 0.5), (1.8, 0.55)]),
    ...          Step("cyl", "cone", Cylinder([0, 0.3, 1.0], 40.0), through=[(0.3, 0.5), (1.7, 0.5)])]
    >>> [(s.name, s.parent, type(s.generator).__name__) for s in chain]
    [('cone', 'patch 0', 'Cone'), ('cyl', 'cone', 'Cylinder')]
    """

    name: str
    parent: str
    generator: Cone | Cylinder
    through: tuple | None = None
    tangent: tuple | None = None
    choose: object = None


def build_chain(root: Panel, steps) -> tuple[list[Panel], list[Crease]]:
    """Run constructive steps in dependency order, each on its parent's panel as left so far.

    ``root`` is the first input panel (its name is the first parent); each step's generated panel
    is called ``step.name`` and may be the parent of later steps.  A request whose parents form a
    cycle (a patch generated from a patch generated from it) cannot be solved one construction
    after another and is refused, naming the cycle; so is a parent nobody generates.

    Returns the final panels (every panel once, trimmed by all its creases) and the creases.

    Examples
    --------
    cylinder → cone → cylinder, each generated patch the input of the next:

    >>> import numpy as np
    >>> from nurbsfold import DevelopablePatch, FoldedModel, NurbsCurve
    >>> arc = NurbsCurve.circular_arc([0, 0, 0], 40.0, 0.0, 2.0)
    >>> sheet = FoldedModel.from_patches([DevelopablePatch.cylinder(arc, [0, 0, 60.0])])
    >>> from nurbsfold import Cone, Cylinder, GeometryError, Step, build_chain
    >>> root = sheet.panels[0]
    >>> panels, creases = build_chain(root, [
    ...     Step("cone", root.name, Cone([0, 0, 130.0]), through=[(0.2, 0.5), (1.8, 0.55)]),
    ...     Step("cyl", "cone", Cylinder([0, 0.3, 1.0], 40.0), through=[(0.3, 0.5), (1.7, 0.5)])])
    >>> [(p.name, p.patch.kind) for p in panels], [c.name for c in creases]
    ([('patch 0', 'cylinder'), ('cone', 'cone'), ('cyl', 'cylinder')], ['crease patch 0 | cone', 'crease cone | cyl'])
    >>> u = np.linspace(*creases[1].domain, 9)           # each crease fits both its panels' patterns
    >>> float(np.abs(creases[1].points2d(u, 0) - creases[1].points2d(u, 1)).max()) < 1e-9
    True
    >>> try:                                            # a cycle of patches is refused
    ...     build_chain(root, [Step("a", "b", Cone([0, 0, 130.0])), Step("b", "a", Cone([0, 0, 130.0]))])
    ... except GeometryError as exc:
    ...     print(exc)
    chain: the patches form a cycle (a -> b -> a); a cycle cannot be built one construction after another — break it or use the isometry-enforcement method
    """
    steps = list(steps)
    names = [root.name] + [s.name for s in steps]
    if len(set(names)) != len(names):
        raise InputError(f"chain: panel names must be unique, got {names}")
    by_name = {s.name: s for s in steps}
    for s in steps:
        if s.parent not in by_name and s.parent != root.name:
            raise InputError(f"chain step {s.name!r}: no panel called {s.parent!r}")
    order, state = [], {}

    def visit(name, path):
        if state.get(name) == "done" or name == root.name:
            return
        if state.get(name) == "visiting":
            cycle = path[path.index(name):] + [name]
            raise GeometryError("chain: the patches form a cycle (" + " -> ".join(cycle) + "); a cycle "
                                "cannot be built one construction after another — break it or "
                                "use the isometry-enforcement method")
        state[name] = "visiting"
        visit(by_name[name].parent, path + [name])
        state[name] = "done"
        order.append(by_name[name])

    for s in steps:
        visit(s.name, [])
    panels = {root.name: root}
    edges = []            # (panel name a, side a, panel name b, side b, crease name)
    for s in order:
        c = construct(panels[s.parent], s.generator, through=s.through, tangent=s.tangent,
                      choose=s.choose, name=s.name)
        panels[s.parent] = c.input
        panels[s.name] = c.generated
        edges.append((s.parent, c.crease.sides[0], s.name, c.crease.sides[1], c.crease.name))
    creases = [Crease((panels[a], panels[b]), (sa, sb), name=n) for a, sa, b, sb, n in edges]
    return list(panels.values()), creases
