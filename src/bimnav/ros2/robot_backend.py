"""A robot on the ROS 2 wire as a :class:`bimnav.navigation.Robot`: its drivers' topics in, velocity
commands out.

:class:`Ros2Robot` reads, in the node's namespace, ``odom`` (nav_msgs/Odometry), ``scan``
(sensor_msgs/LaserScan), ``imu/data`` (sensor_msgs/Imu) and ``uwb/ranges`` (sensor_msgs/Range, one per
beacon measurement, docs/ros2.md), all with the sensor profile (a best-effort reader takes reliable
and best-effort writers alike), and commands ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped).
:class:`RobotTopics` renames any of them (a Jackal's ``/front/scan``, say).

Its clock (``time_s``) is the stamp of the newest odometry: the robot's own. It keeps the newest
reading of each stream; :meth:`Ros2Robot.silent_s` says how long the odometry or the scan has been
missing, for the operator side to stop a mission on a robot that went quiet.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError
from bimnav.geometry.messages import ImuReading, LaserScan, ObstacleView, Odometry, UwbRange
from bimnav.ros2 import convert, msgs, qos
from bimnav.ros2.node import Node, Subscription

TagPosition = Callable[[], tuple[float, float, float]]


@dataclass(frozen=True)
class RobotTopics:
    """The robot's topics, relative to the node's namespace unless absolute."""

    odom: str = "odom"
    scan: str = "scan"
    imu: str = "imu/data"
    uwb: str = "uwb/ranges"
    cmd_vel: str = "cmd_vel"

    def remapped(self, remaps: Iterable[str]) -> RobotTopics:
        """These topics with ``NAME=TOPIC`` remaps (``scan=/front/scan``), as ``ros2 run``'s ``-r`` takes them.

        >>> RobotTopics().remapped(["scan=/front/scan"]).scan
        '/front/scan'
        """
        names = {f.name for f in fields(self)}
        changes = {}
        for remap in remaps:
            name, sep, topic = remap.partition("=")
            if not sep or name.strip() not in names or not topic.strip():
                raise BimnavError(f"topic remap {remap!r}: expected NAME=TOPIC with NAME one of {', '.join(sorted(names))}")
            changes[name.strip()] = topic.strip()
        return replace(self, **changes)


@dataclass(frozen=True)
class DepthView:
    """The forward sector of the lidar that stands in for the twin's depth camera
    (:meth:`bimnav.navigation.Robot.obstacle_view`): a RealSense D435's field of view and reach."""

    fov_deg: float = 87.0
    range_m: float = 4.0


