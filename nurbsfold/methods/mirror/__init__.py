"""Method (c): mirror reflection (the paper, section 2(c)).

- :mod:`.reflection`: fold a model by reflecting it in planes, and the collision check.

The names of :mod:`.reflection` are re-exported here (``nurbsfold.methods.mirror.mirror_fold``).
"""

from .reflection import mirror_fold, require_no_collisions

__all__ = ["mirror_fold", "require_no_collisions"]
