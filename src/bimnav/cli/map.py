"""``bimnav map``: a storey's Nav2 map, masks, semantic map, route graph and preview."""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.cli import positive
from bimnav.cli._context import load, print_json, robot
from bimnav.cli._options import model_option, robot_option, site_options


def add_parser(commands: argparse._SubParsersAction) -> None:
    maps = commands.add_parser(
        "map", help="Nav2 map, keep-out and glass masks, semantic map, route graph and a preview",
        description="Export one storey (or, with --all-storeys, each in a folder of its own): map.yaml/.pgm "
                    "(Nav2 map_server), keepout_mask and glass_mask (Nav2 costmap filter masks), "
                    "semantic_map.json, route_graph.geojson (Nav2 Route Server) and preview.png.",
    )
    maps.add_argument("file", metavar="FILE.ifc", type=Path)
    maps.add_argument("-o", "--out", required=True, type=Path, metavar="DIR")
    model_option(maps)
    levels = maps.add_mutually_exclusive_group()
    levels.add_argument("--storey", metavar="NAME",
                        help="storey name or id (default: the one with most rooms); only its elements are read")
    levels.add_argument("--all-storeys", action="store_true",
                        help="every storey with rooms or walls, each in DIR/<storey name>/")
    maps.add_argument("--resolution", type=positive, metavar="M",
                      help="cell size in metres (default: the grid's own, 0.05)")
    site_options(maps)
    robot_option(maps)
    maps.add_argument("--json", action="store_true", help="print the written files as JSON")
    maps.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.exports.map_export import export_maps
    from bimnav.grid.frame import RESOLUTION_M

    building = load(args, storey=args.storey)
    written = export_maps(building, args.out, storey=args.storey, resolution_m=args.resolution or RESOLUTION_M,
                          hazards=args.hazard, closed_doors=args.closed_door, robot=robot(args),
                          all_storeys=args.all_storeys)
    if args.json:
        print_json({"files": [str(p) for p in written]})
    else:
        print("\n".join(str(p) for p in written))
    return 0
