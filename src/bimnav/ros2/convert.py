"""Pure conversions between bimnav's values and ROS 2 messages (REP 103 units and axes, REP 105 frames).

The numbers come from :mod:`bimnav.rosmsg.values` (shared with the MCAP log and Foxglove live); this
module puts them into the Cyclone DDS message classes and reads messages back. Times are float seconds
of the robot's clock (``time_s``), stamps ``builtin_interfaces/Time``; planar poses are
:class:`~bimnav.geometry.Pose2D` (yaw counter-clockwise from +x), 3-D poses keep z = 0 and a rotation
about z only. Each ``*_msg`` function builds a message; the function named after the bimnav value
reads one back.

>>> round(yaw_rad(quaternion_msg(1.0)), 12)
1.0
>>> time_msg(-0.25)
Time(sec=-1, nanosec=750000000)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from bimnav.geometry import Pose2D, quaternion_yaw
from bimnav.geometry.messages import ImuReading, LaserScan, Odometry, UwbRange
from bimnav.grid.frame import GridFrame
from bimnav.grid.occupancy import MAP_FREE, MAP_OCCUPIED, MAP_UNKNOWN
from bimnav.ros2 import msgs
from bimnav.rosmsg import values
from bimnav.rosmsg.building_meshes import TriangleGroup
from bimnav.rosmsg.frames import BASE_LINK_FRAME, MAP_FRAME, ODOM_FRAME
from bimnav.rosmsg.values import NS_PER_S

# nav_msgs/OccupancyGrid cell values: occupancy in percent, -1 unknown. A map read back is occupied above
# 65 %, the occupied_thresh of Nav2's map_server and of bimnav's Nav2 map files.
OCCUPIED, FREE, UNKNOWN = MAP_OCCUPIED, MAP_FREE, MAP_UNKNOWN
OCCUPIED_ABOVE_PERCENT = 65
# sensor_msgs/Range knows only ULTRASOUND (0) and INFRARED (1); a UWB range is neither.
UWB_RADIATION_TYPE = 255
NOT_MEASURED = -1.0  # element 0 of an Imu covariance: the quantity is not measured (sensor_msgs/Imu)

RangeMsg = msgs.Range | msgs.RangeHumble


def time_msg(time_s: float) -> msgs.Time:
    """The stamp of ``time_s`` seconds, to the nearest nanosecond; ``nanosec`` is always in [0, 1e9), so a
    negative time has a negative ``sec`` and a positive ``nanosec`` (−0.25 s is −1 s + 0.75 s)."""
    stamp = values.stamp(time_s)
    return msgs.Time(sec=stamp.sec, nanosec=stamp.nanosec)


def seconds(stamp: msgs.Time) -> float:
    """Seconds of a stamp."""
    return stamp.sec + stamp.nanosec / NS_PER_S


def header(time_s: float, frame_id: str) -> msgs.Header:
    return msgs.Header(stamp=time_msg(time_s), frame_id=frame_id)


def quaternion_msg(yaw_rad: float) -> msgs.Quaternion:
    """The rotation by ``yaw_rad`` about +z (counter-clockwise seen from above)."""
    return _quaternion(values.quaternion(yaw_rad))


def yaw_rad(q: msgs.Quaternion) -> float:
    """The yaw of a rotation in (−π, π] (the first angle of its z-y'-x'' decomposition); the quaternion
    need not be normalised."""
    return quaternion_yaw(q.x, q.y, q.z, q.w)


def pose_msg(pose: Pose2D) -> msgs.Pose:
    return _pose(values.pose(pose))


def pose2d(pose: msgs.Pose) -> Pose2D:
    """The planar pose of a 3-D pose (its z and any roll or pitch dropped)."""
    return Pose2D(pose.position.x, pose.position.y, yaw_rad(pose.orientation))


def pose_stamped_msg(pose: Pose2D, *, time_s: float, frame_id: str = MAP_FRAME) -> msgs.PoseStamped:
    return msgs.PoseStamped(header=header(time_s, frame_id), pose=pose_msg(pose))


def pose_covariance_msg(covariance_xyyaw: np.ndarray) -> list[float]:
    """A 3×3 covariance over (x, y, yaw) (m², m·rad, rad²) as ROS's row-major 6×6 over (x, y, z, roll,
    pitch, yaw), the other rows and columns zero."""
    planar = _matrix(covariance_xyyaw, 3, "a pose covariance over x, y, yaw")
    full = np.zeros((6, 6))
    full[np.ix_([0, 1, 5], [0, 1, 5])] = planar
    return full.ravel().tolist()


def pose_covariance(covariance: Sequence[float]) -> np.ndarray:
    """The 3×3 (x, y, yaw) block of ROS's row-major 6×6 pose covariance."""
    full = np.asarray(covariance, dtype=float).reshape(6, 6)
    return full[np.ix_([0, 1, 5], [0, 1, 5])].copy()


