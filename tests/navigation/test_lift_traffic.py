"""A lift's car in the fleet's traffic schedule: one robot per car, given in the order the robots asked
for it; the landings of a lift as passages of each storey; the claim of a path that ends at a lift
taking the car and the landing upstairs; a fleet across storeys refused where there is one storey."""

from __future__ import annotations

import random

import numpy as np
import pytest

from bimnav.app.services.fleet import FleetRequest, FleetRun
from bimnav.app.services.twin import digital_twin
from bimnav.errors import BimnavError
from bimnav.navigation import MissionState, Site
from bimnav.navigation.fleet_traffic import TrafficConfig, fleet_floors
from bimnav.navigation.traffic import Reservations, find_cycle, path_claims
from small_buildings import lift_floors, two_floors, two_rooms

CAR = -1
RIDE_S = 5  # the time steps a ride takes, from entering the car to out of the landing upstairs


def _ride_in_turns(asks: dict[str, int], order: list[str]) -> tuple[dict[str, tuple[int, int]], list[dict]]:
    """Robots that each ask for the car at their time step of ``asks`` and, once given it, hold it for
    RIDE_S steps; the schedule asked in ``order`` at every step (as the fleet does, by name). Each
    robot's (given, given back) steps, and each step's wait-for graph."""
    reservations = Reservations(first_come={CAR})
    rides: dict[str, tuple[int, int]] = {}
    graphs = []
    for t in range(RIDE_S * (len(asks) + 1) + max(asks.values())):
        waits = {}
        for robot, (_, out) in rides.items():
            if t == out:
                reservations.keep_only(robot, ())  # out of the landing upstairs: the car is free
        for robot in order:
            if t >= asks[robot] and robot not in rides:
                if reservations.request(robot, {CAR}):
                    rides[robot] = (t, t + RIDE_S)
                else:
                    waits[robot] = reservations.blockers(robot, {CAR})
        reservations.end_round()
        graphs.append(waits)
    return rides, graphs


@pytest.mark.parametrize("seed", range(3))
def test_robots_wanting_one_car_ride_one_at_a_time_in_the_order_they_asked_whatever_the_order_they_are_asked_in(
        seed):
    rng = random.Random(seed)
    names = ["r1", "r2", "r3", "r4"]
    asks = dict(zip(names, rng.sample(range(8), len(names))))  # each asks at a step of its own
    order = sorted(names, key=lambda n: -asks[n])  # the schedule asks the latest first
    rides, graphs = _ride_in_turns(asks, order)
    assert set(rides) == set(names)  # every robot rode
    by_start = sorted(rides, key=lambda n: rides[n][0])
    assert by_start == sorted(names, key=lambda n: asks[n])  # in the order they asked
    spans = sorted(rides.values())
    assert all(a[1] <= b[0] for a, b in zip(spans, spans[1:]))  # never two in the car at once
    for name in names:  # no robot waited once the car was free and it was first in line
        start = rides[name][0]
        assert start == max(asks[name], max((e for s, e in rides.values() if s < start), default=0))
    assert all(find_cycle(g) is None for g in graphs)  # waiting in line is no deadlock


def test_two_robots_asking_for_the_car_at_the_same_step_one_rides_the_other_waits_on_it_then_rides():
    rides, graphs = _ride_in_turns({"r1": 0, "r2": 0}, ["r1", "r2"])
    assert rides == {"r1": (0, RIDE_S), "r2": (RIDE_S, 2 * RIDE_S)}
    assert graphs[0] == {"r2": {"r1"}}  # the wait is a wait on the car's holder, for the deadlock finder


def test_a_robot_that_no_longer_asks_for_the_car_leaves_the_line():
    reservations = Reservations(first_come={CAR})
    assert reservations.request("a", {CAR})
    assert not reservations.request("b", {CAR}) and not reservations.request("c", {CAR})
    assert reservations.blockers("c", {CAR}) == {"a", "b"}
    reservations.end_round()
    assert not reservations.request("c", {CAR})  # b went another way: it did not ask this round
    reservations.end_round()
    reservations.keep_only("a", ())
    assert reservations.queue[CAR] == ["c"] and reservations.request("c", {CAR})


@pytest.fixture(scope="module")
def lift_site():
    return Site(two_floors())


