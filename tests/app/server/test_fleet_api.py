"""Several robots in one server (``serve --robots N``): each addressed by id, all on one site, a mission
for "any" to the free robot that does it cheapest, today's single-robot paths the first robot's."""

from __future__ import annotations

import math

import httpx
import pytest

from bimnav.navigation.mission import TERMINAL
from conftest import until

ENDED = {state.value for state in TERMINAL} | {"IDLE"}


def _robots(base: str) -> dict[str, dict]:
    return {r["id"]: r for r in httpx.get(f"{base}/api/robots").raise_for_status().json()["robots"]}


@pytest.fixture
def fleet(fleet_server):
    base, token, fleet = fleet_server
    headers = {"X-Bimnav-Token": token}
    yield base, headers, fleet
    for robot in ("r1", "r2"):
        httpx.post(f"{base}/api/robots/{robot}/mission/stop", headers=headers).raise_for_status()


def test_the_fleet_lists_each_robot_in_a_room_of_its_own_and_the_first_is_todays_robot(fleet):
    base, _, _ = fleet
    robots = _robots(base)
    assert list(robots) == ["r1", "r2"]
    assert robots["r1"]["room"] != robots["r2"]["room"]
    for robot in robots.values():
        assert robot["last_heard_s"] == 0.0 and not robot["silent"] and "battery" not in robot  # no battery known
        assert robot["profile"] == {"name": "jackal", "length_m": 0.51, "width_m": 0.43, "max_speed_mps": 1.0,
                                    "climbs": ["lift", "ramp"]}  # the default profile, every robot's
    state = httpx.get(f"{base}/api/state").json()["robot"]  # today's path: the first robot
    mine = httpx.get(f"{base}/api/robots/r1/state").json()["robot"]
    assert math.dist((state["x"], state["y"]), (mine["x"], mine["y"])) < 0.2
    other = httpx.get(f"{base}/api/robots/r2/state").json()["robot"]
    assert math.dist((other["x"], other["y"]), (robots["r2"]["pose"]["x"], robots["r2"]["pose"]["y"])) < 0.2


def test_an_unknown_robot_is_404_naming_the_fleets_robots(fleet):
    base, headers, _ = fleet
    for response in (httpx.get(f"{base}/api/robots/r9/state"),
                     httpx.post(f"{base}/api/robots/r9/mission/move", json={"goal": "HALL CENTRAL"}, headers=headers),
                     httpx.post(f"{base}/api/missions", json={"robot": "r9", "goal": "HALL CENTRAL"}, headers=headers)):
        assert response.status_code == 404
        assert response.json()["detail"] == "no robot 'r9' in this fleet: it has r1, r2"


def test_a_mission_for_any_takes_a_room_and_is_refused_a_point(fleet):
    base, headers, _ = fleet
    response = httpx.post(f"{base}/api/missions", json={"robot": "any", "goal_xy": [5.0, 5.0]}, headers=headers)
    assert response.status_code == 400
    assert "goes to a room" in response.json()["detail"]
    unknown = httpx.post(f"{base}/api/missions", json={"robot": "any", "goal": "NO SUCH ROOM"}, headers=headers)
    assert unknown.status_code == 404


def test_two_robots_driven_at_once_both_arrive_on_the_one_site(fleet):
    base, headers, fleet_ = fleet
    start = _robots(base)
    goals = {"r1": "HALL CENTRAL", "r2": "CORRIDOR NORD"}  # the nearest rooms of each
    for robot, goal in goals.items():
        httpx.post(f"{base}/api/robots/{robot}/mission/move", json={"goal": goal}, headers=headers).raise_for_status()
    moving = _robots(base)
    assert {r["mission"] for r in moving.values()} == set(goals.values())
    assert all(r["path"] for r in moving.values())  # each its own path
    assert until(lambda: all(r["status"] in ENDED for r in _robots(base).values()), 120)
    end = _robots(base)
    for robot, goal in goals.items():
        assert end[robot]["status"] == "SUCCEEDED", end[robot]
        assert end[robot]["room"] == goal
        moved = math.dist((start[robot]["pose"]["x"], start[robot]["pose"]["y"]),
                          (end[robot]["pose"]["x"], end[robot]["pose"]["y"]))
        assert moved > 3.0
    sessions = fleet_.robots
    assert sessions["r1"].site is sessions["r2"].site  # one site: what either scanned, both plan with
    scanned = {r["label"] for r in httpx.get(f"{base}/api/rooms").json()["rooms"] if r["scan_age_s"] is not None}
    assert set(goals.values()) <= scanned
    assert fleet_.bodies.collisions == 0


def test_any_goes_to_the_free_robot_whose_route_is_shortest(fleet):
    base, headers, fleet_ = fleet
    robots = _robots(base)
    planner = fleet_.first.site.planner
    rooms = {r["label"]: r for r in httpx.get(f"{base}/api/rooms").json()["rooms"]}
    here = {name: rooms[r["room"]]["id"] for name, r in robots.items()}
    # the oracle: each robot's room route from where it stands, the one of least length
    goal = "SALLE DE REUNION"
    lengths = {name: planner.route(room, goal).length_m for name, room in here.items()}
    nearest = min(lengths, key=lengths.get)
    given = httpx.post(f"{base}/api/missions", json={"robot": "any", "goal": goal}, headers=headers)
    assert given.raise_for_status().json()["robot"] == nearest
    # the nearest is busy now: the other takes the next mission for any
    other = httpx.post(f"{base}/api/missions", json={"robot": "any", "goal": "BUREAU 204"}, headers=headers)
    assert other.raise_for_status().json()["robot"] != nearest
    busy = httpx.post(f"{base}/api/missions", json={"robot": "any", "goal": "HALL CENTRAL"}, headers=headers)
    assert busy.status_code == 409 and "no robot is free" in busy.json()["detail"]


def test_the_live_state_of_a_robot_picked_by_id_is_that_robots(fleet):
    import json

    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    base, _, _ = fleet
    robots = _robots(base)
    live = base.replace("http", "ws") + "/ws"
    for name in ("r1", "r2"):
        with connect(f"{live}?robot={name}") as socket:
            pose = json.loads(socket.recv(timeout=10))["robot"]
        assert math.dist((pose["x"], pose["y"]), (robots[name]["pose"]["x"], robots[name]["pose"]["y"])) < 0.2
    with connect(f"{live}?robot=r9") as socket, pytest.raises(ConnectionClosed) as closed:
        socket.recv(timeout=10)
    assert closed.value.rcvd.code == 4404 and "no robot 'r9'" in closed.value.rcvd.reason


def test_a_survey_for_an_unknown_or_busy_robot_is_refused_and_each_robots_survey_is_its_own(fleet):
    base, headers, _ = fleet
    unknown = httpx.post(f"{base}/api/survey", json={"robot": "r9"}, headers=headers)
    assert unknown.status_code == 404 and unknown.json()["detail"] == "no robot 'r9' in this fleet: it has r1, r2"
    assert httpx.get(f"{base}/api/robots/r9/survey").status_code == 404
    httpx.post(f"{base}/api/robots/r1/mission/move", json={"goal": "SALLE DE REUNION"},
               headers=headers).raise_for_status()
    for robot in ("r1", ["r2", "r1"]):
        busy = httpx.post(f"{base}/api/survey", json={"robot": robot}, headers=headers)
        assert busy.status_code == 409 and "busy" in busy.json()["detail"], busy.json()
    mine = httpx.get(f"{base}/api/robots/r2/survey").raise_for_status().json()
    assert mine["robot"] == "r2" and httpx.get(f"{base}/api/survey").json()["robot"] == "r1"
