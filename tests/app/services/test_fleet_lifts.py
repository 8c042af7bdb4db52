"""A fleet across two storeys in the twin: one robot sent upstairs and one downstairs, both by the one
lift at once. One rides while the other waits on its floor, off the landing and out of the doors;
never two robots in the car; both arrive."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import box

from bimnav.app.services.fleet import FleetRequest, FleetRun
from bimnav.building import Building, Door, LinkSource, Space, Storey, VerticalConnection
from bimnav.building.connectors import land
from bimnav.navigation import MissionState

LIFT_PHASES = ("calling lift", "waiting for lift", "entering lift", "riding lift", "leaving lift")


def lift_floors() -> Building:
    """Two storeys 3 m apart, each West (0–4 m), a hall (4–10 m) and East (10–14 m), 4 m deep, joined
    by doors 0.9 m wide (one robot wide) at x = 4 and x = 10; a lift in the hall's north side whose
    shaft the upper hall is drawn over."""
    storeys = (Storey("L0", "Ground", 0.0), Storey("L1", "Upper", 3.0))
    spaces, doors = [], []
    for n, storey in enumerate(storeys):
        for key, name, x0, x1 in (("W", "West", 0.1, 3.9), ("H", "Hall", 4.1, 9.9), ("E", "East", 10.1, 13.9)):
            spaces.append(Space(f"{key}{n}", f"{key}{n}", f"{name} {n}", storey.id, box(x0, 0.1, x1, 3.9)))
        for key, x, rooms in (("DW", 4.0, ("W", "H")), ("DE", 10.0, ("H", "E"))):
            doors.append(Door(f"{key}{n}", f"{key}{n}", storey.id, (x, 2.0), 0.9, 2.1, (1.0, 0.0), "SLIDING_TO_LEFT",
                              (f"{rooms[0]}{n}", f"{rooms[1]}{n}"), LinkSource.SPACE_BOUNDARY, wall_thickness_m=0.2,
                              footprint=box(x - 0.1, 1.55, x + 0.1, 2.45)))
    lift = VerticalConnection("LF", "Lift 1", "lift", "L0", box(6.4, 2.7, 7.6, 3.8), z_range_m=(0.0, 2.4))
    return Building("lift floors", "IFC4", "-", storeys, tuple(spaces), tuple(doors), (),
                    vertical_connections=(land(lift, storeys, tuple(spaces)),))


@pytest.mark.slow
def test_a_robot_going_up_and_one_going_down_by_one_lift_at_once_take_the_car_in_turn_and_both_arrive():
    building = lift_floors()
    run = FleetRun(building, FleetRequest(robots=2, missions=2, storey="all", starts=("W0", "E1"),
                                          goals=(("W1",), ("E0",)), localization="truth"))
    traffic = run.traffic
    landing = {p.storey: p.point for p in building.connection("LF").landings}
    in_car: list[set[str]] = []  # each control period: who is at the lift, calling it, in it or leaving it
    waited: dict[str, list[tuple[str, float, float]]] = {}  # who stood waiting for the car: storey, where
    rode: list[str] = []  # in the order they entered the car
    traffic_step = traffic.step

    def step(now_s: float) -> None:
        traffic_step(now_s)
        at_lift = set()
        for name, runtime in run.runtimes.items():
            truth = run.twins[name].simulator.true_pose()
            if runtime.state == MissionState.CHANGING_STOREY and runtime.reason.startswith(LIFT_PHASES):
                at_lift.add(name)
                if runtime.reason.startswith("entering lift") and name not in rode:
                    rode.append(name)
            if runtime.state == MissionState.PAUSED and runtime.reason.startswith("waiting for lift Lift 1: "):
                waited.setdefault(name, []).append((runtime.grid.storey, truth.x_m, truth.y_m))
        in_car.append(at_lift)

    traffic.step = step
    report = run.run()
    assert (report.missions, report.succeeded, report.failed, report.deadlocks) == (2, 2, 0, 0), report.failures
    assert report.robot_collisions == 0 and report.collisions == 0
    assert report.lift_rides == 2 and report.lift_waits >= 1  # (a robot that stepped aside waits anew)
    assert max(len(robots) for robots in in_car) == 1  # never two robots at the car, in it or leaving it
    assert sorted(rode) == ["r1", "r2"]  # both rode
    assert list(waited) == [rode[1]]  # the second waited for the first, …
    start = {"r1": "L0", "r2": "L1"}[rode[1]]
    for storey, x, y in waited[rode[1]]:  # … on its own floor, off the landing and out of every doorway
        assert storey == start and traffic.passage_at(x, y, storey) == 0
        assert math.dist((x, y), landing[storey]) > traffic.config.landing_m
    assert {row["robot"]: (row["from"], row["to"]) for row in report.runs} == {
        "r1": ("West 0", "West 1"), "r2": ("East 1", "East 0")}
    assert {name: runtime.grid.storey for name, runtime in run.runtimes.items()} == {"r1": "L1", "r2": "L0"}