def test_a_lift_s_landings_are_passages_of_their_storeys_and_no_two_storeys_share_a_label(lift_site):
    floors = fleet_floors(lift_site, ["L0", "L1"], TrafficConfig())
    (lift,) = [c for c in lift_site.building.vertical_connections if c.kind == "lift"]
    assert floors.cars == {"LF": -1}
    for storey in ("L0", "L1"):
        landing = floors.landings[("LF", storey)]
        x, y = next(p.point for p in lift.landings if p.storey == storey)
        assert floors.passage_at(storey, x, y) == landing
        assert floors.passage_at(storey, x + 0.9, y) == landing and floors.passage_at(storey, x + 1.2, y) != landing
    labels = [set(np.unique(floors.labels[s])) - {0} for s in ("L0", "L1")]
    assert labels[0] and labels[1] and not labels[0] & labels[1]


def test_the_claim_of_a_path_to_a_lift_takes_the_car_and_at_the_lift_the_landing_it_rides_to(lift_site):
    floors = fleet_floors(lift_site, ["L0", "L1"], TrafficConfig())
    twin = digital_twin(lift_site, lift_site.building.space("Stair 0"), localization="truth")
    runtime = twin.runtime
    runtime.plan("Office")  # Stair 0 → D0 → Hall → the lift → Office
    path = runtime.path
    cells = path.cells
    step_m = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
    plain = path_claims(floors.labels["L0"][cells[:, 0], cells[:, 1]], step_m, join_within_m=3.0)
    claims = floors.lift_claims(runtime, path, plain)
    last = claims[-1]
    car, downstairs, upstairs = floors.cars["LF"], floors.landings[("LF", "L0")], floors.landings[("LF", "L1")]
    assert last.end == len(path.points) - 1
    assert {car, downstairs} <= last.passages and upstairs not in last.passages
    assert [c.passages - last.passages for c in claims[:-1]] == [c.passages - last.passages for c in plain[:-1]]
    assert not floors.riding(runtime)  # not changing storeys yet: nothing held for a ride
    runtime.move()
    while runtime.state != MissionState.CHANGING_STOREY and runtime.robot.time_s < 60.0:
        runtime.tick()
        runtime.robot.advance(runtime.dt_s)
    assert runtime.state == MissionState.CHANGING_STOREY, runtime.reason
    assert floors.riding(runtime) == {car, upstairs}  # at the lift: the car and the landing it rides to


def test_a_fleet_across_storeys_is_refused_on_a_building_of_one_storey():
    with pytest.raises(BimnavError, match="sends the fleet across storeys, and two rooms has rooms on one storey"):
        FleetRun(two_rooms(), FleetRequest(robots=1, missions=1, storey="all"))


@pytest.mark.parametrize("ahead", [0, 1, 2])
def test_a_robot_that_climbs_stairs_takes_them_when_waiting_for_the_car_would_take_longer(ahead):
    from bimnav.building.robot_spec import LEGGED
    from bimnav.navigation.lift_or_stairs import SAVES, route_time_s, stairs_instead

    site = Site(lift_floors(stair_west=True), robot=LEGGED)
    twin = digital_twin(site, site.building.space("Hall 0"), localization="truth")
    runtime = twin.runtime
    runtime.move("East 1")  # the planner's way: the lift in the hall, not the stair in West
    assert [c.kind for c in runtime.route.storey_changes] == ["lift"]
    by_lift = route_time_s(runtime.route, runtime)
    site.planner.set_door_closed("LF")
    by_stairs = route_time_s(site.planner.route("Hall 0", "East 1"), runtime)
    site.planner.set_door_closed("LF", False)
    ride_s = 3.0 + 10.0 + 4.0 + 3.0 * 1.0 + 4.0  # call, wait, enter, ride 3 m at 1 s/m, leave
    expected = by_stairs <= SAVES * (by_lift + ahead * ride_s)  # the stairs' way does not pass the lift's landing
    assert stairs_instead(runtime, ahead) is expected
    assert expected is (ahead > 0)  # the lift is quicker with no one in it, the stairs behind one ride or more
    kinds = [c.kind for c in runtime.route.storey_changes]
    assert kinds == (["stair"] if expected else ["lift"])
    assert runtime.reason == ("lift Lift 1 taken: going by the stairs" if expected else "")
    assert "LF" not in site.planner.conditions.closed_doors  # closed for this robot's plan only
    assert [c.kind for c in site.planner.route("Hall 0", "East 1").storey_changes] == ["lift"]
