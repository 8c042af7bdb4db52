"""The occupancy grid and its layers, on the demo building (whose layout is known exactly)."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

from bimnav.building import Building, Storey, Wall
from bimnav.errors import GridError, NoPathError
from bimnav.grid import astar, build_occupancy_grid, planning_costs


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


def _at(grid, layer, x, y):
    return layer[grid.frame.to_cell(x, y)]


def test_walls_are_occupied_doors_open_and_outside_unknown(grid, demo_building):
    assert _at(grid, grid.occupied, 0.0, 12.0)  # west facade
    assert _at(grid, grid.occupied, 10.0, 0.0)  # the curtain wall's 3 cm panels do not slip through
    assert not _at(grid, grid.occupied, *demo_building.door("D02").centre)
    assert not _at(grid, grid.occupied | grid.unknown, 2.0, 12.0)
    assert _at(grid, grid.unknown, -0.8, 12.0) and not _at(grid, grid.unknown, 20.0, 10.5)
    assert _at(grid, grid.occupied, 34.0, 8.0)  # a column


def test_world_and_cells_convert_both_ways(grid):
    points = np.array([[2.0, 12.0], [36.0, 1.5], [41.9, 23.9]])
    back = grid.frame.to_world(grid.frame.to_cells(points))
    assert np.abs(back - points).max() <= grid.frame.resolution_m / 2 + 1e-9
    with pytest.raises(GridError, match="outside"):
        grid.frame.check(grid.frame.to_cell(500.0, 0.0), "goal")


def test_layers_glass_keepout_and_speed(demo_building):
    hall = demo_building.space("HALL CENTRAL")
    grid = build_occupancy_grid(demo_building, hazards=[hall.id])
    assert _at(grid, grid.glass_zone, 15.0, 1.0) and not _at(grid, grid.glass_zone, 8.0, 17.0)
    assert _at(grid, grid.keepout, *hall.interior_point) and not _at(grid, grid.keepout, 2.0, 12.0)
    assert _at(grid, grid.speed, 15.0, 1.0) < 1.0 and _at(grid, grid.speed, 8.0, 17.0) == 1.0
    assert _at(grid, grid.speed, *demo_building.door("D07").centre) < 1.0


def test_closing_doors_cuts_the_grid(demo_building):
    grid = build_occupancy_grid(demo_building)
    essai = demo_building.space("SALLE D'ESSAI")
    start, goal = grid.frame.to_cell(2.0, 12.0), grid.frame.to_cell(*essai.interior_point)
    costs = planning_costs(grid)
    astar(~np.isfinite(costs), start, goal, cost=costs)
    grid.set_door_closed(demo_building.door("D11").id)  # SALLE D'ESSAI's only door
    costs = planning_costs(grid)
    with pytest.raises(NoPathError):
        astar(~np.isfinite(costs), start, goal, cost=costs)
    grid.set_door_closed(demo_building.door("D11").id, False)
    costs = planning_costs(grid)
    assert astar(~np.isfinite(costs), start, goal, cost=costs).cost > 0


def test_only_elements_in_the_robot_band_are_obstacles():
    storey = Storey("S", "L0", 10.0)
    low = Wall("low", "parapet", "S", box(0, 0, 4, 0.2), 10.0, 10.6, (), False)
    high = Wall("high", "bulkhead", "S", box(0, 2, 4, 2.2), 12.4, 13.0, (), False)
    building = Building("b", "-", "-", (storey,), (), (), (low, high))
    grid = build_occupancy_grid(building, "L0")
    assert _at(grid, grid.occupied, 2.0, 0.1) and not _at(grid, grid.occupied, 2.0, 2.1)
    raised = build_occupancy_grid(building, "L0", band_m=(2.0, 3.0))
    assert _at(raised, raised.occupied, 2.0, 2.1) and not _at(raised, raised.occupied, 2.0, 0.1)


def test_inflation_keeps_the_robot_centre_off_the_walls(grid):
    costs = planning_costs(grid, radius_m=0.2, margin_m=0.05)
    assert not np.isfinite(costs[grid.frame.to_cell(2.0, 0.2)])  # 5 cm from the south wall's face (y = 0.15)
    assert np.isfinite(costs[grid.frame.to_cell(2.0, 1.0)])
    free = costs[np.isfinite(costs)]
    assert free.min() >= 1.0
