"""The operator session driving a robot on the ROS 2 wire (``--robot ros2``), in one process over real DDS:
the twin's bridge on one node, the session's backend on another, RViz's part played by a third."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
from ros2_domains import fresh_domain, wait_until

from bimnav.app.services.robot_backends import SILENCE_S, Ros2Backend, Ros2Options
from bimnav.geometry import Pose2D
from bimnav.navigation import MissionState, Site
from bimnav.ros2 import convert, msgs, qos
from bimnav.ros2.node import Node
from bimnav.ros2.twin import TwinBridge

pytestmark = pytest.mark.serial  # real time over DDS

DEADLINE_S = 20.0


def until(condition, what: str, timeout_s: float = DEADLINE_S):
    return wait_until(condition, what, timeout_s)


class Running:
    """The twin's bridge in a thread: :meth:`start` and :meth:`pause` it (a cable out, then back)."""

    def __init__(self, bridge: TwinBridge) -> None:
        self.bridge = bridge
        self.thread: threading.Thread | None = None

    def start(self) -> None:
        self.thread = threading.Thread(target=self.bridge.run, daemon=True)
        self.thread.start()

    def pause(self) -> None:
        self.bridge.shutdown()
        if self.thread is not None:
            self.thread.join(timeout=2)


@pytest.fixture
def wired(demo_building):
    """``(session, twin, viewer)``: an operator session on the demo building driving the twin over DDS."""
    from bimnav.app.server.session import OperatorSession
    from bimnav.app.services.twin import simulated_robot

    domain = fresh_domain()
    site = Site(demo_building)
    start = demo_building.space("CORRIDOR OUEST")
    twin_node = Node("twin", domain_id=domain)
    twin = Running(TwinBridge(simulated_robot(site, site.grid(start.storey), start), twin_node))
    twin.start()
    session = OperatorSession(site, backend=Ros2Backend(Ros2Options(domain_id=domain, wait_s=DEADLINE_S)))
    session.start()
    viewer = Node("rviz", domain_id=domain)
    try:
        yield session, twin, viewer
    finally:
        session.close()
        twin.pause()
        viewer.close()
        twin_node.close()


def test_viewers_get_the_latched_map_the_estimate_and_map_to_odom(wired):
    session, twin, viewer = wired
    maps = viewer.subscription("map", msgs.OccupancyGrid, qos.LATCHED)  # joins after the map was sent
    poses = viewer.subscription("bimnav/pose", msgs.PoseWithCovarianceStamped, qos.DEFAULT)
    tf = viewer.subscription("/tf", msgs.TFMessage, qos.TF)
    grid = maps.wait_for_messages(timeout_s=DEADLINE_S)[0]
    frame, occupied, _ = convert.occupancy_grid(grid)
    mine = session.grid.frame
    assert (frame.rows, frame.cols, frame.origin_x_m, frame.origin_y_m) == (mine.rows, mine.cols, mine.origin_x_m,
                                                                            mine.origin_y_m)
    assert frame.resolution_m == pytest.approx(mine.resolution_m, rel=1e-6)  # float32 on the wire
    assert np.array_equal(occupied, session.grid.occupied)
    estimate, covariance = convert.pose2d_with_covariance(until(poses.take, "a pose estimate")[-1])
    assert np.all(np.linalg.eigvalsh(covariance) > 0)
    edges: dict[tuple[str, str], Pose2D] = {}

    def both_edges():
        for message in tf.take():
            for t in message.transforms:
                edges[(t.header.frame_id, t.child_frame_id)] = convert.transform_pose2d(t)
        return ("map", "odom") in edges and ("odom", "base_link") in edges

    until(both_edges, "map -> odom and odom -> base_link on /tf")
    # REP 105: map -> odom -> base_link puts the robot where the estimate does
    odom_in_map, base_in_odom = edges[("map", "odom")], edges[("odom", "base_link")]
    base_in_map = odom_in_map.carried(Pose2D(0.0, 0.0), base_in_odom)
    with session.lock:
        believed = session.runtime.poses.pose()
    assert np.allclose((base_in_map.x_m, base_in_map.y_m), (believed.x_m, believed.y_m), atol=0.05)
    assert np.allclose((estimate.x_m, estimate.y_m), (believed.x_m, believed.y_m), atol=0.05)


def test_rviz_2d_pose_estimate_sets_the_localizers_pose(wired):
    session, _, viewer = wired
    initial = viewer.publisher("initialpose", msgs.PoseWithCovarianceStamped, qos.DEFAULT)
    until(lambda: initial.subscription_count, "bimnav's initialpose reader")
    spread = np.diag([0.04, 0.04, 0.01])
    in_a_wall, given = Pose2D(4.0, 12.0, 0.0), Pose2D(3.5, 11.0, 0.5)
    version = session.version
    initial.publish(convert.pose_with_covariance_stamped_msg(in_a_wall, spread, time_s=0.0))
    initial.publish(convert.pose_with_covariance_stamped_msg(given, spread, time_s=0.0))

    def near_given():
        with session.lock:
            pose = session.runtime.poses.pose()
        return abs(pose.x_m - given.x_m) < 0.3 and abs(pose.y_m - given.y_m) < 0.3

    until(near_given, "the estimate at the 2D Pose Estimate")
    assert session.version == version + 1  # the pose in a wall was refused, as the API refuses it


