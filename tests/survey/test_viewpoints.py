"""Viewpoints: what they see is checked by plane geometry, the cover against brute force, and a room whose
target cannot be met says so."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from shapely.geometry import box

from bimnav.building import Building, Space, Wall
from bimnav.building.robot_spec import JACKAL
from bimnav.errors import BimnavError
from bimnav.grid import RoomIndex, build_occupancy_grid
from bimnav.survey import ViewpointOptions, greedy_cover, plan_viewpoints, travel_grid
from bimnav.survey.viewpoints import SURVEY_RANGE_M
from small_buildings import STOREY, two_rooms

from .oracles import seen_by_geometry


def _wall(id_: str, x0: float, y0: float, x1: float, y1: float) -> Wall:
    return Wall(id_, id_, STOREY.id, box(x0, y0, x1, y1), 0.0, 3.0, ("Concrete",), False)


def room_with_a_slot() -> Building:
    """One 4 × 4 m room, a fin wall at x = 3.2–3.4 from the floor's south side up to y = 3.5, so that
    a 0.5 m wide slot east of it opens only through a 0.4 m gap at its north end: the robot fits in
    neither, and the lidar sees into the slot only through the gap."""
    room = Space("R", "1", "Room", STOREY.id, box(0.1, 0.1, 3.9, 3.9))
    walls = (_wall("s", -0.1, -0.1, 4.1, 0.1), _wall("n", -0.1, 3.9, 4.1, 4.1), _wall("w", -0.1, -0.1, 0.1, 4.1),
             _wall("e", 3.9, -0.1, 4.1, 4.1), _wall("fin", 3.2, 0.1, 3.4, 3.5))
    return Building("slot", "IFC4", "-", (STOREY,), (room,), (), walls)


def _plan(building: Building, target: float, seed: int):
    grid = build_occupancy_grid(building)
    rooms = RoomIndex(grid.frame, building.spaces)
    stand = travel_grid(grid, JACKAL).standable
    planned = plan_viewpoints(rooms, grid.blocked, stand, JACKAL, list(range(len(rooms.spaces))),
                              [target] * len(rooms.spaces), options=ViewpointOptions(seed=seed))
    return grid, rooms, stand, planned


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_cells_seen_are_those_the_beams_cross_by_plane_geometry(seed):
    grid, rooms, stand, planned = _plan(two_rooms(), 0.99, seed)
    for index, room in enumerate(planned):
        truth = seen_by_geometry(rooms, index, grid.blocked, [p.xy for p in room.poses], JACKAL.lidar_beams,
                                 JACKAL.lidar_range_m[1])
        ours = {tuple(c) for c in room.seen.tolist()}
        theirs = {tuple(c) for c in truth.tolist()}
        assert len(ours ^ theirs) <= 0.002 * room.free_cells, room.label
        assert abs(len(theirs) / room.free_cells - room.share) <= 0.002
        assert room.cells.size and stand[room.cells[:, 0], room.cells[:, 1]].all()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_room_of_two_rooms_reaches_its_target_with_few_poses(seed):
    _, _, _, planned = _plan(two_rooms(), 0.9, seed)
    for room in planned:
        assert room.met and room.share >= 0.9
        assert len(room.poses) == 1  # a bare 4 m room: the middle sees it all


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_room_whose_target_cannot_be_met_says_so_with_the_share_it_can_reach(seed):
    grid, rooms, _, planned = _plan(room_with_a_slot(), 0.95, seed)
    (room,) = planned
    slot = rooms.frame.to_cells(np.array([[3.65, 1.0]]))[0]
    assert not grid.blocked[tuple(slot)]
    truth = seen_by_geometry(rooms, 0, grid.blocked, [p.xy for p in room.poses], JACKAL.lidar_beams,
                             JACKAL.lidar_range_m[1])
    assert not room.met
    assert room.share == pytest.approx(len(truth) / room.free_cells, abs=0.003)
    assert room.share <= room.reachable_share < 0.95
    assert f"{room.reachable_share:.1%}" in room.reason and "95%" in room.reason
    assert room.share >= room.reachable_share - 1e-9  # what all candidates see, the chosen ones see


def test_the_greedy_cover_meets_the_need_and_keeps_no_pose_it_could_drop():
    for seed in range(20):
        rng = np.random.default_rng(seed)
        seen = rng.random((7, 12)) < 0.35
        need = int(seen.any(axis=0).sum() * 0.8)
        chosen, count = greedy_cover(seen, need)
        assert count == int(seen[chosen].any(axis=0).sum()) >= need
        for k in chosen:
            others = [c for c in chosen if c != k]
            assert not others or seen[others].any(axis=0).sum() < need
        fewest = next(size for size in range(len(seen) + 1) for rows in itertools.combinations(range(len(seen)), size)
                      if seen[list(rows)].any(axis=0).sum() >= need)
        assert fewest <= len(chosen) <= fewest + 2  # greedy is within ln(N) of the fewest; here, in practice, 2


def test_a_target_outside_0_1_is_refused():
    with pytest.raises(BimnavError, match="share"):
        _plan(two_rooms(), 1.5, 0)


def corridor() -> Building:
    """One 16 × 2 m corridor: from its middle, a 360-beam lidar sees it all, but only out to 8 m."""
    room = Space("C", "1", "Corridor", STOREY.id, box(0.1, 0.1, 15.9, 1.9))
    walls = (_wall("s", -0.1, -0.1, 16.1, 0.1), _wall("n", -0.1, 1.9, 16.1, 2.1), _wall("w", -0.1, -0.1, 0.1, 2.1),
             _wall("e", 15.9, -0.1, 16.1, 2.1))
    return Building("corridor", "IFC4", "-", (STOREY,), (room,), (), walls)


def test_the_floor_counts_as_seen_within_the_survey_range_only():
    building = corridor()
    grid = build_occupancy_grid(building)
    rooms = RoomIndex(grid.frame, building.spaces)
    stand = travel_grid(grid, JACKAL).standable
    (room,) = plan_viewpoints(rooms, grid.blocked, stand, JACKAL, [0], [0.95], options=ViewpointOptions())
    truth = seen_by_geometry(rooms, 0, grid.blocked, [p.xy for p in room.poses], JACKAL.lidar_beams, SURVEY_RANGE_M)
    assert room.met and abs(len(truth) / room.free_cells - room.share) <= 0.003
    assert len(room.poses) >= 2  # to 6 m a pose sees 12 m of it at most, and 95 % of it is 15 m
    (far,) = plan_viewpoints(rooms, grid.blocked, stand, JACKAL, [0], [0.95],
                             options=ViewpointOptions(range_m=JACKAL.lidar_range_m[1]))
    assert len(far.poses) <= len(room.poses)
    with pytest.raises(BimnavError, match="range"):
        ViewpointOptions(range_m=0.0)
