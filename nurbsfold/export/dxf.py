"""DXF export of a flat pattern: exact splines on cut / mountain / valley / rulings layers.

The drawing is DXF R2010 in millimetres (``$INSUNITS = 4``, metric linetypes), or DXF R12 on
request (``version="R12"``: its header has no ``$INSUNITS``, so the unit is said in a comment,
group 999, at the top of the file).  Layer names, colours and linetypes come from a shop profile
(:mod:`nurbsfold.export.profiles`; today's layers by default).  With ``curves="spline"`` (the
default) curves keep their exact NURBS definition: a two-pole degree-1 curve becomes a ``LINE``, a longer degree-1
curve an ``LWPOLYLINE`` (the same point set, exactly; closed when its last pole repeats its
first, e.g. a mesh outline loop), every other curve a ``SPLINE`` whose
degree, knots, control points and weights are those of the :class:`~nurbsfold.geometry.nurbs.NurbsCurve`
unchanged (2D poles at ``z = 0``).  With ``curves="arcs"`` or ``"polyline"`` every curve is
one LWPOLYLINE (R12: POLYLINE) of arcs (bulges) or straight segments within ``tolerance``, and
the outline one closed polyline per boundary loop (:mod:`nurbsfold.export.cutter_curves`).
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from ..atomic import atomic_write
from ..errors import InputError
from ..geometry.nurbs import NurbsCurve
from ..sheet.pattern import TOOLING_LAYERS, FlatPattern
from .cutter_curves import CURVE_MODES, cutter_drawing, path_bounds
from .profiles import load_profile

#: Layer name -> (ACI colour, linetype, description) of the default profile.
LAYER_STYLES = {k: (v.color, v.linetype, v.description) for k, v in load_profile("default").layers.items()}
#: The DXF versions written.
VERSIONS = ("R2010", "R12")
#: The comment at the top of an R12 file, whose header cannot carry the unit.
R12_UNIT_COMMENT = "nurbsfold flat pattern; units: millimetres (mm)"

_INSUNITS_MM = 4


def _layers_used(rulings: bool, pattern: FlatPattern | None = None) -> list[str]:
    names = ["OUTLINE", "MOUNTAIN", "VALLEY"]
    if rulings:
        names.append("RULINGS")
    if pattern is not None:
        names += [layer for layer in TOOLING_LAYERS if pattern.by_layer(layer)]
    return names


def _add_path(msp, path, layer: str, r12: bool) -> None:
    """Add a cutter path as one LWPOLYLINE (R12: POLYLINE) with bulges."""
    points = [(float(x), float(y), float(b)) for (x, y), b in zip(path.points, np.r_[path.bulges, 0.0])]
    if r12:
        msp.add_polyline2d(points, format="xyb", close=path.closed, dxfattribs={"layer": layer})
    else:
        msp.add_lwpolyline(points, format="xyb", close=path.closed, dxfattribs={"layer": layer})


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
    from ezdxf.entities import Spline

    spline = msp.add_spline(dxfattribs=attribs)
    spline.dxf.degree = curve.degree
    spline.control_points = [(float(x), float(y), 0.0) for x, y in poles]
    spline.knots = [float(k) for k in curve.knots]
    flags = Spline.PLANAR
    if curve.weights is not None:
        spline.weights = [float(w) for w in curve.weights]
        flags |= Spline.RATIONAL
    spline.dxf.flags = flags


def check_options(curves: str, tolerance: float, version: str) -> None:
    """Raise :class:`InputError` for an unknown curve mode or DXF version, a tolerance that is not
    a positive number, or R12 with splines (R12 has no SPLINE entity)."""
    if curves not in CURVE_MODES:
        raise InputError(f"--curves: must be one of {CURVE_MODES}, got {curves!r}")
    if version not in VERSIONS:
        raise InputError(f"--dxf-version: must be one of {VERSIONS}, got {version!r}")
    if not (isinstance(tolerance, (int, float)) and np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"--tolerance: must be a positive number of mm, got {tolerance!r}")
    if version == "R12" and curves == "spline":
        raise InputError("--dxf-version R12: R12 has no SPLINE entity; use --curves arcs or polyline")


def build_dxf(pattern: FlatPattern, *, rulings: bool = True, profile="default", curves: str = "spline",
              tolerance: float = 0.01, version: str = "R2010"):
    """Build the DXF document of ``pattern`` in memory.

    Parameters
    ----------
    pattern:
        The flat pattern (mm).
    rulings:
        Include the ``RULINGS`` layer and its curves.
    profile:
        A shop profile (name, file or :class:`~nurbsfold.export.profiles.Profile`).
    curves:
        ``"spline"`` (exact NURBS), ``"arcs"`` (biarcs) or ``"polyline"``.
    tolerance:
        Largest distance of the exact curves from the arcs or polylines, mm.
    version:
        ``"R2010"`` or ``"R12"`` (not with splines).

    Returns
    -------
    ezdxf.document.Drawing
        The drawing with the pattern layers and entities.
    """
    import ezdxf           # loaded by the first drawing: the options and their checks need it not

    check_options(curves, tolerance, version)
    profile = load_profile(profile)
    r12 = version == "R12"
    if r12:
        doc = ezdxf.new("R12", setup=["linetypes"])
    else:
        doc = ezdxf.new("R2010", setup=["linetypes"], units=_INSUNITS_MM)
    # ezdxf writes one CLASS per entity type in use, in the order of a set of type names (which
    # follows the process's string hash seed): give it the types sorted, so that the CLASSES
    # section, and the file, is the same from one process to the next
    db = doc.entitydb
    db.dxf_types_in_use = lambda: sorted({entity.dxftype() for entity in db.values()})
    if not r12:
        doc.header["$INSUNITS"] = _INSUNITS_MM
        doc.header["$MEASUREMENT"] = 1
    doc.header["$LTSCALE"] = 1.0
    for name in _layers_used(rulings, pattern):
        style = profile.style(name)
        layer = doc.layers.add(style.name, color=style.color, linetype=style.linetype)
        if not r12:
            layer.description = style.description
    msp = doc.modelspace()
    if curves == "spline":
        for item in pattern.curves:
            if item.layer == "RULINGS" and not rulings:
                continue
            _add_curve(msp, item.curve, profile.style(item.layer).name)
        box = pattern.bounds() if pattern.curves else None
    else:
        drawing = cutter_drawing(pattern, curves, tolerance)
        items = [(lay, p) for lay, _, p in drawing.items if rulings or lay != "RULINGS"]
        for layer, path in items:
            _add_path(msp, path, profile.style(layer).name, r12)
        box = path_bounds([p for _, p in items]) if items else None
    if box is not None:
        xmin, ymin, xmax, ymax = box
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
    import ezdxf

    previous = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = bool(on) or previous
    try:
        yield
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = previous


def write_dxf(pattern: FlatPattern, path, *, rulings: bool = True, deterministic: bool = False,
              profile="default", curves: str = "spline", tolerance: float = 0.01,
              version: str = "R2010") -> Path:
    """Write ``pattern`` as a DXF R2010 (or R12) file in mm, atomically.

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
    profile, curves, tolerance, version:
        As for :func:`build_dxf`.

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
        build_dxf(pattern, rulings=rulings, profile=profile, curves=curves, tolerance=tolerance,
                  version=version).write(buffer)
    text = buffer.getvalue()
    if version == "R12":
        text = f"999\n{R12_UNIT_COMMENT}\n" + text
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)
