"""The scaling of the newton step on a mesh (method (a), the paper's section 2(a)): how far a step
bends the sheet, measured hinge by hinge.

:class:`TwinBending` has rows of two kinds, fixed at the start of the solve:

- **Flat hinges** (folding less than ``flat``, 1°, at the start: facet edges where the sheet is
  nearly flat): one row per hinge and coordinate axis, the first-order turn of the fold angle
  that the step's displacement field, taken along that axis, would make on the *planar twin*
  laid flat in 3D.  On a flat sheet a fold angle turns only with the displacements normal to it,
  and its gradient ``∂θ/∂z`` over the hinge's four vertices is a second difference across the
  edge: a field affine over the pattern turns no fold, a field that kinks across the edge does.
  The same weights on the ``x``, ``y`` and ``z`` displacements of the folded mesh measure the
  kink of the step there whatever its direction, in the sheet's plane too.
- **Folded hinges** (creases, and facets that bend the sheet): the Jacobian of the fold angle at
  the start, the turn of the fold in the step.  A rigid motion or a scaling of the folded mesh
  kinks over the pattern where the mesh folds, so measured by the first kind a step that moves
  or scales panels around a fold would be dear; by its fold angle it costs nothing.

In the Levenberg–Marquardt damping ``λ(I + c DᵀD)`` a step that kinks the sheet where it is flat
or turns a fold is dear, one that moves or bends panels as a whole cheap.  Measured (the README's
method (a) figures): with the fold angles' Jacobian on every hinge the basic tripod at 16 strips
kept 6 facet pleats of 0.07-0.12° (sign changes where its legs and cones are nearly flat, made on
the way by the decaying crease rods); with these rows it has none (the sign changes are
0.014-0.023°, as without damping), and the three tripods, the benchmark meshes (facets within
1.2° at 1k and 9k vertices) and the far starts take as many steps as before.  The twin's rows on
every hinge also removed the pleats but stalled the far start at 9k (1.1e-10 after 100 steps: its
6 % scaling kinks at every crease); on every hinge folding less than 20° they kinked the outline
of the Huffman example's pattern, whose facets fold 1-5° (5.5° at a strip's end, against 2.4°).

Examples
--------
A flat strip of two quads: an affine step turns no fold, a kink at the middle edge does.

>>> import numpy as np
>>> from nurbsfold.methods.isometry.frames import Frame, Layout
>>> flat = np.array([[0.0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]])
>>> layout = Layout({"3d": Frame(0, 3, 6), "2d": Frame(18, 2, 6)})
>>> x = np.concatenate([np.pad(flat, ((0, 0), (0, 1))).ravel(), flat.ravel()])
>>> d = TwinBending([[1, 4, 0, 2]])                  # the middle edge (1, 4) between the quads
>>> d.bind(layout, x)
>>> J = d.jacobian(x)
>>> affine = np.concatenate([(flat @ [[0.3, 0.1, 0.2], [-0.1, 0.3, 0.5]]).ravel(), np.zeros(12)])
>>> kink = np.concatenate([np.pad(np.abs(flat[:, :1] - 1), ((0, 0), (2, 0))).ravel(), np.zeros(12)])
>>> bool(np.allclose(J @ affine, 0)), bool(np.abs(J @ kink).max() > 1)
(True, True)

The second quad folded up 90° about that edge (a crease): turning the whole mesh turns no fold.

>>> folded = x.copy()
>>> folded[6:9], folded[15:18] = [1.0, 0, 1], [1.0, 1, 1]
>>> d.bind(layout, folded)
>>> turn = np.concatenate([np.cross([0.2, -0.1, 0.3], folded[:18].reshape(6, 3)).ravel(), np.zeros(12)])
>>> d.jacobian(folded).shape, bool(np.allclose(d.jacobian(folded) @ turn, 0))
((1, 30), True)
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from .goals import Goal, Hinge, _check_range, _index_array

__all__ = ["TwinBending"]


class TwinBending(Goal):
    """The bending of a displacement of the folded mesh (see the module docstring): for every
    hinge folding less than ``flat`` radians at the start, rows ``(hinge, axis)`` with the weights
    ``∂θ/∂z`` of the fold angle of the flat twin (laid in the plane ``z = 0``) on the
    displacements along that axis of the hinge's four vertices; then, for every other hinge, the
    fold angle's gradient at the start.  A linear map of the displacements (constant values):
    a scaling of the newton step, not a goal to solve (its residuals are zero).

    ``hinges``: ``(k, 4)`` rows ``(i, j, k, l)`` as for :class:`~.goals.Hinge`; ``frames``: the
    folded mesh's frame and its twin's."""

    units = "angle"

    def __init__(self, hinges, frames=("3d", "2d"), flat: float = np.radians(1.0), **kw):
        super().__init__(**kw)
        self.hinges = _index_array(hinges, 4, f"{self.name}: hinges")
        self.frames = tuple(frames)
        self.flat = float(flat)

    def bind(self, layout, x0):
        self._frame, twin = (layout.frame(f) for f in self.frames)
        self._pattern = None
        if self._frame.dim != 3 or twin.dim != 2 or twin.count != self._frame.count:
            raise InputError(f"{self.name}: expected a 3D frame and its 2D twin of as many vertices")
        _check_range(self, self.hinges)
        hinge = Hinge(self.hinges)                   # the fold angles of the twin laid in z = 0
        hinge.bind(layout, x0)
        x = np.array(x0, float)
        x[self._frame.cols(np.arange(self._frame.count)).ravel()] = np.pad(twin.points(x0), ((0, 0), (0, 1))).ravel()
        self._weights = hinge.jacobian_values(x).reshape(-1, 4, 3)[:, :, 2]     # ∂θ/∂z per vertex
        folded = np.abs(hinge.angles(np.asarray(x0, float))) > self.flat
        self._fold = np.flatnonzero(folded)                  # folded hinges: their fold angles' turn
        self._flat = np.flatnonzero(~folded)
        self._fold_values = hinge.jacobian_values(np.asarray(x0, float)).reshape(-1, 12)[self._fold]

    def residuals(self, x):
        return np.zeros(3 * len(self._flat) + len(self._fold))

    def jacobian_values(self, x):
        w = self._weights[self._flat]
        return np.concatenate([np.repeat(w[:, None, :], 3, axis=1).ravel(), self._fold_values.ravel()])

    def _entries(self):
        k = len(self._flat)
        cols = self.cols(self.hinges[self._flat]).transpose(0, 2, 1)           # (hinge, axis, vertex)
        folded = self.cols(self.hinges[self._fold]).reshape(-1)
        rows = np.concatenate([np.repeat(np.arange(3 * k), 4), np.repeat(np.arange(3 * k, 3 * k + len(self._fold)), 12)])
        return rows, np.concatenate([cols.reshape(-1), folded])

    def locate(self, rows):
        k, out = 3 * len(self._flat), []
        for r in rows:
            h = self.hinges[self._flat[r // 3] if r < k else self._fold[r - k]]
            out.append(f"edge ({h[0]}, {h[1]})" + (f" along {'xyz'[r % 3]}" if r < k else ""))
        return out
