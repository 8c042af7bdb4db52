"""RoomRoute: waypoints made once when first read, routes joined leg after leg (checked against routes
built by hand and against the planner's own route through the same rooms)."""

from __future__ import annotations

import pickle
from dataclasses import replace

import pytest

from bimnav.semantic import RoomPlanner, build_semantic_map
from bimnav.semantic.route import Deferred, RoomRoute, StoreyChange, Waypoint, join_legs, made_route


def _leg(rooms, doors, weights, length, changes=()):
    points = tuple(Waypoint(float(i), 0.0, "room", r) for i, r in enumerate(rooms))
    return RoomRoute(tuple(rooms), tuple(r.lower() for r in rooms), tuple(doors), tuple(d.lower() for d in doors),
                     points, sum(weights.values()), dict(weights), notes=(f"{rooms[0]}-{rooms[-1]}",),
                     length_m=length, storey_changes=tuple(changes))


def test_waypoints_are_made_on_first_read_and_kept():
    calls = []

    def make():
        calls.append(1)
        return (Waypoint(1.0, 2.0, "room", "A"),)

    route = made_route(("A",), ("a",), (), (), Deferred(make), 0.0, {}, (), (), 0.0, ())
    assert calls == []
    assert route.waypoints == (Waypoint(1.0, 2.0, "room", "A"),) and route.waypoints is route.waypoints
    assert calls == [1]
    again = made_route(("A",), ("a",), (), (), Deferred(make), 0.0, {}, (), (), 0.0, ())
    assert again == route and len(calls) == 2  # equality reads the made value
    copied = pickle.loads(pickle.dumps(made_route(("A",), ("a",), (), (), Deferred(make), 0.0, {}, (), (), 0.0, ())))
    assert copied == route and type(copied.__dict__["_waypoints_value"]) is tuple
    assert replace(route, length_m=3.0).waypoints == route.waypoints


def test_made_route_is_the_dataclass_built_field_by_field():
    points = (Waypoint(0.0, 0.0, "room", "A"), Waypoint(1.0, 0.0, "room", "B"))
    fields = (("A", "B"), ("a", "b"), ("D",), ("d",), points, 2.5, {"distance": 2.5}, ("B",), ("n",), 1.0, ())
    assert made_route(*fields) == RoomRoute(*fields)


def test_join_legs_counts_each_via_room_once_and_shifts_the_storey_changes():
    change = StoreyChange(1, "ST", "stair", "Stair", "L0", "L1", (0.0, 0.0), (1.0, 1.0))
    first = _leg(["A", "B", "C"], ["d1", "d2"], {"distance": 1.0, "door": 0.5}, 4.0)
    second = _leg(["C", "D", "E", "F"], ["d3", "d4", "d5"], {"distance": 2.0, "door": 0.25}, 6.0, [change])
    joined = join_legs([first, second])
    assert joined.rooms == ("A", "B", "C", "D", "E", "F") and joined.room_labels == ("a", "b", "c", "d", "e", "f")
    assert joined.doors == ("d1", "d2", "d3", "d4", "d5") and joined.door_labels == ("d1", "d2", "d3", "d4", "d5")
    assert [w.ref for w in joined.waypoints] == ["A", "B", "C", "D", "E", "F"]
    assert joined.weights == {"distance": 3.0, "door": 0.75} and joined.total_weight == pytest.approx(3.75)
    assert joined.length_m == 10.0 and joined.notes == ("A-C", "C-F")
    assert joined.storey_changes == (replace(change, step=3),)  # after rooms[3], D, of the whole route
    assert len(joined.doors) == len(joined.rooms) - 1


def test_a_route_via_a_room_is_the_two_legs_joined(demo_building):
    planner = RoomPlanner(build_semantic_map(demo_building))
    via = planner.route("CORRIDOR OUEST", "CORRIDOR EST", via=["BUREAU 202"])
    there = planner.route("CORRIDOR OUEST", "BUREAU 202")
    on = planner.route("BUREAU 202", "CORRIDOR EST")
    assert via.rooms == there.rooms + on.rooms[1:] and via.doors == there.doors + on.doors
    assert via.length_m == pytest.approx(there.length_m + on.length_m)
    # the via room's own weight (material, area) counts once: what a route that stays in it weighs
    alone = planner.route("BUREAU 202", "BUREAU 202").total_weight
    assert alone > 0 and via.total_weight == pytest.approx(there.total_weight + on.total_weight - alone, abs=1e-9)


def test_to_dict_rounds_for_the_page():
    route = _leg(["A", "B"], ["d"], {"distance": 1.234567}, 2.345678)
    d = route.to_dict()
    assert d["rooms"] == [{"id": "A", "label": "a"}, {"id": "B", "label": "b"}]
    assert d["total_weight"] == 1.2346 and d["length_m"] == 2.35 and d["waypoint_kinds"] == ["room", "room"]
