"""The ``bimnav`` command line: a thin layer over the library.

Every command maps to a library call; errors a user can cause (a missing or broken file, an
unknown room) print one line on stderr and exit with status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from collections.abc import Sequence
from datetime import UTC
from pathlib import Path

from bimnav.app.cli_parser import LOCALIZATION, build_parser, cli_reference
from bimnav.app.sanitize import MAX_CHARS, shown
from bimnav.errors import BimnavError, NoRouteError

EXIT_USER_ERROR = 2
EXIT_NO_ROUTE = 3
__all__ = ["LOCALIZATION", "build_parser", "cli_reference", "main"]


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(RUNNERS[args.run](args) or 0)
    except NoRouteError as exc:  # messages quote names from the model: printed as text
        _print_error("bimnav: ", exc)
        return EXIT_NO_ROUTE
    except BimnavError as exc:
        _print_error("bimnav: error: ", exc)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("bimnav: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`bimnav ... | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _print_error(prefix: str, exc: Exception) -> None:
    """The error's message on stderr: its first line after ``prefix``, each line shown as text and cut (a
    message that lists candidates gives them a line each, indented)."""
    first, *more = str(exc).split("\n")
    print(prefix + shown(first, max_chars=4 * MAX_CHARS), file=sys.stderr)
    for line in more:
        print("  " + shown(line.strip(), max_chars=4 * MAX_CHARS), file=sys.stderr)


def _print_building(building, as_json: bool, joined=None) -> None:
    from bimnav.app.inspect_report import building_summary, building_table

    if as_json:
        _print_json(building_summary(building, joined))
    else:
        print(building_table(building, joined))


def _load(args: argparse.Namespace):
    """The command's building: its file, with the model options it was given."""
    from bimnav.building.connectors import with_connectors
    from bimnav.ifc import load_building

    building = load_building(args.file, use_space_boundaries=not getattr(args, "no_space_boundaries", False),
                             derive_rooms=True if getattr(args, "derive_rooms", False) else None)
    connectors = getattr(args, "connectors", None)
    return building if connectors is None else with_connectors(building, connectors)


def _inspect(args: argparse.Namespace) -> int:
    from bimnav.navigation.connectivity import connectivity

    building = _load(args)
    if args.write_rooms is not None:
        from bimnav.ifc.rooms_out import write_rooms

        path = write_rooms(args.file, args.write_rooms, building)
        print(f"wrote {sum(s.derived for s in building.spaces)} derived rooms into {path}", file=sys.stderr)
    joined = connectivity(_site(building, args)) if building.spaces else None
    _print_building(building, args.json, joined)
    return 0


def _demo_building(args: argparse.Namespace) -> int:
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


def _demo(args: argparse.Namespace) -> int:
    """The demo building, written as IFC and read back like any model, in the operator GUI."""
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    start = None if args.json else _server_start(args)
    with tempfile.TemporaryDirectory(prefix="bimnav-demo-") as folder:
        building = load_building(write_demo_building(Path(folder) / "bimnav-demo.ifc", upper_floor=args.upper_floor))
        if start is None:
            _print_building(building, True)
            return 0
        _serve_building(building, args, start)
    return 0


def _serve(args: argparse.Namespace) -> int:
    from bimnav.ifc import load_building

    start = _server_start(args)
    building = _load(args)
    world = load_building(args.world) if getattr(args, "world", None) is not None else None
    if world is not None and args.robot != "twin":
        raise BimnavError(f"--world gives the simulated robot its world: it does not go with --robot {args.robot}")
    _serve_building(building, args, start, world)
    return 0


def _server_start(args: argparse.Namespace):
    """Where the server listens and its token, checked before a model is read."""
    from bimnav.app.server.listener import Listener
    from bimnav.app.server.serve import session_token

    listener = Listener(args.host, args.port, tls_cert=args.tls_cert, tls_key=args.tls_key,
                        allowed_hosts=tuple(args.allowed_host))
    return listener, session_token()


