"""The door check on two rooms: an element across the doorway is the door, closed; one before it that
leaves the robot no way through blocks it (with the floor near it that no beam saw empty counted as more
of it); one elsewhere, or none, is nothing."""

from __future__ import annotations

import pytest
from shapely.geometry import box
from shapely.ops import unary_union

from bimnav.grid import rasterize
from bimnav.navigation import Site
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_finder import DeviationFinder
from bimnav.navigation.deviation_record import DOOR_BLOCKED, DOOR_CLOSED
from bimnav.navigation.element_finder import ElementFinder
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


STACK = box(4.35, 1.2, 5.35, 2.8)  # pallets before the doorway, 0.25 m off the wall: no way through
# what the lidar returned from, seen from the south-east: the stack's east and south faces, whose hull
# leaves its north-west half (and a way round it to the door) free
FACES = unary_union([box(5.25, 1.2, 5.35, 2.8), box(4.35, 1.2, 5.35, 1.3)]).convex_hull


def _seen_empty_but(site, grid, hidden):
    """An element finder whose beams saw the floor empty everywhere but on ``hidden``."""
    finder = ElementFinder(site, grid)
    finder.log_odds[:] = -1.0
    finder.log_odds[rasterize(grid.frame, [hidden])] = 0.0
    return finder


@pytest.mark.parametrize(("stands", "shape", "kind"), [
    (STACK, FACES, DOOR_BLOCKED),  # the far side never seen empty: more of the stack, the way closed
    (FACES, FACES, None),  # the far side seen empty: what was seen is all there is, the way is open
    (box(4.3, 1.0, 4.6, 1.4), box(4.3, 1.0, 4.6, 1.4), None)])  # one box, room to pass it
def test_the_floor_behind_an_element_that_no_beam_saw_empty_counts_as_more_of_it(stands, shape, kind):
    site = Site(two_rooms(door_width_m=0.9))
    grid = site.grid("L0")
    assert [d.kind for d in DeviationFinder(site, grid).doors.deviations([element("N1", FACES)])] == []  # faces alone
    doors = DeviationFinder(site, grid, elements=_seen_empty_but(site, grid, stands)).doors
    assert [d.kind for d in doors.deviations([element("N1", shape)])] == ([kind] if kind else [])
