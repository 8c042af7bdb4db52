"""The site and the runtime with storeys: a lift out of service, hand-overs allowed, and a mission whose
route changes storeys refused with the room where it would (the runtime drives one storey)."""

from __future__ import annotations

import pytest

from bimnav.errors import NoRouteError, UnknownDoorError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.navigation import PlanningGrid, Site
from bimnav.navigation.planners import PlanRequest, SemanticCascade
from small_buildings import two_floors


def test_the_site_puts_a_lift_out_of_service_and_allows_hand_overs_telling_its_subscribers():
    site = Site(two_floors())
    changes = []
    site.subscribe(changes.append)
    assert site.planner.route("Hall", "Office").storey_changes[0].kind == "lift"
    assert site.set_out_of_service("Lift 1").id == "LF"
    with pytest.raises(NoRouteError, match="out of service on the way: Lift 1"):
        site.planner.route("Hall", "Office")
    site.set_handover_allowed(True)
    assert site.planner.route("Hall", "Office").storey_changes[0].kind == "handover"
    assert [(c.kind, c.ref) for c in changes] == [("door", "LF"), ("handover", None)]
    assert "LF" in site.store.conditions().closed_doors  # kept with the site state
    with pytest.raises(UnknownDoorError, match="no stair, ramp or lift called 'D0'"):
        site.set_out_of_service("D0")


def test_a_mission_whose_route_changes_storeys_is_refused_naming_where_it_would():
    site = Site(two_floors())
    grid = site.grid("L0")
    rooms = RoomIndex(grid.frame, [s for s in site.building.spaces if s.storey == "L0"])
    request = PlanRequest(Pose2D(3.0, 2.0, 0.0), "H1", (3.0, 2.0), (), 0.0,
                          PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m))
    with pytest.raises(NoRouteError, match="goes from Ground to Upper by the lift Lift 1, and this runtime drives one "
                                           "storey: send the robot to Hall and change storeys there"):
        SemanticCascade(site, rooms).plan(request)

