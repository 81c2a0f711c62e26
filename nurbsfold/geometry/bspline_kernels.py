"""scipy's compiled B-spline routines (de Boor evaluation, the least-squares QR steps) without
the rest of ``scipy.interpolate``.

The routines live in the extension module ``scipy.interpolate._dierckx``, which needs only
numpy; importing it the usual way runs the package's ``__init__`` first, and that imports
``scipy.optimize``, ``scipy.special``, ``scipy.linalg``, ``scipy.sparse`` and ``scipy.fft``
(0.5–1 s, most of the start of a run that only builds and exports a model).  :func:`dierckx`
loads the extension module alone, under its own name (so that the package, imported later by
whatever needs it, finds it and does not load it twice), and falls back to the usual import
wherever that fails.

>>> import numpy as np
>>> k = dierckx()
>>> t = np.array([0.0, 0, 1, 1])                  # the line from 2 to 5, degree 1
>>> k.evaluate_spline(t, np.array([[2.0], [5.0]]), 1, np.array([0.5]), 0, True).ravel().tolist()
[3.5]
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys

NAME = "scipy.interpolate._dierckx"


def dierckx():
    """The module ``scipy.interpolate._dierckx``, loaded alone if ``scipy.interpolate`` is not
    loaded yet."""
    if NAME in sys.modules:
        return sys.modules[NAME]
    if "scipy.interpolate" not in sys.modules:
        try:
            import scipy

            folder = os.path.join(os.path.dirname(scipy.__file__), "interpolate")
            for suffix in importlib.machinery.EXTENSION_SUFFIXES:
                path = os.path.join(folder, "_dierckx" + suffix)
                if os.path.isfile(path):
                    loader = importlib.machinery.ExtensionFileLoader(NAME, path)
                    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(NAME, loader, origin=path))
                    loader.exec_module(module)
                    sys.modules[NAME] = module
                    return module
        except ImportError:       # pragma: no cover - another layout: the usual import below
            pass
    from scipy.interpolate import _dierckx

    return _dierckx
