"""What bimnav's operator side shows on the ROS 2 wire while it drives a robot, for RViz, Foxglove and
Nav2 users, and the 2D Pose Estimate it takes from them.

======================  ==========================================  ===========================
topic                   type                                        QoS
======================  ==========================================  ===========================
``NS/map``              nav_msgs/OccupancyGrid (the storey's grid)  ``LATCHED`` (transient local)
``NS/bimnav/path``      nav_msgs/Path (the path being followed)     ``DEFAULT``
``NS/bimnav/pose``      geometry_msgs/PoseWithCovarianceStamped     ``DEFAULT``
``NS/bimnav/building``  visualization_msgs/MarkerArray (the         ``LATCHED`` (transient local)
                        building: a triangle list per storey and
                        IFC class, in ``map``)
``/tf``                 ``map`` → ``odom`` (REP 105)                ``TF``
``NS/initialpose``      (read) PoseWithCovarianceStamped, RViz's    ``DEFAULT``
                        2D Pose Estimate
======================  ==========================================  ===========================

The pose estimate is on ``bimnav/pose`` rather than ``amcl_pose``, so that it never mixes with the
robot's own AMCL where one runs.
"""

from __future__ import annotations

import threading

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import Odometry
from bimnav.grid import OccupancyGrid
from bimnav.ros2 import convert, msgs
from bimnav.ros2.node import Node
from bimnav.rosmsg.building_meshes import TriangleGroup
from bimnav.rosmsg.frames import MAP_FRAME, ODOM_FRAME
from bimnav.rosmsg.topics import INITIAL_POSE, OPERATOR_BUILDING, OPERATOR_MAP, OPERATOR_PATH, OPERATOR_POSE, TF_TOPIC

PATH_REPEAT_S = 1.0  # a viewer that joins late gets the path within this long


class OperatorTopics:
    """The operator side's publishers and its ``initialpose`` listener on ``node``."""

    def __init__(self, node: Node) -> None:
        self._map = node.publisher(OPERATOR_MAP.name, msgs.OccupancyGrid, OPERATOR_MAP.qos)
        self._path = node.publisher(OPERATOR_PATH.name, msgs.Path, OPERATOR_PATH.qos)
        self._pose = node.publisher(OPERATOR_POSE.name, msgs.PoseWithCovarianceStamped, OPERATOR_POSE.qos)
        self._tf = node.publisher(TF_TOPIC.name, msgs.TFMessage, TF_TOPIC.qos)
        self._building = node.publisher(OPERATOR_BUILDING.name, msgs.MarkerArray, OPERATOR_BUILDING.qos)
        self._lock = threading.Lock()
        self._initial: list[Pose2D] = []
        self._initial_sub = node.subscription(INITIAL_POSE.name, msgs.PoseWithCovarianceStamped, INITIAL_POSE.qos,
                                              callback=self._on_initial_pose)
        self._path_sent: np.ndarray | None = None
        self._path_sent_s = -float("inf")

    def publish_map(self, grid: OccupancyGrid, *, time_s: float) -> None:
        """The storey's grid, latched: walls occupied, what lies outside the building unknown."""
        self._map.publish(convert.occupancy_grid_msg(grid.frame, grid.occupied, grid.unknown, time_s=time_s))

    def publish_building(self, groups: list[TriangleGroup], *, time_s: float) -> None:
        """The building in 3-D, latched: ``export-3d``'s triangles, a marker per storey and IFC class."""
        self._building.publish(convert.building_markers_msg(groups, time_s=time_s))

    def publish_pose(self, pose: Pose2D, covariance_xyyaw: np.ndarray, odometry: Odometry, *, time_s: float) -> None:
        """The estimate of the robot in ``map``, and ``map`` → ``odom`` so that tf places the robot there too."""
        self._pose.publish(convert.pose_with_covariance_stamped_msg(pose, covariance_xyyaw, time_s=time_s))
        odom_in_map = pose.carried(Pose2D(odometry.x_m, odometry.y_m, odometry.yaw_rad), Pose2D(0.0, 0.0, 0.0))
        self._tf.publish(msgs.TFMessage(transforms=[convert.transform_stamped_msg(
            odom_in_map, parent_frame=MAP_FRAME, child_frame=ODOM_FRAME, time_s=time_s)]))

    def publish_path(self, points: np.ndarray | None, *, time_s: float) -> None:
        """The path being followed, when it changes and every :data:`PATH_REPEAT_S` (an empty one: no path)."""
        if points is self._path_sent and time_s - self._path_sent_s < PATH_REPEAT_S:
            return
        self._path_sent, self._path_sent_s = points, time_s
        self._path.publish(convert.path_msg(np.zeros((0, 2)) if points is None else points, time_s=time_s))

    def initial_poses(self) -> list[Pose2D]:
        """The poses given on ``initialpose`` since the last call (RViz's 2D Pose Estimate)."""
        with self._lock:
            poses, self._initial = self._initial, []
        return poses

    def _on_initial_pose(self, msg: msgs.PoseWithCovarianceStamped) -> None:
        pose, _ = convert.pose2d_with_covariance(msg)
        with self._lock:
            self._initial.append(pose)
