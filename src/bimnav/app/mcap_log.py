"""Mission logs as MCAP with ROS 2 message schemas, which Foxglove and ROS 2 tools open.

Topics: ``/robot/pose`` (geometry_msgs/PoseStamped), ``/plan`` (nav_msgs/Path), ``/scan``
(sensor_msgs/LaserScan, frame ``base_link``) and ``/map`` (nav_msgs/OccupancyGrid).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from mcap_ros2.writer import Writer

from bimnav.geometry import Pose2D, yaw_quaternion
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, occupancy_percent

_SEP = "=" * 80
_TIME = "int32 sec\nuint32 nanosec"
_HEADER = "builtin_interfaces/Time stamp\nstring frame_id"
_POINT = "float64 x\nfloat64 y\nfloat64 z"
_QUATERNION = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w"
_POSE = "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation"
_POSE_STAMPED = "std_msgs/Header header\ngeometry_msgs/Pose pose"


def _definition(main: str, *dependencies: tuple[str, str]) -> str:
    return main + "".join(f"\n{_SEP}\nMSG: {name}\n{text}" for name, text in dependencies)


_HEADER_DEPS = (("std_msgs/Header", _HEADER), ("builtin_interfaces/Time", _TIME))
_POSE_DEPS = (("geometry_msgs/Pose", _POSE), ("geometry_msgs/Point", _POINT),
              ("geometry_msgs/Quaternion", _QUATERNION))
SCHEMAS = {
    "geometry_msgs/PoseStamped": _definition(_POSE_STAMPED, *_HEADER_DEPS, *_POSE_DEPS),
    "nav_msgs/Path": _definition("std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses",
                                 ("geometry_msgs/PoseStamped", _POSE_STAMPED), *_HEADER_DEPS, *_POSE_DEPS),
    "sensor_msgs/LaserScan": _definition(
        "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n"
        "float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n"
        "float32[] ranges\nfloat32[] intensities", *_HEADER_DEPS),
    "nav_msgs/OccupancyGrid": _definition(
        "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data",
        ("nav_msgs/MapMetaData", "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\n"
                                 "uint32 height\ngeometry_msgs/Pose origin"),
        *_HEADER_DEPS, *_POSE_DEPS),
}
TOPICS = {"/robot/pose": "geometry_msgs/PoseStamped", "/plan": "nav_msgs/Path",
          "/scan": "sensor_msgs/LaserScan", "/map": "nav_msgs/OccupancyGrid"}


def _stamp(time_s: float) -> dict:
    sec = int(math.floor(time_s))
    return {"sec": sec, "nanosec": int(round((time_s - sec) * 1e9)) % 1_000_000_000}


def _pose(x: float, y: float, yaw: float) -> dict:
    return {"position": {"x": x, "y": y, "z": 0.0},
            "orientation": dict(zip("xyzw", yaw_quaternion(yaw)))}


class MissionLog:
    """Write a mission as it runs; use as a context manager."""

    def __init__(self, path: str | Path):
        self._stream = open(path, "wb")
        self._writer = Writer(self._stream)
        self._schemas = {name: self._writer.register_msgdef(name, text) for name, text in SCHEMAS.items()}

    def __enter__(self) -> MissionLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._writer.finish()
        self._stream.close()

    def _write(self, topic: str, time_s: float, message: dict) -> None:
        ns = int(time_s * 1e9)
        self._writer.write_message(topic, self._schemas[TOPICS[topic]], message, log_time=ns, publish_time=ns)

    def pose(self, time_s: float, pose: Pose2D) -> None:
        self._write("/robot/pose", time_s, {"header": {"stamp": _stamp(time_s), "frame_id": "map"},
                                             "pose": _pose(pose.x_m, pose.y_m, pose.yaw_rad)})

    def path(self, time_s: float, points: np.ndarray) -> None:
        header = {"stamp": _stamp(time_s), "frame_id": "map"}
        self._write("/plan", time_s, {"header": header, "poses": [
            {"header": header, "pose": _pose(float(x), float(y), 0.0)} for x, y in points]})

    def scan(self, scan: LaserScan) -> None:
        angles = scan.angles_rad
        step = float(angles[1] - angles[0]) if len(angles) > 1 else 0.0
        self._write("/scan", scan.time_s, {
            "header": {"stamp": _stamp(scan.time_s), "frame_id": "base_link"},
            "angle_min": float(angles[0]), "angle_max": float(angles[-1]), "angle_increment": step,
            "time_increment": 0.0, "scan_time": 0.1, "range_min": scan.range_min_m, "range_max": scan.range_max_m,
            "ranges": [float(r) for r in scan.ranges_m], "intensities": []})

    def occupancy(self, time_s: float, grid: OccupancyGrid) -> None:
        frame = grid.frame
        data = occupancy_percent(grid.occupied, grid.unknown)
        self._write("/map", time_s, {
            "header": {"stamp": _stamp(time_s), "frame_id": "map"},
            "info": {"map_load_time": _stamp(time_s), "resolution": frame.resolution_m, "width": frame.cols,
                     "height": frame.rows, "origin": _pose(frame.origin_x_m, frame.origin_y_m, 0.0)},
            # row-major from the origin cell, rows growing with y: the grid's own layout
            "data": data.ravel().tolist()})

    def recorder(self):
        """A ``MissionRuntime.run`` ``on_tick`` callback: the pose every tick, each new plan and scan."""
        logged = {"path": None, "scan": None}

        def record(runtime) -> None:
            time_s = runtime.robot.time_s
            self.pose(time_s, runtime.poses.pose())
            if runtime.path is not None and runtime.path is not logged["path"]:
                logged["path"] = runtime.path
                self.path(time_s, runtime.path.points)
            if runtime.last_scan is not None and runtime.last_scan is not logged["scan"]:
                logged["scan"] = runtime.last_scan
                self.scan(runtime.last_scan)

        return record
