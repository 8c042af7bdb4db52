"""bounding_summary against hand-computed answers on a 4 m × 3 m room."""

import pytest
from shapely.geometry import box

from bimnav.building.boundaries import Boundary, bounding_summary

ROOM = box(0, 0, 4, 3)  # perimeter 14 m


def test_a_glass_south_wall_glazes_its_share_of_the_outline():
    walls = [
        Boundary(box(-0.1, -0.2, 4.1, 0.0), ("Glass",), True),  # south, 4 m
        Boundary(box(-0.2, 3.0, 4.2, 3.2), ("Concrete",), False),  # north
        Boundary(box(-0.2, -0.2, 0.0, 3.2), ("Gypsum board",), False),  # west
        Boundary(box(4.0, -0.2, 4.2, 3.2), ("Gypsum board",), False),  # east
    ]
    materials, glazed = bounding_summary(ROOM, walls)
    assert glazed == pytest.approx(4 / 14, abs=0.01)
    assert materials[0] == "Gypsum board"  # 6 m of it, more than either other material
    assert set(materials) == {"Glass", "Concrete", "Gypsum board"}


def test_a_wall_meeting_the_room_end_on_at_a_corner_does_not_count():
    walls = [Boundary(box(4.0, -3.0, 4.15, 0.0), ("Glass",), True)]  # runs away from the corner (4, 0)
    assert bounding_summary(ROOM, walls) == ((), 0.0)