def _serve_building(building, args: argparse.Namespace, start, world=None) -> None:
    from bimnav.app.robots import Ros2Options
    from bimnav.app.server.serve import serve

    listener, token = start
    ros2 = Ros2Options(namespace=args.namespace, distro=args.distro, remaps=tuple(args.topic),
                       cmd_vel_stamped=args.cmd_vel_stamped, wait_s=5.0)
    serve(building, listener=listener, token=token, state=args.state, localization=args.localization,
          uwb_bias_m=args.uwb_bias, robot=_robot(args), backend=args.robot, ros2=ros2, foxglove_port=args.foxglove,
          out_of_service=getattr(args, "out_of_service", ()), allow_handover=getattr(args, "allow_handover", False),
          world=world)


def _twin(args: argparse.Namespace) -> int:
    """The digital twin as a ROS 2 robot on the network (the demo building with --demo)."""
    from bimnav.app.ros2_twin import TwinOptions, run_twin
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    if (args.file is None) == (not args.demo):
        raise BimnavError("give the building: FILE.ifc, or --demo for the built-in demo building")
    options = TwinOptions(namespace=args.namespace, seed=args.seed, start_room=args.start,
                          cmd_vel_stamped=args.cmd_vel_stamped, distro=args.distro, foxglove_port=args.foxglove,
                          foxglove_host=args.host)
    if args.file is not None:
        run_twin(_load(args), options, robot=_robot(args))
        return 0
    with tempfile.TemporaryDirectory(prefix="bimnav-twin-") as folder:
        run_twin(load_building(write_demo_building(Path(folder) / "bimnav-demo.ifc")), options, robot=_robot(args))
    return 0


def _plan(args: argparse.Namespace) -> int:
    from bimnav.app.route_report import route_text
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
    site = _site(_load(args), args)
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
            print(f"\nRooms seen only on the way back: {', '.join(shown(r) for r in new_rooms) or 'none'}")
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
    for connection in getattr(args, "out_of_service", ()):
        site.set_out_of_service(connection)
    if getattr(args, "allow_handover", False):
        site.set_handover_allowed(True)
    return site


def _robot(args: argparse.Namespace):
    from bimnav.building.robot import JACKAL, load_robot_profile

    profile = getattr(args, "robot_profile", None)
    return JACKAL if profile is None else load_robot_profile(profile)


