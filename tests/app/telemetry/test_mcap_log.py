"""The mission log read back with the ``mcap`` reader and Foxglove's ROS 2 decoder (``mcap_ros2``): its
schemas parse, with rosbags, to ROS 2's own definitions; its messages hold the values written (stamps to
the nearest nanosecond by exact arithmetic, headings by the rotation of x, cells written by hand)."""

from __future__ import annotations

import math
from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bimnav.app.telemetry.mcap_log import MissionLog
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import GridFrame, OccupancyGrid

JAZZY = get_typestore(Stores.ROS2_JAZZY)
TOPIC_TYPES = {"/robot/pose": "geometry_msgs/PoseStamped", "/plan": "nav_msgs/Path",
               "/scan": "sensor_msgs/LaserScan", "/map": "nav_msgs/OccupancyGrid"}


def read(path):
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {s.name: (s.encoding, s.data.decode()) for s in summary.schemas.values()}
        channels = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        messages = [(c.topic, m.log_time, decoded) for _, c, m, decoded in reader.iter_decoded_messages()]
    return schemas, channels, messages


def grid_of(rng: np.random.Generator) -> OccupancyGrid:
    rows, cols = 3, 4
    occupied, unknown = rng.random((rows, cols)) < 0.3, rng.random((rows, cols)) < 0.3
    none = np.zeros((rows, cols), bool)
    return OccupancyGrid(GridFrame(-1.5, 2.25, 0.05, rows, cols), None, occupied, unknown, none, none,
                         np.ones((rows, cols)))


def assert_stamp(stamp, time_s: float) -> None:
    assert 0 <= stamp.nanosec < 10**9
    assert abs(stamp.sec * 10**9 + stamp.nanosec - Fraction(time_s) * 10**9) <= Fraction(1, 2) + 1


def yaw_of(q) -> float:
    assert (q.x, q.y) == (0.0, 0.0) and math.isclose(q.z**2 + q.w**2, 1.0)
    return math.atan2(2 * q.w * q.z, q.w**2 - q.z**2)  # where the rotation takes +x


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_log_reads_back_with_the_schemas_of_ros2_and_the_values_written(tmp_path, seed):
    rng = np.random.default_rng(seed)
    times = sorted(rng.uniform(0, 5e4, 5).tolist() + [2.9999999999999996])
    poses = [Pose2D(*rng.uniform(-9, 9, 2), float(rng.uniform(-3, 3))) for _ in times]
    angles = np.linspace(-math.pi, math.pi, 90, endpoint=False)
    ranges = rng.uniform(0.1, 12.0, 90).astype(np.float32)
    points = rng.uniform(-5, 5, (4, 2))
    grid = grid_of(rng)
    with MissionLog(tmp_path / "run.mcap") as log:
        for t, pose in zip(times, poses):
            log.pose(t, pose)
            log.scan(LaserScan(t, angles, ranges, 0.05, 12.0))
        log.path(1.0, points)
        log.occupancy(2.0, grid)
    schemas, channels, messages = read(tmp_path / "run.mcap")

    assert channels == TOPIC_TYPES
    for name, (encoding, text) in schemas.items():
        full = name.replace("/", "/msg/")
        assert encoding == "ros2msg"
        for type_name, definition in get_types_from_msg(text, full).items():
            assert definition == JAZZY.fielddefs[type_name], type_name

    by_topic = {topic: [(t, m) for tp, t, m in messages if tp == topic] for topic in TOPIC_TYPES}
    for (log_ns, msg), t, pose in zip(by_topic["/robot/pose"], times, poses):
        assert log_ns == int(t * 1e9) and msg.header.frame_id == "map"
        assert_stamp(msg.header.stamp, t)
        assert (msg.pose.position.x, msg.pose.position.y, msg.pose.position.z) == (pose.x_m, pose.y_m, 0.0)
        assert math.remainder(yaw_of(msg.pose.orientation) - pose.yaw_rad, math.tau) == pytest.approx(0, abs=1e-12)
    for (_, scan), t in zip(by_topic["/scan"], times):
        assert scan.header.frame_id == "base_link" and scan.scan_time == pytest.approx(0.1)
        assert_stamp(scan.header.stamp, t)
        assert (scan.angle_min, scan.angle_max) == pytest.approx((-math.pi, angles[-1]), abs=1e-6)
        assert scan.angle_increment == pytest.approx(2 * math.pi / 90, rel=1e-6)
        assert np.array_equal(np.asarray(scan.ranges, np.float32), ranges) and list(scan.intensities) == []
    ((_, path),) = by_topic["/plan"]
    assert [(p.pose.position.x, p.pose.position.y) for p in path.poses] == [tuple(p) for p in points.tolist()]
    assert all(p.pose.orientation.w == 1.0 for p in path.poses)  # the log's plan keeps yaw 0
    ((_, grid_msg),) = by_topic["/map"]
    expected = [[100 if o else -1 if u else 0 for o, u in zip(ro, ru)] for ro, ru in zip(grid.occupied, grid.unknown)]
    assert list(grid_msg.data) == [c for row in expected for c in row]
    info = grid_msg.info
    assert (info.width, info.height, info.origin.position.x, info.origin.position.y) == (4, 3, -1.5, 2.25)
    assert info.resolution == pytest.approx(0.05) and info.map_load_time.sec == 2


def test_a_time_just_below_a_whole_second_is_stamped_at_that_second(tmp_path):
    with MissionLog(tmp_path / "edge.mcap") as log:
        log.pose(2.9999999999999996, Pose2D(0.0, 0.0, 0.0))
    (_, _, msg), = read(tmp_path / "edge.mcap")[2]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (3, 0)


def test_the_recorder_logs_the_pose_each_tick_and_each_plan_and_scan_once(tmp_path):
    scan = LaserScan(0.5, np.array([0.0, 0.5]), np.array([1.0, 2.0]), 0.05, 12.0)
    path = SimpleNamespace(points=np.array([[0.0, 0.0], [1.0, 1.0]]))
    ticks = [(0.1, None, None), (0.2, path, scan), (0.3, path, scan), (0.4, SimpleNamespace(points=path.points), scan)]
    with MissionLog(tmp_path / "ticks.mcap") as log:
        record = log.recorder()
        for t, plan, last_scan in ticks:
            record(SimpleNamespace(robot=SimpleNamespace(time_s=t), poses=SimpleNamespace(pose=lambda t=t: Pose2D(t, 0, 0)),
                                   path=plan, last_scan=last_scan))
    topics = [topic for topic, _, _ in read(tmp_path / "ticks.mcap")[2]]
    assert topics.count("/robot/pose") == 4 and topics.count("/plan") == 2 and topics.count("/scan") == 1
