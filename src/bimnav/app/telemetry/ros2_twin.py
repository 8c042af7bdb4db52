"""``bimnav twin FILE.ifc --ros2``: the digital twin as a ROS 2 robot on the network, until interrupted."""

from __future__ import annotations

import json
import signal
import sys
import threading
from dataclasses import dataclass

from bimnav.app.services.twin import simulated_robot, start_name, start_place, storey_of
from bimnav.building import Building
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError
from bimnav.navigation import Site


@dataclass(frozen=True)
class TwinOptions:
    namespace: str = ""
    seed: int = 0
    start_room: str | None = None  # None: the scenario's start room, else the first room of the lowest storey
    cmd_vel_stamped: bool = False
    distro: str = "jazzy"
    domain_id: int | None = None  # None: ROS_DOMAIN_ID
    foxglove_port: int | None = None  # also show the twin (its true pose, scan and map) live in Foxglove
    foxglove_host: str = "127.0.0.1"


def run_twin(building: Building, options: TwinOptions = TwinOptions(), *, robot: RobotSpec = JACKAL,
             stop: threading.Event | None = None) -> dict:
    """Run the twin on the wire until SIGINT or SIGTERM (or ``stop``); return its summary.

    It prints one JSON line when it is on the wire (``{"ready": ...}``, with the topics and its start)
    and one when it ends (``{"summary": ...}``: collisions, distance, the true pose, commands obeyed),
    so that whoever started it learns what only the simulator knows."""
    from bimnav.ros2.node import Node
    from bimnav.ros2.twin import TwinBridge

    site = Site(building, robot=robot)
    start = start_place(building, options.start_room)
    if not storey_of(start):
        raise BimnavError(f"{start_name(start)} is on no storey: the twin drives on a storey's floor")
    simulator = simulated_robot(site, site.grid(storey_of(start)), start, seed=options.seed)
    stop = stop or threading.Event()
    feed = _foxglove(options, site, simulator)  # before the wire: a missing extra stops it before it starts
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with Node("bimnav_twin", options.namespace, domain_id=options.domain_id, distro=options.distro) as node:
            bridge = TwinBridge(simulator, node, cmd_vel_stamped=options.cmd_vel_stamped)
            runner = threading.Thread(target=bridge.run, name="bimnav-twin", daemon=True)
            runner.start()
            truth = simulator.true_pose()
            _say({"ready": {"building": building.name, "namespace": node.namespace, "domain_id": node.domain_id,
                            "start_room": start_name(start), "start": {"x": round(truth.x_m, 3), "y": round(truth.y_m, 3),
                                                                 "yaw": round(truth.yaw_rad, 4)},
                            "odom": node.topic_name("odom"), "cmd_vel": node.topic_name("cmd_vel")}})
            while not stop.wait(0.1):
                if not runner.is_alive():
                    raise BimnavError("the twin's loop ended unexpectedly")
                if feed is not None:
                    feed.update(simulator.time_s, simulator.true_pose(), scan=simulator.scan(), grid=simulator.world.grid)
            bridge.shutdown()
            runner.join(timeout=2)
            summary = bridge.summary()
    finally:
        if feed is not None:
            feed.live.close()
        for s, handler in previous.items():
            signal.signal(s, handler)
    _say({"summary": summary})
    return summary


def _foxglove(options: TwinOptions, site: Site, simulator):
    """The twin in Foxglove, when asked: its true pose (a simulator's to show), the newest scan, the map."""
    if options.foxglove_port is None:
        return None
    from bimnav.app.telemetry.foxglove_live import FoxgloveLive, LiveFeed, send_building

    live = FoxgloveLive(options.foxglove_port, options.foxglove_host, name="bimnav twin")
    send_building(live, site.building)
    _say({"foxglove": live.url})
    return LiveFeed(live)


def _say(document: dict) -> None:
    sys.stdout.write(json.dumps(document, ensure_ascii=False) + "\n")
    sys.stdout.flush()
