"""A planar pose: position in metres, heading in radians."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Pose2D:
    """A pose in the plane of a storey: ``x_m``, ``y_m`` in metres, ``yaw_rad`` counter-clockwise from +x."""

    x_m: float
    y_m: float
    yaw_rad: float = 0.0

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x_m, self.y_m)

    def heading(self) -> tuple[float, float]:
        """Unit vector the pose faces."""
        return (math.cos(self.yaw_rad), math.sin(self.yaw_rad))

    def carried(self, odom_from: Pose2D, odom_to: Pose2D) -> Pose2D:
        """This pose moved as odometry moved from ``odom_from`` to ``odom_to`` (the same motion in
        the robot's own frame): how a localizer's last fix is carried on between its updates.

        Odometry says the robot drove 1 m straight ahead; a fix facing +y moves 1 m along +y:

        >>> Pose2D(1.0, 2.0, math.pi / 2).carried(Pose2D(0.0, 0.0), Pose2D(1.0, 0.0))
        Pose2D(x_m=1.0, y_m=3.0, yaw_rad=1.5707963267948966)

        The motion is taken in the robot's frame, whatever frame odometry counts it in: 1 m ahead
        and a quarter turn left, from a fix at the origin facing +x:

        >>> moved = Pose2D(0.0, 0.0).carried(Pose2D(2.0, 1.0, math.pi / 2), Pose2D(2.0, 2.0, math.pi))
        >>> round(moved.x_m, 9), round(moved.y_m, 9), round(math.degrees(moved.yaw_rad), 9)
        (1.0, 0.0, 90.0)
        """
        c, s = math.cos(odom_from.yaw_rad), math.sin(odom_from.yaw_rad)
        dx, dy = odom_to.x_m - odom_from.x_m, odom_to.y_m - odom_from.y_m
        fx, fy = c * dx + s * dy, -s * dx + c * dy
        cp, sp = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        yaw = self.yaw_rad + odom_to.yaw_rad - odom_from.yaw_rad
        return Pose2D(self.x_m + cp * fx - sp * fy, self.y_m + sp * fx + cp * fy, math.atan2(math.sin(yaw), math.cos(yaw)))


def yaw_quaternion(yaw_rad: float) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` of the rotation by ``yaw_rad`` about +z (counter-clockwise seen from above), as
    ROS, MCAP and Foxglove write an orientation.

    >>> [round(c, 6) for c in yaw_quaternion(math.pi / 2)]
    [0.0, 0.0, 0.707107, 0.707107]
    """
    return 0.0, 0.0, math.sin(yaw_rad / 2.0), math.cos(yaw_rad / 2.0)


def quaternion_yaw(x: float, y: float, z: float, w: float) -> float:
    """The yaw of a rotation in (−π, π] (the first angle of its z-y'-x'' decomposition); the quaternion
    need not be normalised.

    >>> round(quaternion_yaw(*yaw_quaternion(-2.5)), 12)
    -2.5
    """
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)
