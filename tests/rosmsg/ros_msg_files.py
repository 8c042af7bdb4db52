"""The ``.msg`` files of ROS 2 for the types bimnav speaks, comments and blank lines dropped, as the
sources hold them: ros2/common_interfaces (rolling c0c0bc5; ``sensor_msgs/Range`` of Humble at 53761cb),
ros2/rcl_interfaces (f6b3741), ros2/geometry2 (1b005c65), ros2/rmw_dds_common (3.2.0 0cf1ce4; Humble's
Gid at e26ba10), ros-navigation/navigation2 (a3a97043). Default values (``float64 w 1``) are the files'."""

from __future__ import annotations

import re

MSG_FILES = {
    "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec",
    "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "rosgraph_msgs/msg/Clock": "builtin_interfaces/Time clock",
    "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/msg/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/msg/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
    "geometry_msgs/msg/Pose": "Point position\nQuaternion orientation",
    "geometry_msgs/msg/PoseStamped": "std_msgs/Header header\nPose pose",
    "geometry_msgs/msg/PoseWithCovariance": "Pose pose\nfloat64[36] covariance",
    "geometry_msgs/msg/PoseWithCovarianceStamped": "std_msgs/Header header\nPoseWithCovariance pose",
    "geometry_msgs/msg/Twist": "Vector3 linear\nVector3 angular",
    "geometry_msgs/msg/TwistStamped": "std_msgs/Header header\nTwist twist",
    "geometry_msgs/msg/TwistWithCovariance": "Twist twist\nfloat64[36] covariance",
    "geometry_msgs/msg/Transform": "Vector3 translation\nQuaternion rotation",
    "geometry_msgs/msg/TransformStamped": "std_msgs/Header header\nstring child_frame_id\nTransform transform",
    "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms",
    "nav_msgs/msg/Odometry": "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
                             "geometry_msgs/TwistWithCovariance twist",
    "nav_msgs/msg/MapMetaData": "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\n"
                                "uint32 height\ngeometry_msgs/Pose origin",
    "nav_msgs/msg/OccupancyGrid": "std_msgs/Header header\nMapMetaData info\nint8[] data",
    "nav_msgs/msg/Path": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses",
    "sensor_msgs/msg/LaserScan": "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n"
                                 "float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n"
                                 "float32[] ranges\nfloat32[] intensities",
    "sensor_msgs/msg/Imu": "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
                           "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
                           "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
                           "float64[9] linear_acceleration_covariance",
    "sensor_msgs/msg/Range": "std_msgs/Header header\nuint8 ULTRASOUND=0\nuint8 INFRARED=1\nuint8 radiation_type\n"
                             "float32 field_of_view\nfloat32 min_range\nfloat32 max_range\nfloat32 range\nfloat32 variance",
    "nav2_msgs/msg/CostmapFilterInfo": "std_msgs/Header header\nuint8 type\nstring filter_mask_topic\nfloat32 base\n"
                                       "float32 multiplier",
    "builtin_interfaces/msg/Duration": "int32 sec\nuint32 nanosec",
    "std_msgs/msg/ColorRGBA": "float32 r\nfloat32 g\nfloat32 b\nfloat32 a",
    "sensor_msgs/msg/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data",
    "visualization_msgs/msg/UVCoordinate": "float32 u\nfloat32 v",
    "visualization_msgs/msg/MeshFile": "string filename\nuint8[] data",
    "visualization_msgs/msg/Marker": "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n"
                                     "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n"
                                     "int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n"
                                     "int32 ARROW_STRIP=12\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
                                     "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n"
                                     "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n"
                                     "builtin_interfaces/Duration lifetime\nbool frame_locked\n"
                                     "geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\n"
                                     "sensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\n"
                                     "string mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials",
    "visualization_msgs/msg/MarkerArray": "Marker[] markers",
    "rmw_dds_common/msg/Gid": "char[16] data",
    "rmw_dds_common/msg/NodeEntitiesInfo": "string<=256 node_namespace\nstring<=256 node_name\nGid[] reader_gid_seq\n"
                                           "Gid[] writer_gid_seq",
    "rmw_dds_common/msg/ParticipantEntitiesInfo": "Gid gid\nNodeEntitiesInfo[] node_entities_info_seq",
}
HUMBLE_MSG_FILES = {
    "sensor_msgs/msg/Range": "std_msgs/Header header\nuint8 ULTRASOUND=0\nuint8 INFRARED=1\nuint8 radiation_type\n"
                             "float32 field_of_view\nfloat32 min_range\nfloat32 max_range\nfloat32 range",
    "rmw_dds_common/msg/Gid": "char[24] data",
}
_FIELD = re.compile(r"(?P<type>[\w/]+(?:<=\d+)?)(?P<shape>\[(?:<=)?\d*\])? (?P<name>\w+)(?: \S+)?")


def parse(name: str, text: str) -> tuple[list[str], list[tuple[str, str, str]]]:
    """``(constant lines, [(field name, value type, shape)])`` of a ``.msg`` file; a nested type is named
    ``pkg/Name``, its package the file's own when the file leaves it out."""
    package = name.split("/")[0]
    constants, fields = [], []
    for line in text.splitlines():
        if "=" in line.split("<=")[0]:
            constants.append(line)
            continue
        match = _FIELD.fullmatch(line)
        assert match, line
        value_type = match["type"]
        if value_type[0].isupper():
            value_type = f"{package}/{value_type}"
        fields.append((match["name"], value_type, match["shape"] or ""))
    return constants, fields
