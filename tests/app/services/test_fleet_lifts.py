"""A fleet across two storeys in the twin: one robot sent upstairs and one downstairs, both by the one
lift at once. One rides while the other waits on its floor, off the landing and out of the doors;
never two robots in the car; both arrive."""

from __future__ import annotations

import math

import pytest

from bimnav.app.services.fleet import FleetRequest, FleetRun
from bimnav.navigation import MissionState
from small_buildings import lift_floors

LIFT_PHASES = ("calling lift", "waiting for lift", "entering lift", "riding lift", "leaving lift")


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
    trails: dict[str, list[tuple[str, float, float]]] = {}  # where each robot drove: storey, where
    traffic_step = traffic.step

    def step(now_s: float) -> None:
        traffic_step(now_s)
        at_lift = set()
        for name, runtime in run.runtimes.items():
            truth = run.twins[name].simulator.true_pose()
            trails.setdefault(name, []).append((runtime.grid.storey, truth.x_m, truth.y_m))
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
    out = [(x, y) for storey, x, y in trails[rode[0]] if storey == start]  # the first one's way out of the car there
    for storey, x, y in waited[rode[1]]:  # … on its own floor, off the landing and out of every doorway, …
        assert storey == start and traffic.passage_at(x, y, storey) == 0
        assert math.dist((x, y), landing[storey]) > traffic.config.landing_m
        # … and out of the way of the first one coming out of the car there (its body's circle and a margin clear)
        assert min(math.dist((x, y), p) for p in out) > 2 * run.twins[rode[0]].simulator.robot.circumscribed_radius_m
    assert {row["robot"]: (row["from"], row["to"]) for row in report.runs} == {
        "r1": ("West 0", "West 1"), "r2": ("East 1", "East 0")}
    assert {name: runtime.grid.storey for name, runtime in run.runtimes.items()} == {"r1": "L1", "r2": "L0"}


def test_simulate_refuses_a_fleet_across_storeys_on_a_building_of_one_storey_in_one_line(demo_ifc, capsys):
    from bimnav.cli import main

    assert main(["simulate", str(demo_ifc), "--robots", "2", "--storey", "all"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "storey 'all' sends the fleet across storeys" in err
    assert "has rooms on one storey only: leave the storey out" in err


def test_a_robot_standing_for_good_on_the_landing_upstairs_holds_the_car_no_longer_than_the_wait_limit():
    from bimnav.geometry import Pose2D
    from bimnav.navigation.fleet_traffic import TrafficConfig

    building = lift_floors()
    landing = next(p.point for p in building.connection("LF").landings if p.storey == "L1")
    # r2 stands on the lift's landing upstairs with no mission: it stands there for good
    run = FleetRun(building, FleetRequest(robots=2, missions=1, storey="all", starts=("W0", "H1"), goals=(("W1",), ()),
                                          localization="truth", traffic=TrafficConfig(max_wait_s=5.0)))
    simulator = run.twins["r2"].simulator
    simulator.place(simulator.world, Pose2D(landing[0], landing[1], 0.0))
    r2 = run.runtimes["r2"].poses.pose()
    assert math.dist((r2.x_m, r2.y_m), landing) <= run.traffic.config.landing_m
    report = run.run()
    assert (report.missions, report.succeeded, report.deadlocks, report.lift_rides) == (1, 0, 1, 1)
    assert report.failures[0]["reason"] == "waited 5 s at the lift for r2 to clear the landing it rides to"
    assert report.sim_time_s < 60  # the car was let go after the limit, not held until the mission's time ran out
    assert run.runtimes["r1"].grid.storey == "L0"  # it never rode
