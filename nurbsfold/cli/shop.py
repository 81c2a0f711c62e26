"""The shop options of the commands that write a flat pattern: profile, curves, DXF version and
crease tooling (``--profile``, ``--curves``, ``--tolerance``, ``--dxf-version``, ``--mountain``,
``--valley``, ``--cut``, ``--bridge``, ``--back-side``); see :mod:`nurbsfold.export.shop`."""

from __future__ import annotations

from .common import number

_positive = number(float, lambda v: v > 0, "a positive number of mm")


def add_shop_options(parser) -> None:
    """Add the shop options to an argparse (sub)parser."""
    g = parser.add_argument_group("shop (DXF and SVG for cutters)")
    g.add_argument("--profile", default="default", metavar="NAME|FILE",
                   help="layer names, colours, linetypes and SVG strokes: default, laser, "
                        "origami-simulator, or a TOML file (default: default)")
    g.add_argument("--curves", choices=["spline", "arcs", "polyline"], default="spline",
                   help="curves as exact splines (default), biarcs (lines and arcs) or polylines")
    g.add_argument("--tolerance", type=_positive, default=0.01, metavar="MM",
                   help="largest distance of the arcs or polylines from the exact curves, mm (default 0.01)")
    g.add_argument("--dxf-version", choices=["R2010", "R12"], default="R2010",
                   help="DXF version (R12 needs --curves arcs or polyline; default R2010)")
    for which in ("mountain", "valley"):
        g.add_argument(f"--{which}", choices=["line", "perforate", "score"], default="line",
                       help=f"how the {which} creases are made: drawn line (default), perforated "
                            "(dashes), scored (own layer)")
    g.add_argument("--cut", type=_positive, default=3.0, metavar="MM",
                   help="perforation: dash length along the crease, mm (default 3)")
    g.add_argument("--bridge", type=_positive, default=1.0, metavar="MM",
                   help="perforation: uncut bridge between dashes, mm (default 1; half at the ends)")
    g.add_argument("--back-side", action="store_true",
                   help="write the valley scores mirrored on NAME-back.dxf, to score from the back")


def shop_options(args):
    """The :class:`~nurbsfold.export.shop.ShopOptions` of parsed ``args``."""
    from ..export.shop import ShopOptions
    from ..export.tooling import Tooling

    tooling = Tooling(mountain=args.mountain, valley=args.valley, cut=args.cut, bridge=args.bridge,
                      back=args.back_side)
    return ShopOptions(profile=args.profile, curves=args.curves, tolerance=args.tolerance,
                       dxf_version=args.dxf_version, tooling=tooling)

