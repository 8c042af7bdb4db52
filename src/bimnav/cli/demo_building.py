"""``bimnav demo-building``: the demo building written as an IFC4 file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bimnav.cli import count
from bimnav.cli._options import upper_floor_option
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
    demo_building = commands.add_parser("demo-building", help="write the demo building as an IFC4 file")
    demo_building.add_argument("out", metavar="OUT.ifc", type=Path)
    demo_building.add_argument("--as-built", type=Path, metavar="ASBUILT.ifc",
                               help="also write the site as built, unlike its model: a partition between BUREAU 202 "
                                    "and 203 not built, an extra one across HALL CENTRAL, pallets against door D04 "
                                    "and in CORRIDOR SUD (the same GlobalIds for what both have)")
    demo_building.add_argument("--as-built-series", type=Path, metavar="DIR",
                               help="also write DIR/run-01.ifc … a series of site states of the ground floor, one a "
                                    "survey run (a wall put up, a partition built, pallets against a door then "
                                    "cleared, pallet stacks moved), and DIR/truth.json: the changes known between "
                                    "consecutive runs, in the vocabulary of `bimnav changes --json`")
    demo_building.add_argument("--runs", type=count, default=5, metavar="N",
                               help="--as-built-series: how many runs (default 5, at least 2)")
    demo_building.add_argument("--seed", type=int, default=0,
                               help="--as-built-series: which changes happen at which run (default 0)")
    demo_building.add_argument("--unchanged", action="store_true",
                               help="--as-built-series: every run the first run's state (the truth has no change)")
    upper_floor_option(demo_building)
    _build_series_options(demo_building)
    demo_building.set_defaults(run=run)


def _build_series_options(parser: argparse.ArgumentParser) -> None:
    """The demo being built: its 4-D schedule, and the site week by week (see docs/progress.md)."""
    parser.add_argument("--schedule", action="store_true",
                        help="write the model with its construction schedule (an IfcWorkSchedule: tasks by "
                             "trade and zone over nine weeks, the elements each builds)")
    parser.add_argument("--build-series", type=Path, metavar="DIR",
                        help="also write the site at the end of each week, DIR/week-01.ifc …: the elements of "
                             "the tasks done built, of those under way some, the rest absent (the same GlobalIds), "
                             "and DIR/truth.json, each element's state and each task's %% complete per week "
                             "(implies --schedule)")
    parser.add_argument("--weeks", type=int, default=None, metavar="N",
                        help="how many weeks --build-series writes (default: the schedule's nine)")


def run(args: argparse.Namespace) -> int:
    from bimnav.ifc.demo import write_demo_building

    for out in (args.out, args.as_built):
        if out is not None and out.suffix.lower() != ".ifc":
            raise BimnavError(f"{out}: the output file must end in .ifc")
    if args.as_built is not None and args.as_built.resolve() == args.out.resolve():
        raise BimnavError(f"{args.as_built}: the as-built variant needs a file of its own")
    series = args.as_built_series
    if series is None and (args.unchanged or args.runs != 5 or args.seed != 0):
        raise BimnavError("--runs, --seed and --unchanged shape the series of --as-built-series DIR: give it")
    if series is not None:
        if series.exists() and not series.is_dir():
            raise BimnavError(f"{series}: not a folder (--as-built-series writes its runs into one)")
        if args.runs < 2:
            raise BimnavError(f"--runs: a series needs at least 2 runs to change between, got {args.runs}")
        if args.upper_floor:
            raise BimnavError("--as-built-series: the series is of the ground floor; leave out --upper-floor")
    if args.schedule or args.build_series is not None or args.weeks is not None:
        _write_scheduled(args)
    else:
        print(f"wrote {write_demo_building(args.out, upper_floor=args.upper_floor)}", file=sys.stderr)
    if args.as_built is not None:
        written = write_demo_building(args.as_built, as_built=True, upper_floor=args.upper_floor)
        print(f"wrote {written} (as built)", file=sys.stderr)
    if series is not None:
        from bimnav.ifc.demo_series import write_demo_series

        truth = write_demo_series(series, runs=args.runs, seed=args.seed, unchanged=args.unchanged)
        print(f"wrote {args.runs} runs of the site in {series} and the changes between them in {truth}",
              file=sys.stderr)
    return 0


def _write_scheduled(args: argparse.Namespace) -> None:
    from bimnav.building.demo_schedule import WEEKS
    from bimnav.ifc.demo_schedule import write_build_series, write_scheduled_demo

    weeks = WEEKS if args.weeks is None else args.weeks
    if args.weeks is not None and args.build_series is None:
        raise BimnavError("--weeks is how many weeks --build-series writes: give --build-series DIR")
    if not 1 <= weeks <= 52:
        raise BimnavError(f"--weeks {weeks}: give 1 to 52 weeks")
    if args.build_series is not None and args.build_series.exists() and not args.build_series.is_dir():
        raise BimnavError(f"{args.build_series}: not a folder (the weeks are written there)")
    print(f"wrote {write_scheduled_demo(args.out, upper_floor=args.upper_floor)} (with its schedule)", file=sys.stderr)
    if args.build_series is not None:
        written = write_build_series(args.build_series, weeks, upper_floor=args.upper_floor)
        print(f"wrote {len(written)} weeks into {args.build_series} ({written[0].name} … {written[-1].name}, "
              "truth.json)", file=sys.stderr)
