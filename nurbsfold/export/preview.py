"""PNG preview: the folded 3D shape beside the flat pattern.

Rendered with matplotlib's object API (:class:`matplotlib.figure.Figure` on a
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`), so no global backend or pyplot
state is touched.  The image is rendered into memory, encoded by PIL (8-bit RGB where every
pixel is opaque, zlib at its fastest level: as small here) and written atomically.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..sheet.pattern import LAYERS, FlatPattern, dense_points
from ..atomic import atomic_write

#: Layer name -> (matplotlib colour, line style, line width) of the flat view.
LAYER_COLORS = {
    "OUTLINE": ("black", "-", 1.2),
    "MOUNTAIN": ("red", "-.", 1.0),
    "VALLEY": ("blue", "--", 1.0),
    "RULINGS": ("0.75", "-", 0.5),
}

_DPI = 150
_SIZE = (12.0, 6.0)
#: The panes' places in the figure (fractions of it), fixed: what ``tight_layout`` finds for a
#: tripod, without the extra drawing of the figure that finding them costs (a third of a preview).
_LAYOUT = {"left": 0.02, "right": 0.985, "bottom": 0.065, "wspace": 0.18}


def _check_grid(i: int, grid) -> np.ndarray:
    g = np.asarray(grid, dtype=float)
    if g.ndim != 3 or g.shape[2] != 3 or min(g.shape[:2]) < 2:
        raise InputError(f"panels_3d[{i}]: expected an (m, n, 3) grid with m, n >= 2, got {g.shape}")
    return g


_PAPER = np.array([0.93, 0.87, 0.70])
_LIGHT = np.array([-0.4, -0.5, 0.77]) / np.linalg.norm([-0.4, -0.5, 0.77])


def _quads(g: np.ndarray) -> np.ndarray:
    """The quadrilaterals (k, 4, 3) of an (m, n, 3) grid, cell by cell."""
    return np.stack([g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]], axis=2).reshape(-1, 4, 3)


def _shaded(normals: np.ndarray) -> np.ndarray:
    """Light, two-sided Lambert shading (both sides of the paper are lit alike) of faces with
    the (k, 3) ``normals`` (any length), as RGBA colours."""
    norm = np.linalg.norm(normals, axis=1, keepdims=True)
    n = np.divide(normals, norm, out=np.zeros_like(normals), where=norm > 0)
    rgb = np.clip((0.6 + 0.4 * np.abs(n @ _LIGHT))[:, None] * _PAPER, 0, 1)
    return np.concatenate([rgb, np.ones((len(rgb), 1))], axis=1)


def _quad_colors(quads: np.ndarray) -> np.ndarray:
    """The shading of quadrilaterals (k, 4, 3), from the cross product of their diagonals."""
    return _shaded(np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1]))


def _facet_colors(facets: list) -> np.ndarray:
    """The same shading for planar polygons (Newell normals)."""
    return _shaded(np.array([np.cross(f, np.roll(f, -1, axis=0)).sum(axis=0) for f in facets]).reshape(-1, 3))


def _check_facets(facets) -> list:
    out = []
    for i, f in enumerate(facets):
        p = np.asarray(f, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3 or len(p) < 3:
            raise InputError(f"facets[{i}]: expected a (k, 3) polygon with k >= 3, got shape {p.shape}")
        out.append(p)
    return out


def fit_3d_axes(ax, points: np.ndarray, margin: float, exaggerate: bool = False) -> float:
    """Limits of a 3D axes around ``points`` (k, 3) at equal scale, with ``margin`` of the largest
    extent around them (a flat extent gets the margin as its size); with ``exaggerate``, the box
    of a flat-ish model is drawn with its height scaled by :func:`vertical_exaggeration`.  Returns
    the exaggeration used (1 for none)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = hi - lo
    pad = max(float(span.max()), 1e-9) * margin
    ranges = np.maximum(span, pad)
    centre = (lo + hi) / 2
    for setter, c, r in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, ranges):
        setter(c - r / 2 - pad, c + r / 2 + pad)
    exaggeration = vertical_exaggeration(span) if exaggerate else 1.0
    box = ranges + 2 * pad
    ax.set_box_aspect((box[0], box[1], box[2] * exaggeration))
    return exaggeration


