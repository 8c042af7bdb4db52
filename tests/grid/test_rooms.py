"""RoomIndex and RoomTrail on hand-drawn rooms: cell counts from the rooms' areas, the rooms a walk
enters in order, its length summed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import box

from bimnav.building import Space
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex, RoomTrail
from bimnav.grid.frame import GridFrame

FRAME = GridFrame(origin_x_m=0.0, origin_y_m=0.0, resolution_m=0.1, rows=50, cols=120)
# three rooms in a row along x, a 0.2 m wall between each: A [0.2, 4], B [4.2, 8], C [8.2, 11.8]; y [0.2, 4.8]
ROOMS = [Space("A", "A", "Office A", "S", box(0.2, 0.2, 4.0, 4.8)),
         Space("B", "B", "Corridor B", "S", box(4.2, 0.2, 8.0, 4.8)),
         Space("C", "C", "Lab C", "S", box(8.2, 0.2, 11.8, 4.8))]


@pytest.fixture(scope="module")
def rooms():
    return RoomIndex(FRAME, ROOMS)


def test_each_room_covers_its_area_in_cells(rooms):
    for i, space in enumerate(ROOMS):
        expected = space.footprint.area / FRAME.resolution_m ** 2
        # the cells whose centres lie inside (or on) the outline: within one ring of cells of the area
        x0, y0, x1, y1 = space.footprint.bounds
        perimeter_cells = 2 * ((x1 - x0) + (y1 - y0)) / FRAME.resolution_m
        assert abs(rooms.cells[i] - expected) <= perimeter_cells, space.id
        assert rooms.cells[i] == (rooms.of == i).sum()


@pytest.mark.parametrize("seed", range(5))
def test_room_at_equals_point_in_box_away_from_the_outlines(rooms, seed):
    rng = np.random.default_rng(seed)
    checked = 0
    for x, y in rng.uniform([0.0, 0.0], [12.0, 5.0], size=(300, 2)).tolist():
        inside = [s for s in ROOMS if s.footprint.buffer(-0.11).contains(box(x, y, x, y).centroid)]
        near_edge = any(s.footprint.exterior.distance(box(x, y, x, y).centroid) < 0.11 for s in ROOMS)
        if near_edge:
            continue  # a cell astride an outline may go either way
        found = rooms.room_at(x, y)
        assert found == (inside[0] if inside else None), (x, y)
        checked += 1
    assert checked >= 200  # most points lie clear of an outline


def test_points_in_walls_or_off_the_grid_are_in_no_room(rooms):
    assert rooms.room_at(4.1, 2.0) is None  # in the wall between A and B
    assert rooms.room_at(-3.0, 2.0) is None and rooms.index_at(50.0, 50.0) is None
    assert rooms.index_at(6.0, 2.0) == 1


def test_trail_counts_rooms_in_order_hazard_entries_and_its_length(rooms):
    hazards = {"B"}
    trail = RoomTrail(rooms, lambda: hazards)
    # A → B → A → B → C along y = 2, in 0.2 m steps, then a step back into C's far end
    xs = [*np.arange(2.0, 6.0, 0.2), *np.arange(6.0, 2.0, -0.2), *np.arange(2.0, 10.0, 0.2)]
    poses = [Pose2D(float(x), 2.0) for x in xs]
    for pose in poses:
        trail.observe(pose)
    assert trail.rooms_visited == ["Office A", "Corridor B", "Office A", "Corridor B", "Lab C"]
    assert trail.hazard_crossings == 2
    expected = sum(math.dist(a.xy, b.xy) for a, b in zip(poses, poses[1:]))
    assert trail.distance_m == pytest.approx(expected, abs=1e-9)
    assert len(trail.trail()) == len(poses)


def test_trail_keeps_a_point_every_five_centimetres_and_not_the_way_between_storeys(rooms):
    trail = RoomTrail(rooms, set)
    for x in np.arange(1.0, 2.0, 0.01):  # 1 cm steps: only those past 5 cm of the last kept point count
        trail.observe(Pose2D(float(x), 1.0))
    kept = trail.trail()
    assert np.all(np.diff(kept[:, 0]) > 0.05 - 1e-9) and np.all(np.diff(kept[:, 0]) < 0.07)
    assert trail.distance_m == pytest.approx(kept[-1, 0] - kept[0, 0])
    before = trail.distance_m
    trail.enter_storey(rooms)  # set down elsewhere: the jump is no distance
    trail.observe(Pose2D(10.0, 4.0))
    assert trail.distance_m == before
    trail.observe(Pose2D(10.0, 3.0))
    assert trail.distance_m == pytest.approx(before + 1.0)
    assert trail.rooms_visited == ["Office A", "Lab C"]
