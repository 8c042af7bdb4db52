"""The ``bimnav`` command line's parser: every command, its options and their help.

Parsing imports no numerics, so ``bimnav --help`` is instant; :mod:`bimnav.app.cli` runs the
command the parser names (``args.run``).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from bimnav._version import __version__


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bimnav",
        description="BIM-aided robot navigation: read an IFC model, plan by rooms, drive a robot.",
    )
    parser.add_argument("--version", action="version", version=f"bimnav {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    _viewing_commands(commands)
    _planning_commands(commands)
    _uwb_commands(commands)
    _report_commands(commands)
    return parser


def _viewing_commands(commands) -> None:
    """The operator GUI and what bimnav reads from a model."""
    demo = commands.add_parser("demo", help="the main job: the operator GUI on the built-in demo building",
                               description="Open the operator GUI on the demo building with the simulated robot "
                                           "(or, with --robot ros2, a robot on the ROS 2 network).")
    _server_options(demo)
    _storey_options(demo)
    _upper_floor_option(demo)
    demo.add_argument("--json", action="store_true", help="only print the demo building's summary as JSON")
    demo.set_defaults(run="demo")

    serve = commands.add_parser("serve", help="the operator GUI and its API on a building, with the simulated robot "
                                              "or a ROS 2 robot")
    serve.add_argument("file", metavar="FILE.ifc", type=Path)
    serve.add_argument("--world", type=Path, metavar="ASBUILT.ifc",
                       help="the simulated robot drives in this model of the floor (the site as built) while bimnav "
                            "plans on FILE.ifc, and finds where they differ")
    _model_option(serve)
    _server_options(serve)
    _storey_options(serve)
    serve.set_defaults(run="serve")

    twin = commands.add_parser(
        "twin", help="the digital twin as a ROS 2 robot on the network",
        description="Run the simulated robot in real time as a ROS 2 robot (no ROS install needed): it publishes "
                    "NS/odom (50 Hz), NS/scan (10 Hz), NS/imu/data, NS/uwb/ranges (sensor_msgs/Range), odom -> "
                    "base_link on /tf and /clock, and obeys NS/cmd_vel, stopping when no command comes for 0.5 s. "
                    "It prints a JSON line when ready and a JSON summary (collisions, distance, true pose) when "
                    "interrupted. The domain is ROS_DOMAIN_ID's.")
    twin.add_argument("file", metavar="FILE.ifc", type=Path, nargs="?", help="the building (or --demo)")
    twin.add_argument("--demo", action="store_true", help="the built-in demo building")
    twin.add_argument("--ros2", action="store_true", required=True, help="speak ROS 2 over DDS (Cyclone DDS)")
    twin.add_argument("--start", metavar="ROOM", help="the room the robot starts in (default: the scenario's, "
                                                     "else the first room of the lowest storey)")
    twin.add_argument("--seed", type=int, default=0)
    twin.add_argument("--host", default="127.0.0.1", help="address for --foxglove to listen on")
    _foxglove_option(twin)
    _model_option(twin)
    _ros2_options(twin)
    _robot_option(twin)
    twin.set_defaults(run="twin")

    inspect = commands.add_parser("inspect", help="what bimnav extracted from an IFC file")
    inspect.add_argument("file", metavar="FILE.ifc", type=Path)
    inspect.add_argument("--json", action="store_true", help="print JSON instead of a table")
    inspect.add_argument(
        "--no-space-boundaries", action="store_true",
        help="link doors to spaces from geometry only, ignoring the model's IfcRelSpaceBoundary",
    )
    _model_option(inspect)
    inspect.add_argument("--write-rooms", type=Path, metavar="OUT.ifc",
                         help="write the rooms derived from walls and doors into a copy of the model, as IfcSpace "
                              "with their space boundaries (the model itself is never written)")
    _robot_option(inspect)
    inspect.set_defaults(run="inspect")


def _planning_commands(commands) -> None:
    """Routes, maps and missions."""
    plan = commands.add_parser(
        "plan", help="the semantic room route between two rooms",
        description="Plan a route by rooms and doors (Gallo's Shortest Sum B-Tree over the building's "
                    "hypergraph). Rooms match by GlobalId, Name or LongName, case-insensitive.",
    )
    _trip_options(plan)
    plan.add_argument("--via", action="append", default=[], metavar="ROOM", help="pass through ROOM (repeatable)")
    _site_options(plan)
    _storey_options(plan)
    _robot_option(plan)
    plan.add_argument("--weight", action="append", default=[], metavar="TERM=VALUE",
                      help=f"set a planner weight; terms: {', '.join(WEIGHT_TERMS)} (repeatable)")
    plan.add_argument("--return", dest="round_trip", action="store_true",
                      help="plan the way back too, preferring rooms the way there did not scan")
    plan.add_argument("--json", action="store_true", help="print JSON")
    plan.set_defaults(run="plan")

    maps = commands.add_parser(
        "map", help="Nav2 map, keep-out and glass masks, semantic map, route graph and a preview",
        description="Export one storey (or, with --all-storeys, each in a folder of its own): map.yaml/.pgm "
                    "(Nav2 map_server), keepout_mask and glass_mask (Nav2 costmap filter masks), "
                    "semantic_map.json, route_graph.geojson (Nav2 Route Server) and preview.png.",
    )
    maps.add_argument("file", metavar="FILE.ifc", type=Path)
    maps.add_argument("-o", "--out", required=True, type=Path, metavar="DIR")
    _model_option(maps)
    levels = maps.add_mutually_exclusive_group()
    levels.add_argument("--storey", metavar="NAME", help="storey name or id (default: the one with most rooms)")
    levels.add_argument("--all-storeys", action="store_true",
                        help="every storey with rooms or walls, each in DIR/<storey name>/")
    maps.add_argument("--resolution", type=_positive, metavar="M",
                      help="cell size in metres (default: the grid's own, 0.05)")
    _site_options(maps)
    _robot_option(maps)
    maps.add_argument("--json", action="store_true", help="print the written files as JSON")
    maps.set_defaults(run="map")

    sim = commands.add_parser(
        "simulate", help="one whole mission in the digital twin, headless",
        description="Drive the simulated Jackal from one room to another in the building's digital twin "
                    "(lidar with glass effects, odometry, depth camera; the demo building adds boxes, "
                    "a person walking and UWB beacons) and report how it went.",
    )
    _trip_options(sim)
    sim.add_argument("--mode", choices=("semantic", "basic"), default="semantic",
                     help="semantic: the room route and the cascade; basic: one A* to the goal's centre")
    _site_options(sim)
    _storey_options(sim)
    _robot_option(sim)
    sim.add_argument("--seed", type=int, default=0)
    _localization_option(sim)
    sim.add_argument("--realtime", action="store_true", help="run at the pace of the robot's clock")
    sim.add_argument("--log", type=Path, metavar="RUN.mcap", help="write pose, plan, scans and map as MCAP")
    sim.add_argument("--state", type=Path, metavar="SITE.db", help="the site state (SQLite) to read and update")
    sim.add_argument("--max-time", type=_positive, default=900.0, metavar="S", help="give up after S simulated seconds")
    sim.add_argument("--world", type=Path, metavar="ASBUILT.ifc",
                     help="drive in this model of the floor (the site as built, e.g. demo-building --as-built), "
                          "planning on FILE.ifc; what the robot sees that FILE.ifc lacks is recorded")
    sim.add_argument("--json", action="store_true", help="print JSON")
    sim.set_defaults(run="simulate")


def _uwb_commands(commands) -> None:
    """UWB beacons from recorded logs."""
    assets = commands.add_parser(
        "locate-assets", help="UWB beacon positions from a recorded log (inverted trilateration)",
        description="Locate every anchor (beacon) of a UWB log from the tag's own positions: ranges that "
                    "change faster than the tag moved are gated, the rest fitted all at once (linear least "
                    "squares refined by Trust Region Reflective, then a Huber loss at 3 sigma of the range "
                    "noise, so far-off ranges weigh less instead of being dropped). Windows of 70 positions "
                    "at least 10 cm apart grade the data: those of degenerate geometry (a straight line, a "
                    "narrow view, a mirror ambiguity) are counted with their reason, and an anchor no window "
                    "held is still placed, with quality 'whole log' and the covariance it earns.",
    )
    assets.add_argument("ranges", metavar="RANGES.csv", type=Path)
    height = assets.add_mutually_exclusive_group(required=True)
    height.add_argument("--anchors-z", type=Path, metavar="FILE", help="CSV with anchor_id and z (other columns ignored)")
    height.add_argument("--anchor-height", type=_finite, metavar="Z", help="one height for every beacon, metres")
    assets.add_argument("--bias", type=_finite, default=0.0, metavar="B", help="the tag's known range bias, metres")
    assets.add_argument("--ifc", type=Path, metavar="MODEL.ifc", help="the building: name the room each asset is in")
    assets.add_argument("--write-ifc", type=Path, metavar="OUT.ifc", help="with --ifc: a copy of it with the assets")
    assets.add_argument("--state", type=Path, metavar="SITE.db", help="with --ifc: record the assets in the site state")
    assets.add_argument("--json", action="store_true", help="print JSON")
    assets.set_defaults(run="locate_assets")

    calibrate = commands.add_parser("uwb-calibrate", help="a UWB tag's constant range bias, from known beacons")
    calibrate.add_argument("ranges", metavar="RANGES.csv", type=Path)
    calibrate.add_argument("--anchors", required=True, type=Path, metavar="ANCHORS.csv")
    calibrate.add_argument("--use", action="append", required=True, metavar="ID", help="a beacon at a known position")
    calibrate.add_argument("--json", action="store_true", help="print JSON")
    calibrate.set_defaults(run="uwb_calibrate")


def _report_commands(commands) -> None:
    """The paper's experiments, the user study, the demo building."""
    experiment = commands.add_parser("experiment", help="reproduce one of the paper's experiments as a report")
    experiment.add_argument("name", choices=("uwb", "glass", "hazard", "coverage", "study", "missions", "as-built",
                                             "all"),
                            help="uwb: Table 1 and Fig. 9 in the simulated test room; glass: Fig. 10; hazard: "
                                 "Fig. 11; coverage: Fig. 12; study: Tables 2-3 with simulated operators; missions: random "
                                 "trips on real floors; as-built: the as-built demo's deviations found by whole survey tours, "
                                 "over --seeds seeds (not in all); all: every one, into DIR/<name>/ with DIR/README.md")
    experiment.add_argument("--out", required=True, type=Path, metavar="DIR")
    experiment.add_argument("--seed", type=int, default=0, help="uwb: the seed")
    experiment.add_argument("--seeds", type=_count, default=10,
                            help="glass: how many seeds per mode; uwb: Table 1 and the active survey over seeds "
                                 "0 … N-1; hazard: the missions with the zone over seeds 0 … N-1; "
                                 "as-built: how many seeds (0, 1, …)")
    experiment.add_argument("--sweep-draws", type=int, default=2, metavar="N",
                            help="uwb: the radio model's sensitivity sweep hears the drive again N times a value "
                                 "(0: no sweep)")
    experiment.add_argument("--operators", type=int, default=8, help="study: how many simulated operators")
    experiment.add_argument("--pairs", type=_count, default=20,
                            help="missions: how many random pairs of rooms per building")
    experiment.add_argument("--office-a", type=Path, metavar="IFC",
                            help="hazard, coverage: Office_A_20110811.ifc (found in ../shared/ifc if omitted)")
    experiment.add_argument("--json", action="store_true", help="print the summary (DIR/summary.json) as JSON")
    experiment.set_defaults(run="experiment")

    study = commands.add_parser("study", help="the user study: analyse a study log")
    study_commands = study.add_subparsers(dest="study_command", metavar="STUDY_COMMAND", required=True)
    analyze = study_commands.add_parser("analyze", help="the paper's Table 2 and Table 3 from a study log CSV")
    analyze.add_argument("log", metavar="FILE.csv", type=Path)
    analyze.add_argument("--json", action="store_true", help="print JSON")
    analyze.set_defaults(run="study_analyze")

    bcf = commands.add_parser(
        "bcf", help="the site survey's findings as a BCF 3.0 file for BIM tools",
        description="Write a BCF 3.0 file (BIM Collaboration Format) with a topic per as-built deviation (a wall "
                    "not built, a partition the model lacks, a door found closed or blocked), element the robot saw "
                    "that the model lacks, located asset, construction zone and unscanned room of the site state: "
                    "its title, a description with the evidence, the IFC GlobalIds concerned, a viewpoint above it "
                    "looking down and a snapshot of the map around it. Needs bimnav[bcf].",
    )
    _state_report_options(bcf, out="FINDINGS.bcf")
    bcf.add_argument("--write-ifc", type=Path, metavar="COPY.ifc",
                     help="also write a copy of FILE.ifc with the deviations and new elements (never FILE.ifc itself)")
    bcf.add_argument("--json", action="store_true", help="print the topics written as JSON")
    bcf.set_defaults(run="bcf")

    report = commands.add_parser(
        "report", help="the site survey as an HTML page with pictures, for the site engineer",
        description="Write DIR/index.html and its pictures: the coverage per room, the deviations from the model "
                    "(with their evidence and GlobalIds), the elements the model lacks and the assets located, from "
                    "the site state. Any browser opens it; it needs neither bimnav nor a network.",
    )
    _state_report_options(report, out="DIR")
    report.add_argument("--json", action="store_true", help="print what the page holds as JSON")
    report.set_defaults(run="report")

    demo_building = commands.add_parser("demo-building", help="write the demo building as an IFC4 file")
    demo_building.add_argument("out", metavar="OUT.ifc", type=Path)
    demo_building.add_argument("--as-built", type=Path, metavar="ASBUILT.ifc",
                               help="also write the site as built, unlike its model: a partition between BUREAU 202 "
                                    "and 203 not built, an extra one across HALL CENTRAL, pallets against door D04 "
                                    "and in CORRIDOR SUD (the same GlobalIds for what both have)")
    _upper_floor_option(demo_building)
    demo_building.set_defaults(run="demo_building")


