"""``bimnav serve``: what it refuses before it listens, and --foxglove PORT (on demo too): the operator
side's map, pose and plan reach a Foxglove client over a real WebSocket on 127.0.0.1, beside the GUI."""

from __future__ import annotations

import os
import socket
import subprocess
import sys

import pytest

from conftest import bimnav_cli


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.slow


@pytest.mark.serial


def test_serve_with_foxglove_advertises_the_map_pose_and_plan(tmp_path):
    from bimnav.ifc.demo import write_demo_building
    from foxglove_client import first_message

    demo = write_demo_building(tmp_path / "demo.ifc")
    port, live = free_port(), free_port()
    env = os.environ | {"BIMNAV_TOKEN": "foxglove-test-t0ken"}
    server = subprocess.Popen([sys.executable, "-m", "bimnav", "serve", str(demo), "--port", str(port),
                               "--foxglove", str(live)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=env)
    try:
        for line in server.stdout:  # the server says where Foxglove connects once it is listening
            if "Foxglove live at" in line:
                break
        else:
            pytest.fail(server.stderr.read())

        topics, building = first_message(live, "/building", wait_for={"/map", "/robot/pose"})
        assert {"/map", "/robot/pose", "/scan"} <= topics
        assert len(building) > 100_000  # the demo's walls, doors and glass as triangles
    finally:
        server.terminate()
        server.wait(timeout=120)  # a loaded machine: the control loop, Foxglove and the renderer stop first


def test_a_world_is_for_the_simulated_robot_only(demo_ifc):
    out = bimnav_cli("serve", demo_ifc, "--world", demo_ifc, "--robot", "ros2", "--port", free_port())
    assert out.returncode == 2 and "does not go with --robot ros2" in out.stderr and "Traceback" not in out.stderr


def test_serve_refuses_a_missing_model_and_a_bad_robot_before_it_listens(tmp_path, demo_ifc):
    missing = bimnav_cli("serve", tmp_path / "none.ifc", "--port", free_port())
    assert missing.returncode == 2 and missing.stderr.startswith("bimnav: error: ")
    assert len(missing.stderr.strip().splitlines()) == 1
    bad = bimnav_cli("serve", demo_ifc, "--robot", "ros1")
    assert bad.returncode == 2 and "invalid choice: 'ros1'" in bad.stderr


def test_a_fleet_is_of_twins_or_of_robots_named_by_their_namespaces(demo_ifc):
    twins_on_the_wire = bimnav_cli("serve", demo_ifc, "--robots", "2", "--robot", "ros2", "--port", free_port())
    assert twins_on_the_wire.returncode == 2 and "Traceback" not in twins_on_the_wire.stderr
    assert "--robots 2 drives simulated robots: with --robot ros2, give one --namespace per robot" in \
        twins_on_the_wire.stderr
    namespaced_twins = bimnav_cli("serve", demo_ifc, "--namespace", "r1", "--namespace", "r2", "--port", free_port())
    assert namespaced_twins.returncode == 2
    assert "--namespace names robots on the ROS 2 wire" in namespaced_twins.stderr
    no_robot = bimnav_cli("serve", demo_ifc, "--robots", "0")
    assert no_robot.returncode == 2 and "'0' is not a positive number" in no_robot.stderr


def test_a_profile_for_each_robot_names_robots_of_the_fleet_and_profiles_there_are(demo_ifc):
    for profile, message in (("r1=jackal,r9=legged", "there is no robot 'r9'; the robots are r1, r2"),
                             ("r2=hover", "robot profile 'hover': neither a built-in profile")):
        out = bimnav_cli("serve", demo_ifc, "--robots", "2", "--robot-profile", profile, "--port", free_port())
        assert out.returncode == 2 and message in out.stderr, out.stderr
        assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
