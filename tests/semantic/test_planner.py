"""The room planner on the demo building and on real models, against independent oracles."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import pytest

from bimnav.building.robot_spec import JACKAL
from bimnav.errors import NoRouteError, UnknownDoorError, UnknownRoomError
from bimnav.semantic import RoomPlanner, b_tree_edges, build_semantic_map
from bimnav.semantic.sbt import reference_shortest_b_tree


@pytest.fixture
def demo_planner(demo_building):
    return RoomPlanner(build_semantic_map(demo_building))


def _assert_doors_join_consecutive_rooms(building, route):
    assert len(route.doors) == len(route.rooms) - 1
    for door_id, a, b in zip(route.doors, route.rooms, route.rooms[1:]):
        assert {a, b} <= set(building.door(door_id).spaces), (building.door(door_id).name, a, b)


def test_demo_route_from_corridor_ouest_to_corridor_est(demo_building, demo_planner):
    route = demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST")
    assert route.room_labels[0] == "CORRIDOR OUEST" and route.room_labels[-1] == "CORRIDOR EST"
    _assert_doors_join_consecutive_rooms(demo_building, route)
    assert route.total_weight == pytest.approx(sum(route.weights.values()))
    # waypoints: each room's interior point, and before / at / after each door
    kinds = [w.kind for w in route.waypoints]
    assert kinds == ["room"] + ["door_before", "door", "door_after", "room"] * len(route.doors)


def test_a_construction_zone_on_the_route_is_avoided(demo_building, demo_planner):
    """Paper Fig. 11: flag a room of the shortest route and the route goes round it."""
    first = demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST")
    middle = [r for r in first.rooms[1:-1]]
    assert middle, "the demo's shortest route must pass through a room between the corridors"
    demo_planner.set_hazard(middle[0])
    detour = demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST")
    assert middle[0] not in detour.rooms and detour.hazards_touched == ()
    _assert_doors_join_consecutive_rooms(demo_building, detour)
    demo_planner.set_hazard(middle[0], False)
    assert demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST").rooms == first.rooms


def test_a_hazard_is_crossed_only_when_nothing_else_reaches_the_goal_and_the_route_says_so(demo_building, demo_planner):
    sud = demo_building.space("CORRIDOR SUD").id
    demo_planner.set_hazard(sud)
    route = demo_planner.route("CORRIDOR OUEST", "SALLE D'ESSAI")  # its only door opens on CORRIDOR SUD
    assert route.hazards_touched == (sud,)
    assert "CORRIDOR SUD" in route.notes[0]


def test_the_way_back_covers_other_rooms(demo_planner):
    """Paper Fig. 12: on the way back the rooms just scanned cost more."""
    there, back = demo_planner.round_trip("CORRIDOR OUEST", "CORRIDOR EST", now_s=60.0)
    assert there.rooms[0] == back.rooms[-1] and there.rooms[-1] == back.rooms[0]
    assert set(back.rooms[1:-1]).isdisjoint(there.rooms)
    # and the planner's own state is as it was
    assert demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST").rooms == there.rooms


def test_closing_doors_reroutes_and_then_explains_the_cut(demo_building, demo_planner):
    before = demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST")
    first_door = before.doors[0]
    demo_planner.set_door_closed(first_door)
    after = demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST")
    assert first_door not in after.doors
    for name in ("D01", "D02", "D03"):
        demo_planner.set_door_closed(demo_building.door(name).id)
    cut = "closed doors cut the way: D01: CORRIDOR OUEST ↔ CORRIDOR NORD, D02: CORRIDOR OUEST ↔ HALL CENTRAL, D03: "
    with pytest.raises(NoRouteError, match=cut):
        demo_planner.route("CORRIDOR OUEST", "CORRIDOR EST")


def test_one_way_and_narrow_doors(demo_building, demo_planner):
    smap = demo_planner.map
    d15 = demo_building.door("D15")
    assert [(smap.passages[e].tail, smap.passages[e].head) for e in smap.door_passages[d15.id]] == [
        (demo_building.space("BUREAU 202").id, demo_building.space("HALL CENTRAL").id)]
    assert demo_planner.route("BUREAU 202", "HALL CENTRAL").door_labels == ("D15: BUREAU 202 ↔ HALL CENTRAL",)
    assert d15.id not in demo_planner.route("HALL CENTRAL", "BUREAU 202").doors
    assert demo_building.door("D12").id in smap.impassable
    with pytest.raises(NoRouteError, match="impassable doors on the way: D12"):
        demo_planner.route("CORRIDOR SUD", "LOCAL TECHNIQUE")


def test_push_and_pull_cost_differently(demo_building, demo_planner):
    smap = demo_planner.map
    d11 = demo_building.door("D11")  # swings into SALLE D'ESSAI
    costs = {smap.passages[e].approach: smap.passages[e].door_cost for e in smap.door_passages[d11.id]}
    assert costs["pull"] > costs["push"]


def test_weights_and_scans_change_the_route(demo_building):
    planner = RoomPlanner(build_semantic_map(demo_building))
    planner.set_hazard(demo_building.space("HALL CENTRAL").id)
    # NORD and SUD are mirror images, but SUD runs along the curtain wall: glass costs.
    assert planner.route("CORRIDOR OUEST", "CORRIDOR EST").room_labels[1] == "CORRIDOR NORD"
    planner.set_weight("material", 0.0)
    planner.set_weight("door", 0.0)
    planner.mark_scanned(demo_building.space("CORRIDOR NORD").id, when_s=100.0)
    assert planner.route("CORRIDOR OUEST", "CORRIDOR EST", now_s=110.0).room_labels[1] == "CORRIDOR SUD"
    # scans age: three hours later the scan of NORD hardly counts
    late = planner.route("CORRIDOR OUEST", "CORRIDOR EST", now_s=100.0 + 3 * 3600)
    assert late.weights["scan_age"] == pytest.approx(0.0, abs=0.1)
    with pytest.raises(KeyError, match="unknown weight 'speed'"):
        planner.set_weight("speed", 1.0)


def _oracle_digraph(planner):
    """The passages as a networkx digraph, priced by the planner's current weights."""
    graph = nx.DiGraph()
    for edge_id, passage in planner.map.passages.items():
        w = planner.passage_weight(edge_id)
        cheaper = not graph.has_edge(passage.tail, passage.head) or graph[passage.tail][passage.head]["weight"] > w
        if math.isfinite(w) and cheaper:
            graph.add_edge(passage.tail, passage.head, weight=w)
    return graph


