"""What a robot reports and is told, as plain values (SI units, seconds of robot time)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LaserScan:
    """One sweep of a planar lidar, in the robot's frame: beam ``angles_rad`` and ``ranges_m``
    (``inf`` where a beam returned nothing within ``range_max_m``)."""

    time_s: float
    angles_rad: np.ndarray
    ranges_m: np.ndarray
    range_min_m: float
    range_max_m: float


@dataclass(frozen=True)
class Odometry:
    """Wheel odometry: the pose integrated from the wheels since start, and the measured speeds."""

    time_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    v_mps: float
    w_radps: float


@dataclass(frozen=True)
class ImuReading:
    time_s: float
    yaw_rate_radps: float


@dataclass(frozen=True)
class UwbRange:
    """A two-way-ranging measurement from the robot's tag to one beacon."""

    time_s: float
    beacon_id: str
    range_m: float
    tag_x_m: float
    tag_y_m: float
    tag_z_m: float


@dataclass(frozen=True)
class ObstacleView:
    """What the forward depth camera sees: ranges across its field of view, at robot height."""

    time_s: float
    angles_rad: np.ndarray
    ranges_m: np.ndarray

    @property
    def nearest_m(self) -> float:
        return float(np.min(self.ranges_m)) if len(self.ranges_m) else float("inf")
