"""A whole-floor survey over real DDS, started over the operator server's API like any mission: on a ROS 2
robot (``bimnav twin --ros2`` in one process, ``bimnav serve --robot ros2 --state SITE.db`` in another),
and in Nav2 mode (``bimnav serve --robot nav2`` and the fake Nav2 of test_nav2_fake_peer.py).

Each test has a domain of its own (ros2_domains) and waits for states under deadlines.
"""

from __future__ import annotations

import math

import httpx
import pytest
from ros2_domains import fresh_domain
from ros2_processes import HEADERS, FakeNav2, operator, state, twin_and_operator, until

from bimnav.app.services.twin import start_pose
from bimnav.grid import RoomIndex
from bimnav.navigation import Site, SiteStore
from bimnav.survey import SurveyOptions, plan_survey

pytestmark = [pytest.mark.slow, pytest.mark.serial]  # real time over DDS
DOCK = "CORRIDOR OUEST"
SURVEY_DEADLINE_S = 180.0  # some 50 s of driving for HALL CENTRAL and back (bimnav survey in the twin)


def survey(base: str) -> dict:
    return httpx.get(f"{base}/api/survey", timeout=10).raise_for_status().json()


def start_survey(base: str, rooms: list[str]) -> dict:
    reply = httpx.post(f"{base}/api/survey", json={"rooms": rooms}, headers=HEADERS, timeout=60)
    assert reply.status_code == 200, reply.text
    view = reply.json()["survey"]
    assert view["state"] == "RUNNING" and [r["label"] for r in view["rooms"]] == rooms and view["dock"] == DOCK
    return view


def ended(base: str) -> dict:
    return until(lambda: (v := survey(base)["survey"])["state"] in ("ENDED", "STOPPED") and v, "the survey's end",
                 SURVEY_DEADLINE_S, every_s=0.2)


def runs(path) -> list[dict]:
    store = SiteStore(path)
    try:
        return store.survey_runs()
    finally:
        store.close()


def test_a_survey_on_a_ros2_robot_ends_at_the_dock_with_its_room_seen_no_collision_and_its_record(
        demo_building, demo_ifc, tmp_path):
    site_db = tmp_path / "site.db"
    site = Site(demo_building)
    dock = demo_building.space(DOCK)
    dock_pose = start_pose(site, site.grid(dock.storey), dock)
    with twin_and_operator(demo_ifc, fresh_domain(), "--state", str(site_db)) as (twin, base):
        start_survey(base, ["HALL CENTRAL"])
        end = ended(base)
        twin.end()
        summary = twin.json_line("summary", 10)
    result = end["result"]
    assert end["state"] == "ENDED" and result["outcome"] == "SUCCEEDED", result
    (room,) = result["rooms"]
    assert room["label"] == "HALL CENTRAL" and room["reached"] and room["coverage"] >= 0.9 and room["reason"] == ""
    # the twin's truth, which the operator side never sees: no collision, and back at the dock
    assert summary["collisions"] == 0
    assert math.dist((summary["true_pose"]["x"], summary["true_pose"]["y"]), dock_pose.xy) < 0.5
    # a real robot has no truth to count collisions: the result and the record say none, not 0
    assert result["collisions"] is None and 20.0 < result["distance_m"] < 80.0  # driven, by the estimate
    (run,) = runs(site_db)
    record = run["record"]
    assert run["run"] == result["run"] == 1 and record["outcome"] == "SUCCEEDED" and record["collisions"] is None
    assert [(r["label"], r["reached"]) for r in record["rooms"]] == [("HALL CENTRAL", True)]
    log = site_db.parent / "site-surveys" / record["log"]
    assert log.is_file() and log.stat().st_size > 0


def test_nav2_mode_hands_nav2_each_viewpoint_as_its_legs_last_goal_and_says_the_rooms_were_not_seen(
        demo_building, demo_ifc, tmp_path):
    rooms = ["BUREAU 202", "BUREAU 201"]
    site = Site(demo_building)
    dock = demo_building.space(DOCK)
    grid = site.grid(dock.storey)
    dock_pose = start_pose(site, grid, dock)
    # the plan the server makes, made here from the same model: its viewpoints, in its order
    index = RoomIndex(grid.frame, [s for s in demo_building.spaces if s.storey == grid.storey])
    ids = [demo_building.space(r).id for r in rooms]
    plan = plan_survey(grid, index, start=dock_pose, end=dock_pose, room_ids=ids, coverage=dict.fromkeys(ids, 0.9),
                       robot=site.robot, options=SurveyOptions(coverage=0.9, seed=0))
    stops = plan.stops[1:]
    assert len(stops) >= 3 and stops[-1].room_id is None  # a viewpoint per room at least, then the dock
    assert {s.room_id for s in stops[:-1]} == set(ids)
    domain = fresh_domain()
    peer = FakeNav2(domain, dock_pose, [])
    try:
        with operator(demo_ifc, domain, "--robot", "nav2", "--state", str(tmp_path / "site.db")) as base:
            until(lambda: state(base)["mission"]["room"] == DOCK, "the robot placed in the dock by Nav2", 20)
            view = start_survey(base, rooms)
            assert view["stops"] == len(stops) and all(r["reason"] == "" for r in view["rooms"])
            # once a viewpoint is driven to with no scan, the rooms' progress says why none is seen
            going = until(lambda: (v := survey(base)["survey"])["stop"] >= 2 and v, "the first viewpoint passed",
                          SURVEY_DEADLINE_S, every_s=0.2)
            assert all("no lidar scan" in r["reason"] for r in going["rooms"]), going["rooms"]
            end = ended(base)
        goals = peer.said("goal")
    finally:
        peer.end()
    assert {line["frame_id"] for line in peer.lines if "goal" in line} == {"map"}
    # each leg is a mission: its goals end at its viewpoint, in the plan's order, the last at the dock
    ends = []
    for stop in stops:
        at = next((i for i in range(ends[-1] + 1 if ends else 0, len(goals))
                   if math.dist(goals[i][:2], stop.pose.xy) < 1e-6), None)
        assert at is not None, f"no goal at the viewpoint {stop.pose} after goal {ends[-1] if ends else 0}: {goals}"
        ends.append(at)
    assert ends[-1] == len(goals) - 1 and math.dist(goals[-1][:2], dock_pose.xy) < 1e-6
    for i, stop in zip(ends[:-1], stops[:-1], strict=True):  # each viewpoint in its room
        assert index.room_at(*goals[i][:2]).id == stop.room_id
    # the fake Nav2 publishes no scan: the robot went round and came back, but saw nothing, and says so
    result = end["result"]
    assert end["state"] == "ENDED" and result["outcome"] == "INCOMPLETE", result
    assert [r["label"] for r in result["rooms"]] == rooms
    for room in result["rooms"]:
        assert not room["reached"] and room["coverage"] == 0.0 and "no lidar scan" in room["reason"], room
    assert result["collisions"] is None