def _door_link_graph(building, min_width_m):
    """Which rooms the model's door links and openings connect, read straight off the Building (not the planner)."""
    graph = nx.DiGraph()
    for door in building.passages:
        if door.width_m < min_width_m or "REVOLVING" in door.operation:
            continue
        for a, b in itertools.permutations(door.spaces, 2):
            if not door.one_way or b == door.swing_space:
                graph.add_edge(a, b)
    return graph


@pytest.mark.parametrize("name", ["Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc"])
def test_every_linked_pair_of_rooms_on_a_storey_gets_a_valid_optimal_route(load_real, name):
    building = load_real(name)
    planner = RoomPlanner(build_semantic_map(building))
    links = _door_link_graph(building, JACKAL.min_door_width_m)
    oracle = _oracle_digraph(planner)
    checked = 0
    for storey in building.storeys:
        rooms = [s.id for s in building.spaces_on(storey.id) if s.id in links]
        for a, b in itertools.permutations(rooms, 2):
            if not nx.has_path(links, a, b):
                with pytest.raises(NoRouteError):
                    planner.route(a, b)
                continue
            route = planner.route(a, b)
            _assert_doors_join_consecutive_rooms(building, route)
            start_weight = route.total_weight - nx.dijkstra_path_length(oracle, a, b)
            assert start_weight == pytest.approx(_room_weight(planner, a), abs=1e-6)
            checked += 1
    assert checked > 500


def _room_weight(planner, space_id):
    weights = planner.profile.as_dict()
    return sum(weights[t] * v for t, v in planner._room_terms(space_id, planner.map.graph.nodes[space_id]).items())


def test_room_waypoints_lie_inside_their_rooms(load_real):
    from shapely.geometry import Point

    building = load_real("Office_A_20110811.ifc")
    for space in building.spaces:
        assert space.footprint.contains(Point(space.interior_point)), space.label


def test_rooms_on_another_storey_get_a_reason_naming_the_stairs_and_what_would_allow_them(load_real):
    building = load_real("Office_A_20110811.ifc")
    planner = RoomPlanner(build_semantic_map(building))
    by_storey = {}
    for space in building.spaces:
        by_storey.setdefault(space.storey, space)
    a, b = list(by_storey.values())[:2]
    with pytest.raises(NoRouteError, match="the only ways there are stairs: Stair:.*--robot-profile legged.*"
                                           "--allow-handover"):
        planner.route(a.id, b.id)


def test_ambiguous_and_misspelt_rooms(load_real):
    building = load_real("duplex.ifc")
    planner = RoomPlanner(build_semantic_map(building))
    with pytest.raises(UnknownRoomError, match="(?s)2 rooms are called 'Kitchen'.*give the id or Name"):
        planner.route("Kitchen", "Foyer")
    with pytest.raises(UnknownRoomError, match="did you mean 'Kitchen'"):
        planner.route("Kitchn", "Foyer")
    with pytest.raises(UnknownDoorError):
        planner.set_door_closed("no-such-door")


def test_planner_routes_are_the_reference_searchs_routes(demo_building):
    planner = RoomPlanner(build_semantic_map(demo_building))
    H = planner.map.graph
    rooms = sorted(H.nodes, key=str)
    planner.set_hazard(rooms[3])
    planner.mark_scanned(rooms[5], 0.0)
    compared = 0
    for a, b in itertools.permutations(rooms[:14], 2):
        try:
            route = planner.route(a, b, now_s=600.0)
        except NoRouteError:
            continue
        assert planner._landmarks is not None
        distance, predecessor = reference_shortest_b_tree(H, a, target=b, potential=planner._landmarks.potential(b, a))
        if b not in distance:  # only through the hazard: the planner's fallback search
            continue
        edges = b_tree_edges(H, predecessor, b)
        assert route.doors == tuple(planner.map.passages[e].door for e in edges)
        assert route.rooms[1:] == tuple(planner.map.passages[e].head for e in edges)
        compared += 1
    assert compared > 40
