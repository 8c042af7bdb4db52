"""A route as text: each change of storeys said in words."""

from __future__ import annotations

from bimnav.app.exports.route_report import route_text
from bimnav.building.robot_spec import RobotSpec
from bimnav.semantic import RoomPlanner, build_semantic_map
from small_buildings import two_floors


def test_a_route_across_storeys_says_how_it_changes_them():
    planner = RoomPlanner(build_semantic_map(two_floors()))
    assert "storeys: from Hall on Ground, the robot takes the lift Lift 1 to Office on Upper" in route_text(
        planner.route("Hall", "Office"))
    carried = RoomPlanner(build_semantic_map(two_floors(lift=False), robot=RobotSpec(name="flat", climbs=())))
    carried.set_handover_allowed(True)
    text = route_text(carried.route("Hall", "Office"))
    assert "storeys: from Stair 0 on Ground, an operator carries the robot by Stair A to Stair 1 on Upper" in text
