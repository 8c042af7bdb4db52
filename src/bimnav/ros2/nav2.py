"""Nav2 mode: a robot that already runs Nav2, given its legs by bimnav on Nav2's own topics.

bimnav plans the room route and the metric path as always; Nav2 drives. Everything here is on topics
(docs/ros2.md, "Nav2 mode", says why not the NavigateToPose action):

==============================  ===========================================  ==============================
topic (relative: in ``NS``)     type                                         QoS
==============================  ===========================================  ==============================
``goal_pose`` (written)         geometry_msgs/PoseStamped in ``map``: the    ``DEFAULT`` (reliable,
                                end of the leg Nav2 drives now               volatile, 10)
``/tf`` (read)                  ``map`` → ``odom`` (AMCL's) and ``odom`` →   ``TF``
                                ``base_link`` (the robot's odometry)
``amcl_pose`` (read)            geometry_msgs/PoseWithCovarianceStamped,     ``LATCHED`` (AMCL's:
                                the pose where tf does not give it yet       transient local)
``odom`` (read)                 nav_msgs/Odometry, for the speed             ``SENSOR_DATA``
``scan`` (read)                 sensor_msgs/LaserScan, for room coverage     ``SENSOR_DATA``
``keepout_filter_mask``         nav_msgs/OccupancyGrid: 100 in hazard rooms  ``LATCHED``
(written)                       and closed doors, 0 elsewhere
``costmap_filter_info``         nav2_msgs/CostmapFilterInfo: keepout (type   ``LATCHED``
(written)                       0), the mask's topic, base 0, multiplier 1
``speed_filter_mask``           nav_msgs/OccupancyGrid: the speed limit in   ``LATCHED``
(written)                       % near glass, in doorways and construction
                                zones, 0 (no limit) elsewhere
``speed_costmap_filter_info``   nav2_msgs/CostmapFilterInfo: speed limit in  ``LATCHED``
(written)                       percent (type 1), base 0, multiplier 1
``bimnav/path`` (written)       nav_msgs/Path, the whole path                ``DEFAULT``
==============================  ===========================================  ==============================

:class:`Nav2Robot` is the runtime's :class:`bimnav.navigation.Robot` and, through :class:`Nav2Pose`, its
pose source: it never writes ``cmd_vel`` (Nav2's controller does); its :meth:`Nav2Robot.stop` holds the
robot where it is. :class:`Nav2Legs` cuts the path being followed where it enters another room and
hands Nav2 one leg at a time, the next one :data:`HANDOFF_M` before the current ends, so that the robot
does not halt in doorways. :class:`FilterMasks` keeps the masks in step with the site.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import ImuReading, LaserScan, ObstacleView, Odometry, UwbRange
from bimnav.grid import OccupancyGrid
from bimnav.ros2 import convert, msgs, qos
from bimnav.ros2.msgs.nav2_msgs import KEEPOUT_FILTER, SPEED_FILTER_PERCENT
from bimnav.ros2.node import Node, Subscription
from bimnav.rosmsg.frames import BASE_LINK_FRAME, MAP_FRAME, ODOM_FRAME

HANDOFF_M = 1.0  # the next leg goes to Nav2 this far (along the path) before the current one ends
MIN_LEG_M = 1.0  # a room entered less than this after the last leg's end does not start a leg of its own
HOLD_WITHIN_M = 0.3  # stop(): nearer than this to the goal, Nav2 is let finish rather than held
PROGRESS_WINDOW_M = 5.0  # the robot's place on the path is searched this far ahead of the last one


@dataclass(frozen=True)
class Nav2Topics:
    """Nav2's topics, relative to the node's namespace unless absolute (the defaults of Nav2's launch
    files and of its keepout filter tutorial)."""

    goal_pose: str = "goal_pose"
    amcl_pose: str = "amcl_pose"
    odom: str = "odom"
    scan: str = "scan"
    tf: str = "/tf"
    mask: str = "keepout_filter_mask"
    filter_info: str = "costmap_filter_info"
    speed_mask: str = "speed_filter_mask"
    speed_info: str = "speed_costmap_filter_info"
    path: str = "bimnav/path"


def keepout_mask(grid: OccupancyGrid) -> np.ndarray:
    """The cells Nav2 must keep out of: the site's construction zones and the openings of closed doors."""
    mask = np.array(grid.keepout, dtype=bool, copy=True)
    for door_id in grid.closed_doors:
        if door_id in grid.door_cells:
            rows, cols = grid.door_cells[door_id]
            mask[rows, cols] = True
    return mask