class Ros2Robot:
    """The robot behind ``node``'s topics (see the module's docstring); ``robot`` gives the limits its
    commands are clipped to and the body length the obstacle view is measured from."""

    def __init__(self, node: Node, robot: RobotSpec = JACKAL, *, topics: RobotTopics = RobotTopics(),
                 cmd_vel_stamped: bool = False, depth: DepthView = DepthView(),
                 tag_position: TagPosition | None = None) -> None:
        self.node, self.spec, self.topics, self.depth = node, robot, topics, depth
        self.cmd_vel_stamped = cmd_vel_stamped
        self.tag_position = tag_position  # where the UWB tag is believed to be (the wire does not say)
        self._lock = threading.Lock()
        self._odometry: Odometry | None = None
        self._imu: ImuReading | None = None
        self._scan: LaserScan | None = None
        self._uwb: list[msgs.Range | msgs.RangeHumble] = []
        created = time.monotonic()
        self._heard_odometry_at = self._heard_scan_at = created
        self._paced_until = created
        self.last_command = (0.0, 0.0)
        self.time_s = 0.0  # the stamp of the newest odometry (0 before the first)
        self._cmd_vel = node.publisher(topics.cmd_vel, msgs.TwistStamped if cmd_vel_stamped else msgs.Twist,
                                       qos.DEFAULT)
        self._subscriptions: list[Subscription[Any]] = [
            node.subscription(topics.odom, msgs.Odometry, qos.SENSOR_DATA, callback=self._on_odometry),
            node.subscription(topics.scan, msgs.LaserScan, qos.SENSOR_DATA, callback=self._on_scan),
            node.subscription(topics.imu, msgs.Imu, qos.SENSOR_DATA, callback=self._on_imu),
            node.subscription(topics.uwb, node.distro.range_type, qos.SENSOR_DATA, callback=self._on_range),
        ]

    # -- the Robot protocol -------------------------------------------------------------------------
    def odometry(self) -> Odometry:
        with self._lock:
            return self._odometry or Odometry(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def imu(self) -> ImuReading:
        """The newest gyro reading; a robot without one reads its wheels' yaw rate."""
        with self._lock:
            if self._imu is not None:
                return self._imu
            odometry = self._odometry
        return ImuReading(0.0, 0.0) if odometry is None else ImuReading(odometry.time_s, odometry.w_radps)

    def scan(self) -> LaserScan | None:
        with self._lock:
            return self._scan

    def obstacle_view(self) -> ObstacleView:
        """The newest scan's forward sector, measured from the robot's front, within the depth view's reach."""
        scan = self.scan()
        if scan is None:
            return ObstacleView(self.time_s, np.zeros(0), np.zeros(0))
        half = math.radians(self.depth.fov_deg) / 2
        ahead = np.abs(np.arctan2(np.sin(scan.angles_rad), np.cos(scan.angles_rad))) <= half
        ranges = np.minimum(scan.ranges_m[ahead], self.depth.range_m) - self.spec.length_m / 2
        return ObstacleView(scan.time_s, scan.angles_rad[ahead], np.maximum(ranges, 0.0))

    def uwb_ranges(self) -> list[UwbRange]:
        """The ranges received since the last call, placed at the tag's believed position (the wire has none)."""
        with self._lock:
            received, self._uwb = self._uwb, []
        if not received:
            return []
        tag = self.tag_position() if self.tag_position is not None else (math.nan, math.nan, math.nan)
        return [convert.uwb_range(msg, tag_m=tag) for msg in received]

    def send_velocity(self, v_mps: float, w_radps: float) -> None:
        s = self.spec
        v = float(np.clip(v_mps, -s.max_speed_mps, s.max_speed_mps))
        w = float(np.clip(w_radps, -s.max_turn_radps, s.max_turn_radps))
        self.last_command = (v, w)
        if self.cmd_vel_stamped:
            self._cmd_vel.publish(convert.twist_stamped_msg(v, w, time_s=time.time()))
        else:
            self._cmd_vel.publish(convert.twist_msg(v, w))

    def stop(self) -> None:
        self.send_velocity(0.0, 0.0)

    def advance(self, dt_s: float) -> None:
        """Wait until ``dt_s`` of wall time has passed since the last period ended (the robot moves by itself)."""
        now = time.monotonic()
        self._paced_until = max(self._paced_until + dt_s, now)
        time.sleep(max(0.0, self._paced_until - now))

    # -- its link -----------------------------------------------------------------------------------
    def silent_s(self) -> float:
        """Seconds since the odometry or the scan was last heard, whichever is older."""
        with self._lock:
            return time.monotonic() - min(self._heard_odometry_at, self._heard_scan_at)

    def heard(self) -> bool:
        """Whether odometry and a scan have both come at least once (before, the readings are placeholders)."""
        with self._lock:
            return self._odometry is not None and self._scan is not None

    def wait_for_data(self, *, timeout_s: float) -> bool:
        """Wait until :meth:`heard`; False if ``timeout_s`` passes first."""
        deadline = time.monotonic() + timeout_s
        while not self.heard():
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.01)
        return True

    def close(self) -> None:
        """Stop listening and commanding (the node stays the caller's)."""
        for subscription in self._subscriptions:
            subscription.close()
        self._cmd_vel.close()

    # -- the DDS threads ----------------------------------------------------------------------------
    def _on_odometry(self, msg: msgs.Odometry) -> None:
        odometry = convert.odometry(msg)
        with self._lock:
            self._odometry, self._heard_odometry_at = odometry, time.monotonic()
            self.time_s = odometry.time_s

    def _on_scan(self, msg: msgs.LaserScan) -> None:
        scan = convert.laser_scan(msg)
        with self._lock:
            self._scan, self._heard_scan_at = scan, time.monotonic()

    def _on_imu(self, msg: msgs.Imu) -> None:
        try:
            reading = convert.imu_reading(msg)
        except ValueError:  # an IMU that does not measure its turn rate: the wheels' stands in
            return
        with self._lock:
            self._imu = reading

    def _on_range(self, msg: msgs.Range | msgs.RangeHumble) -> None:
        with self._lock:
            self._uwb.append(msg)
