"""The Site: every change reaches the store, the planner, the grids and the subscribers, once."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.errors import NoRouteError, UnknownRoomError, WeightError
from bimnav.navigation import Site, SiteStore
from bimnav.navigation.cascade import PlanningGrid
from small_buildings import two_rooms


@pytest.fixture
def site():
    return Site(two_rooms())


def test_a_hazard_reaches_the_store_the_planner_and_the_grids_keepout(site, tmp_path):
    grid = site.grid()
    changes = []
    site.subscribe(changes.append)
    space = site.set_hazard("East")
    assert space.id == "E" and site.conditions.hazards == {"E"} and site.store.conditions().hazards == {"E"}
    x, y = space.interior_point
    assert grid.keepout[grid.frame.to_cell(x, y)] and not grid.keepout[grid.frame.to_cell(1.0, 1.0)]
    route = site.planner.route("West", "East")
    assert route.hazards_touched == ("E",)  # the only way in: taken, and said
    site.set_hazard("East", False)
    assert not grid.keepout.any() and not site.store.conditions().hazards
    assert [(c.kind, c.ref, c.version) for c in changes] == [("hazard", "E", 1), ("hazard", "E", 2)]


def test_a_closed_door_fills_the_grid_and_cuts_the_route(site):
    grid = site.grid()
    assert math.isfinite(PlanningGrid.from_grid(grid).costs[grid.frame.to_cell(4.0, 2.0)])
    site.set_door_closed("D1")
    assert grid.occupied[grid.frame.to_cell(4.0, 2.0)]
    assert not math.isfinite(PlanningGrid.from_grid(grid).costs[grid.frame.to_cell(4.0, 2.0)])
    with pytest.raises(NoRouteError, match="closed doors cut the way: D1: West ↔ East"):
        site.planner.route("West", "East")
    site.set_door_closed("D1", False)
    assert not grid.occupied[grid.frame.to_cell(4.0, 2.0)] and site.planner.route("West", "East").doors == ("D1",)


def test_a_grid_made_after_a_change_starts_from_it(site):
    site.set_hazard("West")
    site.set_door_closed("D1")
    grid = site.grid()
    assert grid.keepout[grid.frame.to_cell(1.0, 1.0)] and grid.occupied[grid.frame.to_cell(4.0, 2.0)]


def test_weights_are_checked_stored_and_priced(site):
    before = site.planner.route("West", "East").total_weight
    profile = site.set_weights({"door": 3.0})
    assert profile.door == 3.0 and site.store.profile().door == 3.0
    assert site.planner.route("West", "East").total_weight > before
    with pytest.raises(WeightError, match="unknown weight 'speed'"):
        site.set_weights({"speed": 1.0})
    with pytest.raises(WeightError, match="door"):
        site.set_weights({"door": -1.0})
    assert site.profile.door == 3.0  # a refused change changes nothing


def test_what_the_site_knows_survives_in_its_file(tmp_path):
    path = tmp_path / "site.db"
    first = Site(two_rooms(), store=SiteStore(path))
    first.set_hazard("East")
    first.mark_scanned("W", 12.0)
    first.record_asset("A1", 1.0, 2.0, 0.5, space_id="W")
    first.close()
    again = Site(two_rooms(), store=SiteStore(path))
    assert again.conditions.hazards == {"E"} and again.conditions.last_scanned_s == {"W": 12.0}
    assert [a["id"] for a in again.assets()] == ["A1"]
    assert again.planner.route("West", "East").hazards_touched == ("E",)


def test_an_unknown_room_or_door_changes_nothing(site):
    changes = []
    site.subscribe(changes.append)
    with pytest.raises(UnknownRoomError):
        site.set_hazard("Attic")
    with pytest.raises(UnknownRoomError):
        site.set_door_closed("D9")
    assert changes == [] and site.version == 0 and not site.store.conditions().hazards


def test_unsubscribed_listeners_hear_nothing_more(site):
    heard = []
    unsubscribe = site.subscribe(heard.append)
    site.mark_scanned("W", 1.0)
    unsubscribe()
    site.mark_scanned("E", 2.0)
    assert [c.ref for c in heard] == ["W"]
    assert np.isclose(site.conditions.last_scanned_s["E"], 2.0)


def test_a_robot_of_another_profile_plans_on_the_same_site_and_every_change_reaches_both():
    from shapely.geometry import box

    from bimnav.building.robot_spec import JACKAL, LEGGED

    # a 0.66 m door: the Jackal fits through it (0.43 m and 0.1 m each side), the legged robot (0.5 m) does not
    jackal = Site(two_rooms(door_width_m=0.66), robot=JACKAL)
    legged = jackal.for_robot(LEGGED)
    assert legged is not jackal and legged.for_robot(LEGGED) is legged and legged.for_robot(JACKAL) is jackal
    assert legged.store is jackal.store and legged.robot == LEGGED
    assert jackal.planner.route("West", "East").doors == ("D1",)
    with pytest.raises(NoRouteError):
        legged.planner.route("West", "East")
    grids = {"jackal": jackal.grid(), "legged": legged.grid()}
    door = grids["jackal"].frame.to_cell(4.0, 2.0)
    assert not grids["jackal"].occupied[door] and grids["legged"].occupied[door]  # closed on the legged robot's
    heard = []
    jackal.subscribe(heard.append)
    legged.set_hazard("East")  # made through one, on both
    x, y = jackal.building.space("East").interior_point
    assert all(g.keepout[g.frame.to_cell(x, y)] for g in grids.values())
    assert jackal.conditions.hazards == legged.conditions.hazards == {"E"} == jackal.store.conditions().hazards
    jackal.mark_scanned("W", 5.0)
    assert legged.conditions.last_scanned_s == {"W": 5.0}
    jackal.set_door_closed("D1")
    jackal.set_door_closed("D1", False)  # open again: still too narrow for the legged robot
    assert not grids["jackal"].occupied[door] and grids["legged"].occupied[door]
    legged.record_new_element("new-1", box(1.0, 1.0, 1.5, 1.5), storey="L0", scans=3, poses=2, points=40,
                              first_s=0.0, last_s=1.0)
    inside = grids["jackal"].frame.to_cell(1.2, 1.2)
    assert all(g.occupied[inside] for g in grids.values())
    jackal.clear_new_element("new-1")
    assert not any(g.occupied[inside] for g in grids.values())
    assert [c.kind for c in heard] == ["hazard", "scan", "door", "door", "element", "element"]
    assert jackal.version == legged.version == len(heard)
