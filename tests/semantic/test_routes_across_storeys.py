"""Routes across storeys: stairs, ramps and lifts as passages the robot's profile may or may not take, and the
operator's hand-over; checked against Dijkstra (networkx) over the same passages and against the IFC."""

from __future__ import annotations

import math

import ifcopenshell
import networkx as nx
import pytest

from bimnav.building.robot_spec import JACKAL, LEGGED, RobotSpec
from bimnav.errors import NoRouteError
from bimnav.semantic import RoomPlanner, build_semantic_map
from conftest import shared_ifc
from small_buildings import two_floors


def _dijkstra_weight(planner: RoomPlanner, start: str, goal: str) -> float:
    """The least route weight by networkx over the planner's priced passages (one tail each: SBT is Dijkstra)."""
    graph = nx.DiGraph()
    for edge_id, passage in planner.map.passages.items():
        weight = planner.passage_weight(edge_id)
        if math.isfinite(weight) and (not graph.has_edge(passage.tail, passage.head)
                                      or graph[passage.tail][passage.head]["w"] > weight):
            graph.add_edge(passage.tail, passage.head, w=weight)
    node = planner.map.graph.nodes[start]
    weights = planner.profile.as_dict()
    start_weight = weights["material"] * node["material_cost"] + weights["area"] * node["area_cost"]
    return nx.dijkstra_path_length(graph, start, goal, weight="w") + start_weight


def test_a_wheeled_robot_rides_the_lift_and_a_legged_one_takes_what_costs_least():
    for robot in (JACKAL, LEGGED):
        planner = RoomPlanner(build_semantic_map(two_floors(), robot=robot))
        route = planner.route("Hall", "Office")
        assert route.total_weight == pytest.approx(_dijkstra_weight(planner, "H0", "H1"))
        (change,) = route.storey_changes
        assert (change.from_storey, change.to_storey) == ("L0", "L1")
    wheeled = RoomPlanner(build_semantic_map(two_floors())).route("Hall", "Office")
    assert wheeled.rooms == ("H0", "H1") and wheeled.storey_changes[0].kind == "lift"
    assert wheeled.waypoints[1].kind == "connector_start" and wheeled.waypoints[2].kind == "connector_end"


def test_with_the_lift_out_of_service_a_wheeled_robot_is_told_which_stairs_it_cannot_take():
    planner = RoomPlanner(build_semantic_map(two_floors()))
    planner.set_door_closed("LF")
    with pytest.raises(NoRouteError, match=r"Office is on Upper, Hall on Ground, and closed or out of service on the "
                                           r"way: Lift 1; the only other ways there are stairs: "
                                           r"Stair A; the robot \(jackal\) climbs lifts and ramps: "
                                           r"--robot-profile legged .* or --allow-handover"):
        planner.route("Hall", "Office")
    legged = RoomPlanner(build_semantic_map(two_floors(), robot=LEGGED))
    legged.set_door_closed("LF")
    route = legged.route("Hall", "Office")
    assert route.rooms == ("H0", "S0", "S1", "H1") and route.storey_changes[0].kind == "stair"


def test_a_hand_over_is_off_until_allowed_then_taken_only_where_the_robot_has_no_way_of_its_own():
    planner = RoomPlanner(build_semantic_map(two_floors(), robot=RobotSpec(name="flat", climbs=())))
    assert set(planner.map.unclimbable) == {"ST", "LF"}
    with pytest.raises(NoRouteError, match=r"lifts and stairs: Lift 1, Stair A; the robot \(flat\) climbs nothing: "
                                           r".*--allow-handover"):
        planner.route("Hall", "Office")
    planner.set_handover_allowed(True)
    route = planner.route("Hall", "Office")
    assert route.storey_changes[0].kind == "handover"
    assert route.total_weight == pytest.approx(_dijkstra_weight(planner, "H0", "H1"))
    # the robot's own lift is cheaper than any hand-over: allowing them changes nothing for a wheeled robot
    wheeled = RoomPlanner(build_semantic_map(two_floors()))
    before = wheeled.route("Hall", "Office")
    wheeled.set_handover_allowed(True)
    assert wheeled.route("Hall", "Office") == before
    wheeled.set_door_closed("LF")
    assert wheeled.route("Hall", "Office").storey_changes[0].kind == "handover"  # now the stairs, carried
    wheeled.set_door_closed("ST")
    with pytest.raises(NoRouteError):  # out of service: not even carried
        wheeled.route("Hall", "Office")


def test_office_a_level_1_to_level_2_by_its_stairs_for_a_legged_robot_and_a_reason_for_a_wheeled_one(load_real):
    building = load_real("Office_A_20110811.ifc")
    stairs = {s.GlobalId for s in ifcopenshell.open(shared_ifc("Office_A_20110811.ifc")).by_type("IfcStair")}
    levels = {s.name: s.id for s in building.storeys}
    start = next(s for s in building.spaces if s.storey == levels["Level 1"] and s.long_name == "OPEN OFFICE")
    goal = next(s for s in building.spaces if s.storey == levels["Level 2"] and s.long_name == "OPEN OFFICE")
    legged = RoomPlanner(build_semantic_map(building, robot=LEGGED))
    route = legged.route(start.id, goal.id)
    (change,) = route.storey_changes
    assert change.kind == "stair" and change.connector in stairs
    assert (change.from_storey, change.to_storey) == (levels["Level 1"], levels["Level 2"])
    climbed = route.rooms[change.step:change.step + 2]
    assert [building.space(r).long_name for r in climbed] == ["STAIR", "STAIR"]
    assert route.total_weight == pytest.approx(_dijkstra_weight(legged, start.id, goal.id))
    with pytest.raises(NoRouteError, match="the only ways there are stairs: .*--robot-profile legged"):
        RoomPlanner(build_semantic_map(building)).route(start.id, goal.id)


def test_villa_savoye_s_ramp_takes_a_wheeled_robot_upstairs_and_a_robot_that_climbs_nothing_is_told(load_real):
    building = load_real("04.ifc")
    ramps = {r.GlobalId for r in ifcopenshell.open(shared_ifc("04.ifc")).by_type("IfcRamp")}
    levels = {s.name: s.id for s in building.storeys}
    start = building.space("面积")  # the model's one IfcSpace, on F1; the upper floor's rooms are derived
    goal = next(s for s in building.spaces if s.storey == levels["F2"])
    route = RoomPlanner(build_semantic_map(building)).route(start.id, goal.id)
    (change,) = route.storey_changes
    assert change.kind == "ramp" and change.connector in ramps
    assert (change.from_storey_name, change.to_storey_name) == ("F1", "F2")
    flat = RoomPlanner(build_semantic_map(building, robot=RobotSpec(name="flat", climbs=())))
    with pytest.raises(NoRouteError, match="ramps.*a robot profile that climbs .*ramps.* or --allow-handover"):
        flat.route(start.id, goal.id)