def speed_mask(grid: OccupancyGrid) -> np.ndarray:
    """The speed filter's mask (int8): bimnav's speed factor in percent where it is below 1 (near glass,
    in doorways, in construction zones), 0 — Nav2's "no limit" — elsewhere."""
    percent = np.rint(np.asarray(grid.speed, dtype=float) * 100.0)
    return np.where(percent < 100.0, np.clip(percent, 1.0, 99.0), 0.0).astype(np.int8)


class FilterMasks:
    """The keepout filter's mask and the speed filter's, each with its ``CostmapFilterInfo``, all latched,
    written now and again after every hazard or door change of ``site`` (a
    :meth:`bimnav.navigation.Site.subscribe` listener)."""

    def __init__(self, node: Node, site: Any, grid: OccupancyGrid, *, topics: Nav2Topics = Nav2Topics()) -> None:
        self.grid = grid
        self.mask_topic, self.speed_mask_topic = node.topic_name(topics.mask), node.topic_name(topics.speed_mask)
        self._mask = node.publisher(topics.mask, msgs.OccupancyGrid, qos.LATCHED)
        self._info = node.publisher(topics.filter_info, msgs.CostmapFilterInfo, qos.LATCHED)
        self._speed_mask = node.publisher(topics.speed_mask, msgs.OccupancyGrid, qos.LATCHED)
        self._speed_info = node.publisher(topics.speed_info, msgs.CostmapFilterInfo, qos.LATCHED)
        self.published = 0
        self.publish()
        self._unsubscribe = site.subscribe(self._on_change)

    def publish(self) -> None:
        now = time.time()
        frame = self.grid.frame
        self._mask.publish(convert.occupancy_grid_msg(frame, keepout_mask(self.grid), time_s=now))
        self._info.publish(msgs.CostmapFilterInfo(
            header=convert.header(now, MAP_FRAME), type=KEEPOUT_FILTER,
            filter_mask_topic=self.mask_topic, base=0.0, multiplier=1.0))
        speed = convert.occupancy_grid_msg(frame, np.zeros(frame.shape, bool), time_s=now)
        speed.data = speed_mask(self.grid).ravel().tolist()
        self._speed_mask.publish(speed)
        self._speed_info.publish(msgs.CostmapFilterInfo(
            header=convert.header(now, MAP_FRAME), type=SPEED_FILTER_PERCENT,
            filter_mask_topic=self.speed_mask_topic, base=0.0, multiplier=1.0))
        self.published += 1

    def close(self) -> None:
        self._unsubscribe()
        for publisher in (self._mask, self._info, self._speed_mask, self._speed_info):
            publisher.close()

    def _on_change(self, change: Any) -> None:
        if change.kind in ("hazard", "door"):
            self.publish()