def _upper_floor_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--upper-floor", action="store_true",
                        help="the demo building with a storey more (R+1: PALIER R+1 and BUREAU 301, over CORRIDOR "
                             "EST), reached by a lift (ASCENSEUR 1) and a ramp (RAMPE 1); the ground floor is the same")



def _trip_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE.ifc", type=Path)
    parser.add_argument("--from", dest="start", required=True, metavar="ROOM")
    parser.add_argument("--to", dest="goal", required=True, metavar="ROOM")
    _model_option(parser)


def _state_report_options(parser: argparse.ArgumentParser, *, out: str) -> None:
    """The model, the site state to report on and where the report goes (``bcf``, ``report``)."""
    parser.add_argument("file", metavar="FILE.ifc", type=Path)
    parser.add_argument("--state", required=True, type=Path, metavar="SITE.db", help="the site state (SQLite) to report")
    parser.add_argument("-o", "--out", required=True, type=Path, metavar=out)
    _model_option(parser)
    _robot_option(parser)


def _model_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--derive-rooms", action="store_true",
                        help="find the rooms from the walls and doors on every storey, in place of the model's "
                             "IfcSpace (they are found anyway on storeys that have none)")
    parser.add_argument("--connectors", type=Path, metavar="FILE.toml",
                        help="a site file declaring stairs, ramps and lifts (hoists) the model lacks: [[connector]] "
                             "tables of name, kind (lift, ramp, stair), storeys, at = [x, y], and optionally rooms "
                             "and size_m (docs/storeys.md)")


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number")
    return value


