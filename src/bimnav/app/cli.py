"""The ``bimnav`` command line: a thin layer over the library.

Every command maps to a library call; errors a user can cause (a missing or broken file, an
unknown room) print one line on stderr and exit with status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from bimnav._version import __version__
from bimnav.errors import BimnavError, NoRouteError
from bimnav.semantic.weights import TERMS

EXIT_USER_ERROR = 2
EXIT_NO_ROUTE = 3


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bimnav",
        description="BIM-aided robot navigation: read an IFC model, plan by rooms, drive a robot.",
    )
    parser.add_argument("--version", action="version", version=f"bimnav {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    demo = commands.add_parser("demo", help="the main job: the operator GUI on the built-in demo building",
                               description="Open the operator GUI on the demo building with the simulated robot.")
    _server_options(demo)
    demo.add_argument("--json", action="store_true", help="only print the demo building's summary as JSON")
    demo.set_defaults(run=_demo)

    serve = commands.add_parser("serve", help="the operator GUI and its API on a building, with the simulated robot")
    serve.add_argument("file", metavar="FILE.ifc", type=Path)
    _server_options(serve)
    serve.set_defaults(run=_serve)

    inspect = commands.add_parser("inspect", help="what bimnav extracted from an IFC file")
    inspect.add_argument("file", metavar="FILE.ifc", type=Path)
    inspect.add_argument("--json", action="store_true", help="print JSON instead of a table")
    inspect.add_argument(
        "--no-space-boundaries", action="store_true",
        help="link doors to spaces from geometry only, ignoring the model's IfcRelSpaceBoundary",
    )
    inspect.set_defaults(run=_inspect)

    plan = commands.add_parser(
        "plan", help="the semantic room route between two rooms",
        description="Plan a route by rooms and doors (Gallo's Shortest Sum B-Tree over the building's "
                    "hypergraph). Rooms match by GlobalId, Name or LongName, case-insensitive.",
    )
    _trip_options(plan)
    plan.add_argument("--via", action="append", default=[], metavar="ROOM", help="pass through ROOM (repeatable)")
    _site_options(plan)
    _robot_option(plan)
    plan.add_argument("--weight", action="append", default=[], metavar="TERM=VALUE",
                      help=f"set a planner weight; terms: {', '.join(TERMS)} (repeatable)")
    plan.add_argument("--return", dest="round_trip", action="store_true",
                      help="plan the way back too, preferring rooms the way there did not scan")
    plan.add_argument("--json", action="store_true", help="print JSON")
    plan.set_defaults(run=_plan)

    maps = commands.add_parser(
        "map", help="Nav2 map, keep-out and glass masks, semantic map, route graph and a preview",
        description="Export one storey: map.yaml/.pgm (Nav2 map_server), keepout_mask and glass_mask "
                    "(Nav2 costmap filter masks), semantic_map.json, route_graph.geojson (Nav2 Route "
                    "Server) and preview.png.",
    )
    maps.add_argument("file", metavar="FILE.ifc", type=Path)
    maps.add_argument("-o", "--out", required=True, type=Path, metavar="DIR")
    maps.add_argument("--storey", metavar="NAME", help="storey name or id (default: the one with most rooms)")
    maps.add_argument("--resolution", type=_positive, default=0.05, metavar="M", help="cell size in metres")
    _site_options(maps)
    _robot_option(maps)
    maps.add_argument("--json", action="store_true", help="print the written files as JSON")
    maps.set_defaults(run=_map)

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
    _robot_option(sim)
    sim.add_argument("--seed", type=int, default=0)
    _localization_option(sim)
    sim.add_argument("--realtime", action="store_true", help="run at the pace of the robot's clock")
    sim.add_argument("--log", type=Path, metavar="RUN.mcap", help="write pose, plan, scans and map as MCAP")
    sim.add_argument("--state", type=Path, metavar="SITE.db", help="the site state (SQLite) to read and update")
    sim.add_argument("--max-time", type=_positive, default=900.0, metavar="S", help="give up after S simulated seconds")
    sim.add_argument("--json", action="store_true", help="print JSON")
    sim.set_defaults(run=_simulate)

    assets = commands.add_parser(
        "locate-assets", help="UWB beacon positions from a recorded log (inverted trilateration)",
        description="Locate every anchor (beacon) of a UWB log from the tag's own positions: windows of 70 "
                    "positions at least 10 cm apart, linear least squares refined by Trust Region Reflective, "
                    "degenerate windows (a straight line, a narrow view, a mirror ambiguity) rejected with "
                    "their reason, the rest combined robustly.",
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
    assets.set_defaults(run=_locate_assets)

    calibrate = commands.add_parser("uwb-calibrate", help="a UWB tag's constant range bias, from known beacons")
    calibrate.add_argument("ranges", metavar="RANGES.csv", type=Path)
    calibrate.add_argument("--anchors", required=True, type=Path, metavar="ANCHORS.csv")
    calibrate.add_argument("--use", action="append", required=True, metavar="ID", help="a beacon at a known position")
    calibrate.add_argument("--json", action="store_true", help="print JSON")
    calibrate.set_defaults(run=_uwb_calibrate)

    experiment = commands.add_parser("experiment", help="reproduce one of the paper's experiments as a report")
    experiment.add_argument("name", choices=("uwb", "glass", "hazard", "coverage", "study", "all"),
                            help="uwb: Table 1 and Fig. 9 in the simulated test room; glass: Fig. 10; hazard: "
                                 "Fig. 11; coverage: Fig. 12; study: Tables 2-3 with simulated operators; all: "
                                 "every one, into DIR/<name>/ with DIR/README.md")
    experiment.add_argument("--out", required=True, type=Path, metavar="DIR")
    experiment.add_argument("--seed", type=int, default=0, help="uwb: the seed")
    experiment.add_argument("--seeds", type=int, default=10, help="glass: how many seeds per mode")
    experiment.add_argument("--operators", type=int, default=8, help="study: how many simulated operators")
    experiment.add_argument("--office-a", type=Path, metavar="IFC",
                            help="hazard, coverage: Office_A_20110811.ifc (found in ../shared/ifc if omitted)")
    experiment.add_argument("--json", action="store_true", help="print the summary (DIR/summary.json) as JSON")
    experiment.set_defaults(run=_experiment)

    study = commands.add_parser("study", help="the user study: analyse a study log")
    study_commands = study.add_subparsers(dest="study_command", metavar="STUDY_COMMAND", required=True)
    analyze = study_commands.add_parser("analyze", help="the paper's Table 2 and Table 3 from a study log CSV")
    analyze.add_argument("log", metavar="FILE.csv", type=Path)
    analyze.add_argument("--json", action="store_true", help="print JSON")
    analyze.set_defaults(run=_study_analyze)

    demo_building = commands.add_parser("demo-building", help="write the demo building as an IFC4 file")
    demo_building.add_argument("out", metavar="OUT.ifc", type=Path)
    demo_building.set_defaults(run=_demo_building)
    return parser


def _trip_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE.ifc", type=Path)
    parser.add_argument("--from", dest="start", required=True, metavar="ROOM")
    parser.add_argument("--to", dest="goal", required=True, metavar="ROOM")


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def _positive(text: str) -> float:
    value = _finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number")
    return value


def _robot_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--robot-profile", metavar="NAME|FILE",
                        help="the robot's size, limits and sensors: a built-in profile (jackal, the default) or a "
                             "TOML file of RobotSpec fields")


def _site_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--hazard", action="append", default=[], metavar="ROOM",
                        help="flag ROOM as a construction zone (repeatable)")
    parser.add_argument("--closed-door", action="append", default=[], metavar="ID",
                        help="treat a door (GlobalId or Name) as closed (repeatable)")


def _server_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8765)
    parser.add_argument("--state", type=Path, metavar="SITE.db", help="the site state (SQLite) to keep")
    parser.add_argument("--uwb-bias", type=_finite, default=0.2, metavar="B",
                        help="the UWB tag's constant range bias in metres, as `bimnav uwb-calibrate` finds it, for "
                             "locating beacons (default 0.2: the simulated tag's)")
    _localization_option(parser)
    _robot_option(parser)


# bimnav.navigation.Localization's values, written out so that parsing arguments imports no numerics
# (a test checks that the two agree)
LOCALIZATION = ("bridge", "pf", "naive", "truth")


def _localization_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--localization", choices=LOCALIZATION, default="bridge",
                        help="what the robot steers on: the BIM-aware bridge (default), the particle filter "
                             "alone, an EKF fusing every filter pose, or the simulator's truth")


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except NoRouteError as exc:
        print(f"bimnav: {exc}", file=sys.stderr)
        return EXIT_NO_ROUTE
    except BimnavError as exc:
        print(f"bimnav: error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("bimnav: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`bimnav ... | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _print_building(building, as_json: bool) -> None:
    from bimnav.app.inspect_report import building_summary, building_table

    if as_json:
        _print_json(building_summary(building))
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
    """The demo building, written as IFC and read back like any model, in the operator GUI."""
    from bimnav.app.server.serve import serve
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    with tempfile.TemporaryDirectory(prefix="bimnav-demo-") as folder:
        building = load_building(write_demo_building(Path(folder) / "bimnav-demo.ifc"))
        if args.json:
            _print_building(building, True)
            return 0
        serve(building, host=args.host, port=args.port, state=args.state, localization=args.localization,
              uwb_bias_m=args.uwb_bias, robot=_robot(args))
    return 0


def _serve(args: argparse.Namespace) -> int:
    from bimnav.app.server.serve import serve
    from bimnav.ifc import load_building

    serve(load_building(args.file), host=args.host, port=args.port, state=args.state,
          localization=args.localization, uwb_bias_m=args.uwb_bias, robot=_robot(args))
    return 0


def _plan(args: argparse.Namespace) -> int:
    from bimnav.app.route_report import route_text
    from bimnav.ifc import load_building
    from bimnav.semantic import DEFAULT_PROFILE

    weights = {}
    for spec in args.weight:
        term, sep, value = spec.partition("=")
        try:
            DEFAULT_PROFILE.with_weight(term.strip(), float(value))
        except (KeyError, ValueError) as exc:
            reason = exc.args[0] if isinstance(exc, KeyError) else f"{value!r} is not a non-negative number"
            raise BimnavError(f"--weight {spec!r}: {reason}" if sep else f"--weight {spec!r}: expected TERM=VALUE") from None
        weights[term.strip()] = float(value)
    site = _site(load_building(args.file), args)
    if weights:
        site.set_weights(weights)
    planner = site.planner
    if args.round_trip:
        outbound, back = planner.round_trip(args.start, args.goal)
        new_rooms = [label for room, label in zip(back.rooms, back.room_labels) if room not in outbound.rooms]
        if args.json:
            _print_json({"outbound": outbound.to_dict(), "return": back.to_dict(), "new_rooms_on_return": new_rooms})
        else:
            print("There:\n" + route_text(outbound) + "\n\nBack:\n" + route_text(back))
            print(f"\nRooms seen only on the way back: {', '.join(new_rooms) or 'none'}")
        return 0
    route = planner.route(args.start, args.goal, via=args.via)
    if args.json:
        _print_json(route.to_dict())
    else:
        print(route_text(route))
    return 0


def _site(building, args: argparse.Namespace, state: Path | None = None):
    """The site of ``building`` for the command's robot, with its --hazard and --closed-door."""
    from bimnav.navigation import Site, SiteStore

    site = Site(building, store=SiteStore(state) if state else None, robot=_robot(args))
    for room in getattr(args, "hazard", ()):
        site.set_hazard(room)
    for door in getattr(args, "closed_door", ()):
        site.set_door_closed(door)
    return site


