"""Room and door labels: unique in a building, and made of what the model calls the room."""

from dataclasses import replace

import pytest
from shapely.geometry import box

from bimnav.building import Building, Door, LinkSource, Space, Storey
from bimnav.errors import UnknownRoomError


def _room(id_, name, long_name, storey=None, x=0.0):
    return Space(id_, name, long_name, storey, box(x, 0, x + 2, 2))


def _door(id_, name, spaces, tag=""):
    return Door(id_, name, None, (0.0, 0.0), 0.9, 2.1, (0.0, 1.0), "SINGLE_SWING_LEFT", spaces,
                LinkSource.SPACE_BOUNDARY, tag=tag)


def _building(spaces, doors=(), storeys=()):
    return Building(name="t", schema="IFC4", source="-", storeys=tuple(storeys), spaces=tuple(spaces),
                    doors=tuple(doors), walls=())


def _labels(building):
    return [s.label for s in building.spaces]


def test_a_long_name_no_other_room_has_is_the_label():
    building = _building([_room("a", "101", "Kitchen"), _room("b", "102", "Hall", x=2)])
    assert _labels(building) == ["Kitchen", "Hall"]


def test_rooms_sharing_a_long_name_are_told_apart_by_their_number():
    building = _building([_room("a", "11", "Office"), _room("b", "12", "Office", x=2), _room("c", "13", "Kitchen", x=4)])
    assert _labels(building) == ["11 · Office", "12 · Office", "Kitchen"]


def test_a_long_name_every_room_has_gives_way_to_the_name():
    rooms = [_room(f"id{i}", f"R{i}", "oldSpaceGuids_", x=2 * i) for i in range(5)]
    assert _labels(_building(rooms)) == ["R0", "R1", "R2", "R3", "R4"]


def test_a_long_name_most_but_not_nearly_all_rooms_have_is_kept_beside_the_number():
    # 13 of 19 spaces of AC90R1-niedriha are "Technik": a room type, not an artefact
    rooms = [_room(f"t{i}", str(i), "Technik", x=2 * i) for i in range(13)]
    rooms += [_room(f"o{i}", str(20 + i), f"Room {i}", x=40 + 2 * i) for i in range(6)]
    labels = _labels(_building(rooms))
    assert labels[:3] == ["0 · Technik", "1 · Technik", "2 · Technik"]
    assert labels[13:15] == ["Room 0", "Room 1"]


def test_an_empty_long_name_falls_back_to_the_name_then_the_id():
    building = _building([_room("a", "101", ""), _room("b", "", "", x=2)])
    assert _labels(building) == ["101", "b"]


def test_labels_that_still_clash_get_the_storey_then_the_id():
    storeys = [Storey("s0", "Keller", 0.0), Storey("s1", "Erdgeschoss", 3.0)]
    rooms = [_room("a", "15", "Technik", "s0"), _room("b", "15", "Technik", "s1"),
             _room("c", "16", "Technik", "s1"), _room("d", "16", "Technik", "s1", x=2),
             _room("e", "1", "WC", "s0"), _room("f", "2", "Garage", "s1")]
    assert _labels(_building(rooms, storeys=storeys)) == [
        "15 · Technik (Keller)", "15 · Technik (Erdgeschoss)",
        "16 · Technik (Erdgeschoss) [c]", "16 · Technik (Erdgeschoss) [d]", "WC", "Garage"]


def test_a_unique_long_name_that_is_another_rooms_name_gets_its_number():
    building = _building([_room("a", "5", "Kitchen"), _room("b", "Kitchen", "", x=2)])
    assert _labels(building) == ["5 · Kitchen", "Kitchen"]


def test_labels_differ_even_in_case():
    building = _building([_room("a", "1", "Office"), _room("b", "2", "OFFICE", x=2)])
    assert _labels(building) == ["1 · Office", "2 · OFFICE"]


