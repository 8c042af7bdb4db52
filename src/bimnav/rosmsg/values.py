"""bimnav's values as the numbers of ROS messages: stamps, poses, scan angles, map cells, paths.

The one place where a float time becomes ``builtin_interfaces/Time``, a planar pose a 3-D pose with a
quaternion, a grid the cells and metadata of ``nav_msgs/OccupancyGrid``, a scan's beam angles the three
numbers of ``sensor_msgs/LaserScan``. The ROS 2 messages (:mod:`bimnav.ros2.convert`), the MCAP mission log
and Foxglove live are built from these values. REP 103: SI units, x forward, z up, yaw counter-clockwise.

>>> stamp(-0.25)
Stamp(sec=-1, nanosec=750000000)
>>> pose(Pose2D(1.0, 2.0, math.pi)).orientation
Quaternion(x=0.0, y=0.0, z=1.0, w=6.123233995736766e-17)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bimnav.geometry import Pose2D, yaw_quaternion
from bimnav.grid.frame import GridFrame
from bimnav.grid.occupancy import occupancy_percent

NS_PER_S = 1_000_000_000
INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1
SPACING_TOLERANCE_RAD = 1e-6


@dataclass(frozen=True)
class Stamp:
    """``builtin_interfaces/Time``: ``sec`` whole seconds (may be negative) plus ``nanosec`` in [0, 1e9)."""

    sec: int
    nanosec: int


@dataclass(frozen=True)
class Point:
    x: float
    y: float
    z: float


@dataclass(frozen=True)
class Quaternion:
    x: float
    y: float
    z: float
    w: float


@dataclass(frozen=True)
class Pose:
    """``geometry_msgs/Pose``: a position (m) and an orientation."""

    position: Point
    orientation: Quaternion


@dataclass(frozen=True)
class ScanAngles:
    """The beam angles of ``sensor_msgs/LaserScan`` (rad): beam i at ``angle_min + i * angle_increment``."""

    angle_min: float
    angle_max: float
    angle_increment: float


@dataclass(frozen=True)
class MapInfo:
    """``nav_msgs/MapMetaData`` without its load time: cell size (m), columns, rows, and the pose of the
    outer corner of cell (0, 0)."""

    resolution: float
    width: int
    height: int
    origin: Pose


def stamp(time_s: float) -> Stamp:
    """The stamp of ``time_s`` seconds, to the nearest nanosecond; ``nanosec`` is always in [0, 1e9), so a
    negative time has a negative ``sec`` and a positive ``nanosec`` (−0.25 s is −1 s + 0.75 s)."""
    if not math.isfinite(time_s):
        raise ValueError(f"a stamp needs a finite time, got {time_s!r} s")
    sec, nanosec = divmod(round(time_s * NS_PER_S), NS_PER_S)
    if not INT32_MIN <= sec <= INT32_MAX:
        raise ValueError(f"{time_s!r} s does not fit a ROS stamp (int32 seconds)")
    return Stamp(sec, nanosec)


def quaternion(yaw_rad: float) -> Quaternion:
    """The rotation by ``yaw_rad`` about +z (counter-clockwise seen from above)."""
    return Quaternion(*yaw_quaternion(yaw_rad))


def pose(planar: Pose2D, z_m: float = 0.0) -> Pose:
    """The 3-D pose of a planar one, at height ``z_m``, rotated about z only."""
    return Pose(Point(planar.x_m, planar.y_m, z_m), quaternion(planar.yaw_rad))


def path_poses(points: np.ndarray) -> list[Pose]:
    """The poses of a path through N×2 world points: each faces the next point (the last one keeps the
    heading of the last leg, a lone point faces +x), as Nav2's planners orient theirs."""
    xy = np.asarray(points, dtype=float).reshape(-1, 2)
    legs = np.diff(xy, axis=0)
    headings = np.arctan2(legs[:, 1], legs[:, 0]) if len(legs) else np.zeros(0)
    headings = np.append(headings, headings[-1] if len(headings) else 0.0)
    return [pose(Pose2D(x, y, yaw)) for (x, y), yaw in zip(xy.tolist(), headings.tolist())]


def scan_angles(angles_rad: Sequence[float] | np.ndarray) -> ScanAngles:
    """``angle_min``, ``angle_max`` and ``angle_increment`` of a sweep's beams, which must be evenly spaced
    (those three numbers are all that ROS keeps of them)."""
    angles = np.asarray(angles_rad, dtype=float)
    if not len(angles):
        return ScanAngles(0.0, 0.0, 0.0)
    increment = float((angles[-1] - angles[0]) / (len(angles) - 1)) if len(angles) > 1 else 0.0
    worst = float(np.max(np.abs(angles - (angles[0] + increment * np.arange(len(angles))))))
    if worst > SPACING_TOLERANCE_RAD:
        raise ValueError(f"a LaserScan needs evenly spaced beams; these stray {worst:.3g} rad from even spacing")
    return ScanAngles(float(angles[0]), float(angles[-1]), increment)


def map_info(frame: GridFrame) -> MapInfo:
    """The metadata of a map of ``frame``: its origin is the outer corner of the lowest-x, lowest-y cell."""
    return MapInfo(frame.resolution_m, frame.cols, frame.rows, pose(Pose2D(frame.origin_x_m, frame.origin_y_m)))


def map_cells(frame: GridFrame, occupied: np.ndarray, unknown: np.ndarray | None = None) -> np.ndarray:
    """The int8 cells of ``nav_msgs/OccupancyGrid``, ``[row, col]`` of ``frame``: 100 occupied, −1 unknown
    (occupied wins), 0 free. Row-major from cell (0, 0), rows growing with y, as bimnav's grid rows
    already run (a map image flips them)."""
    return occupancy_percent(_cells(occupied, frame, "occupied"),
                             None if unknown is None else _cells(unknown, frame, "unknown"))


def _cells(mask: np.ndarray, frame: GridFrame, what: str) -> np.ndarray:
    cells = np.asarray(mask, dtype=bool)
    if cells.shape != frame.shape:
        raise ValueError(f"the {what} cells are {cells.shape}, the grid is {frame.shape}")
    return cells
