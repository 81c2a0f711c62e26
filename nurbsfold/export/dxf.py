"""DXF export of a flat pattern: exact splines on cut / mountain / valley / rulings layers.

The drawing is DXF R2010 in millimetres (``$INSUNITS = 4``, metric linetypes).  Curves keep
their exact NURBS definition: a two-pole degree-1 curve becomes a ``LINE``, a longer degree-1
curve an ``LWPOLYLINE`` (the same point set, exactly; closed when its last pole repeats its
first, e.g. a mesh outline loop), every other curve a ``SPLINE`` whose
degree, knots, control points and weights are those of the :class:`~nurbsfold.geometry.nurbs.NurbsCurve`
unchanged (2D poles at ``z = 0``).
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import ezdxf
import numpy as np
from ezdxf.entities import Spline

from ..geometry.nurbs import NurbsCurve
from ..sheet.pattern import FlatPattern
from ..atomic import atomic_write

#: Layer name -> (ACI colour, linetype, description).
LAYER_STYLES = {
    "OUTLINE": (7, "Continuous", "cut line"),
    "MOUNTAIN": (1, "DASHDOT", "mountain fold"),
    "VALLEY": (5, "DASHED", "valley fold"),
    "RULINGS": (8, "Continuous", "rulings (construction, not cut)"),
}

_INSUNITS_MM = 4


def _layers_used(rulings: bool) -> list[str]:
    names = ["OUTLINE", "MOUNTAIN", "VALLEY"]
    if rulings:
        names.append("RULINGS")
    return names


def _add_curve(msp, curve: NurbsCurve, layer: str) -> None:
    """Add ``curve`` to the modelspace ``msp`` as LINE, LWPOLYLINE or SPLINE."""
    attribs = {"layer": layer}
    poles = np.asarray(curve.poles, dtype=float)
    if curve.degree == 1:
        if len(poles) == 2:
            msp.add_line(tuple(poles[0]), tuple(poles[1]), dxfattribs=attribs)
        elif len(poles) > 3 and np.array_equal(poles[0], poles[-1]):
            msp.add_lwpolyline([tuple(p) for p in poles[:-1]], format="xy", close=True, dxfattribs=attribs)
        else:
            msp.add_lwpolyline([tuple(p) for p in poles], format="xy", dxfattribs=attribs)
        return
    spline = msp.add_spline(dxfattribs=attribs)
    spline.dxf.degree = curve.degree
    spline.control_points = [(float(x), float(y), 0.0) for x, y in poles]
    spline.knots = [float(k) for k in curve.knots]
    flags = Spline.PLANAR
    if curve.weights is not None:
        spline.weights = [float(w) for w in curve.weights]
        flags |= Spline.RATIONAL
    spline.dxf.flags = flags


def build_dxf(pattern: FlatPattern, *, rulings: bool = True):
    """Build the DXF document of ``pattern`` in memory.

    Parameters
    ----------
    pattern:
        The flat pattern (mm).
    rulings:
        Include the ``RULINGS`` layer and its curves.

    Returns
    -------
    ezdxf.document.Drawing
        An R2010 drawing with the pattern layers and entities.
    """
    doc = ezdxf.new("R2010", setup=["linetypes"], units=_INSUNITS_MM)
    # ezdxf writes one CLASS per entity type in use, in the order of a set of type names (which
    # follows the process's string hash seed): give it the types sorted, so that the CLASSES
    # section, and the file, is the same from one process to the next
    db = doc.entitydb
    db.dxf_types_in_use = lambda: sorted({entity.dxftype() for entity in db.values()})
    doc.header["$INSUNITS"] = _INSUNITS_MM
    doc.header["$MEASUREMENT"] = 1
    doc.header["$LTSCALE"] = 1.0
    for name in _layers_used(rulings):
        color, linetype, description = LAYER_STYLES[name]
        layer = doc.layers.add(name, color=color, linetype=linetype)
        layer.description = description
    msp = doc.modelspace()
    for item in pattern.curves:
        if item.layer == "RULINGS" and not rulings:
            continue
        _add_curve(msp, item.curve, item.layer)
    if pattern.curves:
        xmin, ymin, xmax, ymax = pattern.bounds()
        # ezdxf copies the modelspace layout's extents into $EXTMIN/$EXTMAX when it writes the
        # file (its "empty" default 1e20 / -1e20 otherwise): set them there, and in the header
        # for the document in memory
        msp.dxf.extmin = doc.header["$EXTMIN"] = (xmin, ymin, 0.0)
        msp.dxf.extmax = doc.header["$EXTMAX"] = (xmax, ymax, 0.0)
    return doc


@contextlib.contextmanager
def _fixed_metadata(on: bool):
    """While active (and ``on``), ezdxf writes fixed metadata: dates 2000-01-01, constant GUIDs
    and marker strings instead of time stamps, so the same drawing gives the same bytes."""
    previous = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = bool(on) or previous
    try:
        yield
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = previous


def write_dxf(pattern: FlatPattern, path, *, rulings: bool = True, deterministic: bool = False) -> Path:
    """Write ``pattern`` as a DXF R2010 file in mm, atomically.

    Parameters
    ----------
    pattern:
        The flat pattern (mm).
    path:
        The output file.
    rulings:
        Include the ``RULINGS`` layer (grey, colour 8) and its curves.
    deterministic:
        Write fixed metadata instead of the current time and random GUIDs (``$TDCREATE``,
        ``$TDUPDATE``, ``$VERSIONGUID``, ``$FINGERPRINTGUID``, ezdxf's marker), so that the same
        pattern gives the same bytes.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ExportError
        If the file cannot be written.
    """
    buffer = io.StringIO()
    with _fixed_metadata(deterministic):      # ezdxf stamps the document when created and written
        build_dxf(pattern, rulings=rulings).write(buffer)
    text = buffer.getvalue()
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)