def draw_folded(ax, panels, creases, facets=()) -> None:
    """Draw the folded sheet on the 3D axes ``ax``: the cells of the ``panels`` grids and the
    ``facets``, shaded, as one collection (so that they are sorted by depth together), and the
    ``creases`` (pairs of a (k, 3) polyline and a layer) over them."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    pts = [np.asarray(f) for f in facets] + [g.reshape(-1, 3) for g in panels]
    quads = np.concatenate([_quads(g) for g in panels]) if len(panels) else np.zeros((0, 4, 3))
    if len(quads) or len(facets):
        colors = np.concatenate([_quad_colors(quads), _facet_colors(facets) if len(facets) else np.zeros((0, 4))])
        ax.add_collection3d(Poly3DCollection(list(quads) + list(facets), facecolors=colors, linewidths=0.2,
                                             edgecolors=(0.5, 0.45, 0.35, 0.3)))
    for i, (poly, layer) in enumerate(creases):
        p = np.asarray(poly, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise InputError(f"creases_3d[{i}]: expected a (k, 3) polyline, got shape {p.shape}")
        if layer not in LAYER_COLORS:
            raise InputError(f"creases_3d[{i}]: layer must be one of {LAYERS}, got {layer!r}")
        color, style, width = LAYER_COLORS[layer]
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=color, linestyle=style, linewidth=width * 1.5,
                zorder=10)
        pts.append(p)
    exaggeration = fit_3d_axes(ax, np.vstack(pts), 0.02, exaggerate=True) if pts else 1.0
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):         # few ticks: their labels do not collide
        axis.set_major_locator(MaxNLocator(nbins=4))
    ax.tick_params(labelsize="small")
    ax.set_title("folded" if exaggeration == 1 else f"folded (z exaggerated ×{exaggeration:g})", y=1.0)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


#: A 3D view whose height is below this fraction of its width is drawn with the height exaggerated.
FLAT_ISH = 0.25


def vertical_exaggeration(span) -> float:
    """The factor (1, 2, 2.5, 5, 10, ... at most 20) by which the preview stretches z when the
    model's height is below :data:`FLAT_ISH` of its horizontal extent, so that the legs of a
    60 mm tall tripod over a 400 mm span show; 1 otherwise.

    >>> vertical_exaggeration([400.0, 350.0, 60.0]), vertical_exaggeration([100.0, 80.0, 60.0])
    (2.5, 1.0)
    >>> vertical_exaggeration([100.0, 100.0, 0.0])         # a flat sheet stays flat
    1.0
    """
    sx, sy, sz = (float(x) for x in span)
    width = max(sx, sy)
    if not sz > 1e-6 * width or sz >= FLAT_ISH * width:
        return 1.0
    want = 0.4 * width / sz              # the height drawn at 40% of the width
    return max(k for k in (1.0, 2.0, 2.5, 5.0, 10.0, 20.0) if k <= max(want, 1.0))


def _moments(polylines) -> np.ndarray:
    """The second moments (2, 2) about their centroid of polylines as curves (per unit length,
    exact for their straight segments): a curve sampled densely weighs no more than a straight
    edge with two points."""
    a = np.vstack([p[:-1, :2] for p in polylines])
    b = np.vstack([p[1:, :2] for p in polylines])
    length = np.linalg.norm(b - a, axis=1)
    total = max(float(length.sum()), 1e-300)
    mean = (length[:, None] * (a + b) / 2).sum(axis=0) / total
    a, b = a - mean, b - mean
    outer = lambda x, y: np.einsum("ki,kj,k->ij", x, y, length)        # noqa: E731
    return (outer(a, a) / 3 + (outer(a, b) + outer(b, a)) / 6 + outer(b, b) / 3) / total


def pattern_rotation(pattern: FlatPattern) -> float:
    """The angle (radians) that turns the flat pattern onto its principal axes (the long axis
    horizontal), or, when it has none (about as wide as long: a triangle, a square), that lays
    its longest straight outline edge horizontal.  Only the preview turns: the DXF, SVG and FOLD
    keep the pattern's coordinates.

    >>> import numpy as np
    >>> from nurbsfold import NurbsCurve
    >>> from nurbsfold.sheet.pattern import FlatPattern, PatternCurve
    >>> t = np.radians(17.0)
    >>> c, s = np.cos(t), np.sin(t)
    >>> corners = [np.array([0, 0]), np.array([100 * c, 100 * s]), np.array([100 * c - 30 * s, 100 * s + 30 * c]),
    ...            np.array([-30 * s, 30 * c])]
    >>> p = FlatPattern([PatternCurve(NurbsCurve.line(a, b), "OUTLINE")
    ...                  for a, b in zip(corners, corners[1:] + corners[:1])])
    >>> round(float(np.degrees(pattern_rotation(p))), 9)
    -17.0
    """
    outline = [dense_points(item.curve) for item in pattern.by_layer("OUTLINE")]
    if not outline:
        return 0.0
    values, vectors = np.linalg.eigh(_moments(outline))
    if values[1] > 1.2 * values[0]:
        direction = vectors[:, 1]
    else:
        def off_chord(p):                   # largest |chord x (point - start)|: 0 on a straight edge
            c, r = p[-1, :2] - p[0, :2], p[:, :2] - p[0, :2]
            return float(np.abs(c[0] * r[:, 1] - c[1] * r[:, 0]).max())

        chords = [p[-1, :2] - p[0, :2] for p in outline
                  if off_chord(p) <= 1e-9 * max(np.linalg.norm(p[-1, :2] - p[0, :2]), 1e-300) ** 2]
        if not chords:
            return 0.0
        direction = max(chords, key=np.linalg.norm)
    angle = -float(np.arctan2(direction[1], direction[0]))
    angle = (angle + np.pi / 2) % np.pi - np.pi / 2           # the axis, not its sense: (-90, 90] deg
    return 0.0 if abs(angle) < 1e-12 else angle


def _drawn_points(curve) -> np.ndarray:
    """The points a curve is drawn through: a polynomial curve of degree 1 (a ruling, a straight
    edge) is exactly the polyline of its poles; any other curve is sampled densely."""
    if curve.degree == 1 and curve.weights is None:
        return np.asarray(curve.poles, dtype=float)
    return dense_points(curve)


def draw_flat(ax, pattern: FlatPattern) -> None:
    angle = pattern_rotation(pattern)
    c, s = np.cos(angle), np.sin(angle)
    turn = np.array([[c, -s], [s, c]])
    for layer in LAYERS:
        color, style, width = LAYER_COLORS[layer]
        lines = [_drawn_points(item.curve)[:, :2] @ turn.T for item in pattern.by_layer(layer)]
        if layer == "RULINGS" and lines:        # many: one collection, and the legend's best place ignores them
            from matplotlib.collections import LineCollection

            ax.add_collection(LineCollection(lines, colors=color, linestyles=style, linewidths=width,
                                             label=layer.lower()))
            continue
        for k, p in enumerate(lines):
            ax.plot(p[:, 0], p[:, 1], color=color, linestyle=style, linewidth=width,
                    label=layer.lower() if k == 0 else None)
    ax.set_aspect("equal", adjustable="datalim")
    turned = abs(np.degrees(angle)) >= 0.05
    # y given: the title sits on the axes, without matplotlib measuring every tick label to place it
    ax.set_title("flat pattern (mm" + (f", turned {np.degrees(angle):.1f}° onto its axes)" if turned else ")"), y=1.0)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    if pattern.curves:
        ax.legend(loc="best", fontsize="small")


def render_preview(pattern: FlatPattern, panels_3d, creases_3d, title: str = "", *, facets=()) -> bytes:
    """Render the preview PNG into memory.

    Parameters
    ----------
    pattern, panels_3d, creases_3d, title, facets:
        As for :func:`write_preview`.

    Returns
    -------
    bytes
        The PNG file content.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    panels = [_check_grid(i, g) for i, g in enumerate(panels_3d)]
    polygons = _check_facets(facets)
    fig = Figure(figsize=_SIZE, dpi=_DPI)
    FigureCanvasAgg(fig)
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    draw_folded(ax3, panels, list(creases_3d), polygons)
    draw_flat(fig.add_subplot(1, 2, 2), pattern)
    if title:
        fig.suptitle(title)
    fig.subplots_adjust(top=0.885 if title else 0.93, **_LAYOUT)
    canvas = fig.canvas
    canvas.draw()
    return png_bytes(np.asarray(canvas.buffer_rgba()))


