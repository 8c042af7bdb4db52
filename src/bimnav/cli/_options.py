"""The options that several commands share, each group added by one function.

The choices that name library values (robot backends, ROS 2 distributions, localization modes) are
written out here so that parsing arguments imports no numerics; tests check that they agree with the
library's.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.cli import count, finite, port, positive

# the robot backends of bimnav.app.services.robot_backends and the distributions of bimnav.ros2.msgs.Distro
ROBOTS = ("twin", "ros2", "nav2")
DISTROS = ("humble", "jazzy", "kilted")

# bimnav.navigation.Localization's values
LOCALIZATION = ("bridge", "pf", "naive", "truth")

DEFAULT_COVERAGE = 0.9  # bimnav.app.services.survey.SurveyRequest's


def upper_floor_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--upper-floor", action="store_true",
                        help="the demo building with a storey more (R+1: PALIER R+1 and BUREAU 301, over CORRIDOR "
                             "EST), reached by a lift (ASCENSEUR 1) and a ramp (RAMPE 1); the ground floor is the same")


def trip_options(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    parser.add_argument("file", metavar="FILE.ifc", type=Path)
    parser.add_argument("--from", dest="start", required=required, metavar="ROOM")
    parser.add_argument("--to", dest="goal", required=required, metavar="ROOM")
    model_option(parser)


def state_report_options(parser: argparse.ArgumentParser, *, out: str) -> None:
    """The model, the site state to report on and where the report goes (``bcf``, ``report``)."""
    parser.add_argument("file", metavar="FILE.ifc", type=Path)
    parser.add_argument("--state", required=True, type=Path, metavar="SITE.db", help="the site state (SQLite) to report")
    parser.add_argument("-o", "--out", required=True, type=Path, metavar=out)
    model_option(parser)
    robot_option(parser)


def model_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--derive-rooms", action="store_true",
                        help="find the rooms from the walls and doors on every storey, in place of the model's "
                             "IfcSpace (they are found anyway on storeys that have none)")
    parser.add_argument("--connectors", type=Path, metavar="FILE.toml",
                        help="a site file declaring stairs, ramps and lifts (hoists) the model lacks: [[connector]] "
                             "tables of name, kind (lift, ramp, stair), storeys, at = [x, y], and optionally rooms "
                             "and size_m (docs/storeys.md)")


def robot_option(parser: argparse.ArgumentParser, *, fleet: bool = False) -> None:
    parser.add_argument("--robot-profile", metavar="NAME|FILE" + ("|ID=NAME,…" if fleet else ""),
                        help="the robot's size, limits, sensors and what it climbs: a built-in profile (jackal, the "
                             "default, and wheeled: lifts and ramps; legged: stairs too) or a TOML file of RobotSpec "
                             "fields" + ("; every robot's, or each robot's by id (r1=jackal,r2=legged: a robot not "
                                         "named is a jackal)" if fleet else ""))


def site_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--hazard", action="append", default=[], metavar="ROOM",
                        help="flag ROOM as a construction zone (repeatable)")
    parser.add_argument("--closed-door", action="append", default=[], metavar="ID",
                        help="treat a door (GlobalId or Name) as closed (repeatable)")


def survey_selection_options(parser: argparse.ArgumentParser) -> None:
    """What a whole-floor survey covers (``survey``, ``survey-plan add``)."""
    parser.add_argument("--rooms", nargs="+", default=[], metavar="ROOM", action=_Rooms,
                        help="these rooms (default: every room of the storey)")
    parser.add_argument("--storey", metavar="NAME|ID", help="the storey to survey (default: the dock's)")
    parser.add_argument("--stale-hours", type=positive, metavar="N",
                        help="only the rooms not scanned for N hours (by the site state)")
    parser.add_argument("--coverage", type=share, default=DEFAULT_COVERAGE, metavar="SHARE",
                        help=f"the share of each room's free floor the lidar must see (default {DEFAULT_COVERAGE})")
    parser.add_argument("--dock", metavar="ROOM", help="where the robot starts and ends (default: the model's "
                        "start room, else the first room of the lowest storey)")


class _Rooms(argparse.Action):
    """``--rooms``, whose list would swallow a model file named after it: refused with how to write it."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        model = next((v for v in values if v.lower().endswith((".ifc", ".ifczip", ".ifcxml"))), None)
        if model is not None:
            raise argparse.ArgumentError(self, f"{model!r} is a model file, not a room: put FILE.ifc before "
                                         "--rooms, or the options after it")
        setattr(namespace, self.dest, list(values))


