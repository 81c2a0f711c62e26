"""Python's cyclic garbage collector paused while one model is built, exported or read.

Such work allocates hundreds of thousands of objects on top of the hundreds of thousands that the
imports of OpenCascade, scipy and matplotlib leave alive, and the collector's full passes re-check
all of them (0.3–1 s of a run) to find almost nothing: numpy arrays and OCCT handles are freed by
reference counting as they go.  The few cycles of the work (a preview figure) are collected after
it, once the collector runs again.

>>> import gc
>>> with paused():
...     gc.isenabled()
False
>>> gc.isenabled()
True
"""

from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def paused():
    """A block run with the cyclic collector disabled; it is enabled again after the block if
    it was before."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
