"""The planner's compiled query and array-built routes against the planner as it was (reference_planner.py):
the same RoomRoute, field for field, every float to the bit, on a synthetic campus and on the real models,
with site state (hazards, scans, closed doors, hand-overs), via rooms and a second profile."""

from __future__ import annotations

import pickle
import random
import sys
from dataclasses import fields, replace
from pathlib import Path

import pytest
from reference_planner import ReferencePlanner

from bimnav.building.robot_spec import JACKAL, LEGGED
from bimnav.errors import NoRouteError
from bimnav.semantic import RoomPlanner, RoomRoute, build_semantic_map
from small_buildings import two_floors, two_rooms

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from bench_semantic import campus  # noqa: E402

MODELS = ["Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc", "duplex.ifc", "FamilyHouse_AC13.ifc",
          "AC90R1-niedriha-V2-2x3.ifc", "AC20-FZK-Haus.ifc", "ExampleHOM.ifc",
          "3rooms_Heater_AirTerminal_Table_with_SB.ifc"]


def _bits(value) -> object:
    """Floats by their bits (hex), through tuples, lists and dicts."""
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value).hex()  # a route of no passages had length 0 (int) before, 0.0 now
    if isinstance(value, dict):
        return {k: _bits(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return tuple(_bits(v) for v in value)
    if hasattr(value, "__dataclass_fields__"):
        return (type(value).__name__, *(_bits(getattr(value, f.name)) for f in fields(value)))
    return value


def assert_same_route(ours: RoomRoute, theirs: RoomRoute) -> None:
    for f in fields(RoomRoute):
        a, b = getattr(ours, f.name), getattr(theirs, f.name)
        assert _bits(a) == _bits(b), (f.name, a, b)
    assert ours == theirs


def _pair(smap_builder):
    """The planner and the reference, each on a map of its own (each prices its map's hypergraph)."""
    return RoomPlanner(smap_builder()), ReferencePlanner(smap_builder())


def _compare(ours: RoomPlanner, ref: ReferencePlanner, pairs, *, now_s: float = 0.0, via=()) -> int:
    compared = 0
    for a, b in pairs:
        try:
            expected = ref.route(a, b, now_s=now_s, via=via)
        except NoRouteError as error:
            with pytest.raises(NoRouteError) as raised:
                ours.route(a, b, now_s=now_s, via=via)
            assert str(raised.value) == str(error)
            continue
        route = ours.route(a, b, now_s=now_s, via=via)
        assert_same_route(route, expected)
        compared += 1
    return compared


def _both(ours, ref, method: str, *args) -> None:
    getattr(ours, method)(*args)
    getattr(ref, method)(*args)


def test_campus_routes_are_the_reference_planners_to_the_bit():
    building = campus(12)
    ours, ref = _pair(lambda: build_semantic_map(building))
    rooms = [s.id for s in building.spaces]
    rng = random.Random(7)
    pairs = [tuple(rng.sample(rooms, 2)) for _ in range(150)] + [(rooms[5], rooms[5])]
    assert _compare(ours, ref, pairs) == len(pairs)
    # site state: hazards (one on a corridor, crossed when nothing else reaches), scans, a closed door
    for room in rng.sample(rooms, 12):
        _both(ours, ref, "set_hazard", room)
    for room in rng.sample(rooms, 20):
        _both(ours, ref, "mark_scanned", room, rng.uniform(0.0, 900.0))
    for door in rng.sample([d.id for d in building.passages], 15):
        _both(ours, ref, "set_door_closed", door)
    assert _compare(ours, ref, pairs, now_s=1200.0) > 100
    assert _compare(ours, ref, pairs[:30], now_s=1500.0, via=(rooms[40], rooms[3])) > 10
    _both(ours, ref, "set_weight", "area", 3.0)
    _both(ours, ref, "set_hazard", rooms[0], False)
    assert _compare(ours, ref, pairs, now_s=1800.0) > 100
    there, back = ours.round_trip(*pairs[0], now_s=60.0)
    ref_there, ref_back = ref.round_trip(*pairs[0], now_s=60.0)
    assert_same_route(there, ref_there)
    assert_same_route(back, ref_back)


@pytest.mark.parametrize("name", MODELS)
def test_real_model_routes_are_the_reference_planners_to_the_bit(load_real, name):
    building = load_real(name)
    for robot in (JACKAL, LEGGED):
        ours, ref = _pair(lambda robot=robot: build_semantic_map(building, robot=robot))
        rooms = sorted(ours.map.graph.nodes, key=str)
        pairs = [(a, b) for a in rooms for b in rooms][:900]
        reached = _compare(ours, ref, pairs)
        assert reached > 0 or len(rooms) < 2
        _both(ours, ref, "set_handover_allowed", True)
        rng = random.Random(3)
        for room in rng.sample(rooms, min(3, len(rooms))):
            _both(ours, ref, "set_hazard", room)
            _both(ours, ref, "mark_scanned", room, 10.0)
        doors = sorted(ours.map.door_passages) + sorted(ours.map.connector_passages)
        for door in rng.sample(doors, min(2, len(doors))):
            _both(ours, ref, "set_door_closed", door)
        _compare(ours, ref, pairs, now_s=700.0)


def test_storey_changes_and_waypoints_made_on_read():
    ours, ref = _pair(lambda: build_semantic_map(two_floors()))
    route, expected = ours.route("Hall", "Office"), ref.route("Hall", "Office")
    assert "_waypoints_value" in route.__dict__ and route.storey_changes
    assert_same_route(route, expected)
    # a route's waypoints survive replace, pickling and copies as a tuple of Waypoint
    fresh = ours.route("Hall", "Office")
    assert replace(fresh, storey_changes=()).waypoints == expected.waypoints
    assert pickle.loads(pickle.dumps(ours.route("Hall", "Office"))) == expected


def test_the_steps_through_a_door_by_hand():
    """West (2, 2) to East (6, 2) through D1 at x = 4: 1.5 m to the approach point, 0.5 to the door's centre,
    0.5 past it, 1.5 into East; the waypoints those four points and East's."""
    from bimnav.semantic.route_steps import RouteSteps

    steps = RouteSteps(build_semantic_map(two_rooms()))
    assert steps.gaps[0].tolist() == pytest.approx([1.5, 0.5, 0.5, 1.5]) and steps.gap_count.tolist() == [4, 4]
    assert steps.head_ids == ["E", "W"] and steps.door_ids == ["D1", "D1"] and steps.door_labels == ["D1: West ↔ East"] * 2
    assert steps.node_label == ["West", "East"] and not steps.changes and not steps.handover.any()
    points = steps.waypoints("W", [0])
    assert [(round(p.x, 9), round(p.y, 9), p.kind, p.ref) for p in points] == [
        (2.0, 2.0, "room", "W"), (3.5, 2.0, "door_before", "D1"), (4.0, 2.0, "door", "D1"),
        (4.5, 2.0, "door_after", "D1"), (6.0, 2.0, "room", "E")]
    back = steps.waypoints("E", [1, 0])  # and back, then through again: the step made once serves both
    assert [p.kind for p in back] == ["room", "door_before", "door", "door_after", "room"] + [
        "door_before", "door", "door_after", "room"]
    assert back[5:] == points[1:] and back[1].x == pytest.approx(4.5)


def test_a_change_of_storeys_has_three_steps_and_the_rise_between_its_landings():
    from bimnav.semantic.route_steps import RouteSteps

    smap = build_semantic_map(two_floors())
    steps = RouteSteps(smap)
    for e, change in steps.changes.items():
        passage = smap.passages[e]
        assert steps.gap_count[e] == 3 and change.kind == passage.connector and change.step == 0
        assert sum(steps.gaps[e, :3]) == pytest.approx(passage.travel_m)
        assert {change.from_storey, change.to_storey} == {"L0", "L1"} and change.from_storey != change.to_storey
    assert len(steps.changes) == sum(1 for p in smap.passages.values() if p.connector)