class Nav2Robot:
    """The robot Nav2 drives, as the runtime sees it: pose from Nav2's localization (tf ``map`` →
    ``odom`` ∘ ``odom`` → ``base_link``, else ``amcl_pose``), odometry and scan from the robot's topics,
    goals on ``goal_pose``; no velocity command ever leaves it."""

    def __init__(self, node: Node, robot: RobotSpec = JACKAL, *, topics: Nav2Topics = Nav2Topics(),
                 start: Pose2D = Pose2D(0.0, 0.0)) -> None:
        self.node, self.spec, self.topics = node, robot, topics
        self._lock = threading.Lock()
        self._start = start
        self._map_odom: Pose2D | None = None
        self._odom_base: Pose2D | None = None
        self._amcl: Pose2D | None = None
        self._odometry: Odometry | None = None
        self._scan: LaserScan | None = None
        self._heard_at: float | None = None
        self._paced_until = time.monotonic()
        self.time_s = 0.0  # the stamp of the newest pose data: the robot's clock
        self.last_command = (0.0, 0.0)  # what the runtime's own follower would steer (never sent)
        self.goal: Pose2D | None = None  # the goal Nav2 was last given, None once held or reached
        self.goals_sent: list[Pose2D] = []
        self._goal_pose = node.publisher(topics.goal_pose, msgs.PoseStamped, qos.DEFAULT)
        self._path = node.publisher(topics.path, msgs.Path, qos.DEFAULT)
        self._subscriptions: list[Subscription[Any]] = [
            node.subscription(topics.tf, msgs.TFMessage, qos.TF, callback=self._on_tf),
            node.subscription(topics.amcl_pose, msgs.PoseWithCovarianceStamped, qos.LATCHED,
                              callback=self._on_amcl_pose),
            node.subscription(topics.odom, msgs.Odometry, qos.SENSOR_DATA, callback=self._on_odometry),
            node.subscription(topics.scan, msgs.LaserScan, qos.SENSOR_DATA, callback=self._on_scan),
        ]

    # -- Nav2's goals ---------------------------------------------------------------------------------
    def send_goal(self, goal: Pose2D) -> None:
        """Drive to ``goal`` (in ``map``): bt_navigator turns a ``goal_pose`` into a NavigateToPose goal,
        preempting the one it runs."""
        self.goal = goal
        self.goals_sent.append(goal)
        self._goal_pose.publish(convert.pose_stamped_msg(goal, time_s=time.time(), frame_id=MAP_FRAME))

    def hold(self) -> None:
        """End Nav2's navigation where the robot is: a goal at its own pose preempts the running one, and
        is reached at once (the topic interface has no cancel; docs/ros2.md)."""
        if self.goal is None:
            return
        here = self.map_pose()
        if math.dist(here.xy, self.goal.xy) > HOLD_WITHIN_M:
            self._goal_pose.publish(convert.pose_stamped_msg(here, time_s=time.time(), frame_id=MAP_FRAME))
        self.goal = None

    def publish_path(self, points: np.ndarray) -> None:
        """The whole path, for RViz and Foxglove (Nav2 plans each leg itself and publishes its own ``plan``)."""
        self._path.publish(convert.path_msg(points, time_s=time.time()))

    def map_pose(self) -> Pose2D:
        with self._lock:
            if self._map_odom is not None and self._odom_base is not None:
                return self._map_odom.carried(Pose2D(0.0, 0.0, 0.0), self._odom_base)
            return self._amcl or self._start

    # -- the Robot protocol ---------------------------------------------------------------------------
    def odometry(self) -> Odometry:
        with self._lock:
            if self._odometry is not None:
                return self._odometry
            odom = self._odom_base or Pose2D(0.0, 0.0)
        return Odometry(self.time_s, odom.x_m, odom.y_m, odom.yaw_rad, 0.0, 0.0)

    def imu(self) -> ImuReading:
        odometry = self.odometry()
        return ImuReading(odometry.time_s, odometry.w_radps)

    def scan(self) -> LaserScan | None:
        with self._lock:
            return self._scan

    def obstacle_view(self) -> ObstacleView:
        """Nothing: what the BIM lacks is Nav2's local costmap's business, not bimnav's detours."""
        return ObstacleView(self.time_s, np.zeros(0), np.zeros(0))

    def uwb_ranges(self) -> list[UwbRange]:
        return []

    def send_velocity(self, v_mps: float, w_radps: float) -> None:
        self.last_command = (v_mps, w_radps)  # Nav2's controller drives: recorded, never sent

    def stop(self) -> None:
        self.last_command = (0.0, 0.0)
        self.hold()

    def advance(self, dt_s: float) -> None:
        """Wait until ``dt_s`` of wall time has passed since the last period ended (Nav2 drives meanwhile)."""
        now = time.monotonic()
        self._paced_until = max(self._paced_until + dt_s, now)
        time.sleep(max(0.0, self._paced_until - now))

    # -- its link -------------------------------------------------------------------------------------
    def listening(self) -> bool:
        """Whether a Nav2 (bt_navigator) listens on ``goal_pose``: a goal sent before it does is lost
        (the topic is volatile, as Nav2's is)."""
        return self._goal_pose.subscription_count > 0

    def heard(self) -> bool:
        """Whether Nav2's localization has placed the robot (both tf edges, or an ``amcl_pose``)."""
        with self._lock:
            return (self._map_odom is not None and self._odom_base is not None) or self._amcl is not None

    def silent_s(self) -> float:
        """Seconds since the newest pose data (tf or ``amcl_pose``); infinite before the first."""
        with self._lock:
            return math.inf if self._heard_at is None else time.monotonic() - self._heard_at

    def close(self) -> None:
        for subscription in self._subscriptions:
            subscription.close()
        self._goal_pose.close()
        self._path.close()

    # -- the DDS threads ------------------------------------------------------------------------------
    def _on_tf(self, msg: msgs.TFMessage) -> None:
        for edge in msg.transforms:
            parent, child = edge.header.frame_id.lstrip("/"), edge.child_frame_id.lstrip("/")
            pose = convert.transform_pose2d(edge)
            with self._lock:
                if (parent, child) == (MAP_FRAME, ODOM_FRAME):
                    self._map_odom = pose
                elif (parent, child) == (ODOM_FRAME, BASE_LINK_FRAME):
                    self._odom_base, self._heard_at = pose, time.monotonic()
                    self.time_s = max(self.time_s, convert.seconds(edge.header.stamp))

    def _on_amcl_pose(self, msg: msgs.PoseWithCovarianceStamped) -> None:
        pose, _ = convert.pose2d_with_covariance(msg)
        with self._lock:
            self._amcl, self._heard_at = pose, time.monotonic()
            self.time_s = max(self.time_s, convert.seconds(msg.header.stamp))

    def _on_odometry(self, msg: msgs.Odometry) -> None:
        odometry = convert.odometry(msg)
        with self._lock:
            self._odometry = odometry

    def _on_scan(self, msg: msgs.LaserScan) -> None:
        scan = convert.laser_scan(msg)
        with self._lock:
            self._scan = scan


