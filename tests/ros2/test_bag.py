"""A DDS session recorded to MCAP reads back, with two independent readers, as the messages that were sent.

The other process (this file run as a script: ``python test_bag.py DOMAIN_ID``) publishes a latched map
first, then, once told, a few odometry, scan and tf messages. This process records them with
:class:`bimnav.ros2.bag.Recorder` and reads the file back with ``rosbags`` (AnyReader, which builds its
types from the file's own message definitions and, for a bag directory, checks them against the RIHS01
hashes of metadata.yaml) and with ``mcap_ros2.reader`` (Foxglove's decoder); both must give the values
sent. The message definitions themselves are checked against rosbags' copies of the ``.msg`` files in
tests/ros2/msgs/test_describe.py.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import time
import typing
from pathlib import Path

import numpy as np
import pytest
from cyclonedds.idl import IdlStruct
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as Rosbag2Reader

from bimnav.ros2 import msgs, qos
from bimnav.ros2.bag import Recorder
from bimnav.ros2.msgs import ros_type_name, type_hash
from bimnav.ros2.msgs.describe import message_definition
from bimnav.ros2.node import Node

pytestmark = pytest.mark.serial  # real time over DDS

DEADLINE_S = 30.0


def _stamp(sec: int, nanosec: int) -> dict:
    return {"sec": sec, "nanosec": nanosec}


def _odometry(i: int) -> dict:
    return {"header": {"stamp": _stamp(1_700_000_000 + i, 250_000_000), "frame_id": "odom"},
            "child_frame_id": "base_link",
            "pose": {"pose": {"position": {"x": 1.5 + i, "y": -2.25, "z": 0.0},
                              "orientation": {"x": 0.0, "y": 0.0, "z": 0.6, "w": 0.8}},
                     "covariance": [float(k) / 8 for k in range(36)]},
            "twist": {"twist": {"linear": {"x": 0.5 * i, "y": 0.0, "z": 0.0},
                                "angular": {"x": 0.0, "y": 0.0, "z": -0.75}},
                      "covariance": [0.0] * 35 + [float(i)]}}


def _scan(i: int) -> dict:
    # float32 fields hold values a float32 keeps exactly, so that equality is exact
    return {"header": {"stamp": _stamp(1_700_000_100 + i, 5), "frame_id": "base_link"},
            "angle_min": -3.140625, "angle_max": 3.140625, "angle_increment": 0.015625, "time_increment": 0.0,
            "scan_time": 0.125, "range_min": 0.0625, "range_max": 30.0,
            "ranges": [0.25 * (k % 40) + i for k in range(360)], "intensities": [] if i % 2 else [1.0, 2.5]}


def _tf(i: int) -> dict:
    edge = {"header": {"stamp": _stamp(1_700_000_200 + i, 0), "frame_id": "odom"}, "child_frame_id": "base_link",
            "transform": {"translation": {"x": float(i), "y": 0.5, "z": 0.0},
                          "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}
    return {"transforms": [edge, {**edge, "child_frame_id": "laser"}] if i % 2 else [edge]}


MAP = {"header": {"stamp": _stamp(1_699_999_999, 1), "frame_id": "map"},
       "info": {"map_load_time": _stamp(1_699_999_999, 0), "resolution": 0.0625, "width": 4, "height": 3,
                "origin": {"position": {"x": -1.25, "y": -0.75, "z": 0.0},
                           "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}},
       "data": [0, 100, -1, 0, 0, 100, 100, 0, -1, -1, 0, 50]}
# topic: (type, QoS of both ends, the messages in the order sent)
STREAMS: dict[str, tuple[type[IdlStruct], qos.QosProfile, list[dict]]] = {
    "/t/map": (msgs.OccupancyGrid, qos.LATCHED, [MAP]),
    "/t/odom": (msgs.Odometry, qos.DEFAULT, [_odometry(i) for i in range(4)]),
    "/t/scan": (msgs.LaserScan, qos.SENSOR_DATA, [_scan(i) for i in range(3)]),
    "/tf": (msgs.TFMessage, qos.TF, [_tf(i) for i in range(3)]),
}


def build(cls: type, value: typing.Any) -> typing.Any:
    """A bimnav message of class ``cls`` from plain data."""
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        return value
    hints = typing.get_type_hints(cls, include_extras=True)
    fields = {}
    for name, item in value.items():
        hint = hints[name]
        marker = typing.get_args(hint)[1] if typing.get_origin(hint) is typing.Annotated else None
        subtype = getattr(marker, "subtype", None)
        if isinstance(item, list) and dataclasses.is_dataclass(subtype):
            fields[name] = [build(subtype, x) for x in item]
        else:
            fields[name] = build(hint, item)
    return cls(**fields)


def plain(obj: typing.Any, like: typing.Any) -> typing.Any:
    """``obj`` (a decoded message of any reader) as plain data shaped like ``like``."""
    if isinstance(like, dict):
        return {key: plain(getattr(obj, key), value) for key, value in like.items()}
    if isinstance(like, list):
        items = list(obj)
        return [plain(o, like[k] if k < len(like) else None) for k, o in enumerate(items)]
    return obj.item() if isinstance(obj, np.generic) else obj


# --- the other process ---------------------------------------------------------------------------------

def publish(domain: int) -> None:
    with Node("bag_source", domain_id=domain) as node:
        publishers = {topic: node.publisher(topic, cls, profile) for topic, (cls, profile, _) in STREAMS.items()}
        publishers["/t/map"].publish(build(msgs.OccupancyGrid, MAP))
        print("latched", flush=True)
        if sys.stdin.readline().strip() != "go":
            return
        for publisher in publishers.values():
            assert publisher.wait_for_subscriptions(1, timeout_s=DEADLINE_S), publisher.topic
        for topic, (cls, _, values) in STREAMS.items():
            if topic != "/t/map":
                for value in values:  # fewer than any reader's history depth: none is pushed out
                    publishers[topic].publish(build(cls, value))
        print("sent", flush=True)
        sys.stdin.read()


if __name__ == "__main__":
    publish(int(sys.argv[1]))


# --- the tests -----------------------------------------------------------------------------------------

@pytest.fixture
def domain() -> int:
    from ros2_domains import fresh_domain

    return fresh_domain()


def _line(process: subprocess.Popen[str]) -> str:
    line = process.stdout.readline().strip()
    assert line, process.stderr.read() if process.poll() is not None else "the peer said nothing"
    return line


def record_session(domain: int, path: Path) -> tuple[Recorder, int, int]:
    """Run the peer and record its session to ``path``; the recorder (closed) and the wall-clock ns
    before and after."""
    source = subprocess.Popen([sys.executable, __file__, str(domain)], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _line(source) == "latched"  # the map is out before the recorder exists
        before = time.time_ns()
        with Node("bag_recorder", domain_id=domain) as node:
            recorder = Recorder(node, [(topic, cls, profile) for topic, (cls, profile, _) in STREAMS.items()], path)
            with recorder:
                assert recorder.wait_for_publishers(1, timeout_s=DEADLINE_S), "the peer's writers never matched"
                source.stdin.write("go\n")
                source.stdin.flush()
                assert _line(source) == "sent"
                expected = {topic: len(values) for topic, (_, _, values) in STREAMS.items()}
                assert recorder.wait_for_counts(expected, timeout_s=DEADLINE_S), recorder.message_counts
        after = time.time_ns()
    finally:
        source.stdin.close()
        source.wait(timeout=DEADLINE_S)
    assert recorder.message_counts == expected
    return recorder, before, after


@pytest.mark.parametrize("layout", ["file", "directory"])
def test_a_recorded_session_reads_back_with_rosbags_and_mcap_ros2(domain, tmp_path, layout):
    target = tmp_path / ("session.mcap" if layout == "file" else "session")
    recorder, before, after = record_session(domain, target)
    mcap_file = recorder.mcap_path
    assert mcap_file == (target if layout == "file" else target / "session_0.mcap")

    # the MCAP records, as rosbag2 writes them
    with open(mcap_file, "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        raw = [(channel.topic, message) for _, channel, message in reader.iter_messages(log_time_order=False)]
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == "ros2"
    channels = {c.topic: c for c in summary.channels.values()}
    assert set(channels) == set(STREAMS)
    for topic, (cls, _, _) in STREAMS.items():
        channel, schema = channels[topic], summary.schemas[channels[topic].schema_id]
        assert (channel.message_encoding, schema.encoding, schema.name) == ("cdr", "ros2msg", ros_type_name(cls))
        assert schema.data.decode() == message_definition(cls)
        assert channel.metadata["topic_type_hash"] == type_hash(cls)
    assert metadata == {"rosbag2": {"ROS_DISTRO": "jazzy"}}
    for topic, message in raw:
        assert before <= message.log_time <= after
        values = STREAMS[topic][2]
        if topic == "/tf":  # no header: the writer's source timestamp
            assert before - 10**9 <= message.publish_time <= message.log_time
        else:
            stamps = [v["header"]["stamp"]["sec"] * 10**9 + v["header"]["stamp"]["nanosec"] for v in values]
            assert message.publish_time in stamps
        assert message.data[:4] == b"\x00\x01\x00\x00"  # CDR little endian, as sent

    # mcap_ros2's decoder, from the schemas in the file
    decoded: dict[str, list] = {topic: [] for topic in STREAMS}
    for message in read_ros2_messages(mcap_file):
        decoded[message.channel.topic].append(message.ros_msg)
    for topic, (_, _, values) in STREAMS.items():
        assert [plain(m, v) for m, v in zip(decoded[topic], values)] == values, topic
        assert len(decoded[topic]) == len(values)

    # rosbags: the file or the rosbag2 directory (metadata.yaml, hashes checked against the definitions)
    bag = target if layout == "directory" else mcap_file
    got: dict[str, list] = {topic: [] for topic in STREAMS}
    with AnyReader([bag]) as any_reader:
        for connection, _, data in any_reader.messages():
            message = any_reader.deserialize(data, connection.msgtype)
            got[connection.topic].append(message)
            # rosbags writes the bytes it read back unchanged: they are plain ROS 2 CDR
            assert any_reader.typestore.serialize_cdr(message, connection.msgtype) == data
    for topic, (_, _, values) in STREAMS.items():
        assert [plain(m, v) for m, v in zip(got[topic], values)] == values, topic
        assert len(got[topic]) == len(values)

    with Rosbag2Reader(bag) as bag_reader:
        offered = {c.topic: c.ext.offered_qos_profiles for c in bag_reader.connections}
        counts = {c.topic: c.msgcount for c in bag_reader.connections}
        digests = {c.topic: c.digest for c in bag_reader.connections}
    assert {t: [(q.reliability.name, q.durability.name) for q in o] for t, o in offered.items()} == {
        "/t/map": [("RELIABLE", "TRANSIENT_LOCAL")], "/t/odom": [("RELIABLE", "VOLATILE")],
        "/t/scan": [("BEST_EFFORT", "VOLATILE")], "/tf": [("RELIABLE", "VOLATILE")]}
    if layout == "directory":
        assert counts == {topic: len(values) for topic, (_, _, values) in STREAMS.items()}
        assert digests == {topic: type_hash(cls) for topic, (cls, _, _) in STREAMS.items()}


def test_a_recorder_refuses_an_existing_bag_directory(tmp_path, domain):
    (tmp_path / "bag").mkdir()
    with Node("bag_refuser", domain_id=domain, discovery_info=False) as node, pytest.raises(FileExistsError):
        Recorder(node, [("/x", msgs.Twist, qos.DEFAULT)], tmp_path / "bag")
