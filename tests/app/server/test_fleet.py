"""The fleet of one operator server, without HTTP: where its robots start, and what its control loop does
with a robot that stepped aside for another (it takes its mission up again, unless the operator spoke)."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from bimnav.app.server import views
from bimnav.app.server.fleet import Fleet
from bimnav.errors import BimnavError, UnknownRobotError
from bimnav.navigation import MissionState, Site


@pytest.fixture(scope="module")
def fleet(demo_building):
    made = Fleet.twins(Site(demo_building), 3)
    yield made
    made.close()


def test_the_robots_start_each_in_a_room_of_their_own_the_nearest_to_the_first_first(fleet):
    rooms = [session.placed for session in fleet.robots.values()]
    assert list(fleet.robots) == ["r1", "r2", "r3"] and len({r.id for r in rooms}) == 3
    first = rooms[0].interior_point
    away = [math.dist(first, room.interior_point) for room in rooms[1:]]
    assert away == sorted(away)
    for session, room in zip(fleet.robots.values(), rooms):  # each stands in its room
        pose = session.runtime.poses.pose()
        assert session.runtime.room_at(pose.x_m, pose.y_m).id == room.id
    assert len({id(s.site) for s in fleet.robots.values()}) == 1 and fleet.traffic is not None


def test_an_unknown_robot_and_too_many_robots_are_refused_by_name(fleet, demo_building):
    with pytest.raises(UnknownRobotError, match="no robot 'r7' in this fleet: it has r1, r2, r3"):
        fleet.robot("r7")
    with pytest.raises(BimnavError, match="40 robots need as many rooms to start in"):
        Fleet.twins(Site(demo_building), 40)


def test_a_robot_that_stepped_aside_takes_its_mission_up_again_unless_stopped(fleet):
    r2, r3 = fleet.robots["r2"], fleet.robots["r3"]
    traffic = fleet.traffic
    goal = fleet.robots["r1"].placed.id
    # r2's short leg aside has ended: the traffic hands it its mission back
    # as the traffic sends it aside: on a mission to r1's room, r2 follows a leg of its own (the basic mode)
    r2.runtime.plan(goal)
    leg = r2.runtime.path
    r2.runtime.follow(replace(leg, cells=leg.cells[:5], points=leg.points[:5]))
    traffic.making_way["r2"] = goal
    label = fleet.robots["r1"].placed.label
    assert views.fleet_robot("r2", r2, goal).mission == label  # while aside: its mission is still the room
    r2.runtime.fail("the leg aside ended")
    fleet.step(r2.runtime.dt_s)
    assert r2.runtime.state == MissionState.MOVING and r2.runtime.asked[0] == goal
    assert "r2" not in traffic.making_way
    # taken up in the basic mode (no room route), the fleet panel still names the room, not a point
    assert r2.runtime.route is None and views.fleet_robot("r2", r2).mission == label
    # r3 steps aside too, but the operator stops it meanwhile: it stays stopped
    traffic.making_way["r3"] = goal
    r3.stop()
    fleet.step(r3.runtime.dt_s)
    assert r3.runtime.state == MissionState.CANCELED and "r3" not in traffic.making_way
    r2.stop()


def test_any_goes_to_a_robot_whose_own_profile_climbs_the_stair_the_route_needs():
    from bimnav.building.robot_spec import JACKAL, LEGGED
    from bimnav.errors import NoRouteError
    from small_buildings import two_floors

    # the only way up is the stair: the legged robot r1 (in the hall) climbs it, the Jackal r2 (in the stairwell,
    # at its foot) does not
    mixed = Fleet.twins(Site(two_floors(lift=False)), 2, profiles={"r1": LEGGED}, localization="truth")
    try:
        r1, r2 = mixed.robots["r1"], mixed.robots["r2"]
        assert (r1.site.robot, r2.site.robot, r1.placed.label, r2.placed.label) == (LEGGED, JACKAL, "Hall", "Stair 0")
        assert r1.site.store is r2.site.store
        with pytest.raises(NoRouteError):
            r2.site.planner.route("S0", "Office")  # the oracle: the Jackal's own planner has no way up
        up = r1.site.planner.route("H0", "Office")
        assert [c.kind for c in up.storey_changes] == ["stair"]
        bids = {b.robot: b.cost_s for b in mixed.bids("Office")}
        assert bids == {"r1": pytest.approx(up.length_m / LEGGED.max_speed_mps), "r2": None}
        assert mixed.dispatch("any", "Office") == "r1"
        assert mixed.dispatch("any", "Stair 0") == "r2"  # on the floor, the nearer robot: the Jackal standing there
        r1.site.set_handover_allowed(True)  # an operator may carry a robot up: the Jackal bids too
        carried = r2.site.planner.route("S0", "Office")
        assert [c.kind for c in carried.storey_changes] == ["handover"]
        costs = {"r1": up.length_m / LEGGED.max_speed_mps, "r2": carried.length_m / JACKAL.max_speed_mps}
        assert {b.robot: b.cost_s for b in mixed.bids("Office")} == pytest.approx(costs)
        assert mixed.dispatch("any", "Office") == min(costs, key=costs.get)
        r2.site.set_hazard("Hall")  # made on r2's site, r1 plans with it: the legged robot's route prices it
        assert r1.site.planner.route("H0", "Office").hazards_touched == ("H0",)
        with pytest.raises(BimnavError, match="a profile for r7, which is not a robot of this fleet: it has r1, r2"):
            Fleet.twins(Site(two_floors(lift=False)), 2, profiles={"r7": LEGGED})
    finally:
        mixed.close()