def _positive(text: str) -> float:
    value = _finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number")
    return value


def _robot_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--robot-profile", metavar="NAME|FILE",
                        help="the robot's size, limits, sensors and what it climbs: a built-in profile (jackal, the "
                             "default, and wheeled: lifts and ramps; legged: stairs too) or a TOML file of RobotSpec "
                             "fields")


def _site_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--hazard", action="append", default=[], metavar="ROOM",
                        help="flag ROOM as a construction zone (repeatable)")
    parser.add_argument("--closed-door", action="append", default=[], metavar="ID",
                        help="treat a door (GlobalId or Name) as closed (repeatable)")


def _storey_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out-of-service", action="append", default=[], metavar="ID",
                        help="treat a stair, ramp or lift (GlobalId or Name) as out of service (repeatable)")
    parser.add_argument("--allow-handover", action="store_true",
                        help="let an operator carry the robot over the stairs (ramps, lifts) it cannot climb: a "
                             "costly way between storeys, taken only where the robot has none of its own")


def _foxglove_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--foxglove", type=int, metavar="PORT",
                        help="also serve the map, scan, pose, plan and beacons live to Foxglove (its WebSocket "
                             "protocol, on the same host; needs bimnav[foxglove])")


def _server_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default 127.0.0.1, this machine only); any other is reachable from "
                             "the network, and viewing needs the token too (docs/security.md)")
    parser.add_argument("--port", type=int, default=8765)
    parser.add_argument("--tls-cert", type=Path, metavar="CERT.pem", help="serve HTTPS with this certificate (PEM)")
    parser.add_argument("--tls-key", type=Path, metavar="KEY.pem", help="the private key of --tls-cert (PEM)")
    parser.add_argument("--allowed-host", action="append", default=[], metavar="NAME",
                        help="another name the server answers to in the Host header, e.g. a reverse proxy's public "
                             "name (repeatable); requests by any other name are refused")
    parser.add_argument("--state", type=Path, metavar="SITE.db", help="the site state (SQLite) to keep")
    parser.add_argument("--uwb-bias", type=_finite, default=0.2, metavar="B",
                        help="the UWB tag's constant range bias in metres, as `bimnav uwb-calibrate` finds it, for "
                             "locating beacons (default 0.2: the simulated tag's)")
    _localization_option(parser)
    _robot_option(parser)
    _foxglove_option(parser)
    parser.add_argument("--robot", choices=ROBOTS, default="twin",
                        help="twin: the simulated robot in process (default); ros2: a robot on the ROS 2 network "
                             "(its NS/odom, NS/scan, NS/imu/data, NS/uwb/ranges in, NS/cmd_vel out); nav2: a robot "
                             "that runs Nav2 (bimnav hands it the legs on goal_pose and its masks, see docs/ros2.md)")
    parser.add_argument("--topic", action="append", default=[], metavar="NAME=TOPIC",
                        help="with --robot ros2: rename one of the robot's topics (odom, scan, imu, uwb, cmd_vel), "
                             "e.g. scan=/front/scan (repeatable)")
    _ros2_options(parser)


