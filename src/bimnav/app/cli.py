"""The ``bimnav`` command line: a thin layer over the library.

Every command maps to a library call; errors a user can cause (a missing or broken file, an
unknown room) print one line on stderr and exit with status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from bimnav._version import __version__
from bimnav.errors import BimnavError

EXIT_USER_ERROR = 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bimnav",
        description="BIM-aided robot navigation: read an IFC model, plan by rooms, drive a robot.",
    )
    parser.add_argument("--version", action="version", version=f"bimnav {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    demo = commands.add_parser("demo", help="the main job, on the built-in demo building")
    demo.add_argument("--json", action="store_true", help="print the demo building's summary as JSON")
    demo.set_defaults(run=_demo)

    inspect = commands.add_parser("inspect", help="what bimnav extracted from an IFC file")
    inspect.add_argument("file", metavar="FILE.ifc", type=Path)
    inspect.add_argument("--json", action="store_true", help="print JSON instead of a table")
    inspect.add_argument(
        "--no-space-boundaries", action="store_true",
        help="link doors to spaces from geometry only, ignoring the model's IfcRelSpaceBoundary",
    )
    inspect.set_defaults(run=_inspect)

    demo_building = commands.add_parser("demo-building", help="write the demo building as an IFC4 file")
    demo_building.add_argument("out", metavar="OUT.ifc", type=Path)
    demo_building.set_defaults(run=_demo_building)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except BimnavError as exc:
        print(f"bimnav: error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("bimnav: interrupted", file=sys.stderr)
        return 130


def _print_building(building, as_json: bool) -> None:
    from bimnav.app.inspect_report import building_summary, building_table

    if as_json:
        json.dump(building_summary(building), sys.stdout, indent=2, ensure_ascii=False)
        sys.stdout.write("\n")
    else:
        print(building_table(building))


def _inspect(args: argparse.Namespace) -> int:
    from bimnav.ifc import load_building

    building = load_building(args.file, use_space_boundaries=not args.no_space_boundaries)
    _print_building(building, args.json)
    return 0


def _demo_building(args: argparse.Namespace) -> int:
    from bimnav.ifc.demo import write_demo_building

    if args.out.suffix.lower() != ".ifc":
        raise BimnavError(f"{args.out}: the output file must end in .ifc")
    path = write_demo_building(args.out)
    print(f"wrote {path}", file=sys.stderr)
    return 0


def _demo(args: argparse.Namespace) -> int:
    """Until the operator GUI lands: write the demo building, read it back, show what it holds."""
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    with tempfile.TemporaryDirectory(prefix="bimnav-demo-") as folder:
        building = load_building(write_demo_building(Path(folder) / "bimnav-demo.ifc"))
    _print_building(building, args.json)
    return 0