def pose_with_covariance_stamped_msg(pose: Pose2D, covariance_xyyaw: np.ndarray, *, time_s: float,
                                     frame_id: str = MAP_FRAME) -> msgs.PoseWithCovarianceStamped:
    """A pose estimate (what AMCL publishes on ``amcl_pose``, RViz on ``initialpose``)."""
    return msgs.PoseWithCovarianceStamped(
        header=header(time_s, frame_id),
        pose=msgs.PoseWithCovariance(pose=pose_msg(pose), covariance=pose_covariance_msg(covariance_xyyaw)))


def pose2d_with_covariance(msg: msgs.PoseWithCovarianceStamped) -> tuple[Pose2D, np.ndarray]:
    """The planar pose of an estimate and its 3×3 (x, y, yaw) covariance."""
    return pose2d(msg.pose.pose), pose_covariance(msg.pose.covariance)


def twist_msg(v_mps: float, w_radps: float) -> msgs.Twist:
    """A planar velocity command: forward speed (m/s) and yaw rate (rad/s, counter-clockwise)."""
    return msgs.Twist(linear=msgs.Vector3(x=v_mps), angular=msgs.Vector3(z=w_radps))


def twist_stamped_msg(v_mps: float, w_radps: float, *, time_s: float,
                      frame_id: str = BASE_LINK_FRAME) -> msgs.TwistStamped:
    return msgs.TwistStamped(header=header(time_s, frame_id), twist=twist_msg(v_mps, w_radps))


def velocity(msg: msgs.Twist | msgs.TwistStamped) -> tuple[float, float]:
    """``(v_mps, w_radps)`` of a velocity command, stamped or not (other components dropped)."""
    twist = msg.twist if isinstance(msg, msgs.TwistStamped) else msg
    return twist.linear.x, twist.angular.z


def transform_stamped_msg(pose: Pose2D, *, parent_frame: str, child_frame: str,
                          time_s: float) -> msgs.TransformStamped:
    """The tf edge placing ``child_frame`` at ``pose`` in ``parent_frame`` (``map`` → ``odom``,
    ``odom`` → ``base_link``)."""
    return msgs.TransformStamped(
        header=header(time_s, parent_frame), child_frame_id=child_frame,
        transform=msgs.Transform(translation=msgs.Vector3(x=pose.x_m, y=pose.y_m, z=0.0),
                                 rotation=quaternion_msg(pose.yaw_rad)))


def transform_pose2d(msg: msgs.TransformStamped) -> Pose2D:
    """Where a tf edge puts its child frame in its parent, in the plane."""
    t = msg.transform
    return Pose2D(t.translation.x, t.translation.y, yaw_rad(t.rotation))


def odometry_msg(odometry: Odometry, *, frame_id: str = ODOM_FRAME, child_frame_id: str = BASE_LINK_FRAME,
                 pose_covariance_xyyaw: np.ndarray | None = None,
                 twist_covariance_vw: np.ndarray | None = None) -> msgs.Odometry:
    """Wheel odometry: the pose in ``frame_id``, the speeds in ``child_frame_id`` (the robot's frame, so
    the forward speed is ``linear.x``). Covariances left out are all zeros, which ROS reads as unknown;
    ``twist_covariance_vw`` is 2×2 over (forward speed, yaw rate)."""
    twist_covariance = np.zeros((6, 6))
    if twist_covariance_vw is not None:
        twist_covariance[np.ix_([0, 5], [0, 5])] = _matrix(twist_covariance_vw, 2, "a twist covariance over v, w")
    return msgs.Odometry(
        header=header(odometry.time_s, frame_id), child_frame_id=child_frame_id,
        pose=msgs.PoseWithCovariance(
            pose=pose_msg(Pose2D(odometry.x_m, odometry.y_m, odometry.yaw_rad)),
            covariance=pose_covariance_msg(np.zeros((3, 3)) if pose_covariance_xyyaw is None else pose_covariance_xyyaw)),
        twist=msgs.TwistWithCovariance(twist=twist_msg(odometry.v_mps, odometry.w_radps),
                                       covariance=twist_covariance.ravel().tolist()))


def odometry(msg: msgs.Odometry) -> Odometry:
    """bimnav's odometry of a ``nav_msgs/Odometry`` (its twist taken to be in the robot's frame, as REP 105
    has it with ``child_frame_id`` ``base_link``)."""
    pose = pose2d(msg.pose.pose)
    v, w = velocity(msg.twist.twist)
    return Odometry(seconds(msg.header.stamp), pose.x_m, pose.y_m, pose.yaw_rad, v, w)


