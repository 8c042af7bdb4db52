"""Inflation and planning costs against brute-force distances to every blocked cell."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.grid import build_occupancy_grid, inflate, obstacle_distance_m, planning_costs
from bimnav.grid.inflation import COST_DECAY_PER_M, COST_SCALE


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


def brute_distance_m(blocked: np.ndarray, resolution_m: float) -> np.ndarray:
    """For each cell, the least distance between cell centres to any blocked cell, by trying them all."""
    rows, cols = np.indices(blocked.shape)
    walls = np.argwhere(blocked)
    out = np.full(blocked.shape, np.inf)
    for r, c in walls.tolist():
        out = np.minimum(out, np.hypot(rows - r, cols - c) * resolution_m)
    return out


def test_inflation_keeps_the_robot_centre_off_the_walls(grid):
    costs = planning_costs(grid, radius_m=0.2, margin_m=0.05)
    assert not np.isfinite(costs[grid.frame.to_cell(2.0, 0.2)])  # 5 cm from the south wall's face (y = 0.15)
    assert np.isfinite(costs[grid.frame.to_cell(2.0, 1.0)])
    free = costs[np.isfinite(costs)]
    assert free.min() >= 1.0


@pytest.mark.parametrize("seed", range(5))
def test_obstacle_distance_and_inflation_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((int(rng.integers(5, 30)), int(rng.integers(5, 30)))) < rng.uniform(0.02, 0.3)
    blocked[0, 0] = True
    resolution = float(rng.choice([0.05, 0.1]))
    expected = brute_distance_m(blocked, resolution)
    assert np.allclose(obstacle_distance_m(blocked, resolution), expected, atol=1e-12)
    radius = float(rng.uniform(0.05, 0.5))
    assert np.array_equal(inflate(blocked, resolution, radius), expected <= radius + 1e-12)


def test_no_obstacle_is_infinitely_far():
    assert np.isinf(obstacle_distance_m(np.zeros((3, 4), bool), 0.05)).all()
    assert not inflate(np.zeros((3, 4), bool), 0.05, 10.0).any()


def test_planning_costs_follow_the_closed_form_around_one_pillar(demo_building):
    grid = build_occupancy_grid(demo_building)
    grid.occupied[:] = False
    grid.unknown[:] = False
    grid.keepout[:] = False
    centre = (grid.frame.rows // 2, grid.frame.cols // 2)
    grid.occupied[centre] = True
    radius, margin, res = 0.2, 0.05, grid.frame.resolution_m
    costs = planning_costs(grid, radius_m=radius, margin_m=margin)
    for dr, dc in [(0, 4), (0, 5), (3, 4), (0, 6), (10, 0), (7, 7), (40, 3)]:
        d = math.hypot(dr, dc) * res
        value = costs[centre[0] + dr, centre[1] + dc]
        if d <= radius + margin:
            assert value == math.inf, (dr, dc)
        else:
            assert value == pytest.approx(1 + COST_SCALE * math.exp(-COST_DECAY_PER_M * (d - radius - margin))), (dr, dc)
    assert costs[centre] == math.inf


def test_keepout_blocks_only_when_asked(demo_building):
    hall = demo_building.space("HALL CENTRAL")
    grid = build_occupancy_grid(demo_building, hazards=[hall.id])
    cell = grid.frame.to_cell(*hall.interior_point)
    assert grid.keepout[cell]
    assert np.isfinite(planning_costs(grid)[cell])
    assert planning_costs(grid, keepout=True)[cell] == math.inf
