"""``bimnav uwb-calibrate``: a UWB tag's constant range bias, from beacons at known positions."""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.cli._context import print_json


def add_parser(commands: argparse._SubParsersAction) -> None:
    calibrate = commands.add_parser("uwb-calibrate", help="a UWB tag's constant range bias, from known beacons")
    calibrate.add_argument("ranges", metavar="RANGES.csv", type=Path)
    calibrate.add_argument("--anchors", required=True, type=Path, metavar="ANCHORS.csv")
    calibrate.add_argument("--use", action="append", required=True, metavar="ID", help="a beacon at a known position")
    calibrate.add_argument("--json", action="store_true", help="print JSON")
    calibrate.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.services.locate_assets import calibrate

    result = calibrate(args.ranges, args.anchors, args.use)
    if args.json:
        print_json(result)
    else:
        print(f"bias {result['bias_m']:+.3f} m from {result['samples']} ranges to {', '.join(result['anchors'])}")
    return 0
