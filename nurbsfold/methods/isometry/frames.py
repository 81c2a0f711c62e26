"""Frames of the flat coordinate vector of method (a) (the paper's section 2(a)): the folded
``"3d"`` vertices and the planar twin's ``"2d"`` vertices stacked one after the other, each a
:class:`Frame`, together a :class:`Layout`.

Examples
--------
>>> import numpy as np
>>> layout = Layout({"3d": Frame(0, 3, 2), "2d": Frame(6, 2, 2)})    # two vertices in each frame
>>> x = np.arange(10.0)
>>> layout.size, layout.frame("2d").points(x).tolist(), layout.frame(None).cols([1]).tolist()
(10, [[6.0, 7.0], [8.0, 9.0]], [[3, 4, 5]])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError

__all__ = ["Frame", "Layout"]


@dataclass(frozen=True)
class Frame:
    """``count`` points of dimension ``dim`` stored from ``offset`` of the flat vector."""

    offset: int
    dim: int
    count: int

    def points(self, x: np.ndarray) -> np.ndarray:
        return x[self.offset:self.offset + self.dim * self.count].reshape(self.count, self.dim)

    def cols(self, vertices) -> np.ndarray:
        """Coordinate indices ``(..., dim)`` of the given vertex indices."""
        v = np.asarray(vertices, dtype=np.int64)
        return self.offset + self.dim * v[..., None] + np.arange(self.dim)


@dataclass(frozen=True)
class Layout:
    """The frames stacked in a flat coordinate vector (the first is the default)."""

    frames: dict

    @property
    def size(self) -> int:
        return sum(f.dim * f.count for f in self.frames.values())

    def frame(self, name) -> Frame:
        if name is None:
            return next(iter(self.frames.values()))
        if isinstance(name, Frame):
            return name
        if name not in self.frames:
            raise InputError(f"frame {name!r}: not in this problem (frames: {', '.join(self.frames)})")
        return self.frames[name]