def laser_scan_msg(scan: LaserScan, *, frame_id: str = BASE_LINK_FRAME,
                   scan_time_s: float = 0.0) -> msgs.LaserScan:
    """A lidar sweep; its beam angles must be evenly spaced (``angle_min`` and ``angle_increment`` are all
    that ROS keeps of them). Ranges with no return stay ``inf`` (REP 117)."""
    angles = values.scan_angles(scan.angles_rad)
    return msgs.LaserScan(
        header=header(scan.time_s, frame_id), angle_min=angles.angle_min, angle_max=angles.angle_max,
        angle_increment=angles.angle_increment, time_increment=0.0, scan_time=scan_time_s,
        range_min=scan.range_min_m, range_max=scan.range_max_m,
        ranges=np.asarray(scan.ranges_m, dtype=np.float32).tolist(), intensities=[])


def laser_scan(msg: msgs.LaserScan) -> LaserScan:
    """bimnav's sweep of a ``sensor_msgs/LaserScan``: beam i at ``angle_min + i * angle_increment``;
    readings outside [range_min, range_max] or NaN (REP 117's out-of-range and invalid values, and
    drivers that write 0 for no return) become ``inf``, bimnav's "no return"."""
    ranges = np.asarray(msg.ranges, dtype=float)
    with np.errstate(invalid="ignore"):
        valid = (ranges >= msg.range_min) & (ranges <= msg.range_max)
    angles = msg.angle_min + msg.angle_increment * np.arange(len(ranges), dtype=float)
    return LaserScan(seconds(msg.header.stamp), angles, np.where(valid, ranges, np.inf),
                            float(msg.range_min), float(msg.range_max))


def imu_msg(reading: ImuReading, *, frame_id: str = BASE_LINK_FRAME,
            yaw_rate_variance: float = 0.0) -> msgs.Imu:
    """A gyro-only IMU reading: the yaw rate as ``angular_velocity.z``; orientation and linear
    acceleration marked not measured (element 0 of their covariance −1, per sensor_msgs/Imu)."""
    return msgs.Imu(
        header=header(reading.time_s, frame_id),
        orientation=msgs.Quaternion(), orientation_covariance=[NOT_MEASURED] + [0.0] * 8,
        angular_velocity=msgs.Vector3(z=reading.yaw_rate_radps),
        angular_velocity_covariance=[0.0] * 8 + [yaw_rate_variance],
        linear_acceleration=msgs.Vector3(), linear_acceleration_covariance=[NOT_MEASURED] + [0.0] * 8)


def imu_reading(msg: msgs.Imu) -> ImuReading:
    """bimnav's reading of a ``sensor_msgs/Imu``: the yaw rate (``angular_velocity.z``, the IMU mounted
    level and aligned with the robot)."""
    if msg.angular_velocity_covariance[0] == NOT_MEASURED:
        raise ValueError(f"the IMU in {msg.header.frame_id!r} does not measure angular velocity")
    return ImuReading(seconds(msg.header.stamp), msg.angular_velocity.z)


def range_msg(uwb: UwbRange, *, msg_type: type[RangeMsg] = msgs.Range, variance_m2: float = 0.0,
              min_range_m: float = 0.0, max_range_m: float = 100.0) -> RangeMsg:
    """One UWB range as a ``sensor_msgs/Range``: the beacon's id in ``header.frame_id`` (the topic carries
    every beacon), ``radiation_type`` :data:`UWB_RADIATION_TYPE`, an omnidirectional field of view (2π).
    ``msg_type`` is :class:`~bimnav.ros2.msgs.Range` (Iron and later) or
    :class:`~bimnav.ros2.msgs.RangeHumble`, which has no ``variance``. The tag's position stays behind:
    no UWB driver knows it."""
    stamp, fov = header(uwb.time_s, uwb.beacon_id), 2.0 * math.pi
    if msg_type is msgs.RangeHumble:
        return msgs.RangeHumble(stamp, UWB_RADIATION_TYPE, fov, min_range_m, max_range_m, uwb.range_m)
    return msgs.Range(stamp, UWB_RADIATION_TYPE, fov, min_range_m, max_range_m, uwb.range_m, variance_m2)


def uwb_range(msg: RangeMsg, *, tag_m: tuple[float, float, float]) -> UwbRange:
    """bimnav's UWB range of a ``sensor_msgs/Range`` from beacon ``header.frame_id``; the wire has no tag
    position, so the caller gives where it believes the tag was (``tag_m``, world metres)."""
    return UwbRange(seconds(msg.header.stamp), msg.header.frame_id, msg.range, *tag_m)


