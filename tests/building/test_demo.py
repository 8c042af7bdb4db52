"""The demo floor as plain data, checked against its own plan: the rooms tile the floor, every door
sits in its wall between the two rooms it joins, and the as-built variant differs by what it says."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

from bimnav.building import demo as layout

FLOOR = box(0, 0, 42, 24)


def _rect(room: layout.DemoRoom):
    return box(room.x0, room.y0, room.x1, room.y1)


@pytest.mark.parametrize("rooms, floor", [(layout.ROOMS, FLOOR), (layout.UPPER_ROOMS, box(30, 0, 42, 24))],
                         ids=["ground", "upper"])
def test_the_rooms_tile_the_floor_without_overlap(rooms, floor):
    assert sum(_rect(r).area for r in rooms) == pytest.approx(floor.area)  # no overlap …
    assert unary_union([_rect(r) for r in rooms]).symmetric_difference(floor).area == pytest.approx(0)  # … no gap
    assert len({r.number for r in rooms}) == len(rooms) and len({r.name for r in rooms}) == len(rooms)


@pytest.mark.parametrize("door", layout.DOORS + layout.UPPER_DOORS, ids=lambda d: d.name)
def test_each_door_sits_on_its_wall_between_the_rooms_it_joins(door):
    wall = layout.wall(door.wall)
    centre_line = LineString([wall.start, wall.end])
    assert centre_line.distance(Point(door.centre)) < 1e-9
    # the whole leaf fits on the wall's centre line
    assert centre_line.length >= door.width_m and \
        min(math.dist(door.centre, wall.start), math.dist(door.centre, wall.end)) >= door.width_m / 2
    for number in door.rooms:
        assert _rect(layout.room(number)).exterior.distance(Point(door.centre)) < 1e-9, number
    assert door.swing_room is None or door.swing_room in door.rooms
    assert (door.swing_room is None) == ("SLIDING" in door.operation)


def test_every_wall_material_is_a_known_one_and_thicknesses_are_the_two_kinds():
    walls = layout.WALLS + layout.UPPER_WALLS + layout.AS_BUILT_EXTRA_WALLS
    assert {w.material for w in walls} <= set(layout.MATERIALS)
    assert {w.thickness_m for w in walls} == {layout.EXTERIOR_THICKNESS_M, layout.PARTITION_THICKNESS_M}
    assert len({w.name for w in layout.WALLS + layout.UPPER_WALLS}) == len(layout.WALLS) + len(layout.UPPER_WALLS)


def test_each_room_of_the_ground_floor_is_reached_through_a_door():
    joined = {number for door in layout.DOORS for number in door.rooms}
    assert joined == {r.number for r in layout.ROOMS}
    (d11,) = [d for d in layout.DOORS if "B-105" in d.rooms]  # the test room has one way in
    assert layout.room("B-105").name == layout.TEST_ROOM and d11.name == "D11"


def test_rooms_and_walls_are_found_by_number_and_name_on_both_floors():
    assert layout.room("B-302").name == "BUREAU 301" and layout.room("B-100").name == "CORRIDOR OUEST"
    assert layout.wall("W1-PALIER").start == (30, 12) and layout.wall("W-EST").material == "concrete"
    with pytest.raises(StopIteration):
        layout.room("B-999")


def test_the_as_built_floor_lacks_one_partition_and_has_one_more():
    design, built = {w.name for w in layout.WALLS}, {w.name for w in layout.AS_BUILT_WALLS}
    assert design - built == {layout.AS_BUILT_NOT_BUILT} and built - design == {"W-HALL-EXTRA"}
    (wall,) = layout.AS_BUILT_EXTRA_WALLS
    extra = LineString([wall.start, wall.end])
    hall = _rect(next(r for r in layout.ROOMS if r.name == layout.HAZARD_CANDIDATE))
    assert extra.within(hall.buffer(1e-9)) and extra.length == pytest.approx(hall.bounds[3] - hall.bounds[1])
    assert layout.AS_BUILT_BLOCKED_DOOR in {d.name for d in layout.DOORS}
    assert len(layout.AS_BUILT_SCENARIO.boxes) == len(layout.BOXES) + len(layout.AS_BUILT_BOXES)


def test_the_scenario_s_places_are_inside_the_floor_and_its_rooms_exist():
    names = {r.name for r in layout.ROOMS}
    scenario = layout.SCENARIO
    assert {scenario.start_room, scenario.test_room, *scenario.study.visit, scenario.study.avoid} <= names
    test_room = _rect(next(r for r in layout.ROOMS if r.name == layout.TEST_ROOM))
    for beacon in layout.BEACONS:
        assert test_room.contains(Point(beacon.position_m[:2])), beacon
    for box_ in layout.BOXES:
        assert test_room.contains(Point(box_.centre)), box_
    for x0, y0, x1, y1 in (layout.STAIR_FOOTPRINT, layout.LIFT_FOOTPRINT, layout.RAMP_FOOTPRINT):
        assert _rect(layout.room("B-101")).contains(box(x0, y0, x1, y1))
