"""Conversions between bimnav's values and ROS 2 messages, against oracles that could disagree with them:
scipy's rotations, the Nav2 map files bimnav.app writes for the same grid, exact fractions for stamps."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bimnav.app.exports.nav2_map import write_map
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import ImuReading, LaserScan, Odometry, UwbRange
from bimnav.grid.frame import GridFrame
from bimnav.ros2 import convert, msgs

RNG = np.random.default_rng(18)


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.0, math.pi, -math.pi / 2, 3.0, 7.0])
def test_a_yaw_becomes_the_quaternion_scipy_makes(yaw):
    q = convert.quaternion_msg(yaw)
    expected = Rotation.from_euler("z", yaw).as_quat()  # x, y, z, w: ROS's order
    ours = np.array([q.x, q.y, q.z, q.w])
    assert np.allclose(ours, expected, atol=1e-12) or np.allclose(ours, -expected, atol=1e-12)


def test_the_yaw_of_any_rotation_is_scipys_first_zyx_angle():
    for _ in range(200):
        yaw, pitch, roll = RNG.uniform(-math.pi, math.pi), RNG.uniform(-1.4, 1.4), RNG.uniform(-math.pi, math.pi)
        x, y, z, w = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_quat() * RNG.uniform(0.5, 2.0)  # not unit
        expected = Rotation.from_quat([x, y, z, w]).as_euler("ZYX")[0]
        assert convert.yaw_rad(msgs.Quaternion(x=x, y=y, z=z, w=w)) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(("time_s", "sec", "nanosec"), [
    (0.0, 0, 0), (1.5, 1, 500_000_000), (-0.25, -1, 750_000_000), (-2.0, -2, 0), (1e-9, 0, 1),
    (0.9999999999, 1, 0), (-1e-10, 0, 0), (12.000000001, 12, 1), (-12.000000001, -13, 999_999_999),
])
def test_stamps_round_to_the_nearest_nanosecond_with_nanosec_in_0_1e9(time_s, sec, nanosec):
    stamp = convert.time_msg(time_s)
    assert (stamp.sec, stamp.nanosec) == (sec, nanosec)


def test_stamps_are_exact_to_half_a_nanosecond_of_the_float_they_came_from():
    for time_s in np.concatenate([RNG.uniform(-1e4, 1e4, 300), RNG.uniform(-1.0, 1.0, 300)]):
        stamp = convert.time_msg(float(time_s))
        assert 0 <= stamp.nanosec < 1_000_000_000
        exact = Fraction(float(time_s)) * 10**9  # what the float holds, in ns, exactly
        assert abs(Fraction(stamp.sec * 10**9 + stamp.nanosec) - exact) <= Fraction(1, 2) + abs(exact) * Fraction(1, 2**52)
        assert convert.seconds(stamp) == pytest.approx(float(time_s), abs=1e-9)


@pytest.mark.parametrize("bad", [math.nan, math.inf, 2.0**31, -(2.0**31) - 1])
def test_a_time_no_stamp_holds_is_refused(bad):
    with pytest.raises(ValueError, match="stamp"):
        convert.time_msg(bad)


def test_a_planar_covariance_lands_on_x_y_and_yaw_of_the_6x6():
    planar = np.array([[1.0, 0.1, 0.2], [0.1, 2.0, 0.3], [0.2, 0.3, 3.0]])
    full = convert.pose_covariance_msg(planar)
    # row-major 6×6 over x, y, z, roll, pitch, yaw: (x,x)=0, (x,y)=1, (x,yaw)=5, (y,y)=7, (y,yaw)=11, (yaw,x)=30, (yaw,yaw)=35
    assert [full[i] for i in (0, 1, 5, 6, 7, 11, 30, 31, 35)] == [1.0, 0.1, 0.2, 0.1, 2.0, 0.3, 0.2, 0.3, 3.0]
    assert sum(v != 0.0 for v in full) == 9
    assert np.array_equal(convert.pose_covariance(full), planar)
    with pytest.raises(ValueError, match="3×3"):
        convert.pose_covariance_msg(np.eye(2))


def test_a_pose_estimate_survives_the_round_trip():
    pose, covariance = Pose2D(3.5, -1.25, 2.5), np.diag([0.25, 0.25, 0.07])
    msg = convert.pose_with_covariance_stamped_msg(pose, covariance, time_s=4.5)
    assert msg.header.frame_id == "map" and (msg.header.stamp.sec, msg.header.stamp.nanosec) == (4, 500_000_000)
    back, back_covariance = convert.pose2d_with_covariance(msg)
    assert (back.x_m, back.y_m) == (3.5, -1.25) and back.yaw_rad == pytest.approx(2.5, abs=1e-12)
    assert np.array_equal(back_covariance, covariance)


def test_odometry_round_trip_keeps_pose_speeds_and_time():
    odometry = Odometry(time_s=12.25, x_m=1.0, y_m=-2.0, yaw_rad=-3.0, v_mps=0.4, w_radps=-0.2)
    msg = convert.odometry_msg(odometry, twist_covariance_vw=np.diag([0.01, 0.02]))
    assert (msg.header.frame_id, msg.child_frame_id) == ("odom", "base_link")
    assert msg.twist.covariance[0] == 0.01 and msg.twist.covariance[35] == 0.02
    back = convert.odometry(msg)
    assert back.time_s == 12.25 and (back.x_m, back.y_m, back.v_mps, back.w_radps) == (1.0, -2.0, 0.4, -0.2)
    assert back.yaw_rad == pytest.approx(-3.0, abs=1e-12)


def test_velocity_commands_stamped_or_not():
    assert convert.velocity(convert.twist_msg(0.3, -0.5)) == (0.3, -0.5)
    stamped = convert.twist_stamped_msg(0.3, -0.5, time_s=1.0)
    assert stamped.header.frame_id == "base_link" and convert.velocity(stamped) == (0.3, -0.5)


def test_a_transform_places_the_child_frame():
    msg = convert.transform_stamped_msg(Pose2D(1.0, 2.0, 0.5), parent_frame="map", child_frame="odom", time_s=3.0)
    assert (msg.header.frame_id, msg.child_frame_id) == ("map", "odom")
    back = convert.transform_pose2d(msg)
    assert (back.x_m, back.y_m) == (1.0, 2.0) and back.yaw_rad == pytest.approx(0.5, abs=1e-12)


def test_a_scan_keeps_its_evenly_spaced_beams_and_its_inf():
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    ranges = np.where(np.arange(360) % 7 == 0, np.inf, np.linspace(0.2, 9.0, 360))
    msg = convert.laser_scan_msg(LaserScan(2.0, angles, ranges, 0.1, 10.0))
    assert msg.angle_min == pytest.approx(-math.pi) and msg.angle_increment == pytest.approx(2 * math.pi / 360)
    assert msg.angle_max == pytest.approx(angles[-1]) and len(msg.ranges) == 360
    back = convert.laser_scan(msgs.LaserScan.deserialize(msg.serialize()))  # through float32, as on the wire
    assert np.allclose(back.angles_rad, angles, atol=1e-5)
    assert np.array_equal(np.isinf(back.ranges_m), np.isinf(ranges))
    assert np.allclose(back.ranges_m[~np.isinf(ranges)], ranges[~np.isinf(ranges)], rtol=1e-6)


def test_a_scan_with_uneven_beams_is_refused():
    with pytest.raises(ValueError, match="evenly spaced"):
        convert.laser_scan_msg(LaserScan(0.0, np.array([0.0, 0.1, 0.3]), np.ones(3), 0.1, 10.0))


def test_readings_rep_117_calls_invalid_or_out_of_range_become_no_return():
    msg = msgs.LaserScan(range_min=0.1, range_max=10.0, angle_min=0.0, angle_increment=0.5,
                         ranges=[0.05, 5.0, 12.0, math.nan, -math.inf, math.inf, 0.0, 10.0])
    assert convert.laser_scan(msg).ranges_m.tolist() == [math.inf, 5.0, math.inf, math.inf, math.inf, math.inf,
                                                         math.inf, 10.0]


def test_an_imu_reading_is_a_yaw_rate_with_orientation_and_acceleration_not_measured():
    msg = convert.imu_msg(ImuReading(1.5, -0.3), yaw_rate_variance=1e-4)
    assert msg.angular_velocity.z == -0.3 and msg.angular_velocity_covariance[8] == 1e-4
    assert msg.orientation_covariance[0] == -1.0 and msg.linear_acceleration_covariance[0] == -1.0
    assert convert.imu_reading(msg) == ImuReading(1.5, -0.3)
    blind = msgs.Imu(angular_velocity_covariance=[-1.0] + [0.0] * 8)
    with pytest.raises(ValueError, match="does not measure angular velocity"):
        convert.imu_reading(blind)


def test_a_uwb_range_names_its_beacon_in_the_frame_id():
    uwb = UwbRange(7.25, "B3", 6.5, 1.0, 2.0, 0.3)
    msg = convert.range_msg(uwb, variance_m2=0.01)
    assert isinstance(msg, msgs.Range) and msg.header.frame_id == "B3" and msg.range == 6.5
    assert msg.radiation_type == convert.UWB_RADIATION_TYPE and msg.field_of_view == pytest.approx(2 * math.pi)
    assert convert.uwb_range(msg, tag_m=(1.0, 2.0, 0.3)) == uwb
    humble = convert.range_msg(uwb, msg_type=msgs.RangeHumble)
    assert isinstance(humble, msgs.RangeHumble) and not hasattr(humble, "variance")
    assert msgs.Distro("humble").range_type is msgs.RangeHumble and msgs.Distro.JAZZY.range_type is msgs.Range


def read_pgm(path) -> np.ndarray:
    data = path.read_bytes()
    magic, _comment, size, maxval, rest = data.split(b"\n", 4)
    assert magic == b"P5" and maxval == b"255"
    cols, rows = map(int, size.split())
    return np.frombuffer(rest, dtype=np.uint8).reshape(rows, cols)


def test_a_map_message_says_what_the_nav2_map_files_say(tmp_path):
    frame = GridFrame(origin_x_m=-3.25, origin_y_m=1.5, resolution_m=0.05, rows=17, cols=23)
    occupied = RNG.random(frame.shape) < 0.3
    unknown = RNG.random(frame.shape) < 0.3  # some cells both: occupied wins in both writers
    yaml_path = write_map(tmp_path, "map", frame, occupied, unknown)
    msg = convert.occupancy_grid_msg(frame, occupied, unknown, time_s=5.0)

    pixels = read_pgm(tmp_path / "map.pgm")
    # map_server's reading of a trinary image: black (0) occupied, 205 unknown, 254 free; image row 0 is
    # the top of the map, message row 0 its bottom
    expected = np.select([pixels == 0, pixels == 205, pixels == 254], [100, -1, 0], 99)[::-1]
    assert (msg.info.width, msg.info.height) == (pixels.shape[1], pixels.shape[0])
    assert np.array_equal(np.array(msg.data).reshape(msg.info.height, msg.info.width), expected)
    yaml = dict(line.split(": ", 1) for line in yaml_path.read_text().splitlines())
    origin = [float(v) for v in yaml["origin"].strip("[]").split(",")]
    assert (msg.info.origin.position.x, msg.info.origin.position.y) == pytest.approx(origin[:2], abs=1e-6)
    assert convert.yaw_rad(msg.info.origin.orientation) == origin[2]
    assert np.float32(msg.info.resolution) == np.float32(float(yaml["resolution"]))
    assert msg.header.frame_id == "map" and msg.info.map_load_time == msg.header.stamp


def test_a_map_reads_back_into_the_same_grid():
    frame = GridFrame(origin_x_m=2.0, origin_y_m=-1.0, resolution_m=0.25, rows=4, cols=5)
    occupied, unknown = RNG.random(frame.shape) < 0.4, RNG.random(frame.shape) < 0.2
    msg = msgs.OccupancyGrid.deserialize(convert.occupancy_grid_msg(frame, occupied, unknown).serialize())
    back_frame, back_occupied, back_unknown = convert.occupancy_grid(msg)
    assert back_frame == frame
    assert np.array_equal(back_occupied, occupied) and np.array_equal(back_unknown, unknown & ~occupied)


def test_a_rotated_or_mis_sized_map_is_refused():
    rotated = msgs.OccupancyGrid(info=msgs.MapMetaData(width=1, height=1, origin=convert.pose_msg(Pose2D(0, 0, 0.1))),
                                 data=[0])
    with pytest.raises(ValueError, match="rotated"):
        convert.occupancy_grid(rotated)
    with pytest.raises(ValueError, match="needs 6 cells"):
        convert.occupancy_grid(msgs.OccupancyGrid(info=msgs.MapMetaData(width=3, height=2), data=[0]))
    with pytest.raises(ValueError, match="the grid is"):
        convert.occupancy_grid_msg(GridFrame(0, 0, 1, 2, 2), np.zeros((3, 3), bool))


def test_a_path_faces_along_its_legs():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [-1.0, 2.0]])
    msg = convert.path_msg(points, time_s=3.0)
    yaws = [convert.yaw_rad(p.pose.orientation) for p in msg.poses]
    assert yaws == pytest.approx([0.0, math.atan2(2.0, 0.0), math.pi, math.pi])
    assert np.array_equal(convert.path_points(msg), points)
    assert all(p.header.frame_id == "map" for p in msg.poses)
    assert convert.path_points(convert.path_msg(np.zeros((0, 2)), time_s=0.0)).shape == (0, 2)
    assert len(convert.path_msg(np.array([[1.0, 1.0]]), time_s=0.0).poses) == 1


def test_the_clock_carries_the_time():
    assert convert.clock_msg(2.5).clock == msgs.Time(sec=2, nanosec=500_000_000)
