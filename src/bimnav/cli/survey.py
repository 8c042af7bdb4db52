"""``bimnav survey``: a whole-floor survey in the digital twin, from the dock and back."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bimnav.app.sanitize import shown
from bimnav.cli import EXIT_NOT_SUCCEEDED, count
from bimnav.cli._context import load, print_json, robot, robot_profiles
from bimnav.cli._options import localization_option, robot_option, site_options, survey_selection_options


def add_parser(commands: argparse._SubParsersAction) -> None:
    survey = commands.add_parser(
        "survey", help="a whole-floor survey in the digital twin: every room seen, from the dock and back",
        description="Drive the simulated robot from its dock to the viewpoints from which its lidar sees each "
                    "room's floor to the coverage target, in the order that drives the least (hazards avoided, "
                    "closed doors respected), and back; report each room's coverage and why a room was not "
                    "reached. The site state learns the rooms scanned and what the robot found.",
    )
    survey.add_argument("file", metavar="FILE.ifc", type=Path)
    survey_selection_options(survey)
    survey.add_argument("--world", type=Path, metavar="ASBUILT.ifc",
                        help="drive in this model of the floor (the site as built), planning on FILE.ifc")
    site_options(survey)
    robot_option(survey, fleet=True)
    localization_option(survey)
    survey.add_argument("--robots", type=count, default=1, metavar="N",
                        help="split the survey across N robots, each from a dock of its own and back (the first at "
                             "--dock, the others in the rooms nearest it), so that the last is back soonest; they "
                             "share what they see, and the traffic control keeps them out of each other's way")
    survey.add_argument("--seed", type=int, default=0)
    survey.add_argument("--state", required=True, type=Path, metavar="SITE.db",
                        help="the site state (SQLite) to read and update")
    survey.add_argument("--resume", action="store_true",
                        help="go on with the survey the site state holds as cut short (stopped, or its process "
                             "killed): only its rooms not yet seen; with --robots, each robot goes on with the stops "
                             "of its part it had not reached")
    survey.add_argument("--plan", metavar="NAME", help="drive the survey plan saved by this name (bimnav survey-plan "
                        "add) now; its run is the plan's")
    survey.add_argument("--json", action="store_true", help="print JSON")
    survey.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.services.survey import SurveyRequest, run_survey
    from bimnav.cli.survey_plan import survey_by_plan
    from bimnav.ifc import load_building
    from bimnav.navigation import Localization

    # each robot's profile, checked before the model is read
    profiles = robot_profiles(args, [f"r{i + 1}" for i in range(args.robots)]) if args.robots > 1 else None
    if args.resume:
        _check_resumable(args)  # before the model is read
    building = load(args)
    world = load_building(args.world) if args.world is not None else None
    if not args.resume:
        _warn_if_cut_short(args.state)
    request = SurveyRequest(
        rooms=tuple(args.rooms), storey=args.storey, stale_hours=args.stale_hours, coverage=args.coverage,
        dock=args.dock, world=world, hazards=tuple(args.hazard), closed_doors=tuple(args.closed_door),
        seed=args.seed, state=args.state, localization=Localization(args.localization),
        robot=robot(args) if profiles is None else profiles["r1"], resume=args.resume,
    )

    def drive(asked: SurveyRequest):
        return run_survey(building, asked, progress=_progress)

    if profiles is not None:
        return _fleet(args, building, request, tuple(profiles.values()))
    result = drive(request) if args.plan is None else survey_by_plan(args, request, drive)
    if args.json:
        print_json(result.to_dict())
    else:
        print(f"{result.outcome}{': ' + result.reason if result.reason else ''}")
        print(f"{result.distance_m} m in {result.sim_time_s} s simulated; collisions {result.collisions}; "
              f"{len(result.new_elements)} new element(s), {len(result.deviations)} deviation(s)")
        for room in result.rooms:
            print(f"  {shown(room.label)}: {room.coverage:.0%}" + ("" if room.reached else f" — {shown(room.reason)}"))
    return 0 if result.outcome == "SUCCEEDED" else EXIT_NOT_SUCCEEDED


def _fleet(args: argparse.Namespace, building, request, profiles) -> int:
    from bimnav.app.services.survey_fleet import run_fleet_survey
    from bimnav.errors import BimnavError

    alone = [flag for flag, given in (("--plan", args.plan), ("--world", args.world)) if given]
    if alone:
        raise BimnavError(f"{', '.join(alone)} drive{'s' if len(alone) == 1 else ''} one robot's survey: "
                          f"leave {'it' if len(alone) == 1 else 'them'} out with --robots {args.robots}")
    result = run_fleet_survey(building, request, args.robots, profiles, progress=_fleet_progress)
    if args.json:
        print_json(result.to_dict())
    else:
        print(f"{result.outcome}{': ' + result.reason if result.reason else ''}")
        print(f"{len(result.robots)} robots, the last back after {result.sim_time_s} s simulated; robot-robot "
              f"collisions {result.robot_collisions}, collisions {result.collisions}, deadlocks {result.deadlocks}")
        for part in result.robots:
            print(f"  {part.robot} from {shown(part.dock)}: {part.stops} viewpoints, {part.distance_m} m, back after "
                  f"{part.sim_time_s} s" + ("" if part.home else " — not back at its dock"))
        for room in result.rooms:
            by = ", ".join(f"{robot} {share:.0%}" for robot, share in room.seen_by.items())
            print(f"  {shown(room.label)}: {room.coverage:.0%}" + (f" ({by})" if by else "")
                  + ("" if room.reached else f" — {shown(room.reason)}"))
    return 0 if result.outcome == "SUCCEEDED" else EXIT_NOT_SUCCEEDED


def _check_resumable(args: argparse.Namespace) -> None:
    """A survey split across robots is resumed by as many robots, and one robot's by one."""
    from bimnav.app.services.survey import SurveyRequest
    from bimnav.app.services.survey_fleet import held_split, split_robots
    from bimnav.errors import BimnavError

    if args.robots > 1:
        held_split(SurveyRequest(state=args.state, coverage=args.coverage), args.robots)
        return
    held = split_robots(args.state)
    if held is not None and held != args.robots:
        raise BimnavError(f"--resume: the survey cut short in the site state was split across {held} robots: resume "
                          f"it with --robots {held}")


def _warn_if_cut_short(state: Path) -> None:
    from bimnav.navigation import SiteStore

    if not state.is_file():
        return
    store = SiteStore(state)
    try:
        held = store.survey_progress()
    finally:
        store.close()
    if held is not None:
        print(f"bimnav: warning: {shown(str(state))} holds a survey cut short ({len(held['done'])} of "
              f"{len(held['plan']['rooms'])} rooms seen): --resume goes on with it; this one starts afresh",
              file=sys.stderr, flush=True)


def _fleet_progress(robot: str, stop: int, stops: int, label: str, share: float) -> None:
    print(f"bimnav: survey: {robot}: stop {stop}/{stops}, {shown(label)} {share:.0%} seen", file=sys.stderr, flush=True)


def _progress(stop: int, stops: int, label: str, share: float) -> None:
    print(f"bimnav: survey: stop {stop}/{stops}, {shown(label)} {share:.0%} seen", file=sys.stderr, flush=True)
