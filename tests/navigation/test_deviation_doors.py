"""The door check on two rooms: an element across the doorway is the door, closed; one before it that
leaves the robot no way through blocks it; one elsewhere, or none, is nothing."""

from __future__ import annotations

import pytest
from shapely.geometry import box

from bimnav.navigation import Site
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_finder import DeviationFinder
from bimnav.navigation.deviation_record import DOOR_BLOCKED, DOOR_CLOSED
from small_buildings import two_rooms


def element(id_: str, shape) -> dict:
    return {"id": id_, "storey": "L0", "footprint_wkt": shape.wkt, "scans": 16, "poses": 3, "points": 40,
            "first_s": 1.0, "last_s": 4.0}


@pytest.fixture(scope="module")
def check():
    site = Site(two_rooms(door_width_m=0.9))
    return DeviationFinder(site, site.grid("L0"), config=DeviationConfig()).doors


def test_an_element_across_the_doorway_is_the_door_closed(check):
    [closed] = check.deviations([element("N1", box(3.95, 1.6, 4.05, 2.4))])
    assert (closed.id, closed.kind, closed.element, closed.global_ids) == (f"{DOOR_CLOSED}:D1", DOOR_CLOSED, "D1",
                                                                          ("D1", "W", "E"))
    assert closed.confidence == pytest.approx(3 / 6) and closed.evidence["elements"] == ["N1"]


@pytest.mark.parametrize(("shape", "kind"), [(box(4.3, 0.1, 4.6, 3.9), DOOR_BLOCKED),  # a wall of boxes beyond it
                                             (box(4.3, 1.0, 4.6, 1.4), None),  # one box, room to pass it
                                             (box(6.5, 1.5, 7.0, 2.5), None)])  # far from the door
def test_an_element_before_the_door_blocks_it_only_when_the_robot_cannot_get_through(check, shape, kind):
    found = check.deviations([element("N1", shape)])
    assert [d.kind for d in found] == ([kind] if kind else [])


def test_no_elements_no_door_deviations(check):
    assert check.deviations([]) == []
