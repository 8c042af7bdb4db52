"""The ROS 2 message types bimnav speaks, as plain data: the fields of their ``.msg`` files, in order.

One constant per type, named after it (``POSE_STAMPED`` is ``geometry_msgs/msg/PoseStamped``). The two
types that differ between distributions have a ``_HUMBLE`` twin: ``sensor_msgs/Range`` gained
``variance`` in Iron, ``rmw_dds_common/Gid`` shrank from 24 ``char`` to 16 (and with it the two types that
hold Gids). :mod:`bimnav.ros2.msgs` holds the same types as Cyclone DDS structs, field for field.

>>> [f.name for f in LASER_SCAN.fields][:4]
['header', 'angle_min', 'angle_max', 'angle_increment']
>>> RANGE.short_name, [f.name for f in RANGE.fields if f not in RANGE_HUMBLE.fields]
('sensor_msgs/Range', ['variance'])
"""

from __future__ import annotations

from bimnav.rosmsg.definitions import Field, MessageType


def _type(name: str, *fields: tuple[str, str | MessageType] | tuple[str, str | MessageType, str],
          constants: tuple[str, ...] = ()) -> MessageType:
    return MessageType(name, tuple(Field(*f) for f in fields), constants)


def _xyz(name: str) -> MessageType:
    return _type(name, ("x", "float64"), ("y", "float64"), ("z", "float64"))


TIME = _type("builtin_interfaces/msg/Time", ("sec", "int32"), ("nanosec", "uint32"))
HEADER = _type("std_msgs/msg/Header", ("stamp", TIME), ("frame_id", "string"))
CLOCK = _type("rosgraph_msgs/msg/Clock", ("clock", TIME))

VECTOR3 = _xyz("geometry_msgs/msg/Vector3")
POINT = _xyz("geometry_msgs/msg/Point")
QUATERNION = _type("geometry_msgs/msg/Quaternion", ("x", "float64"), ("y", "float64"), ("z", "float64"),
                   ("w", "float64"))
POSE = _type("geometry_msgs/msg/Pose", ("position", POINT), ("orientation", QUATERNION))
POSE_STAMPED = _type("geometry_msgs/msg/PoseStamped", ("header", HEADER), ("pose", POSE))
POSE_WITH_COVARIANCE = _type("geometry_msgs/msg/PoseWithCovariance", ("pose", POSE),
                             ("covariance", "float64", "[36]"))
POSE_WITH_COVARIANCE_STAMPED = _type("geometry_msgs/msg/PoseWithCovarianceStamped", ("header", HEADER),
                                     ("pose", POSE_WITH_COVARIANCE))
TWIST = _type("geometry_msgs/msg/Twist", ("linear", VECTOR3), ("angular", VECTOR3))
TWIST_STAMPED = _type("geometry_msgs/msg/TwistStamped", ("header", HEADER), ("twist", TWIST))
TWIST_WITH_COVARIANCE = _type("geometry_msgs/msg/TwistWithCovariance", ("twist", TWIST),
                              ("covariance", "float64", "[36]"))
TRANSFORM = _type("geometry_msgs/msg/Transform", ("translation", VECTOR3), ("rotation", QUATERNION))
TRANSFORM_STAMPED = _type("geometry_msgs/msg/TransformStamped", ("header", HEADER), ("child_frame_id", "string"),
                          ("transform", TRANSFORM))
TF_MESSAGE = _type("tf2_msgs/msg/TFMessage", ("transforms", TRANSFORM_STAMPED, "[]"))

ODOMETRY = _type("nav_msgs/msg/Odometry", ("header", HEADER), ("child_frame_id", "string"),
                 ("pose", POSE_WITH_COVARIANCE), ("twist", TWIST_WITH_COVARIANCE))
MAP_META_DATA = _type("nav_msgs/msg/MapMetaData", ("map_load_time", TIME), ("resolution", "float32"),
                      ("width", "uint32"), ("height", "uint32"), ("origin", POSE))
OCCUPANCY_GRID = _type("nav_msgs/msg/OccupancyGrid", ("header", HEADER), ("info", MAP_META_DATA),
                       ("data", "int8", "[]"))
PATH = _type("nav_msgs/msg/Path", ("header", HEADER), ("poses", POSE_STAMPED, "[]"))

LASER_SCAN = _type("sensor_msgs/msg/LaserScan", ("header", HEADER),
                   *((name, "float32") for name in ("angle_min", "angle_max", "angle_increment", "time_increment",
                                                    "scan_time", "range_min", "range_max")),
                   ("ranges", "float32", "[]"), ("intensities", "float32", "[]"))
