"""nurbsfold: exact, parametric curved-crease folding on B-rep NURBS.

The names users script with are importable from the package itself (``from nurbsfold import
construct, mirror_fold, solve``); they are listed in ``__all__`` and documented, with a runnable
example each, in ``docs/api.md``.  Only the errors and :class:`Tolerance` are imported with the
package: every other name is loaded from its module on first use (PEP 562), so ``import nurbsfold``
stays light — it loads no numpy, and OpenCascade only when a name that needs it is used.

Examples
--------
>>> import nurbsfold
>>> nurbsfold.mirror_fold.__module__
'nurbsfold.methods.mirror.reflection'
>>> from nurbsfold import Cone, construct
>>> construct is nurbsfold.methods.constructive.construction.construct
True
"""

from .errors import (ExportError, FileFormatError, GeometryError, InputError,
                     NotDevelopableError, NurbsfoldError)
from .tolerances import DEFAULT as DEFAULT_TOLERANCE, Tolerance

__version__ = "0.9.0"

# Every public name -> "module:attribute" (modules relative to the package), grouped by topic as
# in docs/api.md (tools/api-doc reads the groups).  The names not imported above are loaded from
# their module on first use (NurbsCurve and DevelopablePatch too: they need numpy).  A public name must not be the name of a submodule: importing the
# submodule would rebind the package attribute to it, so nurbsfold.geometry.develop.develop and
# nurbsfold.advice.compare.compare are not exported as ``develop`` and ``compare`` (the latter is
# ``compare_methods``; a patch's development is ``patch.development``).
_PUBLIC = {
    "Geometry": {
        "NurbsCurve": "geometry.nurbs:NurbsCurve",
        "DevelopablePatch": "geometry.patch:DevelopablePatch",
        "Development": "geometry.develop:Development",
        "Panel": "sheet.panel:Panel",
        "Crease": "sheet.crease:Crease",
        "FoldedModel": "sheet.model:FoldedModel",
        "Metrics": "sheet.metrics:Metrics",
        "Tolerance": "tolerances:Tolerance",
        "DEFAULT_TOLERANCE": "tolerances:DEFAULT",
    },
    "Method (b): constructive": {
        "construct": "methods.constructive.construction:construct",
        "Cone": "methods.constructive.conditions:Cone",
        "Cylinder": "methods.constructive.conditions:Cylinder",
        "Construction": "methods.constructive.construction:Construction",
        "Step": "methods.constructive.chain:Step",
        "build_chain": "methods.constructive.chain:build_chain",
    },
    "Method (c): mirror reflection": {
        "mirror_fold": "methods.mirror.reflection:mirror_fold",
    },
    "Method (a): isometry enforcement": {
        "FoldMesh": "meshes.fold_mesh:FoldMesh",
        "read_obj": "meshes.fold_mesh:read_obj",
        "write_obj": "meshes.fold_mesh:write_obj",
        "solve": "methods.isometry.enforcement:solve",
        "flatten": "methods.isometry.enforcement:flatten",
        "equalize": "methods.isometry.enforcement:equalize",
        "SolveResult": "methods.isometry.enforcement:SolveResult",
        "Goal": "methods.isometry.goals:Goal",
        "Length": "methods.isometry.goals:Length",
        "EqualLength": "methods.isometry.goals:EqualLength",
        "Anchor": "methods.isometry.goals:Anchor",
        "OnPlane": "methods.isometry.goals:OnPlane",
        "Hinge": "methods.isometry.goals:Hinge",
        "Planarize": "methods.isometry.goals:Planarize",
        "Rod": "methods.isometry.goals:Rod",
        "MeshModel": "meshes.model:MeshModel",
        "ruling_mesh": "meshes.model:ruling_mesh",
        "MeshMetrics": "sheet.metrics:Metrics",
        "measure": "meshes.metrics:measure",
        "fit_strips": "methods.isometry.strip_fit:fit_strips",
    },
    "Designs: the tripod": {
        "TripodParameters": "designs.tripod_parameters:TripodParameters",
        "build_tripod": "designs.tripod:build_tripod",
        "build_isometry_tripod": "designs.tripod_isometry:build_isometry_tripod",
        "MirrorTripodParameters": "designs.tripod_parameters:MirrorTripodParameters",
        "build_mirror_tripod": "designs.tripod_mirror:build_mirror_tripod",
    },
    "Reading and writing files": {
        "read_sheet": "sheet.io:read_sheet",
        "read_patches": "sheet.io:read_patches",
        "write_outputs": "export.bundle:write_outputs",
        "write_mesh_outputs": "export.bundle:write_mesh_outputs",
    },
    "Reading models: analysis, advisor, comparison": {
        "analyze": "analysis:analyze",
        "advise": "advice.advisor:advise",
        "describe": "advice.advisor:describe",
        "compare_methods": "advice.compare:compare",
    },
    "Errors": {
        "NurbsfoldError": "errors:NurbsfoldError",
        "InputError": "errors:InputError",
        "NotDevelopableError": "errors:NotDevelopableError",
        "GeometryError": "errors:GeometryError",
        "FileFormatError": "errors:FileFormatError",
        "ExportError": "errors:ExportError",
    },
}
_TARGETS = {name: target for group in _PUBLIC.values() for name, target in group.items()}
# the core names spelt out (for static tools: pyflakes, IDEs), then the others
__all__ = ["NurbsCurve", "DevelopablePatch", "Tolerance", "DEFAULT_TOLERANCE", "NurbsfoldError",
           "InputError", "NotDevelopableError", "GeometryError", "FileFormatError", "ExportError"]
__all__ += [name for name in _TARGETS if name not in __all__]


def __getattr__(name: str):
    """Load a public name from its module on first use (PEP 562) and keep it here."""
    target = _TARGETS.get(name)
    if target is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    module, attr = target.split(":")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
