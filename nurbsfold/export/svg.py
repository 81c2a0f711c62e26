"""SVG export of a flat pattern, written by hand (no dependency beyond numpy).

The drawing is in millimetres: ``width``/``height`` carry the ``mm`` unit and the ``viewBox``
uses the pattern coordinates with ``y`` negated, so the picture reads as in the DXF (y up).
Every layer is one ``<g id="LAYER">`` with the stroke style of the DXF layer, both from a shop
profile (:mod:`nurbsfold.export.profiles`); the tooling layers (perforation, score) only when
they hold curves.

Curves are written exactly where SVG allows it and sampled otherwise:

* polynomial curves of degree <= 3 become ``<path>`` elements of line / quadratic / cubic Bézier
  segments, obtained by knot insertion (exact);
* rational curves and higher degrees become ``<polyline>`` elements whose chord error is below
  ``tolerance`` (adaptive subdivision until the deviation at the midpoint and quarter points of
  every chord is below a quarter of the tolerance).

With ``curves="arcs"`` or ``"polyline"`` every curve is one ``<path>`` of ``A`` (circular arc)
or ``L`` segments from :mod:`nurbsfold.export.cutter_curves`, each outline loop one closed path.
"""

from __future__ import annotations

from math import comb, factorial
from pathlib import Path

import numpy as np

from ..atomic import atomic_write
from ..errors import InputError
from ..geometry.nurbs import NurbsCurve
from ..sheet.pattern import LAYERS, TOOLING_LAYERS, FlatPattern
from .cutter_curves import CURVE_MODES, adaptive_parameters, arc_geometry, cutter_drawing, path_bounds



def _fmt(v: float) -> str:
    s = f"{v:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _xy(p) -> str:
    """A point in SVG user units (y negated)."""
    return f"{_fmt(p[0])},{_fmt(-p[1])}"


def bezier_segments(curve: NurbsCurve) -> list[np.ndarray]:
    """The Bézier segments of a polynomial B-spline, exactly, all spans at once.

    On the span [a, b] (h = b − a) the curve is the polynomial with Taylor coefficients
    c_j = h^j C^(j)(a) / j! (the B-spline's one-sided derivatives at a), whose Bernstein control
    points are P_i = Σ_{j<=i} binom(i, j) / binom(p, j) · c_j — the points knot insertion
    gives, to rounding.

    Parameters
    ----------
    curve:
        A non-rational clamped curve.

    Returns
    -------
    list of numpy.ndarray
        One ``(degree + 1, dim)`` array of Bézier control points per non-empty knot span.
    """
    if curve.is_rational:
        raise ValueError("bezier_segments: rational curves have no polynomial Bézier form")
    p = curve.degree
    bp = curve.breakpoints
    a, h = bp[:-1], np.diff(bp)
    derivs = curve.derivatives(a, p) if p <= 3 else _all_derivatives(curve, a, p)
    taylor = np.stack([derivs[j] * (h[:, None] ** j / factorial(j)) for j in range(p + 1)], axis=1)
    mix = np.array([[comb(i, j) / comb(p, j) if j <= i else 0.0 for j in range(p + 1)]
                    for i in range(p + 1)])
    points = np.einsum("ij,sjd->sid", mix, taylor)                 # (spans, p + 1, dim)
    points[:, 0] = curve(a)                                           # the span ends exactly
    points[:, -1] = curve(bp[1:])
    return list(points)


def _all_derivatives(curve: NurbsCurve, u, order: int) -> list[np.ndarray]:
    """Derivatives up to ``order`` (beyond 3) of a polynomial curve, from its derivative curves."""
    from ..geometry.patch import _derivative_curve

    out, c = [curve(u)], curve
    for _ in range(order):
        c = _derivative_curve(c) if c.degree > 1 else None
        out.append(c(u) if c is not None else np.zeros_like(out[0]))
    return out


def _title(title: str) -> str:
    """A ``<title>`` element, its text escaped (xml.sax.saxutils loads urllib: on first use)."""
    from xml.sax.saxutils import escape

    return f"<title>{escape(title)}</title>" if title else ""


def _curve_element(curve: NurbsCurve, tolerance: float, title: str) -> str:
    inner = _title(title)
    if not curve.is_rational and curve.degree <= 3:
        cmd = {1: "L", 2: "Q", 3: "C"}[curve.degree]
        segs = bezier_segments(curve)
        d = [f"M {_xy(segs[0][0])}"]
        d += [f"{cmd} " + " ".join(_xy(p) for p in seg[1:]) for seg in segs]
        return f'<path d="{" ".join(d)}">{inner}</path>'
    pts = curve(adaptive_parameters(curve, tolerance))
    return f'<polyline points="{" ".join(_xy(p) for p in pts)}">{inner}</polyline>'


