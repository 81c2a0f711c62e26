"""Shop profiles: the layer names, colours, linetypes and SVG strokes of the 2D files.

Shops read the layers of a flat pattern by name and colour, and they do not agree: CAD
convention draws mountains red, while in many laser shops a red hairline means *cut*.  A profile
maps each pattern layer (:data:`nurbsfold.sheet.pattern.ALL_LAYERS`) to a :class:`LayerStyle` — the
DXF layer name, ACI colour and linetype, and the SVG stroke — and says which SVG to write
(``svg = "drawing"``, the pattern with the DXF's layers, or ``"origami-simulator"``, see
:mod:`nurbsfold.export.origami_svg`).  Built-in profiles (:data:`BUILTIN`):

``default``
    Today's layers: OUTLINE white/black, MOUNTAIN red dash-dot, VALLEY blue dashed, RULINGS grey;
    perforations green, scores magenta; SVG strokes 0.25 mm (rulings 0.1 mm).
``laser``
    Cut red (DXF layer ``CUT``, ACI 1, SVG ``#ff0000``), perforation green (``PERFORATE``), score
    blue (``SCORE``), creases left as lines cyan (``MARK_MOUNTAIN``) and magenta (``MARK_VALLEY``),
    rulings grey (``RULINGS``, not to be cut); every SVG stroke a hairline of 0.00035 mm (0.001 pt,
    what Illustrator-style laser drivers read as a vector line).
``origami-simulator``
    The SVG Origami Simulator imports: border black, mountain red, valley blue, rulings yellow
    (facets), polylines only, stroke-opacity the fold angle.

A profile file is TOML; every table is optional and a layer left out keeps the ``default``
style::

    name = "my-shop"
    svg = "drawing"                 # or "origami-simulator"
    [layers.OUTLINE]
    name = "CUT"                    # DXF layer name and SVG group id
    color = 1                       # AutoCAD colour index 1..255
    linetype = "CONTINUOUS"         # one of ezdxf's standard linetypes
    stroke = "#ff0000"              # SVG stroke colour
    stroke_width = 0.00035          # SVG stroke width, mm
    dasharray = ""                  # SVG dashes, mm ("" for none)

Examples
--------
>>> laser = load_profile("laser")
>>> laser.style("OUTLINE").name, laser.style("OUTLINE").color, laser.style("OUTLINE").stroke
('CUT', 1, '#ff0000')
>>> load_profile("default").style("MOUNTAIN").svg_attributes()
{'stroke': '#ff0000', 'stroke-width': '0.25', 'stroke-dasharray': '6 1.5 1 1.5'}
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import InputError
from ..sheet.pattern import ALL_LAYERS

SVG_KINDS = ("drawing", "origami-simulator")
_LINETYPES = ("CONTINUOUS", "CENTER", "CENTERX2", "CENTER2", "DASHED", "DASHEDX2", "DASHED2",
              "PHANTOM", "PHANTOMX2", "PHANTOM2", "DASHDOT", "DASHDOTX2", "DASHDOT2", "DOT", "DOTX2",
              "DOT2", "DIVIDE", "DIVIDEX2", "DIVIDE2")
_HEX = re.compile(r"^#[0-9a-fA-F]{6}$")
_KEYS = {"name", "color", "linetype", "description", "stroke", "stroke_width", "dasharray"}


def _width(mm: float) -> str:
    return f"{mm:.6f}".rstrip("0").rstrip(".")


@dataclass(frozen=True)
class LayerStyle:
    """How one pattern layer is drawn: DXF ``name``, ACI ``color``, ``linetype`` and
    ``description``; SVG ``stroke``, ``stroke_width`` (mm) and ``dasharray`` (mm, "" for none)."""

    name: str
    color: int
    linetype: str
    description: str
    stroke: str
    stroke_width: float
    dasharray: str = ""

    def svg_attributes(self) -> dict:
        """The SVG stroke attributes of the layer's group."""
        out = {"stroke": self.stroke, "stroke-width": _width(self.stroke_width)}
        if self.dasharray:
            out["stroke-dasharray"] = self.dasharray
        return out


@dataclass(frozen=True)
class Profile:
    """A shop profile: a :class:`LayerStyle` per pattern layer and the kind of SVG."""

    name: str
    layers: dict = field(default_factory=dict)
    svg: str = "drawing"

    def style(self, layer: str) -> LayerStyle:
        """The style of the pattern layer ``layer``."""
        return self.layers[layer]

    def as_dict(self) -> dict:
        return {"name": self.name, "svg": self.svg,
                "layers": {k: {"name": v.name, "color": v.color, "stroke": v.stroke}
                           for k, v in self.layers.items()}}