def png_bytes(pixels: np.ndarray) -> bytes:
    """The PNG file of an RGBA image (height, width, 4) of 8-bit values, by PIL: RGB where every
    pixel is opaque (a quarter less to encode), zlib at its fastest level, the preview's
    resolution and creator in its metadata."""
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    from .. import __version__

    if bool((pixels[..., 3] == 255).all()):
        pixels = np.ascontiguousarray(pixels[..., :3])
    info = PngInfo()
    info.add_text("Software", f"nurbsfold {__version__}")
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="png", compress_level=1, dpi=(_DPI, _DPI), pnginfo=info)
    return buffer.getvalue()


def write_preview(path, pattern: FlatPattern, panels_3d, creases_3d, title: str = "", *,
                  facets=()) -> Path:
    """Write a PNG with the folded 3D view beside the flat pattern, atomically.

    Parameters
    ----------
    path:
        The output file.
    pattern:
        The flat pattern (mm), drawn with layer colours at equal aspect.
    panels_3d:
        Folded panels, each an ``(m, n, 3)`` grid of surface points (drawn shaded).
    creases_3d:
        Folded creases, each a pair ``((k, 3) polyline, layer)``; ``"MOUNTAIN"`` is drawn red,
        ``"VALLEY"`` blue.
    title:
        Figure title (optional).
    facets:
        Folded planar polygons, each a ``(k, 3)`` array (a mesh's faces), drawn shaded like the
        panels; use with or instead of ``panels_3d``.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InputError
        If a grid, polygon or polyline has the wrong shape or a layer is unknown.
    ExportError
        If the file cannot be written.
    """
    data = render_preview(pattern, panels_3d, creases_3d, title, facets=facets)
    with atomic_write(path, "wb") as fh:
        fh.write(data)
    return Path(path)
