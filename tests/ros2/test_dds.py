"""Real DDS between processes on this machine: bimnav's nodes exchange ROS 2 messages over Cyclone DDS.

Each test uses a domain of its own (ros2_domains), so that tests do not hear each other, and waits for
states (a match, a message) under a deadline instead of sleeping.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsParticipant, BuiltinTopicDcpsPublication
from cyclonedds.domain import DomainParticipant
from cyclonedds.qos import Policy
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from ros2_domains import fresh_domain, wait_until

from bimnav.ros2 import msgs, qos
from bimnav.ros2.node import Node

pytestmark = pytest.mark.serial  # real time over DDS

PEER = Path(__file__).with_name("dds_peer.py")
DOCS = Path(__file__).resolve().parents[2] / "docs" / "ros2.md"
DEADLINE_S = 30.0


def until(condition, what: str, timeout_s: float = DEADLINE_S):
    return wait_until(condition, what, timeout_s)


@pytest.fixture
def domain() -> int:
    return fresh_domain()


def peer(role: str, domain: int) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, str(PEER), role, str(domain)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def first_line(process: subprocess.Popen[str]) -> str:
    line = process.stdout.readline().strip()
    assert line, f"the peer said nothing: {process.stderr.read() if process.poll() is not None else 'still running'}"
    return line



def test_a_twist_published_here_arrives_in_another_process(domain):
    listener = peer("listen", domain)
    try:
        assert first_line(listener) == "ready"
        with Node("teleop", domain_id=domain) as node:
            cmd_vel = node.publisher("/t/cmd_vel", msgs.Twist, qos.DEFAULT)
            assert cmd_vel.wait_for_subscriptions(1, timeout_s=DEADLINE_S), "the listener never matched"
            sent = [(0.5, -0.25), (-0.125, 1.5), (0.0, -3.0)]
            for x, z in sent:
                cmd_vel.publish(msgs.Twist(linear=msgs.Vector3(x=x), angular=msgs.Vector3(z=z)))
            out, err = listener.communicate(timeout=DEADLINE_S)
    finally:
        listener.kill()
    received = [json.loads(line) for line in out.splitlines()]
    assert [(r["linear_x"], r["angular_z"]) for r in received] == sent, err


def documented_unicast_configuration() -> str:
    """The CYCLONEDDS_URI text of docs/ros2.md's "Networks without multicast"."""
    section = DOCS.read_text(encoding="utf-8").split("## Networks without multicast", 1)[1]
    return section.split("```xml\n", 1)[1].split("```", 1)[0]


def test_the_documented_unicast_configuration_connects_two_processes(domain, monkeypatch):
    # Cyclone reads CYCLONEDDS_URI whenever it creates a domain: this test's domain is new, and the peer inherits it
    monkeypatch.setenv("CYCLONEDDS_URI", documented_unicast_configuration())
    test_a_twist_published_here_arrives_in_another_process(domain)


def test_a_late_subscriber_still_gets_the_latched_map(domain):
    server = peer("latch", domain)
    try:
        assert first_line(server) == "published"  # the map is out before anyone listens
        with Node("late_viewer", domain_id=domain) as node:
            maps = node.subscription("/t/map", msgs.OccupancyGrid, qos.LATCHED)
            received = maps.wait_for_messages(timeout_s=DEADLINE_S)
    finally:
        server.communicate(input="", timeout=DEADLINE_S)
    assert len(received) == 1
    grid = received[0]
    assert (grid.info.width, grid.info.height, grid.info.resolution) == (3, 2, 0.25)
    assert grid.data == [0, 100, -1, 0, 0, 100]
    assert grid.header.frame_id == "map"


def test_a_callback_subscription_hears_another_process(domain):
    server = peer("latch", domain)
    got: list[msgs.OccupancyGrid] = []
    try:
        assert first_line(server) == "published"
        with Node("viewer", domain_id=domain) as node:
            node.subscription("/t/map", msgs.OccupancyGrid, qos.LATCHED, callback=got.append)
            until(lambda: got, "map through the callback")
    finally:
        server.communicate(input="", timeout=DEADLINE_S)
    assert got[0].data == [0, 100, -1, 0, 0, 100]


def test_the_graph_sees_what_rmw_cyclonedds_would_announce(domain):
    talker = peer("talk", domain)
    try:
        assert first_line(talker) == "ready"
        participant = DomainParticipant(domain)
        publications = BuiltinDataReader(participant, BuiltinTopicDcpsPublication)
        participants = BuiltinDataReader(participant, BuiltinTopicDcpsParticipant)
        info_qos = qos.dds_qos(qos.DISCOVERY_INFO_READER)
        discovery = DataReader(participant, Topic(participant, "ros_discovery_info", msgs.ParticipantEntitiesInfo,
                                                  qos=info_qos), qos=info_qos)
        endpoints = []
        writer = until(lambda: next((e for e in _collect(publications, endpoints) if e.topic_name == "rt/t/cmd_vel"),
                                    None), "cmd_vel writer in DCPSPublication")
        infos: list[msgs.ParticipantEntitiesInfo] = []

        def talker_info():
            infos.extend(s for s in discovery.take(N=64) if isinstance(s, msgs.ParticipantEntitiesInfo))
            return next((i for i in reversed(infos) if i.node_entities_info_seq[0].writer_gid_seq), None)

        info = until(talker_info, "ros_discovery_info of the talker with its writer")
        announced = [p for p in participants.take(N=64) if p.key.bytes == info.gid.data]
    finally:
        talker.communicate(input="", timeout=DEADLINE_S)
    assert writer.type_name == "geometry_msgs::msg::dds_::Twist_"
    twist_hash = "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"  # `ros2 topic info -v`, Jazzy
    assert writer.qos[Policy.Userdata].data == f"typehash={twist_hash};".encode()
    node = info.node_entities_info_seq[0]
    assert (node.node_namespace, node.node_name) == ("/t", "talker")
    assert writer.key.bytes in [g.data for g in node.writer_gid_seq]  # the GUID, as rmw_cyclonedds copies it
    assert writer.participant_key.bytes == info.gid.data
    assert announced and announced[0].qos[Policy.Userdata].data == b"enclave=/;"


def _collect(reader, into: list) -> list:
    into.extend(reader.take(N=64))
    return into


PROFILES = {"SENSOR_DATA": qos.SENSOR_DATA, "DEFAULT": qos.DEFAULT, "LATCHED": qos.LATCHED}


@pytest.mark.parametrize("reader_profile", PROFILES)
@pytest.mark.parametrize("writer_profile", PROFILES)
def test_cyclone_matches_exactly_the_profiles_qos_says_are_compatible(domain, reader_profile, writer_profile):
    reader, writer = PROFILES[reader_profile], PROFILES[writer_profile]
    with Node("qos_check", domain_id=domain, discovery_info=False) as node:
        subscription = node.subscription("/qos/check", msgs.Twist, reader)
        node.publisher("/qos/check", msgs.Twist, writer)
        incompatible = subscription._reader.get_requested_incompatible_qos_status
        matched = until(lambda: "matched" if subscription.publisher_count else
                        "incompatible" if incompatible().total_count else None, "match or QoS refusal")
    assert (matched == "matched") == reader.compatible_with_writer(writer)
