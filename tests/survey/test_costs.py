"""Travel costs: the grid's least costs (A* on the pooled grid says so), closed doors cut, hazards priced."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.building.robot_spec import JACKAL
from bimnav.grid import astar_on_costs, build_occupancy_grid
from bimnav.survey import travel_costs, travel_grid, unreachable_from
from bimnav.survey.costs import pool
from small_buildings import two_rooms


def _astar(travel, a, b) -> float:
    pa, pb = tuple(int(v) for v in travel.pooled(a)[0]), tuple(int(v) for v in travel.pooled(b)[0])
    if pa == pb:
        return 0.0
    finite = travel.costs[np.isfinite(travel.costs)]
    return astar_on_costs(travel.costs, pa, pb, min_cost=float(finite.min())).cost * travel.resolution_m


@pytest.mark.parametrize("seed", range(3))
def test_the_costs_are_the_least_costs_on_the_pooled_grid(demo_building, seed):
    grid = build_occupancy_grid(demo_building)
    travel = travel_grid(grid, JACKAL)
    rng = np.random.default_rng(seed)
    start = np.argwhere(travel.standable)[rng.integers(travel.standable.sum())]
    reach = np.argwhere(travel.standable & travel.reachable(tuple(start)))
    cells = reach[rng.choice(len(reach), 12, replace=False)]
    costs = travel_costs(travel, cells)
    for a in range(len(cells)):
        for b in range(len(cells)):
            assert costs[a, b] == pytest.approx(_astar(travel, cells[a], cells[b]), rel=1e-9, abs=1e-9)
    assert not np.allclose(costs, costs.T)  # a move is priced by the cell it enters: not symmetric


def test_a_closed_door_makes_the_room_behind_it_unreachable():
    grid = build_occupancy_grid(two_rooms(), closed_doors=["D1"])
    travel = travel_grid(grid, JACKAL)
    cells = grid.frame.to_cells(np.array([[2.0, 2.0], [1.0, 3.0], [6.0, 2.0]]))
    costs = travel_costs(travel, cells)
    assert np.isfinite(costs[0, 1]) and np.isinf(costs[0, 2]) and np.isinf(costs[2, 0])
    assert unreachable_from(costs, 0).tolist() == [2]
    opened = travel_costs(travel_grid(build_occupancy_grid(two_rooms()), JACKAL), cells)
    assert np.isfinite(opened).all() and opened[0, 2] > 4.0  # 4 m apart, round the door


def test_a_hazard_costs_its_factor_more_to_cross():
    cells = build_occupancy_grid(two_rooms()).frame.to_cells(np.array([[2.0, 2.0], [1.0, 1.0], [6.0, 2.0]]))
    grid = build_occupancy_grid(two_rooms(), hazards=["E"])
    plain = travel_costs(travel_grid(grid, JACKAL, hazard_cost_factor=1.0), cells)
    priced = travel_costs(travel_grid(grid, JACKAL, hazard_cost_factor=4.0), cells)
    assert priced[0, 1] == pytest.approx(plain[0, 1])  # both in the safe room
    assert priced[0, 2] > plain[0, 2] + 1.5 * 3  # some 1.5 m in the hazard, at 3 times more each
    keep_out = travel_costs(travel_grid(grid, JACKAL, hazard_cost_factor=np.inf), cells)
    assert np.isinf(keep_out[0, 2]) and np.isfinite(keep_out[0, 1])


def test_pooling_takes_the_least_cost_of_a_block_and_blocks_only_fully_blocked_blocks():
    rng = np.random.default_rng(4)
    costs = rng.uniform(1.0, 4.0, (13, 17))
    costs[rng.random(costs.shape) < 0.4] = np.inf
    pooled = pool(costs, 3)
    assert pooled.shape == (5, 6)
    for r in range(5):
        for c in range(6):
            block = costs[3 * r: 3 * r + 3, 3 * c: 3 * c + 3]
            finite = block[np.isfinite(block)]
            assert pooled[r, c] == (finite.min() if finite.size else np.inf)


def test_the_pooled_cell_is_never_wider_than_the_robots_clearance():
    grid = build_occupancy_grid(two_rooms())
    assert travel_grid(grid, JACKAL, cell_m=0.1).factor == 2
    assert travel_grid(grid, JACKAL, cell_m=5.0).factor == 5  # (0.215 m + 0.05 m) / 0.05 m, whole cells


def test_each_open_door_is_a_thin_line_of_gates():
    grid = build_occupancy_grid(two_rooms())
    travel = travel_grid(grid, JACKAL)
    rows, cols = np.unravel_index(travel.gates, travel.costs.shape)
    assert len(travel.gates) >= 1 and np.ptp(cols) == 0  # D1 at x = 4: one column of pooled cells
    assert np.ptp(rows) + 1 <= 0.9 / travel.resolution_m + 1
