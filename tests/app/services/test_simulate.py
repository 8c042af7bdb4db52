"""A whole mission in the twin, headless (``bimnav simulate``'s library call): the report agrees with the
simulator's own account and the plain geometry of the trip."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import Point

from bimnav.app.services.simulate import SimulationRequest, simulate
from bimnav.errors import BimnavError, NoRouteError
from bimnav.navigation import Localization
from small_buildings import two_rooms


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_mission_between_two_rooms_succeeds_and_drives_at_least_the_straight_line(seed):
    building = two_rooms()
    report, twin = simulate(building, SimulationRequest(start="West", goal="East", seed=seed,
                                                        localization=Localization.TRUTH, max_time_s=120.0))
    assert report.outcome.value == "SUCCEEDED", report.reason
    assert report.collisions == 0 and report.hazard_crossings == 0
    assert report.rooms_visited[0] == building.space("W").label and report.rooms_visited[-1] == building.space("E").label
    start = building.space("W").interior_point
    end = twin.simulator.true_pose()
    assert building.space("E").footprint.buffer(0.3).contains(Point(end.x_m, end.y_m))
    # the robot went from near the West room's middle to the East room: at least the gap between them
    assert report.distance_m >= math.dist(start, end.xy) - 1.0
    assert report.sim_time_s > report.distance_m / twin.site.robot.max_speed_mps * 0.9


def test_a_closed_only_door_is_no_route_and_an_unknown_room_a_bad_input():
    with pytest.raises(NoRouteError):
        simulate(two_rooms(), SimulationRequest(start="West", goal="East", closed_doors=("D1",)))
    with pytest.raises(BimnavError, match="Nowhere"):
        simulate(two_rooms(), SimulationRequest(start="West", goal="Nowhere"))


def test_the_site_state_keeps_the_rooms_the_mission_scanned(tmp_path):
    from bimnav.navigation import SiteStore

    report, _ = simulate(two_rooms(), SimulationRequest(start="West", goal="East", state=tmp_path / "site.db",
                                                        localization=Localization.TRUTH, max_time_s=120.0))
    assert report.outcome.value == "SUCCEEDED"
    store = SiteStore(tmp_path / "site.db")
    scanned = store.conditions().last_scanned_s
    store.close()
    assert {"W", "E"} <= set(scanned)
