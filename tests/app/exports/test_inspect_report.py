"""What ``bimnav inspect`` reports: the JSON document and the table agree with the building they describe,
and a model's names reach the terminal as text."""

from __future__ import annotations

from dataclasses import replace

import pytest

from bimnav.app.exports.inspect_report import building_summary, building_table
from bimnav.navigation import Site
from bimnav.navigation.connectivity import connectivity
from small_buildings import two_floors, two_rooms


@pytest.mark.parametrize("make", [two_rooms, two_floors])
def test_the_summary_lists_every_storey_space_and_door_with_its_geometry(make):
    building = make()
    summary = building_summary(building)
    assert [s["id"] for s in summary["storeys"]] == [s.id for s in building.storeys]
    assert [s["id"] for s in summary["spaces"]] == [s.id for s in building.spaces]
    for entry, space in zip(summary["spaces"], building.spaces):
        assert entry["area_m2"] == pytest.approx(space.footprint.area, abs=0.005)
        assert entry["centroid"] == pytest.approx([space.footprint.centroid.x, space.footprint.centroid.y], abs=5e-4)
    for entry, door in zip(summary["doors"], building.doors):
        assert entry["spaces"] == list(door.spaces) and entry["width_m"] == round(door.width_m, 3)
        assert entry["link_source"] == door.link_source.value
    assert summary["walls"]["count"] == len(building.walls) and "connectivity" not in summary
    assert len(summary["vertical_connections"]) == len(building.vertical_connections)


def test_the_connectivity_of_two_rooms_joined_by_a_door_is_one_island():
    building = two_rooms()
    summary = building_summary(building, connectivity(Site(building)))
    (island,) = summary["connectivity"]["islands"]
    assert sorted(island["spaces"]) == ["E", "W"] and summary["connectivity"]["disagreements"] == []


def test_a_door_too_narrow_for_the_robot_is_reported_impassable():
    building = two_rooms(door_width_m=0.4)
    summary = building_summary(building, connectivity(Site(building)))
    assert [entry["passage"] for entry in summary["connectivity"]["impassable"]] == ["D1"]
    assert len(summary["connectivity"]["islands"]) == 2
    assert "not for this robot: D1" in building_table(building, connectivity(Site(building)))


def test_the_table_counts_and_joins_what_the_building_has():
    building = two_rooms()
    table = building_table(building)
    assert "Storeys (1)" in table and "Spaces (2)" in table and "Doors (1)" in table
    west, east = building.space("W"), building.space("E")
    assert f"{west.label} <-> {east.label}" in table
    assert f"Walls: {len(building.walls)} (0 glass, 0 curtain-wall parts)" in table


def test_a_name_with_control_characters_is_printed_as_text():
    building = two_rooms()
    west = replace(building.space("W"), long_name="West\x1b[2J\x07")
    hostile = replace(building, spaces=(west, building.space("E")))
    table = building_table(hostile)
    assert "\x1b" not in table and "\x07" not in table and "West" in table
