"""A fleet on the wire: two ``bimnav twin --ros2`` processes in their namespaces, one operator server
(``bimnav serve --robot ros2 --namespace r1 --namespace r2``) over real DDS, driven through the HTTP API.

Each test has a domain of its own (ros2_domains) and waits for states under deadlines."""

from __future__ import annotations

import math

import httpx
import pytest
from ros2_domains import fresh_domain
from ros2_processes import HEADERS, START_DEADLINE_S, Process, dds_env, operator, until

from bimnav.app.services.robot_backends import SILENCE_S

pytestmark = [pytest.mark.slow, pytest.mark.serial]  # real time over DDS

START = {"r1": "CORRIDOR OUEST", "r2": "BUREAU 201"}  # where the server assumes each (it prints so)
GOALS = {"r1": "HALL CENTRAL", "r2": "CORRIDOR NORD"}  # each robot's nearest room


def _robots(base: str) -> dict[str, dict]:
    return {r["id"]: r for r in httpx.get(f"{base}/api/robots", timeout=5).raise_for_status().json()["robots"]}


def _ended(robots: dict[str, dict]) -> bool:
    return all(r["status"] in ("SUCCEEDED", "FAILED", "CANCELED") for r in robots.values())


def _move(base: str, robot: str, goal: str) -> None:
    httpx.post(f"{base}/api/robots/{robot}/mission/move", json={"goal": goal}, headers=HEADERS,
               timeout=10).raise_for_status()


def test_two_twins_on_dds_each_finish_a_mission_at_once_and_a_killed_twin_pauses_only_its_own(demo_ifc):
    domain = fresh_domain()
    twins = {name: Process(["twin", str(demo_ifc), "--ros2", "--namespace", name, "--start", room, "--seed",
                            str(i)], dds_env(domain)) for i, (name, room) in enumerate(START.items())}
    try:
        with operator(demo_ifc, domain, "--robot", "ros2", "--namespace", "r1", "--namespace", "r2") as base:
            for twin in twins.values():
                twin.json_line("ready", START_DEADLINE_S)
            until(lambda: not any(r["silent"] for r in _robots(base).values()), "both robots heard", START_DEADLINE_S)
            assert {name: r["room"] for name, r in _robots(base).items()} == START
            for name, goal in GOALS.items():
                _move(base, name, goal)
            done = until(lambda: _ended(robots := _robots(base)) and robots, "both missions ended", 90)
            assert {name: (r["status"], r["room"]) for name, r in done.items()} == {
                name: ("SUCCEEDED", goal) for name, goal in GOALS.items()}, done

            for name, goal in START.items():  # back again, and one twin killed on the way
                _move(base, name, goal)
            until(lambda: all(r["status"] == "MOVING" for r in _robots(base).values()), "both moving", 20)
            twins["r2"].popen.kill()  # a killed process: no goodbye on the wire
            paused = until(lambda: (robots := _robots(base))["r2"]["silent"] and robots, "r2's silence", SILENCE_S + 5)
            assert paused["r2"]["status"] == "PAUSED" and "silent" in paused["r2"]["reason"]
            assert paused["r1"]["status"] == "MOVING" and not paused["r1"]["silent"]
            at = paused["r1"]["pose"]
            moved_on = until(lambda: (r := _robots(base)["r1"])["status"] != "MOVING" or math.dist(
                (at["x"], at["y"]), (r["pose"]["x"], r["pose"]["y"])) > 1.0, "r1 driving on", 20)
            assert moved_on is True
            assert _robots(base)["r1"]["status"] in ("MOVING", "SUCCEEDED")
    finally:
        for twin in twins.values():
            twin.end()
