"""sensor_msgs: lidar scans, IMU readings and single ranges (field order of the ``.msg`` files)."""

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct, types

from bimnav.ros2.msgs._idl import Float32Sequence, Float64Array9, Uint8Sequence, zeros
from bimnav.ros2.msgs.geometry_msgs import Quaternion, Vector3
from bimnav.ros2.msgs.std_msgs import Header


@dataclass
class LaserScan(IdlStruct, typename="sensor_msgs::msg::dds_::LaserScan_"):
    """One sweep of a planar lidar in ``header.frame_id``: beam i points at ``angle_min + i *
    angle_increment`` (rad, counter-clockwise from x); ``ranges`` in metres, ``inf`` where nothing returned."""

    header: Header = field(default_factory=Header)
    angle_min: types.float32 = 0.0
    angle_max: types.float32 = 0.0
    angle_increment: types.float32 = 0.0
    time_increment: types.float32 = 0.0
    scan_time: types.float32 = 0.0
    range_min: types.float32 = 0.0
    range_max: types.float32 = 0.0
    ranges: Float32Sequence = field(default_factory=list)
    intensities: Float32Sequence = field(default_factory=list)


@dataclass
class Imu(IdlStruct, typename="sensor_msgs::msg::dds_::Imu_"):
    """An IMU reading: orientation, angular velocity (rad/s) and linear acceleration (m/s²), each with a
    row-major 3×3 covariance; a covariance whose element 0 is -1 says the quantity is not measured."""

    header: Header = field(default_factory=Header)
    orientation: Quaternion = field(default_factory=Quaternion)
    orientation_covariance: Float64Array9 = field(default_factory=lambda: zeros(9))
    angular_velocity: Vector3 = field(default_factory=Vector3)
    angular_velocity_covariance: Float64Array9 = field(default_factory=lambda: zeros(9))
    linear_acceleration: Vector3 = field(default_factory=Vector3)
    linear_acceleration_covariance: Float64Array9 = field(default_factory=lambda: zeros(9))


@dataclass
class Range(IdlStruct, typename="sensor_msgs::msg::dds_::Range_"):
    """One range reading (m) of a ranger in ``header.frame_id``, as Iron and later define it (Jazzy,
    Kilted): with ``variance`` (m²) after ``range``. bimnav sends a UWB range as one of these per beacon."""

    ULTRASOUND = 0  # radiation_type values of the .msg file (constants, not fields)
    INFRARED = 1

    header: Header = field(default_factory=Header)
    radiation_type: types.uint8 = 0
    field_of_view: types.float32 = 0.0
    min_range: types.float32 = 0.0
    max_range: types.float32 = 0.0
    range: types.float32 = 0.0
    variance: types.float32 = 0.0


@dataclass
class RangeHumble(IdlStruct, typename="sensor_msgs::msg::dds_::Range_"):
    """``sensor_msgs/msg/Range`` as Humble defines it: :class:`Range` without ``variance`` (added in Iron).

    The two share their DDS type name but not their bytes; speak the one of the robot's distribution.
    """

    ULTRASOUND = 0
    INFRARED = 1

    header: Header = field(default_factory=Header)
    radiation_type: types.uint8 = 0
    field_of_view: types.float32 = 0.0
    min_range: types.float32 = 0.0
    max_range: types.float32 = 0.0
    range: types.float32 = 0.0


@dataclass
class CompressedImage(IdlStruct, typename="sensor_msgs::msg::dds_::CompressedImage_"):
    """An image in ``format`` (``jpeg``, ``png``): the bytes of its file (a marker's texture)."""

    header: Header = field(default_factory=Header)
    format: str = ""
    data: Uint8Sequence = field(default_factory=list)
