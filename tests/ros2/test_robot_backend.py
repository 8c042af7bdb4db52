"""The twin on the wire (TwinBridge) and a robot read from it (Ros2Robot): two nodes over real DDS in one
process, each on a domain of its own per test."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest
from ros2_domains import fresh_domain, wait_until

from bimnav.building.robot_spec import JACKAL
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.ros2 import convert, msgs, qos
from bimnav.ros2.node import Node
from bimnav.ros2.robot_backend import RobotTopics, Ros2Robot
from bimnav.ros2.twin import TwinBridge, TwinRates

pytestmark = pytest.mark.serial  # real time over DDS

DEADLINE_S = 20.0


def until(condition, what: str, timeout_s: float = DEADLINE_S):
    return wait_until(condition, what, timeout_s, every_s=0.005)


@pytest.fixture
def simulator(demo_building):
    from bimnav.app.services.twin import simulated_robot
    from bimnav.navigation import Site

    site = Site(demo_building)
    start = demo_building.space("CORRIDOR OUEST")
    return simulated_robot(site, site.grid(start.storey), start, seed=3)


@pytest.fixture
def nodes():
    domain = fresh_domain()
    twin, bimnav = Node("twin", "/jackal", domain_id=domain), Node("bimnav", "/jackal", domain_id=domain)
    yield twin, bimnav
    bimnav.close()
    twin.close()


def test_the_robot_reads_the_twins_odometry_scan_and_imu_in_the_odom_frame(simulator, nodes):
    twin_node, node = nodes
    bridge = TwinBridge(simulator, twin_node, clock_offset_s=1000.0)
    robot = Ros2Robot(node, JACKAL)
    until(lambda: bridge._odom.subscription_count and bridge._scan.subscription_count, "the robot's readers")
    assert robot.odometry().time_s == 0.0 and robot.scan() is None  # nothing heard yet
    until(lambda: robot._cmd_vel.subscription_count, "the twin's cmd_vel reader")
    robot.send_velocity(0.5, 0.0)
    until(lambda: bridge.commands, "the command at the twin")
    for _ in range(10):
        bridge.step(0.02)
    until(lambda: robot.time_s >= 1000.0 + 0.2 - 1e-6, "the newest odometry")
    odometry, truth, start = robot.odometry(), simulator.true_pose(), bridge._start
    # REP 105: odom is where the wheels began, whatever the robot's pose in the map
    sim_odometry = simulator.odometry()
    wheels = Pose2D(0.0, 0.0).carried(Pose2D(start.x_m, start.y_m, start.yaw_rad),
                                      Pose2D(sim_odometry.x_m, sim_odometry.y_m, sim_odometry.yaw_rad))
    assert (odometry.x_m, odometry.y_m, odometry.yaw_rad) == pytest.approx((wheels.x_m, wheels.y_m, wheels.yaw_rad),
                                                                           abs=1e-9)
    assert 0.0 < odometry.x_m < 0.2 and math.dist((truth.x_m, truth.y_m), (start.x_m, start.y_m)) < 0.2
    swept = simulator.scan()
    scan = until(lambda: (s := robot.scan()) is not None and s.time_s == pytest.approx(1000.0 + swept.time_s) and s,
                 "the newest sweep")
    assert len(scan.ranges_m) == JACKAL.lidar_beams
    assert np.array_equal(np.isinf(scan.ranges_m), np.isinf(swept.ranges_m))
    seen = np.isfinite(swept.ranges_m)
    assert np.allclose(scan.ranges_m[seen], swept.ranges_m[seen], rtol=1e-6)  # float32 on the wire
    assert np.allclose(scan.angles_rad, swept.angles_rad, atol=1e-6)  # float32 angle_min and increment
    imu = until(lambda: robot._imu, "an IMU reading")
    assert imu.time_s >= 1000.0 and abs(imu.yaw_rate_radps) < 0.1
    view = robot.obstacle_view()
    assert np.all(np.abs(view.angles_rad) <= math.radians(87.0) / 2 + 1e-9) and np.all(view.ranges_m <= 4.0)


def test_the_twin_obeys_cmd_vel_and_its_watchdog_stops_it_half_a_second_after_the_last(simulator, nodes):
    twin_node, node = nodes
    bridge = TwinBridge(simulator, twin_node, rates=TwinRates(command_timeout_s=0.5))
    robot = Ros2Robot(node, JACKAL)
    runner = threading.Thread(target=bridge.run, daemon=True)
    runner.start()
    try:
        until(lambda: robot._cmd_vel.subscription_count, "the twin's cmd_vel reader")
        robot.send_velocity(0.4, 0.0)
        sent_at = time.monotonic()
        until(lambda: robot.odometry().v_mps > 0.2, "the twin moving on the command")
        until(lambda: simulator._command == (0.0, 0.0), "the base's watchdog", 2.0)
        assert 0.45 <= time.monotonic() - sent_at <= 0.8
        assert bridge.commands == 1
    finally:
        bridge.shutdown()
        runner.join(timeout=2)


def test_a_stamped_cmd_vel_drives_a_twin_that_expects_one(simulator, nodes):
    twin_node, node = nodes
    bridge = TwinBridge(simulator, twin_node, cmd_vel_stamped=True)
    robot = Ros2Robot(node, JACKAL, cmd_vel_stamped=True)
    until(lambda: robot._cmd_vel.subscription_count, "the twin's TwistStamped reader")
    robot.send_velocity(5.0, -0.5)  # clipped to the robot's limits before it goes out
    until(lambda: bridge.commands, "the command")
    assert bridge._command == (JACKAL.max_speed_mps, -0.5)


def test_ranges_on_the_wire_come_back_with_the_beacon_and_the_believed_tag_position(nodes):
    twin_node, node = nodes
    robot = Ros2Robot(node, JACKAL, tag_position=lambda: (1.0, 2.0, 0.78))
    ranges = twin_node.publisher("uwb/ranges", msgs.Range, qos.SENSOR_DATA)
    until(lambda: ranges.subscription_count, "the robot's range reader")
    for beacon, metres in (("A1", 3.5), ("A2", 4.25)):
        ranges.publish(convert.range_msg(convert.UwbRange(7.0, beacon, metres, 0, 0, 0)))
    heard = []
    until(lambda: heard.extend(robot.uwb_ranges()) or len(heard) == 2, "both ranges")
    assert [(r.beacon_id, r.range_m, r.tag_x_m, r.tag_y_m, r.tag_z_m) for r in heard] == [
        ("A1", 3.5, 1.0, 2.0, 0.78), ("A2", 4.25, 1.0, 2.0, 0.78)]
    assert robot.uwb_ranges() == []  # each range once


def test_a_jackals_topics_are_remaps_and_a_bad_remap_says_what_is_expected(nodes):
    _, node = nodes
    topics = RobotTopics().remapped(["scan=/front/scan", "cmd_vel=/jackal_velocity_controller/cmd_vel_unstamped",
                                     "odom=/odometry/filtered"])
    robot = Ros2Robot(node, JACKAL, topics=topics)
    assert robot._cmd_vel.topic == "/jackal_velocity_controller/cmd_vel_unstamped"
    assert [s.topic for s in robot._subscriptions] == ["/odometry/filtered", "/front/scan", "/jackal/imu/data",
                                                      "/jackal/uwb/ranges"]
    with pytest.raises(BimnavError, match="expected NAME=TOPIC with NAME one of cmd_vel, imu, odom, scan, uwb"):
        RobotTopics().remapped(["lidar=/front/scan"])


def test_the_parsers_choices_are_the_backends_and_distributions():
    from bimnav.app.services.robot_backends import BACKENDS
    from bimnav.cli._options import DISTROS, ROBOTS
    from bimnav.ros2.msgs import Distro

    assert ROBOTS == tuple(BACKENDS) and DISTROS == tuple(d.value for d in Distro)
