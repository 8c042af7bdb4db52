import pytest
from shapely.geometry import box

from bimnav.building import Building, Space
from bimnav.errors import UnknownRoomError


def _building(*spaces):
    return Building(name="t", schema="IFC4", source="-", storeys=(), spaces=spaces, doors=(), walls=())


def test_rooms_are_found_by_id_name_or_long_name_case_insensitively():
    a = Space("id-a", "101", "Kitchen", None, box(0, 0, 2, 2))
    b = Space("id-b", "102", "Hall", None, box(2, 0, 4, 2))
    building = _building(a, b)
    assert building.space("id-b") is b
    assert building.space("101") is a
    assert building.space("  kitchen ") is a


def test_unknown_and_ambiguous_rooms_name_the_problem():
    a = Space("id-a", "1", "Bedroom", None, box(0, 0, 2, 2))
    b = Space("id-b", "2", "Bedroom", None, box(2, 0, 4, 2))
    building = _building(a, b)
    with pytest.raises(UnknownRoomError, match="no room called 'Attic'"):
        building.space("Attic")
    with pytest.raises(UnknownRoomError, match="did you mean 'Bedroom'"):
        building.space("Bedrom")
    with pytest.raises(UnknownRoomError, match="(?s)2 rooms are called 'Bedroom'.*id-a.*id-b"):
        building.space("Bedroom")


def test_interior_point_is_inside_even_for_a_u_shaped_room():
    u_shape = box(0, 0, 6, 6).difference(box(1, 1, 5, 6))
    space = Space("u", "U", "", None, u_shape)
    assert not u_shape.contains(u_shape.centroid)
    assert space.footprint.contains(__import__("shapely").geometry.Point(space.interior_point))
