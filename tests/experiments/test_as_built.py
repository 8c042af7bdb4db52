"""The as-built experiment's scoring: which reported deviation matches which known difference, and
precision and recall counted by hand on small cases."""

from __future__ import annotations

from shapely.geometry import LineString, box

from bimnav.experiments.as_built import TOUR, matches, precision_recall
from bimnav.navigation.deviation_record import DOOR_BLOCKED, DOOR_CLOSED, EXTRA_PARTITION, WALL_NOT_BUILT, Deviation


def _found(kind: str, element: str | None = None, footprint=None) -> Deviation:
    footprint = footprint if footprint is not None else box(0.0, 0.0, 0.1, 0.1)
    centre = footprint.centroid
    return Deviation(f"{kind}:{element}", kind, "S", element, (element,) if element else (), footprint.wkt,
                     centre.x, centre.y, 0.9, {}, 0.0, 1.0, "seen")


PARTITION = LineString([(2.0, 1.0), (2.0, 4.0)]).buffer(0.05)  # a 3 m partition the design lacks


def test_a_partition_matches_where_each_lies_within_0_3_m_of_the_other():
    assert matches(_found(EXTRA_PARTITION, footprint=PARTITION), (EXTRA_PARTITION, PARTITION))
    shifted = LineString([(2.2, 1.0), (2.2, 4.0)]).buffer(0.05)  # 0.2 m aside: within
    assert matches(_found(EXTRA_PARTITION, footprint=shifted), (EXTRA_PARTITION, PARTITION))
    away = LineString([(2.5, 1.0), (2.5, 4.0)]).buffer(0.05)  # 0.5 m aside: not the same partition
    assert not matches(_found(EXTRA_PARTITION, footprint=away), (EXTRA_PARTITION, PARTITION))
    # the seen one must reach within 0.3 m of the known one's middle (y = 2.5) and lie within 0.3 m of it
    assert matches(_found(EXTRA_PARTITION, footprint=LineString([(2.0, 1.0), (2.0, 2.3)]).buffer(0.05)),
                   (EXTRA_PARTITION, PARTITION))
    short = LineString([(2.0, 1.0), (2.0, 2.1)]).buffer(0.05)  # ends 0.4 m short of the middle
    assert not matches(_found(EXTRA_PARTITION, footprint=short), (EXTRA_PARTITION, PARTITION))
    longer = LineString([(2.0, 1.0), (2.0, 5.0)]).buffer(0.05)  # 1 m past the known end
    assert not matches(_found(EXTRA_PARTITION, footprint=longer), (EXTRA_PARTITION, PARTITION))
    assert not matches(_found(WALL_NOT_BUILT, footprint=PARTITION), (EXTRA_PARTITION, PARTITION))


def test_a_wall_or_door_matches_by_its_global_id_and_a_blocked_door_also_as_closed():
    assert matches(_found(WALL_NOT_BUILT, "W1"), (WALL_NOT_BUILT, "W1"))
    assert not matches(_found(WALL_NOT_BUILT, "W2"), (WALL_NOT_BUILT, "W1"))
    assert matches(_found(DOOR_BLOCKED, "D1"), (DOOR_BLOCKED, "D1"))
    assert matches(_found(DOOR_CLOSED, "D1"), (DOOR_BLOCKED, "D1"))
    assert not matches(_found(WALL_NOT_BUILT, "D1"), (DOOR_BLOCKED, "D1"))


def test_precision_and_recall_count_the_matches():
    known = [(WALL_NOT_BUILT, "W1"), (EXTRA_PARTITION, PARTITION), (DOOR_BLOCKED, "D1")]
    found = [_found(WALL_NOT_BUILT, "W1"), _found(DOOR_CLOSED, "D1"), _found(WALL_NOT_BUILT, "W9")]
    assert precision_recall(found, known) == (2 / 3, 2 / 3)  # W9 is no difference; the partition was missed
    assert precision_recall([], known) == (1.0, 0.0)  # nothing claimed, nothing found
    assert precision_recall(found[:1], [(WALL_NOT_BUILT, "W1")]) == (1.0, 1.0)
    assert precision_recall(found[:1], []) == (0.0, 1.0)  # every claim false where nothing differs


def test_the_tour_visits_rooms_of_the_demo_building_once_each_and_ends_where_it_starts(demo_building):
    from bimnav.experiments.as_built import START

    rooms = {s.label for s in demo_building.spaces}
    assert set(TOUR) <= rooms and len(set(TOUR)) == len(TOUR) >= len(rooms) - 1 and TOUR[-1] == START
