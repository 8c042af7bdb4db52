"""Robots of one server on several storeys (``serve FILE.ifc --robots N`` on a building with a lift): both
sent upstairs through the API at once, they take the one car in turn (its reservation one robot's at a
time) and both arrive, each on the storey of its goal."""

from __future__ import annotations

import warnings

import pytest

from bimnav.app.server.api import create_app
from bimnav.app.server.fleet import Fleet
from bimnav.navigation import MissionState, Site
from bimnav.navigation.mission import TERMINAL
from small_buildings import lift_floors

LIFT_PHASES = ("calling lift", "waiting for lift", "entering lift", "riding lift", "leaving lift")
HEADERS = {"X-Bimnav-Token": "test-token"}


@pytest.fixture
def client_and_fleet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # starlette's test client on httpx: deprecated, still the in-process one
        from starlette.testclient import TestClient
    fleet = Fleet.twins(Site(lift_floors()), 2, localization="truth")
    try:
        app = create_app(fleet.first, token="test-token", fleet=fleet)
        yield TestClient(app, base_url="http://127.0.0.1", client=("127.0.0.1", 50000)), fleet
    finally:
        fleet.close()


def test_two_robots_of_one_server_sent_upstairs_at_once_ride_the_lift_in_turn_and_both_arrive(client_and_fleet):
    client, fleet = client_and_fleet
    traffic = fleet.traffic
    car = traffic.floors.cars["LF"]
    assert sorted(traffic.floors.labels) == ["L0", "L1"]  # the traffic keeps both storeys
    robots = {r["id"]: r for r in client.get("/api/robots").json()["robots"]}
    assert {r["storey"] for r in robots.values()} == {"L0"}
    goals = {"r1": "W1", "r2": "E1"}
    for robot, goal in goals.items():
        client.post(f"/api/robots/{robot}/mission/move", json={"goal": goal}, headers=HEADERS).raise_for_status()
    at_car: list[set[str]] = []  # each control period: who is at the lift (calling, in it, leaving it)
    holders: set[str] = set()  # who held the car's reservation
    dt = fleet.first.runtime.dt_s
    for _ in range(int(600 / dt)):  # until both missions end (600 s of robot time only ends a test that would hang)
        fleet.step(dt)
        at_car.append({name for name, s in fleet.robots.items() if s.runtime.state == MissionState.CHANGING_STOREY
                       and s.runtime.reason.startswith(LIFT_PHASES)})
        holders |= {traffic.reservations.holder[car]} if car in traffic.reservations.holder else set()
        if all(s.runtime.state in TERMINAL for s in fleet.robots.values()):
            break
    robots = {r["id"]: r for r in client.get("/api/robots").json()["robots"]}
    assert {name: (r["status"], r["storey"], r["room"]) for name, r in robots.items()} == {
        "r1": ("SUCCEEDED", "L1", "West 1"), "r2": ("SUCCEEDED", "L1", "East 1")}
    assert max(len(names) for names in at_car) == 1  # never two robots at the car, in it or leaving it
    assert holders == {"r1", "r2"} and traffic.lift_rides == 2 and traffic.lift_waits >= 1  # one waited its turn
    assert fleet.bodies is not None and fleet.bodies.collisions == 0
    assert sum(s.simulator.collisions for s in fleet.robots.values()) == 0
