"""The ``construct`` and ``isometry`` commands: methods (b) and (a) on the user's own input.

:func:`register` adds them to the ``nurbsfold`` sub-command parser::

    nurbsfold construct INPUT.step (--apex X,Y,Z | --direction DX,DY,DZ [--length MM])
                        (--through P1 --through P2 | --through P1 --tangent TX,TY,TZ) [--face K] ...
    nurbsfold isometry MESH.obj [--flat FLAT.obj] [--anchor I,J,...] [--solver newton|relax] ...

The commands parse their arguments and call the library:
:func:`nurbsfold.methods.sheet_step.construct_on_sheet` and
:func:`nurbsfold.methods.mesh_isometry.isometry_on_mesh`, then write the seven files with
:func:`nurbsfold.export.bundle.write_outputs` / :func:`nurbsfold.export.mesh_outputs.write_mesh_outputs`.
Every error is one line on stderr with exit code 2 and leaves the output folder as it was.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from .cli import _Progress, _SolveProgress, _number, _summary, _thickness
from .cli_shop import add_shop_options
from .errors import InputError

_WORDS = {2: "two", 3: "three"}


def _numbers(text: str, option: str, counts=(3,), names: str = "X,Y,Z") -> list[float]:
    """Comma-separated finite numbers, as many as one of ``counts``."""
    try:
        values = [float(x) for x in text.replace(" ", "").split(",")]
    except ValueError:
        values = []
    if len(values) not in counts or not all(math.isfinite(v) for v in values):
        want = " or ".join(_WORDS[c] for c in counts)
        raise InputError(f"{option} {text!r}: expected {want} finite numbers {names}")
    return values


def _indices(texts) -> list[int]:
    out = []
    for text in texts or []:
        for part in text.replace(" ", "").split(","):
            try:
                out.append(int(part))
            except ValueError:
                raise InputError(f"--anchor {text!r}: expected vertex indices I,J,... (whole numbers "
                                 "counted from 0)") from None
    return out


_POINT = "U,V or X,Y,Z"
_angle = _number(float, lambda v: 0 <= v < 180, "an angle in [0, 180) degrees")
_length = _number(float, lambda v: v > 0, "a positive length in mm")

CONSTRUCT = (
    "Method (b) on a sheet of your own: read a developable face from a STEP file, generate a cone "
    "(--apex) or a cylinder (--direction) across the crease found in closed form on every ruling, "
    "through two points (--through twice) or through a point with a tangent (--through, --tangent), "
    "and write NAME.step (solid), NAME-surface.step, NAME.dxf, NAME.svg, NAME.fold, NAME.png and "
    "NAME.json: the trimmed face and the generated panel, joined by the crease (a file of several "
    "faces: --face K picks the input, the others are left out). A crease point is U,V (the face's "
    "patch parameters: u along its curved direction, v in [0, 1] along its rulings) or X,Y,Z (a "
    "point on the surface, within 1e-4 of its size). The tangent's component along the surface "
    "normal is dropped. The summary and the report give the construction's own residual, its "
    "isometry error: how far the crease misses the cone's (or cylinder's) condition in 3D against "
    "2D, relative to the face's size.")

ISOMETRY = (
    "Method (a) on a mesh of your own: read a folded OBJ mesh (triangles and quads) and its planar "
    "twin (--flat, an OBJ with the same faces in a plane z = const), or flatten it by least squares; "
    "move the folded mesh (and a flattened twin) until every edge and quad diagonal has its twin's "
    "length and every quad is planar, starting from the given mesh (a soft pull towards it fades "
    "out) with the --anchor vertices locked; then write NAME.step (per-face prisms), "
    "NAME-surface.step, NAME.dxf, NAME.svg, NAME.fold, NAME.png and NAME.json. A mesh file knows "
    "no creases: interior edges folding more than --crease-angle degrees (default 20) are the "
    "creases, chained into polylines and drawn on the DXF's MOUNTAIN or VALLEY layer by the sign "
    "of each edge's fold angle (valley: towards the pattern's +z side; faces are re-ordered to run "
    "counter-clockwise in the pattern); every other interior edge is drawn on RULINGS; faces "
    "joined across non-crease edges are one panel.")


def register(subparsers) -> None:
    """Add ``construct`` and ``isometry`` to an argparse sub-parsers object (what
    ``parser.add_subparsers()`` returned)."""
    c = subparsers.add_parser("construct", help="generate a cone or cylinder across a constructive crease "
                              "on a STEP face (method b)", description=CONSTRUCT)
    c.add_argument("input", help="STEP file with the developable face(s) of the sheet")
    gen = c.add_mutually_exclusive_group(required=True)
    gen.add_argument("--apex", metavar="X,Y,Z", help="generate a cone with this apex (mm)")
    gen.add_argument("--direction", metavar="DX,DY,DZ", help="generate a cylinder with this ruling direction")
    c.add_argument("--length", type=_length, metavar="MM",
                   help="cylinder: length of its rulings in mm (default: the input's longest ruling)")
    c.add_argument("--through", action="append", required=True, metavar="P",
                   help=f"a point of the crease on the input, {_POINT} (twice: P1 and P2; once with --tangent)")
    c.add_argument("--tangent", metavar="TX,TY,TZ", help="the crease's direction at P1 (input 2)")
    c.add_argument("--face", type=_number(int, lambda v: v >= 1, "1 or more"), metavar="K",
                   help="the input face, counted from 1 (needed when the file has several)")
    c.add_argument("--choose", type=int, choices=[0, 1], default=None,
                   help="which of the two 2D solutions (default: the one whose pattern does not overlap the input)")
    _outputs(c)
    add_shop_options(c)
    c.set_defaults(func=cmd_construct)

    m = subparsers.add_parser("isometry", help="make a folded OBJ mesh isometric to its flat pattern (method a)",
                              description=ISOMETRY)
    m.add_argument("input", help="OBJ file of the folded mesh")
    m.add_argument("--flat", metavar="FLAT.obj", help="OBJ file of the planar twin, same faces (default: flatten)")
    m.add_argument("--anchor", action="append", metavar="I,J,...",
                   help="vertices held where they are, counted from 0 in the OBJ's order (repeatable)")
    m.add_argument("--solver", choices=["newton", "relax"], default="newton",
                   help="newton (sparse Levenberg-Marquardt, default) or relax (Kangaroo-style dynamic relaxation)")
    m.add_argument("--crease-angle", type=_angle, default=None, metavar="DEG",
                   help="edges folding more than this are creases (default 20)")
    _outputs(m)
    m.set_defaults(func=cmd_isometry)


def _outputs(p) -> None:
    p.add_argument("--thickness", type=_thickness, default=1.0, metavar="T",
                   help="sheet thickness of the STEP solid in mm (default 1.0)")
    p.add_argument("-o", "--output", default="out", metavar="DIR", help="output folder (default: out)")
    p.add_argument("--name", default=None, help="name of the output files (default: the input's stem)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress display")


def _name(args) -> str:
    name = args.name if args.name is not None else Path(args.input).stem
    if not name or name in (".", "..") or any(c in name for c in "/\\\0"):
        raise InputError(f"--name {name!r}: expected a file name without folders")
    return name


def cmd_construct(args) -> int:
    """``nurbsfold construct``: one constructive step on a STEP face, all outputs."""
    from .cli_shop import shop_options

    from .export.bundle import write_outputs
    from .io import read_patches
    from .methods.constructive import Cone, Cylinder
    from .methods.sheet_step import construct_on_sheet

    name = _name(args)
    if args.apex is not None:
        if args.length is not None:
            raise InputError("--length applies to --direction (a cylinder) only")
        generator = Cone(_numbers(args.apex, "--apex"))
    else:
        generator = Cylinder(_numbers(args.direction, "--direction", names="DX,DY,DZ"), args.length)
    points = [_numbers(p, f"--through #{i + 1}", (2, 3), _POINT) for i, p in enumerate(args.through)]
    if args.tangent is None:
        if len(points) != 2:
            raise InputError(f"--through given {len(points)} time(s): give two crease points, or one with --tangent")
        inputs = {"through": points}
    else:
        if len(points) != 1:
            raise InputError(f"--through given {len(points)} times with --tangent: give one crease point")
        inputs = {"tangent": (points[0], _numbers(args.tangent, "--tangent", names="TX,TY,TZ"))}
    t0 = time.perf_counter()
    patches = read_patches(args.input)
    t_read = time.perf_counter() - t0
    step = construct_on_sheet(patches, generator, face=args.face, choose=args.choose, name=name, **inputs)
    t_build = time.perf_counter() - t0 - t_read
    progress = _Progress(9, args.quiet)
    info = step.as_dict()
    report = write_outputs(
        step.model, args.output, name, thickness=args.thickness, method="b (constructive)",
        parameters={"input": str(args.input), "face": args.face, "choose": args.choose,
                    "apex": args.apex, "direction": args.direction, "length_mm": args.length,
                    "through": args.through, "tangent": args.tangent},
        timings={"read": t_read, "construct": t_build}, progress=progress,
        extra_report={"construction": info}, shop=shop_options(args))
    progress.done()
    _summary(report, args.output)
    crease = report["metrics"]["creases"][0]
    print(f"construction: a {info['generated_kind']} across the crease, isometry error "
          f"{info['isometry_error']:.1e} (of the face's size); crease {crease['length_3d']:.6g} mm folded, "
          f"{crease['length_2d']:.6g} mm flat, {crease['assignment']}")
    return 0


def cmd_isometry(args) -> int:
    """``nurbsfold isometry``: method (a) on an OBJ mesh, all outputs."""
    from .export.mesh_outputs import MESH_STEPS, write_mesh_outputs
    from .methods.mesh_isometry import DEFAULT_CREASE_ANGLE, isometry_on_mesh, read_meshes

    name = _name(args)
    anchors = _indices(args.anchor)
    crease_angle = DEFAULT_CREASE_ANGLE if args.crease_angle is None else args.crease_angle
    t0 = time.perf_counter()
    mesh = read_meshes(args.input, args.flat)
    t_read = time.perf_counter() - t0
    result = isometry_on_mesh(mesh, anchors=anchors, method=args.solver, crease_angle=crease_angle,
                              name=name, progress=_SolveProgress(args.quiet))
    if not args.quiet and sys.stderr.isatty():
        sys.stderr.write("\n")
    progress = _Progress(MESH_STEPS, args.quiet)
    report = write_mesh_outputs(
        result.mesh_model, args.output, name, thickness=args.thickness, method="a (isometry enforcement)",
        parameters={"input": str(args.input), "flat": args.flat, "anchors": anchors, "solver": args.solver,
                    "crease_angle_deg": crease_angle},
        timings={"read": t_read, "solve": result.build_time}, progress=progress,
        extra_report={"solve": result.as_dict()})
    progress.done()
    m, mesh_info = report["metrics"], report["mesh"]
    print(f"{name}: {m['vertices']} vertices, {m['faces']} faces, {mesh_info['panels']} panels, "
          f"{mesh_info['creases']} creases; isometry {m['isometry']:.1e}, quads planar {m['planarity']:.1e}, "
          f"angle defect {m['angle_defect']:.1e} rad; equalize {result.equalize.iterations} iterations "
          f"({args.solver}), twin {'given' if result.flatten is None else 'flattened'}")
    print(f"wrote {len(report['files'])} files to {args.output}: {', '.join(report['files'])}")
    return 0