_DEFAULT = Profile("default", {
    "OUTLINE": LayerStyle("OUTLINE", 7, "Continuous", "cut line", "#000000", 0.25),
    "MOUNTAIN": LayerStyle("MOUNTAIN", 1, "DASHDOT", "mountain fold", "#ff0000", 0.25, "6 1.5 1 1.5"),
    "VALLEY": LayerStyle("VALLEY", 5, "DASHED", "valley fold", "#0000ff", 0.25, "4 2"),
    "RULINGS": LayerStyle("RULINGS", 8, "Continuous", "rulings (construction, not cut)", "#b4b4b4", 0.1),
    "PERFORATION": LayerStyle("PERFORATION", 3, "Continuous", "perforation dashes (cut through)",
                              "#00a000", 0.25),
    "SCORE": LayerStyle("SCORE", 6, "Continuous", "score lines (cut part way)", "#c000c0", 0.25),
})
_HAIR = 0.00035      # mm: 0.001 pt
_LASER = Profile("laser", {
    "OUTLINE": LayerStyle("CUT", 1, "Continuous", "cut through", "#ff0000", _HAIR),
    "MOUNTAIN": LayerStyle("MARK_MOUNTAIN", 4, "Continuous", "mountain fold line (mark)", "#00ffff", _HAIR),
    "VALLEY": LayerStyle("MARK_VALLEY", 6, "Continuous", "valley fold line (mark)", "#ff00ff", _HAIR),
    "RULINGS": LayerStyle("RULINGS", 8, "Continuous", "rulings (construction, not cut)", "#b4b4b4", _HAIR),
    "PERFORATION": LayerStyle("PERFORATE", 3, "Continuous", "perforation dashes (cut through)",
                              "#00ff00", _HAIR),
    "SCORE": LayerStyle("SCORE", 5, "Continuous", "score (cut part way)", "#0000ff", _HAIR),
})
_ORIGAMI = Profile("origami-simulator", {
    **_DEFAULT.layers,
    "OUTLINE": LayerStyle("BORDER", 7, "Continuous", "border", "#000000", 0.25),
    "MOUNTAIN": LayerStyle("MOUNTAIN", 1, "Continuous", "mountain fold", "#ff0000", 0.25),
    "VALLEY": LayerStyle("VALLEY", 5, "Continuous", "valley fold", "#0000ff", 0.25),
    "RULINGS": LayerStyle("FACETS", 2, "Continuous", "rulings as facet lines", "#ffff00", 0.25),
}, svg="origami-simulator")

#: The built-in profiles by name.
BUILTIN = {p.name: p for p in (_DEFAULT, _LASER, _ORIGAMI)}


def _layer_style(base: LayerStyle, table, where: str) -> LayerStyle:
    if not isinstance(table, dict):
        raise InputError(f"{where}: expected a table of style keys")
    unknown = sorted(set(table) - _KEYS)
    if unknown:
        raise InputError(f"{where}: unknown keys {unknown} (known: {sorted(_KEYS)})")
    style = replace(base, **{k: v for k, v in table.items()})
    if not (isinstance(style.name, str) and re.fullmatch(r"[A-Za-z0-9_\-]+", style.name)):
        raise InputError(f"{where}.name: a layer name of letters, digits, '_' and '-', got {style.name!r}")
    if not (isinstance(style.color, int) and 1 <= style.color <= 255):
        raise InputError(f"{where}.color: an AutoCAD colour index 1..255, got {style.color!r}")
    if not (isinstance(style.linetype, str) and style.linetype.upper() in _LINETYPES):
        raise InputError(f"{where}.linetype: one of {list(_LINETYPES)}, got {style.linetype!r}")
    if not (isinstance(style.stroke, str) and _HEX.match(style.stroke)):
        raise InputError(f"{where}.stroke: a colour #rrggbb, got {style.stroke!r}")
    if not (isinstance(style.stroke_width, (int, float)) and style.stroke_width > 0):
        raise InputError(f"{where}.stroke_width: a positive width in mm, got {style.stroke_width!r}")
    if not (isinstance(style.dasharray, str) and re.fullmatch(r"[0-9. ]*", style.dasharray)):
        raise InputError(f"{where}.dasharray: mm lengths separated by spaces, got {style.dasharray!r}")
    return replace(style, stroke_width=float(style.stroke_width))


def profile_from_toml(text: str, where: str = "profile") -> Profile:
    """A :class:`Profile` from the TOML ``text`` (the module text gives the format); ``where``
    names the source in errors."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: not valid TOML ({exc})") from None
    unknown = sorted(set(data) - {"name", "svg", "layers"})
    if unknown:
        raise InputError(f"{where}: unknown keys {unknown} (known: name, svg, layers)")
    svg = data.get("svg", "drawing")
    if svg not in SVG_KINDS:
        raise InputError(f"{where}: svg must be one of {SVG_KINDS}, got {svg!r}")
    tables = data.get("layers", {})
    if not isinstance(tables, dict):
        raise InputError(f"{where}: layers must be a table")
    bad = sorted(set(tables) - set(ALL_LAYERS))
    if bad:
        raise InputError(f"{where}: unknown pattern layers {bad} (known: {list(ALL_LAYERS)})")
    layers = {k: _layer_style(v, tables[k], f"{where}: layers.{k}") if k in tables else v
              for k, v in _DEFAULT.layers.items()}
    names = [s.name for s in layers.values()]
    if len(set(names)) != len(names):
        raise InputError(f"{where}: two pattern layers share one layer name ({names})")
    return Profile(str(data.get("name", Path(where).stem)), layers, svg)


def load_profile(name_or_file) -> Profile:
    """A built-in profile by name (:data:`BUILTIN`) or a profile from a TOML file.

    Raises
    ------
    InputError
        For an unknown name, an unreadable file or a profile that breaks the format.
    """
    if isinstance(name_or_file, Profile):
        return name_or_file
    text = str(name_or_file)
    if text in BUILTIN:
        return BUILTIN[text]
    path = Path(text)
    if not path.is_file():
        raise InputError(f"--profile {text!r}: neither a built-in profile ({', '.join(BUILTIN)}) "
                         "nor a file")
    try:
        source = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"--profile {text!r}: cannot read it ({exc})") from None
    return profile_from_toml(source, str(path))
