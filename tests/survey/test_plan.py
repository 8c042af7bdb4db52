"""The whole survey: the demo building and Office_A Level 1 covered room by room, the docks kept, the
rooms behind closed doors reported."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.building.robot_spec import JACKAL
from bimnav.errors import NoPathError, UnknownRoomError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex, build_occupancy_grid
from bimnav.survey import SurveyOptions, ViewpointOptions, plan_survey, tour_cost, travel_costs, travel_grid
from small_buildings import two_rooms

from .oracles import seen_by_geometry


def _storey(building, storey=None):
    grid = build_occupancy_grid(building, storey)
    return grid, RoomIndex(grid.frame, [s for s in building.spaces if s.storey == grid.storey])


def _check_plan(grid, rooms, plan, *, oracle_rooms: int, seed: int) -> None:
    """Every room reached meets 0.9 (a sample re-counted by plane geometry); the stops are the viewpoints
    once each between the docks, and the cost is theirs."""
    reached = [r for r in plan.rooms if r.room_id not in plan.unreachable]
    assert reached and all(r.met and r.share >= 0.9 for r in reached), [r.reason for r in plan.short]
    for room_id, why in plan.unreachable.items():
        assert why and not next(r for r in plan.rooms if r.room_id == room_id).poses
    rng = np.random.default_rng(seed)
    for room in rng.choice(np.array(reached, dtype=object), oracle_rooms, replace=False):
        index = next(i for i, s in enumerate(rooms.spaces) if s.id == room.room_id)
        truth = seen_by_geometry(rooms, index, grid.blocked, [p.xy for p in room.poses], JACKAL.lidar_beams,
                                 JACKAL.lidar_range_m[1])
        assert len(truth) / room.free_cells >= 0.9 - 0.003, room.label
    viewpoints = sorted(tuple(c) for r in plan.rooms for c in r.cells.tolist())
    assert sorted(s.cell for s in plan.stops[1:-1]) == viewpoints
    assert plan.stops[0].room_id is None and plan.stops[-1].room_id is None
    cells = np.array([s.cell for s in plan.stops])
    costs = travel_costs(travel_grid(grid, JACKAL), cells)
    assert plan.cost == pytest.approx(tour_cost(costs, list(range(len(cells)))))


@pytest.mark.parametrize("seed", range(3))
def test_every_room_of_the_demo_building_is_seen_to_its_target(demo_building, seed):
    grid, rooms = _storey(demo_building)
    options = SurveyOptions(viewpoints=ViewpointOptions(seed=seed), seed=seed)
    dock = rooms.spaces[seed].id
    plan = plan_survey(grid, rooms, start=dock, options=options)
    _check_plan(grid, rooms, plan, oracle_rooms=2, seed=seed)
    assert plan.stops[0].cell == plan.stops[-1].cell  # the end dock defaults to the start's


@pytest.mark.slow
def test_every_room_of_office_a_level_1_the_robot_reaches_is_seen_to_its_target(load_real):
    grid, rooms = _storey(load_real("Office_A_20110811.ifc"), "Level 1")
    for seed in range(2):
        options = SurveyOptions(viewpoints=ViewpointOptions(seed=seed), seed=seed)
        plan = plan_survey(grid, rooms, start=rooms.spaces[0].id, options=options)
        _check_plan(grid, rooms, plan, oracle_rooms=3, seed=seed)
        assert len(plan.unreachable) <= 3  # two small rooms whose doors the robot does not fit through


def test_a_room_behind_a_closed_door_is_reported_with_the_door():
    building = two_rooms()
    grid = build_occupancy_grid(building, closed_doors=["D1"])
    rooms = RoomIndex(grid.frame, building.spaces)
    plan = plan_survey(grid, rooms, start=Pose2D(2.0, 2.0))
    assert plan.unreachable == {"E": "East: behind closed door D1"}
    assert {s.room_id for s in plan.stops} == {None, "W"}
    with pytest.raises(NoPathError, match="end dock"):
        plan_survey(grid, rooms, start=Pose2D(2.0, 2.0), end="East")


def test_a_list_of_rooms_and_their_own_targets_are_kept():
    building = two_rooms()
    grid = build_occupancy_grid(building)
    rooms = RoomIndex(grid.frame, building.spaces)
    plan = plan_survey(grid, rooms, start="West", end=Pose2D(7.0, 1.0), room_ids=["East"], coverage={"E": 0.5})
    (room,) = plan.rooms
    assert room.room_id == "E" and room.target == 0.5 and room.share >= 0.5
    assert plan.stops[-1].pose.x_m == pytest.approx(7.0, abs=0.05)
    with pytest.raises(UnknownRoomError):
        plan_survey(grid, rooms, start="West", room_ids=["Attic"])
