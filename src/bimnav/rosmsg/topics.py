"""The topics bimnav writes and reads, each with its message type and QoS profile, in one table.

A name without a leading ``/`` is relative: it lands in the node's namespace (``odom`` of the node in
``/jackal`` is ``/jackal/odom``). Three groups:

- the mission log (MCAP) and Foxglove live: the robot's pose, its plan, its scans and the map, under the
  same names in both (Foxglove's ``/tf`` is :data:`TF_TOPIC`);
- the digital twin as a ROS 2 robot (:class:`bimnav.ros2.twin.TwinBridge`): what a robot's drivers publish
  and the ``cmd_vel`` they obey (``geometry_msgs/TwistStamped`` when asked for stamped commands);
- the operator side (:class:`bimnav.ros2.operator.OperatorTopics`): the map, path, pose estimate and the
  building in 3-D for RViz, and RViz's 2D Pose Estimate.

>>> [(t.name, t.type.short_name) for t in MISSION_LOG_TOPICS]  # doctest: +NORMALIZE_WHITESPACE
[('/robot/pose', 'geometry_msgs/PoseStamped'), ('/plan', 'nav_msgs/Path'), ('/scan', 'sensor_msgs/LaserScan'),
 ('/map', 'nav_msgs/OccupancyGrid')]
"""

from __future__ import annotations

from dataclasses import dataclass

from bimnav.rosmsg import catalog
from bimnav.rosmsg.definitions import MessageType
from bimnav.rosmsg.qos_profiles import DEFAULT, LATCHED, SENSOR_DATA, TF, QosProfile


@dataclass(frozen=True)
class Topic:
    """A topic: its name (relative to the node's namespace unless it starts with ``/``), its message
    type and the QoS its writer offers."""

    name: str
    type: MessageType
    qos: QosProfile


ROBOT_POSE = Topic("/robot/pose", catalog.POSE_STAMPED, DEFAULT)
PLAN = Topic("/plan", catalog.PATH, DEFAULT)
SCAN = Topic("/scan", catalog.LASER_SCAN, SENSOR_DATA)
MAP = Topic("/map", catalog.OCCUPANCY_GRID, LATCHED)
MISSION_LOG_TOPICS = (ROBOT_POSE, PLAN, SCAN, MAP)

TF_TOPIC = Topic("/tf", catalog.TF_MESSAGE, TF)
CLOCK_TOPIC = Topic("/clock", catalog.CLOCK, DEFAULT)
TWIN_ODOM = Topic("odom", catalog.ODOMETRY, DEFAULT)
TWIN_SCAN = Topic("scan", catalog.LASER_SCAN, SENSOR_DATA)
TWIN_IMU = Topic("imu/data", catalog.IMU, SENSOR_DATA)
TWIN_UWB = Topic("uwb/ranges", catalog.RANGE, SENSOR_DATA)  # RANGE_HUMBLE on Humble
TWIN_CMD_VEL = Topic("cmd_vel", catalog.TWIST, DEFAULT)  # read; TWIST_STAMPED when stamped
TWIN_TOPICS = (TWIN_ODOM, TWIN_SCAN, TWIN_IMU, TWIN_UWB, TF_TOPIC, CLOCK_TOPIC, TWIN_CMD_VEL)

OPERATOR_MAP = Topic("map", catalog.OCCUPANCY_GRID, LATCHED)
OPERATOR_PATH = Topic("bimnav/path", catalog.PATH, DEFAULT)
OPERATOR_POSE = Topic("bimnav/pose", catalog.POSE_WITH_COVARIANCE_STAMPED, DEFAULT)
OPERATOR_BUILDING = Topic("bimnav/building", catalog.MARKER_ARRAY, LATCHED)
INITIAL_POSE = Topic("initialpose", catalog.POSE_WITH_COVARIANCE_STAMPED, DEFAULT)  # read
OPERATOR_TOPICS = (OPERATOR_MAP, OPERATOR_PATH, OPERATOR_POSE, OPERATOR_BUILDING, INITIAL_POSE, TF_TOPIC)
