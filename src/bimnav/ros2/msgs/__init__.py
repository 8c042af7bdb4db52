"""The ROS 2 messages bimnav speaks, as Cyclone DDS types with ROS 2's DDS type names and field order.

One module per ROS package (``geometry_msgs``, ``nav_msgs``, ``sensor_msgs``, ...), so that a type is
found where ROS keeps it; all are re-exported here. ``msg.serialize()`` gives the CDR bytes ROS 2 puts on
the wire (little-endian XCDR1, after the 4-byte encapsulation header ``00 01 00 00``), and
``Type.deserialize(data)`` reads them back. Sequences are Python lists, fixed-size float arrays lists of
their exact length, strings ASCII. Messages are mutable dataclasses, as rclpy's are (a reader sets
``sample_info`` on what it takes); :mod:`bimnav.ros2.convert` builds fresh ones.

Two types differ between distributions (:class:`Distro`, docs/ros2.md): ``sensor_msgs/Range``
(``variance`` from Iron) and ``rmw_dds_common/Gid`` (16 bytes from Iron, 24 in Humble).
"""

from bimnav.ros2.msgs import visualization_msgs
from bimnav.ros2.msgs.builtin_interfaces import Duration, Time
from bimnav.ros2.msgs.distro import Distro
from bimnav.ros2.msgs.geometry_msgs import (
    Point,
    Pose,
    PoseStamped,
    PoseWithCovariance,
    PoseWithCovarianceStamped,
    Quaternion,
    Transform,
    TransformStamped,
    Twist,
    TwistStamped,
    TwistWithCovariance,
    Vector3,
)

# nav2_msgs is not in rosbags' stores, against which the tests check every type in __all__: CostmapFilterInfo is
# re-exported here (the redundant alias says so) but kept out of __all__, and tests/ros2/test_nav2_msgs.py
# checks it against navigation2's .msg text instead
from bimnav.ros2.msgs.nav2_msgs import CostmapFilterInfo as CostmapFilterInfo
from bimnav.ros2.msgs.nav_msgs import MapMetaData, OccupancyGrid, Odometry, Path
from bimnav.ros2.msgs.rmw_dds_common import (
    Gid,
    GidHumble,
    NodeEntitiesInfo,
    NodeEntitiesInfoHumble,
    ParticipantEntitiesInfo,
    ParticipantEntitiesInfoHumble,
)
from bimnav.ros2.msgs.rosgraph_msgs import Clock
from bimnav.ros2.msgs.sensor_msgs import CompressedImage, Imu, LaserScan, Range, RangeHumble
from bimnav.ros2.msgs.std_msgs import ColorRGBA, Header
from bimnav.ros2.msgs.tf2_msgs import TFMessage
from bimnav.ros2.msgs.type_hash import ros_type_name, type_hash
from bimnav.ros2.msgs.visualization_msgs import Marker, MarkerArray, MeshFile, UVCoordinate

__all__ = [
    "Clock", "ColorRGBA", "CompressedImage", "Distro", "Duration", "Gid", "GidHumble", "Header", "Imu", "LaserScan",
    "MapMetaData", "Marker", "MarkerArray", "MeshFile", "NodeEntitiesInfo", "NodeEntitiesInfoHumble", "OccupancyGrid",
    "Odometry", "ParticipantEntitiesInfo", "ParticipantEntitiesInfoHumble", "Path", "Point", "Pose", "PoseStamped",
    "PoseWithCovariance", "PoseWithCovarianceStamped", "Quaternion", "Range", "RangeHumble", "TFMessage", "Time",
    "Transform", "TransformStamped", "Twist", "TwistStamped", "TwistWithCovariance", "UVCoordinate", "Vector3",
    "ros_type_name", "type_hash", "visualization_msgs",
]