def _ros2_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--namespace", default="", metavar="NS", help="the robot's ROS 2 namespace (default: none)")
    parser.add_argument("--cmd-vel-stamped", action="store_true",
                        help="velocity commands as geometry_msgs/TwistStamped (Nav2's default from Kilted) "
                             "instead of Twist")
    parser.add_argument("--distro", choices=DISTROS, default="jazzy",
                        help="the robot's ROS 2 distribution (humble's sensor_msgs/Range has no variance)")


# the robot backends of bimnav.app.robots and the distributions of bimnav.ros2.msgs.Distro, written out so
# that parsing arguments imports neither (a test checks that they agree)
ROBOTS = ("twin", "ros2", "nav2")
DISTROS = ("humble", "jazzy", "kilted")


# bimnav.semantic.weights.TERMS, written out so that parsing arguments imports no numerics (bimnav.semantic
# brings in numba; a test checks that the two agree)
WEIGHT_TERMS = ("distance", "door", "material", "area", "scan_age", "hazard")

# bimnav.navigation.Localization's values, written out so that parsing arguments imports no numerics
# (a test checks that the two agree)
LOCALIZATION = ("bridge", "pf", "naive", "truth")


def _localization_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--localization", choices=LOCALIZATION, default="bridge",
                        help="what the robot steers on: the BIM-aware bridge (default), the particle filter "
                             "alone, an EKF fusing every filter pose, or the simulator's truth")


def cli_reference() -> str:
    """docs/cli.md: every command's ``--help``, at a fixed width (``scripts/cli_docs.sh`` writes it,
    and a test fails when it drifts from the parser)."""
    import os

    previous = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        parser = build_parser()
        parts = ["# CLI reference", "", "Generated from `bimnav --help` by `bash scripts/cli_docs.sh`; "
                 "`tests/app/test_docs.py` fails when it drifts.", "", "```", parser.format_help().rstrip(), "```"]
        actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        for action in actions:
            for name, sub in action.choices.items():
                parts += ["", f"## bimnav {name}", "", "```", sub.format_help().rstrip(), "```"]
                for nested in (a for a in sub._actions if isinstance(a, argparse._SubParsersAction)):
                    for subname, subsub in nested.choices.items():
                        parts += ["", f"## bimnav {name} {subname}", "", "```", subsub.format_help().rstrip(), "```"]
        return "\n".join(parts) + "\n"
    finally:
        if previous is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = previous
