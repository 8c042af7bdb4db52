"""Mission logs as MCAP with ROS 2 message schemas, which Foxglove and ROS 2 tools open.

Topics (:data:`bimnav.rosmsg.topics.MISSION_LOG_TOPICS`): ``/robot/pose`` (geometry_msgs/PoseStamped),
``/plan`` (nav_msgs/Path), ``/scan`` (sensor_msgs/LaserScan, frame ``base_link``) and ``/map``
(nav_msgs/OccupancyGrid). A fleet's log puts each robot's pose, plan and scan under its namespace, as
ROS 2 names a multi-robot system's topics (``/r1/robot/pose``, ``/r1/plan``, ``/r1/scan`` in frame
``r1/base_link``); the map, the site's, is one ``/map``. Each schema is the type's ``.msg`` text with its dependencies, as
:func:`bimnav.rosmsg.message_definition` writes it (and rosbag2 does); the messages are built from
:mod:`bimnav.rosmsg.values`, as those on the ROS 2 wire are, and written in CDR by
:mod:`bimnav.rosmsg.cdr`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import LIBRARY_IDENTIFIER, Writer

from bimnav._version import __version__
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid
from bimnav.rosmsg import message_definition, topics, values
from bimnav.rosmsg.cdr import encoder
from bimnav.rosmsg.frames import BASE_LINK_FRAME, MAP_FRAME

SCAN_TIME_S = 0.1


def _header(time_s: float, frame_id: str) -> dict:
    return {"stamp": values.stamp(time_s), "frame_id": frame_id}


def _pose(x: float, y: float, yaw: float) -> values.Pose:
    return values.pose(Pose2D(x, y, yaw))


class MissionLog:
    """Write a mission as it runs; use as a context manager. Stamps are the robot's clock plus ``offset_s``
    (the Unix time its clock started at, for a log that lines up with the site state's records)."""

    def __init__(self, path: str | Path, *, offset_s: float = 0.0, namespaces: tuple[str, ...] = ()):
        self.offset_s = offset_s
        self._stream = open(path, "wb")
        self._writer = Writer(self._stream)
        self._writer.start(profile=Profile.ROS2, library=f"{LIBRARY_IDENTIFIER} bimnav/{__version__}")
        self._channels = {}
        for topic in topics.MISSION_LOG_TOPICS:
            schema = self._writer.register_schema(topic.type.short_name, SchemaEncoding.ROS2,
                                                  message_definition(topic.type).encode())
            for ns in (None,) if topic is topics.MAP or not namespaces else namespaces:
                name = _named(topic.name, ns)
                channel = self._writer.register_channel(name, MessageEncoding.CDR, schema)
                self._channels[name] = (channel, encoder(topic.type))

    def __enter__(self) -> MissionLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._writer.finish()
        self._stream.close()

    def _write(self, topic: str, time_s: float, message: dict) -> None:
        ns = int(time_s * 1e9)  # time_s is already offset
        channel, encode = self._channels[topic]
        self._writer.add_message(channel, log_time=ns, data=encode(message), publish_time=ns)

    def pose(self, time_s: float, pose: Pose2D, ns: str | None = None) -> None:
        """Where the robot is (robot ``ns`` of a fleet's log)."""
        time_s += self.offset_s
        self._write(_named(topics.ROBOT_POSE.name, ns), time_s, {"header": _header(time_s, MAP_FRAME),
                                                                 "pose": _pose(pose.x_m, pose.y_m, pose.yaw_rad)})

    def path(self, time_s: float, points: np.ndarray, ns: str | None = None) -> None:
        """The plan through ``points`` (N×2, map frame); its poses keep yaw 0."""
        time_s += self.offset_s
        header = _header(time_s, MAP_FRAME)
        self._write(_named(topics.PLAN.name, ns), time_s, {"header": header, "poses": [
            {"header": header, "pose": _pose(float(x), float(y), 0.0)} for x, y in points]})

    def scan(self, scan: LaserScan, ns: str | None = None) -> None:
        """A sweep in ``base_link`` (``ns/base_link``); its beams must be evenly spaced, as a LaserScan's are."""
        time_s = scan.time_s + self.offset_s
        frame = BASE_LINK_FRAME if ns is None else f"{ns}/{BASE_LINK_FRAME}"
        self._write(_named(topics.SCAN.name, ns), time_s, {
            "header": _header(time_s, frame), **vars(values.scan_angles(scan.angles_rad)),
            "time_increment": 0.0, "scan_time": SCAN_TIME_S, "range_min": scan.range_min_m,
            "range_max": scan.range_max_m, "ranges": scan.ranges_m, "intensities": ()})

    def occupancy(self, time_s: float, grid: OccupancyGrid) -> None:
        time_s += self.offset_s
        cells = values.map_cells(grid.frame, grid.occupied, grid.unknown)
        self._write(topics.MAP.name, time_s, {
            "header": _header(time_s, MAP_FRAME),
            "info": {"map_load_time": values.stamp(time_s), **vars(values.map_info(grid.frame))},
            "data": cells.ravel()})

    def recorder(self, ns: str | None = None):
        """A ``MissionRuntime.run`` ``on_tick`` callback: the pose every tick, each new plan and scan (of
        robot ``ns`` of a fleet's log)."""
        logged = {"path": None, "scan": None}

        def record(runtime) -> None:
            time_s = runtime.robot.time_s
            self.pose(time_s, runtime.poses.pose(), ns)
            if runtime.path is not None and runtime.path is not logged["path"]:
                logged["path"] = runtime.path
                self.path(time_s, runtime.path.points, ns)
            if runtime.last_scan is not None and runtime.last_scan is not logged["scan"]:
                logged["scan"] = runtime.last_scan
                self.scan(runtime.last_scan, ns)

        return record


def _named(topic: str, ns: str | None) -> str:
    """``topic`` (absolute) under namespace ``ns``: ``/r1/scan``."""
    return topic if ns is None else f"/{ns}{topic}"
