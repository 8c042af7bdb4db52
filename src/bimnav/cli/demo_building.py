"""``bimnav demo-building``: the demo building written as an IFC4 file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bimnav.cli._options import upper_floor_option
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
    demo_building = commands.add_parser("demo-building", help="write the demo building as an IFC4 file")
    demo_building.add_argument("out", metavar="OUT.ifc", type=Path)
    demo_building.add_argument("--as-built", type=Path, metavar="ASBUILT.ifc",
                               help="also write the site as built, unlike its model: a partition between BUREAU 202 "
                                    "and 203 not built, an extra one across HALL CENTRAL, pallets against door D04 "
                                    "and in CORRIDOR SUD (the same GlobalIds for what both have)")
    upper_floor_option(demo_building)
    demo_building.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.ifc.demo import write_demo_building

    for out in (args.out, args.as_built):
        if out is not None and out.suffix.lower() != ".ifc":
            raise BimnavError(f"{out}: the output file must end in .ifc")
    if args.as_built is not None and args.as_built.resolve() == args.out.resolve():
        raise BimnavError(f"{args.as_built}: the as-built variant needs a file of its own")
    print(f"wrote {write_demo_building(args.out, upper_floor=args.upper_floor)}", file=sys.stderr)
    if args.as_built is not None:
        written = write_demo_building(args.as_built, as_built=True, upper_floor=args.upper_floor)
        print(f"wrote {written} (as built)", file=sys.stderr)
    return 0
