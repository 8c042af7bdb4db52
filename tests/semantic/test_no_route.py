"""Why there is no route, said in words, on buildings whose cut is known by construction: a door too
narrow, a door closed, a storey reached only by stairs the robot cannot climb, or by nothing."""

from __future__ import annotations

from bimnav.building import Building
from bimnav.building.robot_spec import RobotSpec
from bimnav.semantic import SiteConditions, build_semantic_map
from bimnav.semantic.no_route import shut, why_no_route
from small_buildings import two_floors, two_rooms


def test_a_door_too_narrow_is_named_with_its_width():
    smap = build_semantic_map(two_rooms(door_width_m=0.5))
    message = why_no_route(smap, SiteConditions(), "W", "E")
    assert message.startswith("no route from West to East: no passable doors join them; "
                              "impassable doors on the way: D1: West ↔ East (")
    assert "0.50 m wide, narrower than the robot's" in message


def test_rooms_with_no_door_at_all_get_no_list_of_doors():
    building = two_rooms()
    smap = build_semantic_map(Building(building.name, building.schema, building.source, building.storeys,
                                       building.spaces, (), building.walls))
    assert why_no_route(smap, SiteConditions(), "E", "W") == "no route from East to West: no passable doors join them"


def test_a_closed_door_is_said_to_cut_the_way():
    smap = build_semantic_map(two_rooms())
    closed = SiteConditions(closed_doors={"D1"})
    assert why_no_route(smap, closed, "W", "E") == "no route from West to East: closed doors cut the way: D1: West ↔ East"
    assert shut(smap.passages[0], closed) and not shut(smap.passages[0], SiteConditions())


def test_another_storey_behind_stairs_names_them_and_what_would_allow_them():
    smap = build_semantic_map(two_floors(lift=False))  # the default robot rides lifts and ramps, not stairs
    message = why_no_route(smap, SiteConditions(), "H0", "H1")
    assert message.startswith("no route from Hall to Office: Office is on Upper, Hall on Ground, and the only ways "
                              "there are stairs: Stair A; the robot (jackal) climbs lifts and ramps: ")
    assert message.endswith("--robot-profile legged (it climbs stairs) or --allow-handover (an operator carries it) "
                            "would allow it")


def test_hand_overs_shut_unless_allowed_and_nothing_left_said_so():
    flat = RobotSpec(name="flat", climbs=())
    smap = build_semantic_map(two_floors(), robot=flat)
    handover = next(p for p in smap.passages.values() if p.connector == "handover")
    assert shut(handover, SiteConditions()) and not shut(handover, SiteConditions(allow_handover=True))
    everything_closed = SiteConditions(closed_doors={"ST", "LF"}, allow_handover=True)
    message = why_no_route(smap, everything_closed, "H0", "H1")
    assert message.endswith("and closed or out of service on the way: Lift 1, Stair A")
    nothing = build_semantic_map(Building("apart", "IFC4", "-", two_floors().storeys, two_floors().spaces,
                                          two_floors().doors, ()))
    assert why_no_route(nothing, SiteConditions(), "H0", "H1").endswith(
        "and no stair, ramp or lift the robot can reach joins them")
