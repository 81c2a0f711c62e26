"""nurbsfold: exact, parametric curved-crease folding on B-rep NURBS."""

from .errors import (ExportError, FileFormatError, GeometryError, InputError,
                     NotDevelopableError, NurbsfoldError)
from .nurbs import NurbsCurve
from .patch import DevelopablePatch
from .tolerances import DEFAULT as DEFAULT_TOLERANCE, Tolerance

__version__ = "0.2.0"
__all__ = ["NurbsCurve", "DevelopablePatch", "Tolerance", "DEFAULT_TOLERANCE", "NurbsfoldError",
           "InputError", "NotDevelopableError", "GeometryError", "FileFormatError", "ExportError"]
