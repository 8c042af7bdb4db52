"""The partition check on two rooms: a long thin element where the model has free floor is a partition,
two pieces of one are one; one too short, one along a BIM wall, or a door's closed leaf is none."""

from __future__ import annotations

import pytest
from shapely.geometry import box

from bimnav.navigation import Site
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_finder import DeviationFinder
from bimnav.navigation.deviation_record import EXTRA_PARTITION
from small_buildings import two_rooms


def element(id_: str, shape, scans: int = 8, poses: int = 6) -> dict:
    return {"id": id_, "storey": "L0", "footprint_wkt": shape.wkt, "scans": scans, "poses": poses,
            "points": 40, "first_s": 3.0, "last_s": 9.0}


@pytest.fixture(scope="module")
def check():
    site = Site(two_rooms())
    return DeviationFinder(site, site.grid("L0"), config=DeviationConfig()).partitions


@pytest.mark.parametrize(("pieces", "length_m"), [([(1.0, 3.0)], 2.0), ([(0.8, 1.9), (2.1, 3.0)], 2.2)])
def test_a_long_thin_element_in_the_west_room_is_a_partition_and_pieces_of_it_are_one(check, pieces, length_m):
    elements = [element(f"N{i}", box(x0, 1.95, x1, 2.05)) for i, (x0, x1) in enumerate(pieces)]
    found = check.deviations(elements, set())
    assert list(found) == [f"{EXTRA_PARTITION}:N0"]
    partition = found[f"{EXTRA_PARTITION}:N0"]
    assert partition.global_ids == ("W",) and partition.element is None
    assert f"a partition {length_m:.2f} m long in West" in partition.summary
    assert partition.confidence == pytest.approx(8 / 16)  # 8 of the 16 scans that make it sure, 6 of 6 poses
    assert (partition.first_s, partition.last_s) == (3.0, 9.0)


@pytest.mark.parametrize("shape", [box(1.0, 1.95, 2.2, 2.05),  # too short
                                   box(1.0, 1.0, 3.0, 1.6),  # too wide
                                   box(0.8, 0.3, 3.2, 0.4)])  # along the south wall: that wall, seen off
def test_a_short_a_wide_or_a_wall_s_double_element_is_no_partition(check, shape):
    assert check.deviations([element("N1", shape)], set()) == {}


def test_an_element_that_is_a_door_s_closed_leaf_is_no_partition(check):
    assert check.deviations([element("N1", box(1.0, 1.95, 3.0, 2.05))], {"N1"}) == {}
