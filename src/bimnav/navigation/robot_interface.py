"""The seams of the runtime: what a robot backend provides, and where the pose comes from."""

from __future__ import annotations

import enum
from typing import Protocol

import numpy as np

from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import ImuReading, LaserScan, ObstacleView, Odometry, UwbRange


class Robot(Protocol):
    """A robot the runtime can drive: the simulator is the first backend; a ROS bridge or a
    vendor SDK satisfies the same methods. Times are the robot's clock, in seconds."""

    time_s: float

    def odometry(self) -> Odometry: ...

    def imu(self) -> ImuReading: ...

    def scan(self) -> LaserScan | None:
        """The newest lidar sweep, or None before the first; readers tell new ones by their time."""

    def obstacle_view(self) -> ObstacleView:
        """What the forward depth camera sees now."""

    def uwb_ranges(self) -> list[UwbRange]:
        """UWB ranges received since the last call."""

    def send_velocity(self, v_mps: float, w_radps: float) -> None: ...

    def stop(self) -> None: ...

    def advance(self, dt_s: float) -> None:
        """Let ``dt_s`` of robot time pass: a simulator steps, a real robot's bridge waits."""


class Localization(enum.StrEnum):
    """What the runtime steers on: the BIM-aware bridge, the particle filter alone, an EKF fusing
    every filter pose, the glass's included (see :class:`bimnav.localization.LocalizedPose`; its value
    ``"naive"`` is the localizer's mode of that name), or a simulator's truth."""

    BRIDGE = "bridge"
    PF = "pf"
    EKF_EVERY_POSE = "naive"
    TRUTH = "truth"

    @classmethod
    def parse(cls, value: str | Localization) -> Localization:
        try:
            return cls(value)
        except ValueError:
            raise BimnavError(f"localization must be one of {', '.join(m.value for m in cls)}, "
                              f"got {value!r}") from None


class PoseSource(Protocol):
    """Where the runtime reads the robot's pose: a localizer, or (in simulation) the truth.

    While ``lost`` is true the runtime does not drive on :meth:`pose`: its recovery policy turns
    the robot on the spot until the localizer has found it again.
    """

    lost: bool

    def update(self, robot: Robot) -> None:
        """Take in what the robot reported since the last control tick."""

    def pose(self) -> Pose2D: ...

    def set_path(self, points: np.ndarray) -> None:
        """The path the robot is about to follow (N×2 world points): a localizer may look ahead
        along it (the BIM-aware bridge distrusts the lidar before a glass zone)."""


def pose_uncertainty(poses: PoseSource, default: tuple[float, float]) -> tuple[float, float]:
    """How uncertain ``poses``'s estimate is, as standard deviations (position m, heading rad): what
    its ``uncertainty()`` says, for a source that has one (a localizer's covariance), else ``default``."""
    uncertainty = getattr(poses, "uncertainty", None)
    return default if uncertainty is None else uncertainty()


class GroundTruthPose:
    """The simulator's true pose: a stand-in until a localizer steers the robot instead."""

    lost = False

    def __init__(self, simulator) -> None:
        self._simulator = simulator

    def update(self, robot: Robot) -> None:
        pass

    def pose(self) -> Pose2D:
        return self._simulator.true_pose()

    def uncertainty(self) -> tuple[float, float]:
        """The truth is certain."""
        return 0.0, 0.0

    def set_path(self, points: np.ndarray) -> None:
        pass
