"""``bimnav demo``: the operator GUI on the built-in demo building."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from bimnav.cli._context import print_building
from bimnav.cli._options import server_options, storey_options, upper_floor_option
from bimnav.cli.serve import serve_building, server_start


def add_parser(commands: argparse._SubParsersAction) -> None:
    demo = commands.add_parser("demo", help="the main job: the operator GUI on the built-in demo building",
                               description="Open the operator GUI on the demo building with the simulated robot "
                                           "(or, with --robot ros2, a robot on the ROS 2 network).")
    server_options(demo)
    storey_options(demo)
    upper_floor_option(demo)
    demo.add_argument("--json", action="store_true", help="only print the demo building's summary as JSON")
    demo.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """The demo building, written as IFC and read back like any model, in the operator GUI."""
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    start = None if args.json else server_start(args)
    with tempfile.TemporaryDirectory(prefix="bimnav-demo-") as folder:
        def read():
            return load_building(write_demo_building(Path(folder) / "bimnav-demo.ifc", upper_floor=args.upper_floor))

        if start is None:
            print_building(read(), True)
            return 0
        serve_building(read, args, start, name="bimnav-demo.ifc")  # read once the server listens
    return 0
