"""PNG preview: the folded 3D shape beside the flat pattern.

Rendered with matplotlib's object API (:class:`matplotlib.figure.Figure` on a
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`), so no global backend or pyplot
state is touched.  The image is rendered into memory and written atomically.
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


def _check_grid(i: int, grid) -> np.ndarray:
    g = np.asarray(grid, dtype=float)
    if g.ndim != 3 or g.shape[2] != 3 or min(g.shape[:2]) < 2:
        raise InputError(f"panels_3d[{i}]: expected an (m, n, 3) grid with m, n >= 2, got {g.shape}")
    return g


_PAPER = np.array([0.93, 0.87, 0.70])
_LIGHT = np.array([-0.4, -0.5, 0.77]) / np.linalg.norm([-0.4, -0.5, 0.77])


def _facecolors(g: np.ndarray) -> np.ndarray:
    """Light, two-sided Lambert shading of a grid (both sides of the paper are lit alike)."""
    du = np.gradient(g, axis=0)
    dv = np.gradient(g, axis=1)
    n = np.cross(du, dv)
    norm = np.linalg.norm(n, axis=2, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    lum = 0.6 + 0.4 * np.abs(n @ _LIGHT)
    rgb = np.clip(lum[..., None] * _PAPER, 0, 1)
    return np.concatenate([rgb, np.ones(rgb.shape[:2] + (1,))], axis=2)


def _facet_colors(facets: list) -> np.ndarray:
    """The same two-sided Lambert shading for planar polygons (Newell normals)."""
    n = np.array([np.cross(f, np.roll(f, -1, axis=0)).sum(axis=0) for f in facets]).reshape(-1, 3)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    rgb = np.clip((0.6 + 0.4 * np.abs(n @ _LIGHT))[:, None] * _PAPER, 0, 1)
    return np.concatenate([rgb, np.ones((len(rgb), 1))], axis=1)


def _check_facets(facets) -> list:
    out = []
    for i, f in enumerate(facets):
        p = np.asarray(f, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3 or len(p) < 3:
            raise InputError(f"facets[{i}]: expected a (k, 3) polygon with k >= 3, got shape {p.shape}")
        out.append(p)
    return out


def draw_folded(ax, panels, creases, facets=()) -> None:
    pts = []
    if len(facets):
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        ax.add_collection3d(Poly3DCollection(facets, facecolors=_facet_colors(facets), linewidths=0.2,
                                             edgecolors=(0.5, 0.45, 0.35, 0.3)))
        pts += facets
    for g in panels:
        ax.plot_surface(g[..., 0], g[..., 1], g[..., 2], facecolors=_facecolors(g), shade=False,
                        rstride=1, cstride=1, linewidth=0.2, edgecolor=(0.5, 0.45, 0.35, 0.3),
                        antialiased=True)
        pts.append(g.reshape(-1, 3))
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
    if pts:
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = hi - lo
        pad = max(float(span.max()), 1e-9) * 0.02
        ranges = np.maximum(span, pad)
        centre = (lo + hi) / 2
        for setter, c, r in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, ranges):
            setter(c - r / 2 - pad, c + r / 2 + pad)
        ax.set_box_aspect(tuple(ranges + 2 * pad))
    ax.set_title("folded")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def draw_flat(ax, pattern: FlatPattern) -> None:
    for layer in LAYERS:
        color, style, width = LAYER_COLORS[layer]
        for k, item in enumerate(pattern.by_layer(layer)):
            p = dense_points(item.curve)
            ax.plot(p[:, 0], p[:, 1], color=color, linestyle=style, linewidth=width,
                    label=layer.lower() if k == 0 else None)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("flat pattern (mm)")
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
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=_DPI)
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
