"""``bimnav twin``: the digital twin as a ROS 2 robot on the network."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from bimnav.cli._context import load, robot
from bimnav.cli._options import foxglove_option, model_option, robot_option, ros2_options
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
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
    foxglove_option(twin)
    model_option(twin)
    ros2_options(twin)
    robot_option(twin)
    twin.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """The digital twin as a ROS 2 robot on the network (the demo building with --demo)."""
    from bimnav.app.telemetry.ros2_twin import TwinOptions, run_twin
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    if (args.file is None) == (not args.demo):
        raise BimnavError("give the building: FILE.ifc, or --demo for the built-in demo building")
    options = TwinOptions(namespace=args.namespace, seed=args.seed, start_room=args.start,
                          cmd_vel_stamped=args.cmd_vel_stamped, distro=args.distro, foxglove_port=args.foxglove,
                          foxglove_host=args.host)
    if args.file is not None:
        run_twin(load(args), options, robot=robot(args))
        return 0
    with tempfile.TemporaryDirectory(prefix="bimnav-twin-") as folder:
        run_twin(load_building(write_demo_building(Path(folder) / "bimnav-demo.ifc")), options, robot=robot(args))
    return 0