def _path_element(path, title: str) -> str:
    """A cutter path as ``<path>``: ``L`` for straight segments, ``A`` for arcs (y negated, so
    a counter-clockwise arc has sweep flag 0), ``Z`` for a closed loop."""
    d = [f"M {_xy(path.points[0])}"]
    for a, b, bulge in path.segments():
        if bulge == 0.0:
            d.append(f"L {_xy(b)}")
            continue
        _, r, _, sweep = arc_geometry(a, b, bulge)
        d.append(f"A {_fmt(r)} {_fmt(r)} 0 {int(abs(sweep) > np.pi)} {int(sweep < 0)} {_xy(b)}")
    if path.closed:
        d.append("Z")
    inner = _title(title)
    return f'<path d="{" ".join(d)}">{inner}</path>'


def _layer_elements(pattern: FlatPattern, layer: str, curves: str, tolerance: float, drawing) -> list[str]:
    if drawing is not None:
        return [_path_element(path, name) for name, path in drawing.by_layer(layer)]
    return [_curve_element(item.curve, tolerance, item.name) for item in pattern.by_layer(layer)]


def svg_text(pattern: FlatPattern, *, rulings: bool = True, tolerance: float = 0.01,
             margin: float = 0.0, profile="default", curves: str = "spline") -> str:
    """The SVG document of ``pattern`` as a string.

    Parameters
    ----------
    pattern:
        The flat pattern (mm).
    rulings:
        Include the ``RULINGS`` group.
    tolerance:
        Chord error of sampled curves, mm.
    margin:
        Blank border around the pattern bounds, mm.
    profile:
        A shop profile (name, file or :class:`~nurbsfold.export.profiles.Profile`) for the
        group ids and strokes.
    curves:
        ``"spline"`` (exact Bézier paths where SVG allows), ``"arcs"`` or ``"polyline"``
        (cutter paths within ``tolerance``).

    Returns
    -------
    str
        A standalone SVG 1.1 document.
    """
    from .profiles import load_profile

    if curves not in CURVE_MODES:
        raise InputError(f"--curves: must be one of {CURVE_MODES}, got {curves!r}")
    profile = load_profile(profile)
    drawing = None if curves == "spline" else cutter_drawing(pattern, curves, tolerance)
    if drawing is None:
        xmin, ymin, xmax, ymax = pattern.bounds()
    else:
        xmin, ymin, xmax, ymax = path_bounds([p for lay, _, p in drawing.items if rulings or lay != "RULINGS"])
    x0, y0 = xmin - margin, -(ymax + margin)
    w, h = xmax - xmin + 2 * margin, ymax - ymin + 2 * margin
    lines = [
        '<?xml version="1.0" encoding="UTF-8" standalone="no"?>',
        '<svg xmlns="http://www.w3.org/2000/svg" version="1.1" '
        f'width="{_fmt(w)}mm" height="{_fmt(h)}mm" '
        f'viewBox="{_fmt(x0)} {_fmt(y0)} {_fmt(w)} {_fmt(h)}">',
    ]
    from xml.sax.saxutils import quoteattr

    layers = [*LAYERS, *(layer for layer in TOOLING_LAYERS if pattern.by_layer(layer))]
    for layer in layers:
        if layer == "RULINGS" and not rulings:
            continue
        layer_style = profile.style(layer)
        style = " ".join(f"{k}={quoteattr(v)}" for k, v in layer_style.svg_attributes().items())
        lines.append(f'  <g id="{layer_style.name}" fill="none" stroke-linecap="round" {style}>')
        for element in _layer_elements(pattern, layer, curves, tolerance, drawing):
            lines.append("    " + element)
        lines.append("  </g>")
    lines.append("</svg>")
    return "\n".join(lines) + "\n"


def write_svg(pattern: FlatPattern, path, *, rulings: bool = True, tolerance: float = 0.01,
              margin: float = 0.0, profile="default", curves: str = "spline") -> Path:
    """Write ``pattern`` as an SVG drawing in mm, atomically.

    Parameters
    ----------
    pattern:
        The flat pattern (mm).
    path:
        The output file.
    rulings:
        Include the ``RULINGS`` group (light grey, thin).
    tolerance:
        Chord error of the sampled (rational or high-degree) curves, mm.
    margin:
        Blank border around the pattern bounds, mm.
    profile, curves:
        As for :func:`svg_text`.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ExportError
        If the file cannot be written.
    """
    text = svg_text(pattern, rulings=rulings, tolerance=tolerance, margin=margin, profile=profile,
                    curves=curves)
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)