class Nav2Pose:
    """The runtime's pose source in Nav2 mode: Nav2's localization, never lost (AMCL's recoveries are
    Nav2's own)."""

    lost = False

    def __init__(self, robot: Nav2Robot) -> None:
        self.robot = robot

    def update(self, robot: Any) -> None:
        pass

    def pose(self) -> Pose2D:
        return self.robot.map_pose()

    def set_path(self, points: np.ndarray) -> None:
        pass


def leg_ends(points: np.ndarray, room_at: Callable[[float, float], Any], *, min_leg_m: float = MIN_LEG_M) -> list[int]:
    """The indices of ``points`` (N×2, a path) where legs end: the first point in each room the path
    enters (a point in no room belongs to the room before it), then the path's last point; an end nearer
    than ``min_leg_m`` along the path to the previous end (or to the start) is dropped."""
    n = len(points)
    if n == 0:
        return []
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    ends: list[int] = []
    room = _room_id(room_at(*points[0]))
    last_s = 0.0
    for i in range(1, n):
        here = _room_id(room_at(*points[i]))
        if here is None or here == room:
            continue
        room = here
        if along[i] - last_s >= min_leg_m and along[-1] - along[i] >= min_leg_m:
            ends.append(i)
            last_s = along[i]
    ends.append(n - 1)
    return ends


def _room_id(space: Any) -> str | None:
    return None if space is None else str(space.id)


def leg_goal(points: np.ndarray, index: int) -> Pose2D:
    """The pose at ``points[index]``, facing along the path there."""
    before, after = points[max(index - 1, 0)], points[min(index + 1, len(points) - 1)]
    if index == len(points) - 1 and len(points) > 1:
        before, after = points[-2], points[-1]
    yaw = math.atan2(after[1] - before[1], after[0] - before[0]) if np.any(after != before) else 0.0
    return Pose2D(float(points[index][0]), float(points[index][1]), yaw)


class Nav2Legs:
    """Hands the path the runtime follows to Nav2 a leg at a time (see the module's docstring)."""

    def __init__(self, robot: Nav2Robot, room_at: Callable[[float, float], Any], *,
                 handoff_m: float = HANDOFF_M) -> None:
        self.robot, self.room_at, self.handoff_m = robot, room_at, handoff_m
        self._points: np.ndarray | None = None
        self._along = np.zeros(0)
        self.ends: list[int] = []
        self._progress = 0
        self._leg: int | None = None

    def follow(self, points: np.ndarray | None, *, moving: bool) -> None:
        """One control period: ``points`` the path followed now; ``moving`` whether the mission moves.
        A new path starts its legs from the first; a mission that stops moving holds the robot."""
        if not moving or points is None:
            if self.robot.goal is not None:
                self.robot.hold()  # a goal never outlives its mission
            if not moving:
                self._leg = None  # resumed, the leg is given again
            return
        if points is not self._points:
            self._points = points
            self._along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
            self.ends = leg_ends(points, self.room_at)
            self._progress, self._leg = 0, None
            self.robot.publish_path(points)
        leg = self._current_leg(self.robot.map_pose())
        if leg != self._leg:
            self._leg = leg
            self.robot.send_goal(leg_goal(points, self.ends[leg]))

    def _current_leg(self, pose: Pose2D) -> int:
        points, along = self._points, self._along
        assert points is not None
        window = np.searchsorted(along, along[self._progress] + PROGRESS_WINDOW_M, side="right")
        ahead = points[self._progress:window]
        if len(ahead):
            self._progress += int(np.argmin(np.hypot(ahead[:, 0] - pose.x_m, ahead[:, 1] - pose.y_m)))
        here = along[self._progress]
        for k, end in enumerate(self.ends):
            if along[end] - here > self.handoff_m:
                return max(k, self._leg or 0)  # legs only go forward on one path
        return len(self.ends) - 1
