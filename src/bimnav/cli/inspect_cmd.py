"""``bimnav inspect``: what bimnav extracted from an IFC file (named apart from the standard library's
``inspect``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bimnav.cli._context import load, print_building, robot, site
from bimnav.cli._options import model_option, robot_option


def add_parser(commands: argparse._SubParsersAction) -> None:
    inspect = commands.add_parser("inspect", help="what bimnav extracted from an IFC file")
    inspect.add_argument("file", metavar="FILE.ifc", type=Path)
    inspect.add_argument("--json", action="store_true", help="print JSON instead of a table")
    inspect.add_argument(
        "--no-space-boundaries", action="store_true",
        help="link doors to spaces from geometry only, ignoring the model's IfcRelSpaceBoundary",
    )
    model_option(inspect)
    inspect.add_argument("--write-rooms", type=Path, metavar="OUT.ifc",
                         help="write the rooms derived from walls and doors into a copy of the model, as IfcSpace "
                              "with their space boundaries (the model itself is never written)")
    robot_option(inspect)
    inspect.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.ifc import cache as building_cache

    building = load(args)
    if args.write_rooms is not None:
        from bimnav.ifc.rooms_out import write_rooms

        path = write_rooms(args.file, args.write_rooms, building)
        print(f"wrote {sum(s.derived for s in building.spaces)} derived rooms into {path}", file=sys.stderr)
    joined = None
    if building.spaces:  # the islands of a building and robot seen before: read from the cache
        made = robot(args)
        joined = building_cache.derived("connectivity", (building, made), lambda: _connectivity(building, args))
    print_building(building, args.json, joined)
    return 0


def _connectivity(building, args: argparse.Namespace):
    from bimnav.navigation.connectivity import connectivity

    return connectivity(site(building, args))
