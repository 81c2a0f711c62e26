"""``nurbsfold isometry``: method (a) on the user's own mesh."""

from __future__ import annotations

import sys
import time

from .._words import count
from .common import Progress, SolveProgress, add_outputs, add_solver_options, indices, number, output_name, unconverged

_angle = number(float, lambda v: 0 <= v < 180, "an angle in [0, 180) degrees")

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
    """Add ``isometry`` to an argparse sub-parsers object (what ``parser.add_subparsers()``
    returned)."""
    m = subparsers.add_parser("isometry", help="make a folded OBJ mesh isometric to its flat pattern (method a)",
                              description=ISOMETRY)
    m.add_argument("input", help="OBJ file of the folded mesh")
    m.add_argument("--flat", metavar="FLAT.obj", help="OBJ file of the planar twin, same faces (default: flatten)")
    m.add_argument("--anchor", action="append", metavar="I,J,...",
                   help="vertices held where they are, counted from 0 in the OBJ's order (repeatable)")
    add_solver_options(m, "1e-12 newton, 1e-10 relax")
    m.add_argument("--crease-angle", type=_angle, default=None, metavar="DEG",
                   help="edges folding more than this are creases (default 20)")
    add_outputs(m)
    m.set_defaults(func=run)


def run(args) -> int:
    """``nurbsfold isometry``: method (a) on an OBJ mesh, all outputs."""
    from ..export.bundle import output_steps, write_outputs
    from ..methods.isometry.on_mesh import DEFAULT_CREASE_ANGLE, isometry_on_mesh, read_meshes

    name = output_name(args)
    anchors = indices(args.anchor)
    crease_angle = DEFAULT_CREASE_ANGLE if args.crease_angle is None else args.crease_angle
    t0 = time.perf_counter()
    mesh = read_meshes(args.input, args.flat)
    t_read = time.perf_counter() - t0
    result = isometry_on_mesh(mesh, anchors=anchors, method=args.solver, tol=args.tol, max_iter=args.max_iter,
                              crease_angle=crease_angle, name=name, progress=SolveProgress(args.quiet, args.tol or (1e-10 if args.solver == "relax" else 1e-12)))
    if not args.quiet and sys.stderr.isatty():
        sys.stderr.write("\n")
    progress = Progress(output_steps(args.outputs), args.quiet)
    report = write_outputs(
        result.mesh_model, args.output, name, thickness=args.thickness, offset=args.offset, neutral=args.neutral,
        method="a (isometry enforcement)",
        parameters={"input": str(args.input), "flat": args.flat, "anchors": anchors, "solver": args.solver,
                    "tol": args.tol, "max_iter": args.max_iter, "crease_angle_deg": crease_angle},
        outputs=args.outputs, timings={"read": t_read, "solve": result.build_time}, progress=progress,
        extra_report={"solve": result.as_dict()})
    progress.done()
    m, mesh_info = report["metrics"], report["mesh"]
    print(f"{name}: {m['vertices']} vertices, {m['faces']} faces, {count(mesh_info['panels'], 'panel')}, "
          f"{count(mesh_info['creases'], 'crease')}; isometry {m['isometry']:.1e}, quads planar {m['planarity']:.1e}, "
          f"angle defect {m['angle_defect']:.1e} rad; equalize {result.equalize.iterations} iterations "
          f"({args.solver}{unconverged(result.equalize)}), twin {'given' if result.flatten is None else 'flattened'}")
    print(f"wrote {len(report['files'])} files to {args.output}: {', '.join(report['files'])}")
    return 0
