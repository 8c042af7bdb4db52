"""``run_twin`` over real DDS on 127.0.0.1: a node of the test's own hears the twin's odometry on the
topic table's name and QoS, and the twin says when it is on the wire and what it did, in two JSON lines."""

from __future__ import annotations

import json
import sys
import threading

import pytest

from bimnav.app.telemetry.ros2_twin import TwinOptions, run_twin
from bimnav.ros2 import convert, msgs
from bimnav.ros2.node import Node
from bimnav.rosmsg import topics
from conftest import ROOT

sys.path.insert(0, str(ROOT / "tests" / "ros2"))  # the DDS tests' domains, so that no two tests share one
from ros2_domains import fresh_domain  # noqa: E402

pytestmark = pytest.mark.serial  # real time over DDS
DEADLINE_S = 60.0


def test_the_twin_is_heard_on_its_odometry_until_stopped(demo_building, capsys):
    domain, stop, subscribed, heard = fresh_domain(), threading.Event(), threading.Event(), []

    def listen() -> None:
        try:
            with Node("twin_listener", "/site", domain_id=domain) as node:
                odom = node.subscription(topics.TWIN_ODOM.name, msgs.Odometry, topics.TWIN_ODOM.qos)
                subscribed.set()
                heard.extend(odom.wait_for_messages(timeout_s=DEADLINE_S))
        finally:
            stop.set()

    listener = threading.Thread(target=listen, daemon=True)
    listener.start()
    # the twin's node made after the listener's topic: two participants of one process creating one topic
    # at once may fail in Cyclone DDS ("Non specific error upon initialisation of a Topic")
    assert subscribed.wait(timeout=DEADLINE_S), "the listener did not subscribe"
    summary = run_twin(demo_building, TwinOptions(namespace="site", domain_id=domain, seed=3), stop=stop)
    listener.join(timeout=10)

    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    ready, ended = lines[0]["ready"], lines[-1]["summary"]
    assert (ready["namespace"], ready["domain_id"]) == ("/site", domain)
    assert (ready["odom"], ready["cmd_vel"]) == ("/site/odom", "/site/cmd_vel")
    assert ended == summary and summary["collisions"] == 0 and summary["commands"] == 0
    assert heard, "no odometry heard"
    first = heard[0]
    assert (first.header.frame_id, first.child_frame_id) == ("odom", "base_link")
    start = convert.odometry(first)
    assert abs(start.x_m) < 1e-6 and abs(start.y_m) < 1e-6  # odometry starts where the robot does
