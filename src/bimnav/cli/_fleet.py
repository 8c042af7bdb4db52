"""``bimnav simulate --robots N --missions M``: a fleet's random missions on one storey of the twin, or
across all its storeys (``--storey all``)."""

from __future__ import annotations

import argparse
import sys

from bimnav.app.sanitize import shown
from bimnav.cli import EXIT_NOT_SUCCEEDED, count
from bimnav.cli._context import load, print_json, robot_profiles
from bimnav.errors import BimnavError


def fleet_options(parser: argparse.ArgumentParser) -> None:
    fleet = parser.add_argument_group("a fleet (in place of --from and --to)")
    fleet.add_argument("--robots", type=count, metavar="N",
                       help="simulate N robots together on one storey (or on all of them: --storey all)")
    fleet.add_argument("--missions", type=count, default=10, metavar="M",
                       help="with --robots: how many random missions between rooms, in all (default 10)")
    fleet.add_argument("--storey", metavar="NAME|ID|all",
                       help="with --robots: the storey the fleet drives on (default: the one with the most rooms); "
                            "all: missions between the rooms of every storey, by the lifts (one robot per car), "
                            "ramps and stairs the robot takes")


def check_one_mission(args: argparse.Namespace) -> None:
    """One mission needs both of its rooms (argparse cannot say so: a fleet needs neither)."""
    missing = [flag for flag, value in (("--from", args.start), ("--to", args.goal)) if value is None]
    if missing:
        raise BimnavError(f"simulate needs {' and '.join(missing)} (one mission), or --robots N (a fleet)")


def run_fleet(args: argparse.Namespace) -> int:
    from bimnav.app.services.fleet import FleetRequest, simulate_fleet
    from bimnav.navigation import Localization

    if args.start is not None or args.goal is not None:
        raise BimnavError("--robots draws the fleet's missions itself: give it no --from or --to")
    profiles = robot_profiles(args, [f"r{i + 1}" for i in range(args.robots)])  # checked before the model is read
    building = load(args)
    request = FleetRequest(robots=args.robots, missions=args.missions, storey=args.storey, seed=args.seed,
                           localization=Localization(args.localization), profiles=tuple(profiles.values()),
                           max_mission_s=args.max_time, hazards=tuple(args.hazard),
                           closed_doors=tuple(args.closed_door))

    def progress(report) -> None:
        last = report.runs[-1]
        why = f": {last['robot']} {last['outcome']}: {report.failures[-1]['reason']}" if last["outcome"] != "SUCCEEDED" \
            else ""
        print(f"bimnav: {report.missions}/{args.missions} missions ended ({report.failed} failed, "
              f"{report.sim_time_s:.0f} s simulated){shown(why)}", file=sys.stderr, flush=True)

    report = simulate_fleet(building, request, on_progress=progress)
    result = report.to_dict()
    if args.json:
        print_json(result)
    else:
        print(f"{report.succeeded} of {report.missions} missions succeeded with {report.robots} robots in "
              f"{result['sim_time_s']} s simulated; deadlocks {report.deadlocks}, robot-robot collisions "
              f"{report.robot_collisions}, collisions with the building {report.collisions}")
        for failure in report.failures:
            print(f"{failure['robot']}: {shown(failure['from'])} -> {shown(failure['to'])}: {shown(failure['reason'])}")
    clean = report.failed == 0 and report.deadlocks == 0 and report.robot_collisions == 0 and report.collisions == 0
    return 0 if clean else EXIT_NOT_SUCCEEDED
