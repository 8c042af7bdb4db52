"""The twin as a ROS 2 robot, on a node that records what it is given (no DDS): the topics, types and QoS
of the topic table, odometry from the identity where the robot started (checked by composing the
simulator's own poses by hand), commands obeyed until the base's watchdog stops it (a clock of the
test's own), stamps on the clock offset."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.navigation import Site
from bimnav.ros2 import convert
from bimnav.ros2 import twin as twin_module
from bimnav.ros2.msgs import Distro
from bimnav.ros2.msgs.describe import message_type
from bimnav.ros2.twin import TwinBridge, TwinRates
from bimnav.rosmsg import catalog, topics
from bimnav.sim import Simulator, build_world
from small_buildings import two_rooms

OFFSET_S = 1_700_000_000.0


class RecordingNode:
    """What TwinBridge uses of a Node: its publishers record each message, its subscriptions keep the callback."""

    def __init__(self, distro: Distro = Distro.JAZZY) -> None:
        self.distro = distro
        self.publishers: dict[str, tuple[type, object, list]] = {}
        self.subscriptions: dict[str, tuple[type, object, object]] = {}

    def publisher(self, name, msg_type, profile):
        sent: list = []
        self.publishers[name] = (msg_type, profile, sent)
        return SimpleNamespace(publish=sent.append)

    def subscription(self, name, msg_type, profile, *, callback):
        self.subscriptions[name] = (msg_type, profile, callback)

    def sent(self, name: str) -> list:
        return self.publishers[name][2]


@pytest.fixture
def clock(monkeypatch):
    """The twin's monotonic clock, moved by the test."""
    now = [100.0]
    monkeypatch.setattr(twin_module, "time", SimpleNamespace(monotonic=lambda: now[0], time=lambda: OFFSET_S))
    return now


def twin(seed: int = 0, *, distro: Distro = Distro.JAZZY, stamped: bool = False, start=Pose2D(1.0, 2.0, 0.3)):
    building = two_rooms()
    grid = Site(building).grid()
    simulator = Simulator(build_world(building, grid), start, seed=seed)
    node = RecordingNode(distro)
    return TwinBridge(simulator, node, cmd_vel_stamped=stamped, clock_offset_s=OFFSET_S), node


@pytest.mark.parametrize(("distro", "stamped"), [(Distro.JAZZY, False), (Distro.HUMBLE, True), (Distro.KILTED, True)])
def test_the_twin_speaks_on_the_topics_of_the_table(clock, distro, stamped):
    _, node = twin(distro=distro, stamped=stamped)
    spoken = {name: (message_type(t), profile) for name, (t, profile, _) in node.publishers.items()}
    spoken |= {name: (message_type(t), profile) for name, (t, profile, _) in node.subscriptions.items()}
    variants = {topics.TWIN_UWB.name: catalog.RANGE_HUMBLE if distro is Distro.HUMBLE else catalog.RANGE,
                topics.TWIN_CMD_VEL.name: catalog.TWIST_STAMPED if stamped else catalog.TWIST}
    assert spoken == {t.name: (variants.get(t.name, t.type), t.qos) for t in topics.TWIN_TOPICS}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_odometry_starts_at_the_identity_and_follows_the_wheels(clock, seed):
    bridge, node = twin(seed)
    _, _, command = node.subscriptions[topics.TWIN_CMD_VEL.name]
    bridge.publish()
    first = convert.odometry(node.sent(topics.TWIN_ODOM.name)[0])
    assert (first.x_m, first.y_m, first.yaw_rad) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    start = bridge.simulator.odometry()
    rng = np.random.default_rng(seed)
    for v, w in rng.uniform((0.0, -0.6), (0.4, 0.6), (6, 2)).tolist():
        command(convert.twist_msg(v, w))
        for _ in range(5):
            bridge.step(0.02)
    wheels, last = bridge.simulator.odometry(), convert.odometry(node.sent(topics.TWIN_ODOM.name)[-1])
    dx, dy = wheels.x_m - start.x_m, wheels.y_m - start.y_m
    c, s = math.cos(start.yaw_rad), math.sin(start.yaw_rad)
    assert (last.x_m, last.y_m) == pytest.approx((c * dx + s * dy, -s * dx + c * dy), abs=1e-9)
    assert math.remainder(last.yaw_rad - (wheels.yaw_rad - start.yaw_rad), math.tau) == pytest.approx(0.0, abs=1e-9)
    assert last.time_s == pytest.approx(OFFSET_S + bridge.simulator.time_s, abs=1e-6)
    assert math.hypot(last.x_m, last.y_m) > 0.05 and bridge.summary()["commands"] == 6


def test_the_base_obeys_a_fresh_command_and_stops_when_none_comes(clock):
    bridge, node = twin()
    _, _, command = node.subscriptions[topics.TWIN_CMD_VEL.name]
    command(convert.twist_msg(0.3, 0.0))
    clock[0] += TwinRates().command_timeout_s * 0.8
    bridge.step(0.1)
    assert bridge.simulator.odometry().v_mps > 0.0
    clock[0] += TwinRates().command_timeout_s  # the command is now older than the watchdog allows
    for _ in range(30):
        bridge.step(0.1)
    assert bridge.simulator.odometry().v_mps == 0.0


def test_a_scan_is_published_once_and_stamped_on_the_offset(clock):
    bridge, node = twin()
    for _ in range(12):
        bridge.step(0.05)
        bridge.publish()
    scans = node.sent(topics.TWIN_SCAN.name)
    stamps = [convert.seconds(s.header.stamp) for s in scans]
    assert len(stamps) == len(set(stamps)) >= 2
    assert all(OFFSET_S <= t <= OFFSET_S + bridge.simulator.time_s for t in stamps)
    (tf,) = node.sent(topics.TF_TOPIC.name)[-1].transforms
    assert (tf.header.frame_id, tf.child_frame_id) == ("odom", "base_link")