IMU = _type("sensor_msgs/msg/Imu", ("header", HEADER), ("orientation", QUATERNION),
            ("orientation_covariance", "float64", "[9]"), ("angular_velocity", VECTOR3),
            ("angular_velocity_covariance", "float64", "[9]"), ("linear_acceleration", VECTOR3),
            ("linear_acceleration_covariance", "float64", "[9]"))
_RANGE_FIELDS = (("header", HEADER), ("radiation_type", "uint8"), ("field_of_view", "float32"),
                 ("min_range", "float32"), ("max_range", "float32"), ("range", "float32"))
_RANGE_CONSTANTS = ("uint8 ULTRASOUND=0", "uint8 INFRARED=1")
RANGE = _type("sensor_msgs/msg/Range", *_RANGE_FIELDS, ("variance", "float32"), constants=_RANGE_CONSTANTS)
RANGE_HUMBLE = _type("sensor_msgs/msg/Range", *_RANGE_FIELDS, constants=_RANGE_CONSTANTS)

DURATION = _type("builtin_interfaces/msg/Duration", ("sec", "int32"), ("nanosec", "uint32"))
COLOR_RGBA = _type("std_msgs/msg/ColorRGBA", ("r", "float32"), ("g", "float32"), ("b", "float32"), ("a", "float32"))
COMPRESSED_IMAGE = _type("sensor_msgs/msg/CompressedImage", ("header", HEADER), ("format", "string"),
                         ("data", "uint8", "[]"))
UV_COORDINATE = _type("visualization_msgs/msg/UVCoordinate", ("u", "float32"), ("v", "float32"))
MESH_FILE = _type("visualization_msgs/msg/MeshFile", ("filename", "string"), ("data", "uint8", "[]"))
_MARKER_CONSTANTS = tuple(f"int32 {name}={value}" for name, value in (
    ("ARROW", 0), ("CUBE", 1), ("SPHERE", 2), ("CYLINDER", 3), ("LINE_STRIP", 4), ("LINE_LIST", 5), ("CUBE_LIST", 6),
    ("SPHERE_LIST", 7), ("POINTS", 8), ("TEXT_VIEW_FACING", 9), ("MESH_RESOURCE", 10), ("TRIANGLE_LIST", 11),
    ("ARROW_STRIP", 12), ("ADD", 0), ("MODIFY", 0), ("DELETE", 2), ("DELETEALL", 3)))
MARKER = _type("visualization_msgs/msg/Marker", ("header", HEADER), ("ns", "string"), ("id", "int32"),
               ("type", "int32"), ("action", "int32"), ("pose", POSE), ("scale", VECTOR3), ("color", COLOR_RGBA),
               ("lifetime", DURATION), ("frame_locked", "bool"), ("points", POINT, "[]"), ("colors", COLOR_RGBA, "[]"),
               ("texture_resource", "string"), ("texture", COMPRESSED_IMAGE), ("uv_coordinates", UV_COORDINATE, "[]"),
               ("text", "string"), ("mesh_resource", "string"), ("mesh_file", MESH_FILE),
               ("mesh_use_embedded_materials", "bool"), constants=_MARKER_CONSTANTS)
MARKER_ARRAY = _type("visualization_msgs/msg/MarkerArray", ("markers", MARKER, "[]"))

COSTMAP_FILTER_INFO = _type("nav2_msgs/msg/CostmapFilterInfo", ("header", HEADER), ("type", "uint8"),
                            ("filter_mask_topic", "string"), ("base", "float32"), ("multiplier", "float32"))


def _discovery_info(gid_chars: int) -> tuple[MessageType, MessageType, MessageType]:
    """``(Gid, NodeEntitiesInfo, ParticipantEntitiesInfo)`` of rmw_dds_common with a Gid of ``gid_chars``."""
    gid = _type("rmw_dds_common/msg/Gid", ("data", "char", f"[{gid_chars}]"))
    node = _type("rmw_dds_common/msg/NodeEntitiesInfo", ("node_namespace", "string<=256"),
                 ("node_name", "string<=256"), ("reader_gid_seq", gid, "[]"), ("writer_gid_seq", gid, "[]"))
    participant = _type("rmw_dds_common/msg/ParticipantEntitiesInfo", ("gid", gid),
                        ("node_entities_info_seq", node, "[]"))
    return gid, node, participant


GID, NODE_ENTITIES_INFO, PARTICIPANT_ENTITIES_INFO = _discovery_info(16)
GID_HUMBLE, NODE_ENTITIES_INFO_HUMBLE, PARTICIPANT_ENTITIES_INFO_HUMBLE = _discovery_info(24)