def test_a_room_is_found_by_its_label_as_well_as_its_id_name_and_long_name():
    rooms = [_room("a", "11", "Office"), _room("b", "12", "Office", x=2), _room("c", "13", "Kitchen", x=4)]
    building = _building(rooms)
    assert building.space("12 · office").id == "b"
    assert building.space("12").id == "b"
    assert building.space("kitchen").id == "c"
    assert building.space("b").id == "b"
    with pytest.raises(UnknownRoomError, match="(?s)'11 · Office' on .*'12 · Office' on "):
        building.space("Office")


def test_an_unknown_room_is_answered_with_labels_that_can_be_told_apart():
    rooms = [_room(f"id{i}", f"R{i}", "oldSpaceGuids_", x=2 * i) for i in range(4)]
    with pytest.raises(UnknownRoomError, match="did you mean 'R1'") as raised:
        _building(rooms).space("R1x")
    assert "oldSpaceGuids_" not in str(raised.value)


def test_a_space_keeps_its_own_label_outside_a_building_and_is_relabelled_inside_another():
    office = [_room("a", "11", "Office"), _room("b", "12", "Office", x=2)]
    building = _building(office)
    assert building.spaces[0].label == "11 · Office"
    assert office[0].label == "Office"  # the caller's space is not changed
    alone = _building([building.spaces[0]])
    assert alone.spaces[0].label == "Office"
    renamed = _building([replace(building.spaces[0], long_name="Lab"), building.spaces[1]])
    assert _labels(renamed) == ["Lab", "Office"]
    assert building.spaces[0] == office[0]  # a label is not part of a space's value


def test_a_door_is_labelled_by_its_name_and_the_rooms_it_joins():
    rooms = [_room("a", "11", "Office"), _room("b", "12", "Office", x=2), _room("c", "13", "Kitchen", x=4)]
    doors = [_door("d1", "D01", ("a", "c")), _door("d2", "", ("b",), tag="150173"), _door("d3", "", ())]
    building = _building(rooms, doors)
    assert [d.label for d in building.doors] == ["D01: 11 · Office ↔ Kitchen", "150173: 12 · Office", "door"]
    assert building.door("d01: 11 · office ↔ kitchen").id == "d1"
    assert building.door("D01").id == "d1"


def test_doors_that_read_alike_get_their_ids():
    rooms = [_room("a", "1", "Hall"), _room("b", "2", "Kitchen", x=2)]
    doors = [_door("d1", "Door", ("a", "b")), _door("d2", "Door", ("a", "b")), _door("d3", "Door", ("a",))]
    labels = [d.label for d in _building(rooms, doors).doors]
    assert labels == ["Door: Hall ↔ Kitchen [d1]", "Door: Hall ↔ Kitchen [d2]", "Door: Hall"]


@pytest.mark.parametrize("name", ["duplex.ifc", "AC90R1-niedriha-V2-2x3.ifc", "ExampleHOM.ifc", "Office_A_20110811.ifc",
                                  "AC11-Institute-Var-2-IFC.ifc"])
def test_every_room_and_door_of_a_real_model_has_its_own_label(load_real, name):
    building = load_real(name)
    labels = [s.label for s in building.spaces]
    assert len({label.casefold() for label in labels}) == len(labels) == len(building.spaces) > 0
    for space in building.spaces:  # made of what the model calls the room
        assert (space.long_name or space.name) in space.label
        assert building.space(space.label) is space
    door_labels = [d.label for d in building.doors]
    assert len({label.casefold() for label in door_labels}) == len(door_labels)


def test_the_duplexs_mirrored_flats_are_told_apart_by_room_number(load_real):
    # CATALOG.md: each space name of duplex.ifc appears twice (two mirrored flats, A and B)
    labels = {s.label for s in load_real("duplex.ifc").spaces}
    assert {"A103 · Kitchen", "B103 · Kitchen", "A102 · Living Room", "B102 · Living Room"} <= labels
