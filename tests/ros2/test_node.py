"""The node's own behaviour, in one process: names, closing, wrong types, discovery info."""

from __future__ import annotations

import time

import pytest
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from ros2_domains import fresh_domain

from bimnav.errors import BimnavError
from bimnav.ros2 import Node, msgs, qos
from bimnav.ros2.names import DomainIdError, Ros2NameError

pytestmark = pytest.mark.serial  # real time over DDS

DEADLINE_S = 30.0


@pytest.fixture
def domain() -> int:
    return fresh_domain()


def test_a_node_takes_its_namespace_and_domain_from_rcls_rules(domain, monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    with Node("bimnav", namespace="robot", discovery_info=False) as node:
        assert (node.namespace, node.domain_id) == ("/robot", domain)
        assert node.publisher("cmd_vel", msgs.Twist, qos.DEFAULT).topic == "/robot/cmd_vel"
        assert node.publisher("~/status", msgs.PoseStamped, qos.DEFAULT).topic == "/robot/bimnav/status"
    with pytest.raises(Ros2NameError, match="namespace 'robot one'"):
        Node("bimnav", namespace="robot one")
    with pytest.raises(BimnavError, match="one of humble, jazzy, kilted, got 'iron'"):
        Node("bimnav", distro="iron")
    monkeypatch.setenv("ROS_DOMAIN_ID", "lab")
    with pytest.raises(DomainIdError, match="ROS_DOMAIN_ID='lab'"):
        Node("bimnav")


def test_closing_a_publisher_or_node_unmatches_its_peers(domain):
    with Node("reader", domain_id=domain, discovery_info=False) as reader, \
            Node("writer", domain_id=domain, discovery_info=False) as writer:
        subscription = reader.subscription("/c", msgs.Twist, qos.DEFAULT)
        first = writer.publisher("/c", msgs.Twist, qos.DEFAULT)
        assert subscription.wait_for_publishers(1, timeout_s=DEADLINE_S)
        first.close()
        assert wait_for(lambda: subscription.publisher_count == 0)
        writer.publisher("/c", msgs.Twist, qos.DEFAULT)
        assert subscription.wait_for_publishers(1, timeout_s=DEADLINE_S)
        writer.close()
        writer.close()  # idempotent
        assert wait_for(lambda: subscription.publisher_count == 0)
        with pytest.raises(RuntimeError, match="closed"):
            writer.publisher("/c", msgs.Twist, qos.DEFAULT)


def test_a_callback_for_a_reader_cyclone_no_longer_knows_takes_nothing_and_raises_nothing(domain):
    """Cyclone hands a listener ``Entity.get_entity(handle)``: None when the reader was deleted while
    data came (a subscription closed as messages arrive). That used to end in an AttributeError on
    Cyclone's thread."""
    heard = []
    with Node("late", domain_id=domain, discovery_info=False) as node:
        subscription = node.subscription("/c", msgs.Twist, qos.DEFAULT, callback=heard.append)
        subscription._reader._listener.on_data_available(None)  # what Cyclone passes for a deleted reader
    assert heard == []


def test_a_topic_keeps_one_type_and_a_publisher_its_type(domain):
    with Node("typed", domain_id=domain, discovery_info=False) as node:
        cmd_vel = node.publisher("/cmd_vel", msgs.Twist, qos.DEFAULT)
        with pytest.raises(TypeError, match="carries Twist, not TwistStamped"):
            cmd_vel.publish(msgs.TwistStamped())
        with pytest.raises(TypeError, match="already carries Twist"):
            node.subscription("/cmd_vel", msgs.TwistStamped, qos.DEFAULT)


@pytest.mark.parametrize(("distro", "info_type", "gid_size"), [
    (msgs.Distro.JAZZY, msgs.ParticipantEntitiesInfo, 16), (msgs.Distro.HUMBLE, msgs.ParticipantEntitiesInfoHumble, 24)])
def test_discovery_info_lists_the_nodes_endpoints_in_the_distros_layout(domain, distro, info_type, gid_size):
    with Node("graph", namespace="/ns", domain_id=domain, distro=distro) as node:
        peer = DomainParticipant(domain)
        topic = Topic(peer, "ros_discovery_info", info_type, qos=qos.dds_qos(qos.DISCOVERY_INFO_READER))
        reader = DataReader(peer, topic, qos=qos.dds_qos(qos.DISCOVERY_INFO_READER))
        publisher = node.publisher("odom", msgs.Odometry, qos.DEFAULT)
        subscription = node.subscription("cmd_vel", msgs.Twist, qos.DEFAULT)
        seen: list = []

        def complete():
            seen.extend(s for s in reader.take(N=16) if isinstance(s, info_type))
            return seen and seen[-1].node_entities_info_seq[0].reader_gid_seq

        assert wait_for(complete)
        info = seen[-1]
    entry = info.node_entities_info_seq[0]
    assert info.gid.data == node.guid + bytes(gid_size - 16)
    assert (entry.node_namespace, entry.node_name) == ("/ns", "graph")
    assert [g.data for g in entry.writer_gid_seq] == [publisher.guid + bytes(gid_size - 16)]
    assert [g.data for g in entry.reader_gid_seq] == [subscription.guid + bytes(gid_size - 16)]


def wait_for(condition, timeout_s: float = DEADLINE_S) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return False
