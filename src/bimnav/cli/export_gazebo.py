"""``bimnav export-gazebo``: the building as a Gazebo world (SDFormat), with the robot's start."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from bimnav.cli._context import load, print_json, robot
from bimnav.cli._options import model_option, robot_option
from bimnav.errors import BimnavError

if TYPE_CHECKING:
    from bimnav.app.exports.gazebo import GazeboWorld


def add_parser(commands: argparse._SubParsersAction) -> None:
    export = commands.add_parser(
        "export-gazebo", help="the building as a Gazebo world (SDFormat 1.9) with the robot's start",
        description="Write DIR/world.sdf (SDFormat 1.9, for Gazebo Harmonic and later), its meshes in DIR/meshes/ "
                    "and DIR/README.md: the building's structure as one static model (a visual and a collision "
                    "per storey for the structure and for the glass, which is transparent and has its own "
                    "laser_retro for gpu_lidar), every door open (doors left out, openings cut), a ground plane "
                    "and the frame robot_spawn, where bimnav's digital twin starts the robot. The design model's "
                    "contents (furniture, the services' terminals and devices, building-element proxies) are the "
                    "model DIR/contents/model.sdf, which the world includes with --contents only.",
    )
    export.add_argument("file", metavar="FILE.ifc", type=Path)
    export.add_argument("-o", "--out", required=True, type=Path, metavar="DIR")
    export.add_argument("--start", metavar="ROOM", help="the room the robot starts in (default: the scenario's, "
                        "else the first room of the lowest storey), as in `bimnav twin`")
    export.add_argument("--contents", action="store_true",
                        help="include the contents' model (furniture, services, proxies) in the world; by default "
                             "the world is the structure a construction site has")
    model_option(export)
    robot_option(export)
    export.add_argument("--json", action="store_true", help="print what was written as JSON")
    export.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.out.exists() and not args.out.is_dir():
        raise BimnavError(f"{args.out}: not a folder (the world is written there with its meshes)")
    from bimnav.app.exports.gazebo import twin_spawn, write_gazebo
    from bimnav.ifc.bodies import read_bodies

    spawn = twin_spawn(load(args), args.start, robot(args))
    written = write_gazebo(read_bodies(args.file, openings=True), spawn, args.out, contents=args.contents)
    if args.json:
        print_json({"world": str(written.world), "meshes": [str(p) for p in written.meshes],
                    "readme": str(written.readme), "elements": written.bodies, "doors_left_out": written.doors_left_out,
                    "contents": None if written.contents is None else {
                        "model": str(written.contents), "meshes": [str(p) for p in written.contents_meshes],
                        "elements": written.contents_bodies, "included": written.contents_included},
                    "spawn": {"x_m": spawn.pose.x_m, "y_m": spawn.pose.y_m, "z_m": spawn.z_m,
                              "yaw_rad": spawn.pose.yaw_rad, "in": spawn.place}})
    else:
        print(f"{written.world}: {written.bodies} elements in {len(written.meshes)} meshes, "
              f"{written.doors_left_out} doors left out (open){_contents(written)}; the robot starts in {spawn.place} at "
              f"x={spawn.pose.x_m:.2f} y={spawn.pose.y_m:.2f} z={spawn.z_m:.2f}")
    return 0


def _contents(written: GazeboWorld) -> str:
    if written.contents is None:
        return ""
    return (f", {written.contents_bodies} contents in {written.contents}"
            f"{' (included)' if written.contents_included else ' (not included; --contents includes them)'}")
