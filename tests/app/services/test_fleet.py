"""Two robots in the twin of two rooms joined by one door 0.9 m wide (one robot wide), each sent
through it towards where the other stands: a forced head-on conflict in the door, and, with both
standing in the door, a forced deadlock cycle."""

from __future__ import annotations

import math

import pytest

from bimnav.app.services.fleet import FleetRequest, FleetRun
from bimnav.geometry import Pose2D
from bimnav.navigation.traffic import find_cycle
from small_buildings import two_rooms


@pytest.fixture(scope="module")
def building():
    return two_rooms()


def _swap(building, **request) -> FleetRun:
    return FleetRun(building, FleetRequest(robots=2, missions=2, starts=("W", "E"), **request))


def test_two_robots_sent_head_on_through_one_door_take_turns_and_both_arrive(building):
    run = _swap(building, goals=(("E",), ("W",)))
    door = run.traffic.passage_at(4.0, 2.0)
    assert door > 0  # the door is a passage for one robot
    held_by: set[str] = set()
    in_door: list[set[str]] = []

    traffic_step = run.traffic.step

    def step(now_s: float) -> None:  # record, every control period, who holds the door and who is in it
        traffic_step(now_s)
        holder = run.traffic.reservations.holder.get(door)
        if holder:
            held_by.add(holder)
        in_door.append({n for n, t in run.twins.items()
                        if run.traffic.passage_at(t.simulator.true_pose().x_m, t.simulator.true_pose().y_m) == door})

    run.traffic.step = step
    report = run.run()
    assert (report.succeeded, report.failed, report.deadlocks) == (2, 0, 0), report.failures
    assert report.robot_collisions == 0 and report.collisions == 0
    assert held_by == {"r1", "r2"} and report.passage_waits >= 1  # one waited while the other went through
    assert max(len(robots) for robots in in_door) == 1  # never both in the door's passage at once
    assert {r["robot"]: r["to"] for r in report.runs} == {"r1": "East", "r2": "West"}


def test_two_robots_standing_in_a_door_each_waiting_on_the_other_are_a_deadlock_broken_by_one_stepping_aside(
        building):
    run = _swap(building, goals=(("E",), ("W",)))
    traffic = run.traffic
    door = traffic.passage_at(4.0, 2.0)
    # the door's passage split in two halves; r1 stands in the west one, r2 in the east one, each
    # holding where it stands and wanting both halves to get through: each waits on the other
    rows, cols = (traffic.labels == door).nonzero()
    west = cols < traffic.frame.to_cell(4.0, 2.0)[1]
    traffic.labels[rows[west], cols[west]] = split = int(traffic.labels.max()) + 1
    for name, x, passage in (("r1", 3.5, split), ("r2", 4.5, door)):
        simulator = run.twins[name].simulator
        simulator.place(simulator.world, Pose2D(x, 2.0, 0.0 if name == "r1" else math.pi))
        traffic.reservations.holder[passage] = name
    cycles: list[list[str]] = []
    traffic_step = traffic.step

    def step(now_s: float) -> None:
        traffic_step(now_s)
        cycle = find_cycle(traffic.waits)
        if cycle is not None:
            cycles.append(cycle)

    traffic.step = step
    report = run.run()
    assert cycles and set(cycles[0]) == {"r1", "r2"}
    assert report.deadlocks == 1 and report.made_way >= 1  # broken: r2 backed out of the door
    assert (report.missions, report.succeeded) == (2, 2), report.failures
    assert report.robot_collisions == 0 and report.collisions == 0


def test_robots_of_two_profiles_each_plan_and_drive_as_their_own_and_both_arrive(building):
    from bimnav.app.services.fleet import AGENT_MARGIN_M
    from bimnav.building.robot_spec import JACKAL, LEGGED

    run = _swap(building, goals=(("E",), ("W",)), profiles=(JACKAL, LEGGED))
    r1, r2 = run.twins["r1"], run.twins["r2"]
    assert (r1.runtime.site.robot, r2.runtime.site.robot) == (JACKAL, LEGGED)
    assert (r1.simulator.robot, r2.simulator.robot) == (JACKAL, LEGGED)  # each body its own size
    footprints = [(r.runtime.controller_config.front_m, r.runtime.controller_config.width_m) for r in (r1, r2)]
    assert footprints == [(JACKAL.front_m, JACKAL.width_m), (LEGGED.front_m, LEGGED.width_m)]  # steered as its own
    assert r1.runtime.site.store is r2.runtime.site.store
    assert r1.runtime.obstacles.agent_radius_m == LEGGED.circumscribed_radius_m + AGENT_MARGIN_M  # the larger body
    report = run.run()
    assert (report.succeeded, report.failed, report.deadlocks) == (2, 0, 0), report.failures
    assert report.robot_collisions == 0 and report.collisions == 0
