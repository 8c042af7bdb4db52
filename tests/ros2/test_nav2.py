"""Nav2 mode over real DDS: bimnav (``--robot nav2``'s backend, in this process) and a FAKE Nav2 in another
process (tests/ros2/test_nav2_fake_peer.py, a test peer that drives to each ``goal_pose`` and publishes tf
and ``amcl_pose``), on a domain of their own."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from ros2_domains import fresh_domain
from ros2_processes import FakeNav2

from bimnav.app.services.robot_backends import Nav2Backend, Ros2Options, robot_backend
from bimnav.app.services.twin import start_pose
from bimnav.errors import BimnavError
from bimnav.navigation import Localization, MissionState, Site
from bimnav.ros2.nav2 import keepout_mask, leg_ends, leg_goal

pytestmark = pytest.mark.serial  # real time over DDS

MISSION_DEADLINE_S = 40.0


@pytest.mark.slow
def test_nav2_mode_hands_each_leg_to_nav2_in_order_reads_its_pose_and_keeps_the_mask_in_step(demo_building):
    domain = fresh_domain()
    site = Site(demo_building)
    start = demo_building.space("CORRIDOR OUEST")
    backend = robot_backend("nav2", ros2=Ros2Options(domain_id=domain))
    assert isinstance(backend, Nav2Backend)
    drive = backend.drive(site, start, seed=0, localization=Localization.BRIDGE)
    runtime, link = drive.runtime, drive.link
    assert link is not None
    try:
        planned = runtime.plan("CORRIDOR EST")
        assert planned is not None and runtime.route is not None
        off_route = next(s for s in demo_building.spaces if s.storey == start.storey and s.id not in runtime.route.rooms
                         and runtime.grid.frame.contains(runtime.grid.frame.to_cell(*s.interior_point)))
        grid_start = start_pose(site, runtime.grid, start)
        peer = FakeNav2(domain, grid_start, [off_route.interior_point, start.interior_point])
        try:
            # the mask, latched, reaches a filter that joins after it was written: the doors the robot
            # cannot pass (closed on the grid), no construction zone yet
            doors_only = int(np.count_nonzero(keepout_mask(runtime.grid)))
            assert doors_only == sum(len(runtime.grid.door_cells[d][0]) for d in runtime.grid.closed_doors)
            first = peer.wait_for("mask")[0]
            assert (first["width"], first["height"]) == (runtime.grid.frame.cols, runtime.grid.frame.rows)
            assert first["frame_id"] == "map" and first["keepout_cells"] == doors_only and first["probes"] == [0, 0]
            assert peer.wait_for("info")[0] == {"type": 0, "filter_mask_topic": "/keepout_filter_mask",
                                                "base": 0.0, "multiplier": 1.0}
            assert peer.wait_for("speed_info")[0] == {"type": 1, "filter_mask_topic": "/speed_filter_mask",
                                                      "base": 0.0, "multiplier": 1.0}
            # a hazard flagged on the site is in the next masks, where the room is
            site.set_hazard(off_route.id)
            masks = peer.wait_for("mask", lambda masks: len(masks) >= 2)
            assert masks[-1]["probes"] == [100, 0]
            speeds = peer.wait_for("speed_mask", lambda masks: len(masks) >= 2)
            assert speeds[-1]["probes"][0] == 40  # bimnav's speed in a construction zone: 40 % (SPEED_IN_KEEPOUT)
            assert masks[-1]["keepout_cells"] == int(np.count_nonzero(keepout_mask(runtime.grid))) > doors_only

            deadline = time.monotonic() + 20.0
            while not (link.ready() and runtime.robot.listening()):  # a goal sent before it listens is lost
                assert time.monotonic() < deadline, "no pose from the fake Nav2, or it does not listen for goals"
                time.sleep(0.02)
            assert math.dist(runtime.poses.pose().xy, grid_start.xy) < 0.01  # tf map→odom∘odom→base_link
            runtime.move()
            started = time.monotonic()
            while runtime.state not in (MissionState.SUCCEEDED, MissionState.FAILED, MissionState.CANCELED):
                assert time.monotonic() - started < MISSION_DEADLINE_S, runtime.progress()
                runtime.tick()
                link.after_tick(runtime)
                runtime.robot.advance(runtime.dt_s)
            assert runtime.state == MissionState.SUCCEEDED, runtime.reason
            assert runtime.replans == 0
            # every leg's end, in order, and nothing else, reached Nav2 as a goal in map
            path = runtime.path
            assert path is not None
            ends = leg_ends(path.points, runtime.room_at)
            expected = [leg_goal(path.points, i) for i in ends]
            assert len(expected) >= 2
            goals = peer.wait_for("goal", lambda goals: len(goals) >= len(expected))
            assert len(goals) == len(expected)
            for got, want in zip(goals, expected, strict=True):
                assert got == pytest.approx([want.x_m, want.y_m, want.yaw_rad], abs=1e-9)
            assert tuple(goals[-1][:2]) == pytest.approx(tuple(path.points[-1]), abs=1e-9)
            # one leg per room of the route after the first, in the route's order (CORRIDOR OUEST → HALL
            # CENTRAL → CORRIDOR EST: a goal in the hall, then two in the east corridor, the last its end)
            goal_rooms = [runtime.room_at(*goal[:2]).id for goal in goals]
            assert [r for i, r in enumerate(goal_rooms) if i == 0 or goal_rooms[i - 1] != r] == list(runtime.route.rooms[1:])
            assert {line["frame_id"] for line in peer.lines if "goal" in line} == {"map"}
            first_point, last_point, count = peer.wait_for("path")[-1]
            assert count == len(path.points) and last_point == pytest.approx(list(path.points[-1]), abs=1e-9)
            believed = runtime.poses.pose()
        finally:
            last = peer.end()
        assert math.dist(believed.xy, last[:2]) < 0.05  # bimnav read where the fake Nav2 put the robot
    finally:
        backend.close()


def test_nav2_mode_refuses_the_options_of_a_robot_it_would_command_itself():
    with pytest.raises(BimnavError, match="Nav2 drives the robot"):
        Nav2Backend(Ros2Options(cmd_vel_stamped=True))


def test_legs_end_where_the_path_enters_another_room_and_at_its_end():
    points = np.array([[x, 0.0] for x in np.arange(0.0, 10.01, 0.5)])

    def room_at(x, y):
        room_id = "A" if x < 3.9 else "B" if x < 4.6 else None if x < 5.1 else "C"  # None: in a doorway
        return None if room_id is None else type("Room", (), {"id": room_id})()

    ends = leg_ends(points, room_at)
    # B entered at x = 4 (the first point in it); C at 5.5 is 1.5 m on; the end at 10
    assert [float(points[i][0]) for i in ends] == [4.0, 5.5, 10.0]
    assert leg_goal(points, ends[-1]).yaw_rad == 0.0


@pytest.mark.slow
def test_stop_holds_the_robot_where_it_is_with_a_goal_at_its_pose_and_no_goal_follows(demo_building):
    domain = fresh_domain()
    site = Site(demo_building)
    start = demo_building.space("CORRIDOR OUEST")
    backend = Nav2Backend(Ros2Options(domain_id=domain))
    drive = backend.drive(site, start, seed=0, localization=Localization.BRIDGE)
    runtime, link = drive.runtime, drive.link
    assert link is not None
    try:
        grid_start = start_pose(site, runtime.grid, start)
        peer = FakeNav2(domain, grid_start, [])
        try:
            deadline = time.monotonic() + 20.0
            while not (link.ready() and runtime.robot.listening()):  # a goal sent before it listens is lost
                assert time.monotonic() < deadline, "no pose from the fake Nav2, or it does not listen for goals"
                time.sleep(0.02)
            runtime.move("CORRIDOR EST")
            moved_at = None
            while runtime.state == MissionState.MOVING:
                runtime.tick()
                link.after_tick(runtime)
                runtime.robot.advance(runtime.dt_s)
                if moved_at is None and math.dist(runtime.poses.pose().xy, grid_start.xy) > 3.0:
                    moved_at = runtime.poses.pose()
                    runtime.stop()  # as the API's Stop does: it takes effect at the next tick
            assert runtime.state == MissionState.CANCELED and moved_at is not None
            runtime.tick()
            link.after_tick(runtime)  # a mission that no longer moves sends nothing more
            goals = peer.wait_for("goal", lambda goals: len(goals) >= 2)
            time.sleep(0.5)
            assert len(peer.said("goal")) == len(goals)
            hold = goals[-1]
            # the hold goal is where the robot was at the tick after Stop: one period's drive (2 m/s) on
            assert math.dist(hold[:2], moved_at.xy) < 2.0 * runtime.dt_s * 2 + 0.05
        finally:
            last = peer.end()
        assert math.dist(last[:2], hold[:2]) < 1e-6  # the fake Nav2 drove to it and stayed
    finally:
        backend.close()
