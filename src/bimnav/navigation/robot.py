"""The seams of the runtime: what a robot backend provides, and where the pose comes from."""

from __future__ import annotations

from typing import Protocol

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


class PoseSource(Protocol):
    """Where the runtime reads the robot's pose: a localizer, or (in simulation) the truth.

    A localizer may also say ``lost`` (a bool attribute): while it is true the runtime does not
    drive on :meth:`pose`, but turns on the spot until the localizer has found the robot again.
    One with a ``path_ahead`` attribute is given the runtime's :meth:`MissionRuntime.path_points`.
    """

    def update(self, robot: Robot) -> None:
        """Take in what the robot reported since the last control tick."""

    def pose(self) -> Pose2D: ...


class GroundTruthPose:
    """The simulator's true pose: a stand-in until a localizer steers the robot instead."""

    def __init__(self, simulator) -> None:
        self._simulator = simulator

    def update(self, robot: Robot) -> None:
        pass

    def pose(self) -> Pose2D:
        return self._simulator.true_pose()