def _print_json(document) -> None:
    json.dump(document, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def _bcf(args: argparse.Namespace) -> int:
    from bimnav.app.bcf import site_findings, write_bcf

    if not args.state.is_file():
        raise BimnavError(f"{args.state}: no such site state file")
    if args.out.suffix.lower() != ".bcf":
        raise BimnavError(f"{args.out}: the output file must end in .bcf")
    if args.write_ifc is not None and args.write_ifc.resolve() == args.file.resolve():
        raise BimnavError(f"{args.write_ifc}: write the findings into a copy, not over the model itself")
    site = _site(_load(args), args, args.state)
    try:
        findings = site_findings(site)
        path = write_bcf(args.out, site, findings)
        if args.write_ifc is not None:
            from bimnav.ifc.findings_out import write_findings

            write_findings(args.file, args.write_ifc, site.building, new_elements=site.new_elements(),
                           deviations=[d.to_dict() for d in site.deviations()])
    finally:
        site.close()
    if args.json:
        _print_json({"file": str(path), "ifc_copy": str(args.write_ifc) if args.write_ifc else None,
                     "topics": [{"kind": f.kind, "title": f.title, "global_ids": list(f.global_ids)} for f in findings]})
    else:
        print(f"wrote {len(findings)} topics into {path}")
        if args.write_ifc is not None:
            print(f"wrote the deviations and new elements into {args.write_ifc}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from bimnav.app.survey_report import write_report

    if not args.state.is_file():
        raise BimnavError(f"{args.state}: no such site state file")
    if args.out.exists() and not args.out.is_dir():
        raise BimnavError(f"{args.out}: not a folder (the report is a page with its pictures)")
    site = _site(_load(args), args, args.state)
    try:
        page = write_report(site, args.out)
        counts = {"deviations": len(site.deviations()), "new_elements": len(site.new_elements()),
                  "assets": len(site.assets())}
    finally:
        site.close()
    if args.json:
        _print_json({"page": str(page), **counts})
    else:
        print(f"wrote {page} ({counts['deviations']} deviations, {counts['new_elements']} new elements, "
              f"{counts['assets']} assets)")
    return 0


def _map(args: argparse.Namespace) -> int:
    from bimnav.app.map_export import export_maps
    from bimnav.grid.frame import RESOLUTION_M

    building = _load(args)
    written = export_maps(building, args.out, storey=args.storey, resolution_m=args.resolution or RESOLUTION_M,
                          hazards=args.hazard, closed_doors=args.closed_door, robot=_robot(args),
                          all_storeys=args.all_storeys)
    if args.json:
        _print_json({"files": [str(p) for p in written]})
    else:
        print("\n".join(str(p) for p in written))
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from bimnav.app.simulate import SimulationRequest, simulate
    from bimnav.ifc import load_building
    from bimnav.navigation import Localization, Mode

    building = _load(args)
    world = load_building(args.world) if args.world is not None else None
    report, _ = simulate(building, SimulationRequest(
        start=args.start, goal=args.goal, mode=Mode(args.mode), hazards=tuple(args.hazard),
        closed_doors=tuple(args.closed_door), seed=args.seed, realtime=args.realtime, log=args.log,
        state=args.state, max_time_s=args.max_time, localization=Localization(args.localization),
        robot=_robot(args), world=world, out_of_service=tuple(args.out_of_service), allow_handover=args.allow_handover,
    ))
    if args.json:
        _print_json(report.to_dict())
    else:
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
        if world is not None:
            print(f"seen that the model lacks: {len(report.new_elements)} new element(s)")
            for deviation in report.deviations:
                print(f"deviation ({deviation['confidence']:.2f}): {deviation['title']}: {shown(deviation['summary'])}")
    return 0 if report.outcome == "SUCCEEDED" else 4


def _connector_label(building, connector: str) -> str:
    carried = connector.startswith("handover:")
    label = building.connection(connector.removeprefix("handover:")).label
    return f"carried over {label}" if carried else f"by {label}"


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
        from datetime import datetime

        from bimnav.app.locate_assets import record_assets
        from bimnav.ifc import load_building
        building = load_building(args.ifc)
        site = _site(building, args, args.state) if args.state else None
        result["anchors"] = record_assets(result, building, site=site, write_ifc=args.write_ifc,
                                          detected_at=datetime.now(UTC).isoformat(timespec="seconds"))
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
    from bimnav.experiments.runner import run_all, run_experiment

    if args.office_a is not None and not args.office_a.exists():
        raise BimnavError(f"{args.office_a}: no such file")
    if args.sweep_draws < 0:
        raise BimnavError(f"--sweep-draws must be 0 or more, got {args.sweep_draws}")
    options = {"seeds": args.seeds, "seed": args.seed, "operators": args.operators, "office_a": args.office_a,
               "pairs": args.pairs, "sweep_draws": args.sweep_draws}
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
        from bimnav.experiments.glass import MODES

        for mode, s in ((m, summary[m]) for m in MODES):
            print(f"{mode:<7} RMSE glass {s['rmse_glass_m']:.3f} m, elsewhere {s['rmse_elsewhere_m']:.3f} m, "
                  f"jumps > 0.5 m: {s['jumps_over_0_5m']}, missions {s['missions_succeeded']}/{s['seeds']}")
    elif args.name == "missions":
        for entry in summary["buildings"].values():
            print(f"{entry['model']:<32} {entry['succeeded']}/{entry['runs']} missions succeeded, "
                  f"{entry['collisions']} collisions")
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


RUNNERS = {
    "demo": _demo,
    "serve": _serve,
    "twin": _twin,
    "inspect": _inspect,
    "plan": _plan,
    "map": _map,
    "bcf": _bcf,
    "report": _report,
    "simulate": _simulate,
    "locate_assets": _locate_assets,
    "uwb_calibrate": _uwb_calibrate,
    "experiment": _experiment,
    "study_analyze": _study_analyze,
    "demo_building": _demo_building,
}
