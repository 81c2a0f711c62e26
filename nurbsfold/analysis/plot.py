"""The analysis picture: the folded form with every patch coloured by its kind and its rulings
drawn, beside the flat pattern (same colours) when the input has one (a FoldedModel, a MeshModel,
a FOLD file with a crease pattern).  Creases are red (mountain) / blue (valley), the worst point of
every warped patch is marked.

Rendered with matplotlib's object API on an Agg canvas (no pyplot state).
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field

import numpy as np

from ..export.preview import fit_3d_axes

#: Fill colour of every patch kind.
KIND_COLORS = {
    "plane": "#c9d6e3",
    "cylinder": "#f2b36b",
    "cone": "#8fcf8f",
    "tangent": "#b99be0",
    "general": "#f0e07a",
    "non-developable": "#e05a5a",
}
_CREASE = {"M": ("red", "-."), "V": ("blue", "--")}


@dataclass
class Drawing:
    """Polygons (with the kind of their patch), rulings and creases, folded (3D) and flat (2D)."""

    polygons3d: list = field(default_factory=list)
    kinds3d: list = field(default_factory=list)
    rulings3d: list = field(default_factory=list)
    creases3d: list = field(default_factory=list)        # (polyline, assignment)
    marks3d: list = field(default_factory=list)          # worst points of warped patches
    facet_edges: bool = True                             # draw the polygons' edges (a mesh's facets)
    polygons2d: list = field(default_factory=list)
    kinds2d: list = field(default_factory=list)
    rulings2d: list = field(default_factory=list)
    creases2d: list = field(default_factory=list)

    @property
    def flat(self) -> bool:
        return bool(self.polygons2d)


def render(analysis) -> bytes:
    """PNG bytes of ``analysis.drawing`` (see the module docstring)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    d: Drawing = analysis.drawing or Drawing()
    fig = Figure(figsize=(13.0, 6.5) if d.flat else (8.0, 7.0), dpi=130)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 2 if d.flat else 1, 1, projection="3d")
    ax.computed_zorder = False          # rulings and creases stay visible through the surface
    pts = []
    if d.polygons3d:
        colors = [KIND_COLORS.get(k, "#cccccc") for k in d.kinds3d]
        ax.add_collection3d(Poly3DCollection(d.polygons3d, facecolors=colors, edgecolors=(0.3, 0.3, 0.3, 0.15),
                                             linewidths=0.2 if d.facet_edges else 0.0, alpha=0.95, zorder=1))
        pts.append(np.vstack(d.polygons3d))
    if d.rulings3d:
        ax.add_collection3d(Line3DCollection(d.rulings3d, colors="0.15", linewidths=0.7, alpha=0.8, zorder=5))
    for poly, asg in d.creases3d:
        color, style = _CREASE.get(asg, ("black", "-"))
        p = np.asarray(poly)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=color, linestyle=style, linewidth=1.6, zorder=10)
        pts.append(p)
    for m in d.marks3d:
        ax.scatter([m[0]], [m[1]], [m[2]], color="darkred", marker="x", s=60, zorder=11)
    if pts:
        fit_3d_axes(ax, np.vstack(pts), 0.03)
    ax.set_title("folded form: patch kinds and rulings")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    if d.flat:
        ax2 = fig.add_subplot(1, 2, 2)
        ax2.add_collection(PolyCollection(d.polygons2d, facecolors=[KIND_COLORS.get(k, "#cccccc") for k in d.kinds2d],
                                          edgecolors=(0.3, 0.3, 0.3, 0.15), linewidths=0.2))
        if d.rulings2d:
            ax2.add_collection(LineCollection(d.rulings2d, colors="0.25", linewidths=0.6))
        for poly, asg in d.creases2d:
            color, style = _CREASE.get(asg, ("black", "-"))
            p = np.asarray(poly)
            ax2.plot(p[:, 0], p[:, 1], color=color, linestyle=style, linewidth=1.4)
        ax2.autoscale_view()
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.set_title("flat pattern (mm)")
        ax2.grid(True, linewidth=0.3, alpha=0.5)
    present = [k for k in KIND_COLORS if k in set(d.kinds3d)]
    handles = [Patch(facecolor=KIND_COLORS[k], edgecolor="0.4", label=k) for k in present]
    from matplotlib.lines import Line2D

    handles += [Line2D([], [], color="red", linestyle="-.", label="mountain"),
                Line2D([], [], color="blue", linestyle="--", label="valley"),
                Line2D([], [], color="0.25", label="rulings")]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize="small", frameon=False)
    import textwrap

    fig.suptitle(textwrap.fill(f"{analysis.name}: {analysis.verdict['summary']}", 120), fontsize="medium")
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


# ----------------------------------------------------------------------------- builders
def brep_drawing(result, source, size: float) -> Drawing:
    """The drawing of a B-rep analysis (``result``: :class:`~nurbsfold.analysis.brep.BrepResult`)."""
    from .surfaces import occt

    occ = occt()

    d = Drawing(facet_edges=False)
    for patch, face in zip(result.patches, result.faces):
        v, t, _ = occ.triangulate(face, 2e-3 * size)
        d.polygons3d += list(v[t])
        d.kinds3d += [patch.kind] * len(t)
        d.rulings3d += [np.asarray(s) for s in patch.rulings]
        d.marks3d += [w.worst_point for w in patch.warped]
    d.creases3d = [(np.asarray(c.polyline), c.assignment) for c in result.creases]
    model = getattr(source, "model", None)
    if model is not None:
        _model_flat(d, model, result.patches)
    return d


def _model_flat(d: Drawing, model, patches) -> None:
    """The flat pattern of a FoldedModel: panel outlines coloured by the kind found for them."""
    for panel, patch in zip(model.panels, patches):
        u = np.linspace(*panel.domain, 49)
        lower = panel.points2d(u, np.zeros_like(u))
        upper = panel.points2d(u[::-1], np.ones_like(u))
        d.polygons2d.append(np.vstack([lower, upper]))
        d.kinds2d.append(patch.kind)
        if patch.kind not in ("plane", "non-developable"):
            us = np.linspace(*panel.domain, 9)[1:-1]
            a, b = panel.points2d(us, np.zeros_like(us)), panel.points2d(us, np.ones_like(us))
            d.rulings2d += [np.array([x, y]) for x, y in zip(a, b)]
    for c in model.creases:
        u = np.linspace(*c.domain, 97)
        d.creases2d.append((c.points2d(u), c.assignment))


def mesh_drawing(result, mesh, creases_vertices) -> Drawing:
    """The drawing of a mesh analysis (``result``: :class:`~nurbsfold.analysis.meshes.MeshResult`)."""
    d = Drawing()
    kinds = [result.patches[r].kind for r in result.region]
    p3, p2 = mesh.vertices3d, mesh.vertices2d
    d.polygons3d = [p3[list(f)] for f in mesh.faces]
    d.kinds3d = kinds
    e = mesh.interior_edges[result.bent]
    d.rulings3d = list(p3[e])
    d.marks3d = [w.worst_point for p in result.patches for w in p.warped]
    d.creases3d = [(np.asarray(c.polyline), c.assignment) for c in result.creases]
    if p2 is not None:
        d.polygons2d = [p2[list(f)] for f in mesh.faces]
        d.kinds2d = kinds
        d.rulings2d = list(p2[e])
        d.creases2d = [(p2[np.asarray(line)], c.assignment) for line, c in zip(creases_vertices, result.creases)]
    return d
