"""``bimnav export-3d``: the building in 3-D as a glTF binary (``.glb``) for viewers and engines."""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.cli._context import print_json
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
    export = commands.add_parser(
        "export-3d", help="the building in 3-D as a glTF binary (.glb)",
        description="Write every element's body (IfcOpenShell's geometry, as the import reads it) as a glTF 2.0 "
                    "binary: one node per element named by its GlobalId, with its IFC class, name, storey and "
                    "materials in the node's extras; a material per IFC class and material (glass transparent); "
                    "metres, in the map frame of `bimnav map` turned to glTF's +Y up (map x, y, z -> glTF x, z, "
                    "-y); the storeys as groups, lowest first.",
    )
    export.add_argument("file", metavar="FILE.ifc", type=Path)
    export.add_argument("-o", "--out", required=True, type=Path, metavar="BUILDING.glb")
    export.add_argument("--storey", metavar="NAME", help="only the elements of this storey (name or GlobalId)")
    export.add_argument("--openings", action="store_true",
                        help="cut the openings of walls and slabs (doorways, windows): slower; the import, and so "
                             "the default, leaves them closed, the doors and windows standing in them")
    export.add_argument("--json", action="store_true", help="print what was written as JSON")
    export.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.out.suffix.lower() != ".glb":
        raise BimnavError(f"{args.out}: the output file must end in .glb")
    if args.out.exists() and args.out.is_dir():
        raise BimnavError(f"{args.out}: a folder, not a file")
    from bimnav.app.exports.gltf import write_gltf
    from bimnav.ifc.bodies import read_bodies

    bodies = read_bodies(args.file, storey=args.storey, openings=args.openings)
    if not bodies.bodies:
        where = f" on storey {args.storey!r}" if args.storey else ""
        raise BimnavError(f"{args.file}: no element{where} has a body to export")
    summary = write_gltf(bodies, args.out)
    if args.json:
        print_json({"file": str(summary.path), "elements": summary.elements, "storeys": summary.storeys,
                    "triangles": summary.triangles, "materials": summary.materials})
    else:
        print(f"{summary.path}: {summary.elements} elements on {summary.storeys} storeys, "
              f"{summary.triangles} triangles, {summary.materials} materials")
    return 0