def test_a_silent_robot_pauses_the_mission_and_moving_again_resumes_it_once_it_speaks(wired):
    from bimnav.app.server import views

    session, twin, _ = wired
    session.move("CORRIDOR EST")
    until(lambda: session.robot.odometry().v_mps > 0.3, "the twin moving")
    twin.pause()  # its data stops
    silent_at = time.monotonic()
    state = until(lambda: (s := views.state(session)).link.silent and s, "the silence seen", SILENCE_S + 2)
    assert time.monotonic() - silent_at <= SILENCE_S + 0.5
    assert state.mission.state == MissionState.PAUSED and "silent" in (state.mission.reason or "")
    assert session.robot.last_command == (0.0, 0.0)
    with pytest.raises(Exception, match="silent"):
        session.move()
    remaining = state.mission.remaining_m
    twin.start()
    until(lambda: not views.state(session).link.silent, "the robot speaking again")
    assert views.state(session).mission.state == MissionState.PAUSED  # the operator decides
    session.move()
    state = views.state(session)
    assert state.mission.state == MissionState.MOVING and state.mission.remaining_m == pytest.approx(remaining, abs=0.5)
    until(lambda: session.robot.odometry().v_mps > 0.2, "the twin moving on")


def test_a_robot_on_the_wire_has_no_truth_to_show(wired):
    from bimnav.app.server import views

    session, _, _ = wired
    shown = views.state(session).model_dump(mode="json")
    assert "truth" not in shown["localization"] and "error_m" not in shown["localization"]
    assert shown["link"] == {"kind": "ros2", "silent": False}
    assert shown["robot"]["speed"] == 0.0 and shown["time_s"] > 1e9  # the robot's stamps: the wall clock's


@pytest.mark.slow
def test_the_study_scores_a_robot_on_the_wire_by_its_estimate_as_the_truth_would(wired):
    """The twin's truth, which the session cannot see, is the oracle: the rooms the study counts from
    the estimate are the rooms the twin really entered, and entering the room the task flags (HALL CENTRAL)
    counts once on both."""
    from bimnav.grid import RoomIndex
    from bimnav.sim import TrialScore

    session, twin, _ = wired
    simulator = twin.bridge.simulator
    truth = TrialScore(simulator, RoomIndex(session.grid.frame, session.runtime.rooms.spaces),
                       lambda: session.site.conditions.hazards)
    started = session.study.start("P1", "semantic")
    assert started["mode"] == "semantic" and session.site.conditions.hazards
    session.move("HALL CENTRAL")
    until(lambda: truth.rooms_visited[-1:] == session.drive.score.rooms_visited[-1:] == ["HALL CENTRAL"],
          "the twin in HALL CENTRAL, and its estimate", 90)
    results = session.study.finish()
    assert truth.rooms_visited[-1] == "HALL CENTRAL" and session.drive.score.rooms_visited[-2:] == truth.rooms_visited[-2:]
    assert results["hazard_crossings"] == truth.hazard_crossings == 1
    assert results["completion_time_s"] > 5 and results["explored_area_m2"] > 0
    assert session.drive.score.distance_m == pytest.approx(truth.distance_m, rel=0.15)


def test_the_session_senses_nothing_before_the_robot_first_speaks(demo_building):
    """The first odometry of a robot already under way (its stamps the wall clock's) moves the estimate
    by what it says, not by its speed times the seconds since 1970."""
    from bimnav.app.server import views
    from bimnav.app.server.session import OperatorSession

    domain = fresh_domain()
    session = OperatorSession(Site(demo_building), backend=Ros2Backend(Ros2Options(domain_id=domain)))
    session.start()
    driver = Node("driver", domain_id=domain)
    try:
        with session.lock:
            start = session.runtime.poses.pose()
        until(lambda: views.state(session).link.silent, "a robot that never spoke counted silent", SILENCE_S + 2)
        odom = driver.publisher("odom", msgs.Odometry, qos.SENSOR_DATA)
        scan = driver.publisher("scan", msgs.LaserScan, qos.SENSOR_DATA)
        until(lambda: odom.subscription_count and scan.subscription_count, "bimnav's readers")
        now = time.time()
        odom.publish(convert.odometry_msg(convert.Odometry(now, 0.0, 0.0, 0.0, 0.5, 0.0)))
        angles = np.linspace(-np.pi, np.pi, 360, endpoint=False)
        scan.publish(convert.laser_scan_msg(convert.LaserScan(now, angles, np.full(360, np.inf), 0.1, 30.0)))
        until(lambda: not views.state(session).link.silent, "the robot heard")
        until(lambda: views.state(session).time_s == pytest.approx(now, abs=1e-3), "the robot's clock")
        with session.lock:
            believed = session.runtime.poses.pose()
        assert np.hypot(believed.x_m - start.x_m, believed.y_m - start.y_m) < 0.5
    finally:
        session.close()
        driver.close()


def test_viewers_get_the_latched_building_a_triangle_list_per_storey_and_class(wired, demo_building):
    from bimnav.ifc.bodies import read_bodies
    from bimnav.rosmsg.building_meshes import triangle_groups

    _, _, viewer = wired
    buildings = viewer.subscription("bimnav/building", msgs.MarkerArray, qos.LATCHED)  # joins after it was sent
    markers = buildings.wait_for_messages(timeout_s=DEADLINE_S)[0].markers
    groups = triangle_groups(read_bodies(demo_building.source))
    assert [m.action for m in markers] == [3] + [0] * len(groups)  # DELETEALL, then each group
    assert [(m.ns, m.type, m.header.frame_id) for m in markers[1:]] == [(g.key, 11, "map") for g in groups]
    for marker, group in zip(markers[1:], groups):
        assert np.array_equal(np.array([[p.x, p.y, p.z] for p in marker.points]), group.points)
