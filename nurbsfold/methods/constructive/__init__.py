"""Method (b): the constructive crease, per ruling in closed form (the paper, section 2(b)).

- :mod:`.conditions`: the generators (cone, cylinder) and the 2D apex or direction the inputs fix;
- :mod:`.construction`: one step — a cone or cylinder generated across a crease on a panel;
- :mod:`.chain`: steps in dependency order, each on its parent's panel;
- :mod:`.sheet_step`: one step on a sheet read from a file (crease points given in 3D or (u, v)).

The names of :mod:`.construction` are re-exported here (``nurbsfold.methods.constructive.construct``).

>>> from nurbsfold.methods.constructive import construct
>>> construct.__module__
'nurbsfold.methods.constructive.construction'
"""

from .construction import (Cone, Construction, Cylinder, GeneratedCone, GeneratedCylinder, construct, crease_terms,
                           solutions_2d)

__all__ = ["Cone", "Cylinder", "Construction", "GeneratedCone", "GeneratedCylinder", "construct", "crease_terms",
           "solutions_2d"]