def _robot(args: argparse.Namespace):
    from bimnav.building.robot import JACKAL, load_robot_profile

    profile = getattr(args, "robot_profile", None)
    return JACKAL if profile is None else load_robot_profile(profile)


def _print_json(document) -> None:
    json.dump(document, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def _map(args: argparse.Namespace) -> int:
    from bimnav.app.map_export import export_maps
    from bimnav.ifc import load_building

    building = load_building(args.file)
    written = export_maps(building, args.out, storey=args.storey, resolution_m=args.resolution,
                          hazards=args.hazard, closed_doors=args.closed_door, robot=_robot(args))
    if args.json:
        _print_json({"files": [str(p) for p in written]})
    else:
        print("\n".join(str(p) for p in written))
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from bimnav.app.simulate import SimulationRequest, simulate
    from bimnav.ifc import load_building

    building = load_building(args.file)
    report, _ = simulate(building, SimulationRequest(
        start=args.start, goal=args.goal, mode=args.mode, hazards=tuple(args.hazard),
        closed_doors=tuple(args.closed_door), seed=args.seed, realtime=args.realtime, log=args.log,
        state=args.state, max_time_s=args.max_time, localization=args.localization, robot=_robot(args),
    ))
    if args.json:
        _print_json(report.to_dict())
    else:
        result = report.to_dict()
        print(f"{result['outcome']}{': ' + result['reason'] if result['reason'] else ''}")
        print(f"{result['distance_m']} m in {result['sim_time_s']} s simulated ({result['wall_time_s']} s of wall time); "
              f"explored {result['explored_area_m2']} m²; hazard crossings {result['hazard_crossings']}; "
              f"collisions {result['collisions']}")
        print("rooms: " + " -> ".join(result["rooms_visited"]))
    return 0 if report.outcome == "SUCCEEDED" else 4


def _locate_assets(args: argparse.Namespace) -> int:
    from bimnav.app.locate_assets import locate_assets
    from bimnav.app.uwb_files import read_anchors

    anchors_z = None
    if args.anchors_z is not None:
        anchors_z = {k: v[0] for k, v in read_anchors(args.anchors_z, z_only=True).items()}
    result = locate_assets(args.ranges, anchors_z=anchors_z, anchor_height=args.anchor_height, bias_m=args.bias)
    if (args.write_ifc or args.state) and not args.ifc:
        raise BimnavError("--write-ifc and --state need the building: give --ifc MODEL.ifc")
    if args.ifc:
        from datetime import datetime, timezone

        from bimnav.app.locate_assets import record_assets
        from bimnav.ifc import load_building
        building = load_building(args.ifc)
        site = _site(building, args, args.state) if args.state else None
        result["anchors"] = record_assets(result, building, site=site, write_ifc=args.write_ifc,
                                          detected_at=datetime.now(timezone.utc).isoformat(timespec="seconds"))
        if site is not None:
            site.close()
    if args.json:
        _print_json(result)
    else:
        print(f"{'anchor':<24} {'x m':>9} {'y m':>9} {'z m':>7} {'windows':>8} {'std x':>7} {'std y':>7}")
        for a in result["anchors"]:
            print(f"{a['id']:<24} {a['x']:9.3f} {a['y']:9.3f} {a['z']:7.2f} {a['detections']:8d} "
                  f"{a['std_x']:7.3f} {a['std_y']:7.3f}")
        rejected = ", ".join(f"{k}: {v}" for k, v in result["rejected_windows"].items()) or "none"
        print(f"rejected: {rejected}; malformed rows: {result['malformed_rows']} of {result['rows']}")
    return 0


def _uwb_calibrate(args: argparse.Namespace) -> int:
    from bimnav.app.locate_assets import calibrate

    result = calibrate(args.ranges, args.anchors, args.use)
    if args.json:
        _print_json(result)
    else:
        print(f"bias {result['bias_m']:+.3f} m from {result['samples']} ranges to {', '.join(result['anchors'])}")
    return 0


def _experiment(args: argparse.Namespace) -> int:
    from bimnav.app.experiments.runner import run_all, run_experiment

    if args.office_a is not None and not args.office_a.exists():
        raise BimnavError(f"{args.office_a}: no such file")
    options = {"seeds": args.seeds, "seed": args.seed, "operators": args.operators, "office_a": args.office_a}
    if args.name == "all":
        summary = run_all(args.out, **options)
        if args.json:
            _print_json(summary)
        else:
            print(f"report in {args.out / 'README.md'}")
        return 0
    print(f"running the {args.name} experiment…", file=sys.stderr)
    summary = run_experiment(args.name, args.out, **options)
    if args.json:
        _print_json(summary)
        return 0
    if args.name == "glass":
        for mode, s in summary.items():
            print(f"{mode:<7} RMSE glass {s['rmse_glass_m']:.3f} m, elsewhere {s['rmse_elsewhere_m']:.3f} m, "
                  f"jumps > 0.5 m: {s['jumps_over_0_5m']}, missions {s['missions_succeeded']}/{s['seeds']}")
    elif args.name == "uwb":
        print(f"mean error x {summary['mean_error_x_m']:.3f} m, y {summary['mean_error_y_m']:.3f} m "
              f"(paper: 0.119 / 0.115 m)")
    print(f"report in {args.out / (args.name + '.md')}")
    return 0


def _study_analyze(args: argparse.Namespace) -> int:
    from bimnav.app.study import analyze, format_tables, read_log

    analysis = analyze(read_log(args.log))
    if args.json:
        _print_json(analysis)
    else:
        print(format_tables(analysis))
    return 0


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
