"""``bimnav serve``: the operator GUI and its API on a building."""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.cli._context import load, robot_profiles
from bimnav.cli._options import model_option, server_options, storey_options
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
    serve = commands.add_parser("serve", help="the operator GUI and its API on a building, with the simulated robot "
                                              "or a ROS 2 robot")
    serve.add_argument("file", metavar="FILE.ifc", type=Path)
    serve.add_argument("--world", type=Path, metavar="ASBUILT.ifc",
                       help="the simulated robot drives in this model of the floor (the site as built) while bimnav "
                            "plans on FILE.ifc, and finds where they differ")
    serve.add_argument("--storey", metavar="NAME",
                       help="read and serve only this storey of the model (name or GlobalId): a big model opens in a "
                            "fraction of the time of the whole")
    model_option(serve)
    server_options(serve)
    storey_options(serve)
    serve.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.ifc import load_building

    start = server_start(args)
    if not args.file.is_file():  # what can be told before the server listens is told at once
        raise BimnavError(f"{args.file}: {'no such file' if not args.file.exists() else 'not a file'}")

    def read():
        return load(args, storey=args.storey)

    world = (lambda: load_building(args.world)) if getattr(args, "world", None) is not None else None
    serve_building(read, args, start, world, name=args.file.name)
    return 0


def server_start(args: argparse.Namespace):
    """Where the server listens, its token and each robot's profile by id, checked before a model is read (the
    robots' ids from their own module, not the fleet's: its imports took seconds before the server listened)."""
    from bimnav.app.server.listener import Listener
    from bimnav.app.server.robot_ids import robot_ids
    from bimnav.app.server.serve import check_robots, session_token

    robots = getattr(args, "robots", 1)
    check_robots(robots=robots, backend=args.robot, namespaces=args.namespace,
                 world=getattr(args, "world", None) is not None)
    profiles = robot_profiles(args, robot_ids(robots, args.namespace))
    listener = Listener(args.host, args.port, tls_cert=args.tls_cert, tls_key=args.tls_key,
                        allowed_hosts=tuple(args.allowed_host))
    return listener, session_token(), profiles


def serve_building(building, args: argparse.Namespace, start, world=None, *, name: str | None = None) -> None:
    """The operator server on ``building`` (or what a function reads, once the server listens: ``name`` says
    what meanwhile) with the server options of ``args`` (``serve``, ``demo``)."""
    from bimnav.app.server.serve import serve

    listener, token, profiles = start
    namespaces = args.namespace or [""]
    ros2 = None
    if args.robot != "twin":  # the ROS 2 backends' module: seconds of imports a simulated robot does without
        from bimnav.app.services.robot_backends import Ros2Options

        ros2 = Ros2Options(namespace=namespaces[0], distro=args.distro, remaps=tuple(args.topic),
                           cmd_vel_stamped=args.cmd_vel_stamped, wait_s=5.0)
    serve(building, listener=listener, token=token, state=args.state, localization=args.localization,
          uwb_bias_m=args.uwb_bias, profiles=profiles, backend=args.robot, ros2=ros2, foxglove_port=args.foxglove,
          out_of_service=getattr(args, "out_of_service", ()), allow_handover=getattr(args, "allow_handover", False),
          world=world, robots=getattr(args, "robots", 1), namespaces=tuple(namespaces), name=name)