def share(text: str) -> float:
    """An argument type: a share of the floor, above 0 and at most 1."""
    value = positive(text)
    if value > 1.0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a share in (0, 1]")
    return value


def storey_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out-of-service", action="append", default=[], metavar="ID",
                        help="treat a stair, ramp or lift (GlobalId or Name) as out of service (repeatable)")
    parser.add_argument("--allow-handover", action="store_true",
                        help="let an operator carry the robot over the stairs (ramps, lifts) it cannot climb: a "
                             "costly way between storeys, taken only where the robot has none of its own")


def foxglove_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--foxglove", type=port, metavar="PORT",
                        help="also serve the map, scan, pose, plan, beacons and the building in 3-D live to Foxglove "
                             "(its WebSocket protocol, on the same host; needs bimnav[foxglove])")


def server_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default 127.0.0.1, this machine only); any other is reachable from "
                             "the network, and viewing needs the token too (docs/security.md)")
    parser.add_argument("--port", type=port, default=8765)
    parser.add_argument("--tls-cert", type=Path, metavar="CERT.pem", help="serve HTTPS with this certificate (PEM)")
    parser.add_argument("--tls-key", type=Path, metavar="KEY.pem", help="the private key of --tls-cert (PEM)")
    parser.add_argument("--allowed-host", action="append", default=[], metavar="NAME",
                        help="another name the server answers to in the Host header, e.g. a reverse proxy's public "
                             "name (repeatable); requests by any other name are refused")
    parser.add_argument("--state", type=Path, metavar="SITE.db", help="the site state (SQLite) to keep")
    parser.add_argument("--uwb-bias", type=finite, metavar="B",
                        help="the UWB tag's constant range bias in metres, as `bimnav uwb-calibrate` finds it, for "
                             "locating beacons (default: the simulated tag's, 0.2)")
    localization_option(parser)
    robot_option(parser, fleet=True)
    foxglove_option(parser)
    parser.add_argument("--robot", choices=ROBOTS, default="twin",
                        help="twin: the simulated robot in process (default); ros2: a robot on the ROS 2 network "
                             "(its NS/odom, NS/scan, NS/imu/data, NS/uwb/ranges in, NS/cmd_vel out); nav2: a robot "
                             "that runs Nav2 (bimnav hands it the legs on goal_pose and its masks, see docs/ros2.md)")
    parser.add_argument("--robots", type=count, default=1, metavar="N",
                        help="with --robot twin: N simulated robots on one site, r1 to rN (default 1), the first where "
                             "one robot starts, the others each in a room of its own nearby; the traffic control keeps "
                             "them out of each other's way (docs/fleet.md)")
    parser.add_argument("--topic", action="append", default=[], metavar="NAME=TOPIC",
                        help="with --robot ros2: rename one of the robot's topics (odom, scan, imu, uwb, cmd_vel), "
                             "e.g. scan=/front/scan (repeatable)")
    ros2_options(parser, several=True)


def ros2_options(parser: argparse.ArgumentParser, *, several: bool = False) -> None:
    if several:
        parser.add_argument("--namespace", action="append", default=[], metavar="NS",
                            help="the robot's ROS 2 namespace (default: none); repeated, one robot each (a fleet, "
                                 "its robots named by their namespaces)")
    else:
        parser.add_argument("--namespace", default="", metavar="NS", help="the robot's ROS 2 namespace (default: none)")
    parser.add_argument("--cmd-vel-stamped", action="store_true",
                        help="velocity commands as geometry_msgs/TwistStamped (Nav2's default from Kilted) "
                             "instead of Twist")
    parser.add_argument("--distro", choices=DISTROS, default="jazzy",
                        help="the robot's ROS 2 distribution (humble's sensor_msgs/Range has no variance)")


def localization_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--localization", choices=LOCALIZATION, default="bridge",
                        help="what the robot steers on: the BIM-aware bridge (default), the particle filter "
                             "alone, an EKF fusing every filter pose, or the simulator's truth")
