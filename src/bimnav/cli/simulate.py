"""``bimnav simulate``: one whole mission in the digital twin, headless; or, with ``--robots``, a fleet
taking random missions on one storey (:mod:`bimnav.cli._fleet`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.app.sanitize import shown
from bimnav.cli import EXIT_NOT_SUCCEEDED, positive
from bimnav.cli._context import load, print_json, robot
from bimnav.cli._fleet import check_one_mission, fleet_options, run_fleet
from bimnav.cli._options import localization_option, robot_option, site_options, storey_options, trip_options


def add_parser(commands: argparse._SubParsersAction) -> None:
    sim = commands.add_parser(
        "simulate", help="one whole mission in the digital twin, headless (or a fleet's random missions)",
        description="Drive the simulated Jackal from one room to another in the building's digital twin "
                    "(lidar with glass effects, odometry, depth camera; the demo building adds boxes, "
                    "a person walking and UWB beacons) and report how it went. With --robots N, N robots "
                    "on one storey run --missions M random missions between its rooms together instead, "
                    "each taking the next as its last ends, keeping out of each other's way in the narrow "
                    "passages (docs/fleet.md).",
    )
    trip_options(sim, required=False)
    sim.add_argument("--mode", choices=("semantic", "basic"), default="semantic",
                     help="semantic: the room route and the cascade; basic: one A* to the goal's centre")
    site_options(sim)
    storey_options(sim)
    robot_option(sim, fleet=True)
    sim.add_argument("--seed", type=int, default=0)
    localization_option(sim)
    sim.add_argument("--realtime", action="store_true", help="run at the pace of the robot's clock")
    sim.add_argument("--log", type=Path, metavar="RUN.mcap", help="write pose, plan, scans and map as MCAP")
    sim.add_argument("--state", type=Path, metavar="SITE.db", help="the site state (SQLite) to read and update")
    sim.add_argument("--max-time", type=positive, default=900.0, metavar="S", help="give up after S simulated seconds")
    sim.add_argument("--world", type=Path, metavar="ASBUILT.ifc",
                     help="drive in this model of the floor (the site as built, e.g. demo-building --as-built), "
                          "planning on FILE.ifc; what the robot sees that FILE.ifc lacks is recorded")
    fleet_options(sim)
    sim.add_argument("--json", action="store_true", help="print JSON")
    sim.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.services.simulate import SimulationRequest, simulate
    from bimnav.ifc import load_building
    from bimnav.navigation import Localization, Mode

    if args.robots is not None:
        return run_fleet(args)
    check_one_mission(args)
    building = load(args)
    world = load_building(args.world) if args.world is not None else None
    report, _ = simulate(building, SimulationRequest(
        start=args.start, goal=args.goal, mode=Mode(args.mode), hazards=tuple(args.hazard),
        closed_doors=tuple(args.closed_door), seed=args.seed, realtime=args.realtime, log=args.log,
        state=args.state, max_time_s=args.max_time, localization=Localization(args.localization),
        robot=robot(args), world=world, out_of_service=tuple(args.out_of_service), allow_handover=args.allow_handover,
    ))
    if args.json:
        print_json(report.to_dict())
    else:
        _print_report(report, building, world is not None)
    return 0 if report.outcome == "SUCCEEDED" else EXIT_NOT_SUCCEEDED


def _print_report(report, building, in_a_world: bool) -> None:
    result = report.to_dict()
    print(f"{result['outcome']}{': ' + result['reason'] if result['reason'] else ''}")
    print(f"{result['distance_m']} m in {result['sim_time_s']} s simulated ({result['wall_time_s']} s of wall time); "
          f"explored {result['explored_area_m2']} m²; hazard crossings {result['hazard_crossings']}; "
          f"collisions {result['collisions']}")
    print("rooms: " + " -> ".join(shown(r) for r in result["rooms_visited"]))
    if len(report.storeys) > 1:
        names = {s.id: s.name for s in building.storeys}
        print("storeys: " + " -> ".join(shown(names.get(s, s)) for s in report.storeys)
              + " (" + ", ".join(shown(_connector_label(building, c)) for c in report.connectors) + ")")
    if in_a_world:
        print(f"seen that the model lacks: {len(report.new_elements)} new element(s)")
        for deviation in report.deviations:
            print(f"deviation ({deviation['confidence']:.2f}): {deviation['title']}: {shown(deviation['summary'])}")


def _connector_label(building, connector: str) -> str:
    carried = connector.startswith("handover:")
    label = building.connection(connector.removeprefix("handover:")).label
    return f"carried over {label}" if carried else f"by {label}"