def occupancy_grid_msg(frame: GridFrame, occupied: np.ndarray, unknown: np.ndarray | None = None, *,
                       time_s: float = 0.0, frame_id: str = MAP_FRAME) -> msgs.OccupancyGrid:
    """A map as ``nav_msgs/OccupancyGrid``: 100 occupied, −1 unknown (occupied wins), 0 free, row-major
    from cell (0, 0) at ``origin`` (the outer corner of the lowest-x, lowest-y cell), as bimnav's grid
    rows already run (row 0 at the lowest y; a map image flips them). The conventions of Nav2's map
    files written by bimnav, without the image."""
    cells = values.map_cells(frame, occupied, unknown)
    info = values.map_info(frame)
    stamp = time_msg(time_s)
    return msgs.OccupancyGrid(
        header=msgs.Header(stamp=stamp, frame_id=frame_id),
        info=msgs.MapMetaData(map_load_time=stamp, resolution=info.resolution, width=info.width, height=info.height,
                              origin=_pose(info.origin)),
        data=cells.ravel().tolist())


def occupancy_grid(msg: msgs.OccupancyGrid) -> tuple[GridFrame, np.ndarray, np.ndarray]:
    """``(frame, occupied, unknown)`` of a map (occupied: above :data:`OCCUPIED_ABOVE_PERCENT`); a map whose
    origin is rotated is refused, bimnav's grids are axis-aligned."""
    info = msg.info
    origin = pose2d(info.origin)
    if abs(origin.yaw_rad) > 1e-9:
        raise ValueError(f"the map's origin is rotated by {origin.yaw_rad:.6f} rad; bimnav reads axis-aligned maps only")
    if len(msg.data) != info.width * info.height:
        raise ValueError(f"a {info.width}×{info.height} map needs {info.width * info.height} cells, got {len(msg.data)}")
    frame = GridFrame(origin.x_m, origin.y_m, float(info.resolution), int(info.height), int(info.width))
    cells = np.asarray(msg.data, dtype=np.int8).reshape(frame.shape)
    return frame, cells > OCCUPIED_ABOVE_PERCENT, cells == UNKNOWN


def building_markers_msg(groups: Sequence[TriangleGroup], *, time_s: float,
                         frame_id: str = MAP_FRAME) -> msgs.MarkerArray:
    """The building for RViz: a ``DELETEALL`` marker (what an earlier building drew goes), then a
    ``TRIANGLE_LIST`` marker per storey and IFC class (:func:`bimnav.rosmsg.building_meshes.triangle_groups`),
    its namespace the group's key (``STOREY/CLASS``, so that RViz lists each to show or hide), in ``frame_id``
    at the identity pose, scale 1, lasting forever."""
    header = msgs.Header(stamp=time_msg(time_s), frame_id=frame_id)
    markers = [msgs.Marker(header=header, action=msgs.visualization_msgs.DELETEALL)]
    for group in groups:
        r, g, b, a = group.rgba
        markers.append(msgs.Marker(
            header=header, ns=group.key, id=0, type=msgs.visualization_msgs.TRIANGLE_LIST,
            action=msgs.visualization_msgs.ADD, scale=msgs.Vector3(1.0, 1.0, 1.0),
            color=msgs.ColorRGBA(r, g, b, a), points=[msgs.Point(*p) for p in group.points.tolist()]))
    return msgs.MarkerArray(markers=markers)


def path_msg(points: np.ndarray, *, time_s: float, frame_id: str = MAP_FRAME) -> msgs.Path:
    """A path through N×2 world points; each pose faces the next point (the last one keeps the heading
    of the last leg), as Nav2's planners orient theirs."""
    stamp = header(time_s, frame_id)
    return msgs.Path(header=stamp, poses=[msgs.PoseStamped(header=stamp, pose=_pose(pose))
                                          for pose in values.path_poses(points)])


def path_points(msg: msgs.Path) -> np.ndarray:
    """The N×2 world points of a path."""
    return np.array([(p.pose.position.x, p.pose.position.y) for p in msg.poses], dtype=float).reshape(-1, 2)


def clock_msg(time_s: float) -> msgs.Clock:
    return msgs.Clock(clock=time_msg(time_s))


def _matrix(entries: np.ndarray, n: int, what: str) -> np.ndarray:
    matrix = np.asarray(entries, dtype=float)
    if matrix.shape != (n, n):
        raise ValueError(f"{what} must be {n}×{n}, got shape {matrix.shape}")
    return matrix


def _quaternion(q: values.Quaternion) -> msgs.Quaternion:
    return msgs.Quaternion(x=q.x, y=q.y, z=q.z, w=q.w)


def _pose(pose: values.Pose) -> msgs.Pose:
    p = pose.position
    return msgs.Pose(position=msgs.Point(x=p.x, y=p.y, z=p.z), orientation=_quaternion(pose.orientation))
