"""Exact A* against scipy.sparse.csgraph.dijkstra on the same graph (same corner rule)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from bimnav.errors import GridError, NoPathError
from bimnav.grid import astar, simplify_path


def grid_graph(blocked, cost, connectivity=8):
    """The 8- (or 4-) connected grid as a sparse matrix: a move costs its length times the cost of
    the cell entered; a diagonal move needs both orthogonal neighbours free."""
    rows, cols = blocked.shape
    moves = [(0, 1), (0, -1), (1, 0), (-1, 0)]
    if connectivity == 8:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    src, dst, weight = [], [], []
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                continue
            for dr, dc in moves:
                vr, vc = r + dr, c + dc
                if not (0 <= vr < rows and 0 <= vc < cols) or blocked[vr, vc]:
                    continue
                if dr and dc and (blocked[vr, c] or blocked[r, vc]):
                    continue
                src.append(r * cols + c)
                dst.append(vr * cols + vc)
                weight.append(math.hypot(dr, dc) * cost[vr, vc])
    return csr_matrix((weight, (src, dst)), shape=(rows * cols, rows * cols))


def _path_cost(path, cost):
    cells = path.cells
    steps = np.hypot(*np.diff(cells, axis=0).T)
    return float((steps * cost[cells[1:, 0], cells[1:, 1]]).sum())


@pytest.mark.parametrize("connectivity", [8, 4])
def test_equals_scipy_dijkstra_on_random_maps(connectivity):
    rng = np.random.default_rng(5)
    compared = 0
    for trial in range(40):
        rows, cols = rng.integers(5, 30, size=2)
        blocked = rng.random((rows, cols)) < rng.uniform(0.1, 0.4)
        cost = rng.uniform(1.0, 4.0, size=(rows, cols)) if trial % 2 else np.ones((rows, cols))
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        start, goal = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
        reference = dijkstra(grid_graph(blocked, cost, connectivity), indices=start[0] * cols + start[1])
        expected = reference[goal[0] * cols + goal[1]]
        if np.isinf(expected):
            with pytest.raises(NoPathError):
                astar(blocked, start, goal, cost=cost, connectivity=connectivity)
            continue
        path = astar(blocked, start, goal, cost=cost, connectivity=connectivity)
        assert path.cost == pytest.approx(expected, rel=1e-9), trial
        assert _path_cost(path, cost) == pytest.approx(path.cost)
        assert not blocked[path.cells[:, 0], path.cells[:, 1]].any()
        assert tuple(path.cells[0]) == start and tuple(path.cells[-1]) == goal
        steps = np.abs(np.diff(path.cells, axis=0))
        assert steps.max() == 1 and (connectivity == 8 or steps.sum(axis=1).max() == 1)
        compared += 1
    assert compared > 20


def test_uniform_cost_search_equals_scipy_dijkstra_on_random_maps():
    """Without a cost array, astar runs jump point search: it must find the same optimum."""
    rng = np.random.default_rng(2011)
    compared = 0
    for trial in range(150):
        rows, cols = rng.integers(3, 45, size=2)
        blocked = rng.random((rows, cols)) < rng.uniform(0.0, 0.45)
        if trial % 5 == 0:  # rooms and doors rather than noise
            blocked[:, cols // 2] = True
            blocked[rng.integers(rows), cols // 2] = False
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        start, goal = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
        expected = dijkstra(grid_graph(blocked, np.ones((rows, cols))), indices=start[0] * cols + start[1])[
            goal[0] * cols + goal[1]]
        if np.isinf(expected):
            with pytest.raises(NoPathError):
                astar(blocked, start, goal)
            continue
        path = astar(blocked, start, goal)
        assert path.cost == pytest.approx(expected, rel=1e-9), trial
        cells = path.cells
        steps = np.diff(cells, axis=0)
        assert np.abs(steps).max() == 1 and not blocked[cells[:, 0], cells[:, 1]].any()
        for (r, c), (dr, dc) in zip(cells[:-1], steps):
            assert not (dr and dc and (blocked[r + dr, c] or blocked[r, c + dc])), "cut a corner"
        assert np.hypot(steps[:, 0], steps[:, 1]).sum() == pytest.approx(path.cost)
        compared += 1
    assert compared > 80


def test_equals_scipy_dijkstra_on_the_demo_grid(demo_building):
    from bimnav.grid import build_occupancy_grid, planning_costs

    grid = build_occupancy_grid(demo_building, resolution_m=0.2)
    cost = planning_costs(grid)
    blocked = ~np.isfinite(cost)
    finite = np.where(blocked, 1.0, cost)
    start = grid.frame.to_cell(2.0, 12.0)
    goal = grid.frame.to_cell(36.0, 12.0)
    reference = dijkstra(grid_graph(blocked, finite), indices=start[0] * grid.frame.cols + start[1])
    path = astar(blocked, start, goal, cost=finite, frame=grid.frame)
    assert path.cost == pytest.approx(reference[goal[0] * grid.frame.cols + goal[1]], rel=1e-9)
    assert not grid.occupied[path.cells[:, 0], path.cells[:, 1]].any()
    assert path.world[0] == pytest.approx(np.array([2.0, 12.0]), abs=0.2)


def test_no_corner_cutting():
    blocked = np.array([[0, 1], [1, 0]], bool)
    with pytest.raises(NoPathError):
        astar(blocked, (0, 0), (1, 1))


def test_clear_errors_for_bad_start_and_goal():
    blocked = np.zeros((4, 5), bool)
    blocked[2, 2] = True
    with pytest.raises(GridError, match=r"start cell \(9, 0\) is outside the 4×5 grid"):
        astar(blocked, (9, 0), (0, 0))
    with pytest.raises(GridError, match=r"goal cell \(2, 2\) is on an obstacle"):
        astar(blocked, (0, 0), (2, 2))
    with pytest.raises(GridError, match="connectivity must be 4 or 8"):
        astar(blocked, (0, 0), (1, 1), connectivity=6)
    with pytest.raises(GridError, match="positive"):
        astar(blocked, (0, 0), (1, 1), cost=np.zeros((4, 5)))


def _segment_cells(a, b, samples_per_cell=20):
    """Cells a straight segment between two cell centres passes through, by dense sampling
    (and both neighbours wherever a sample falls on a cell corner)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = int(np.ceil(np.abs(b - a).max() * samples_per_cell)) + 1
    points = a + np.linspace(0, 1, n)[:, None] * (b - a) + 0.5
    cells = set()
    for r, c in points:
        for dr in (-1e-9, 1e-9):
            for dc in (-1e-9, 1e-9):
                cells.add((int(np.floor(r + dr)), int(np.floor(c + dc))))
    return cells


def test_simplified_paths_never_cross_an_occupied_cell():
    rng = np.random.default_rng(11)
    checked = shortened = unreachable = 0
    for _ in range(30):
        blocked = rng.random((40, 40)) < 0.25
        free = np.argwhere(~blocked)
        start, goal = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
        try:
            path = astar(blocked, start, goal)
        except NoPathError:  # only where scipy finds no path either
            distance = dijkstra(grid_graph(blocked, np.ones(blocked.shape)), indices=start[0] * 40 + start[1])
            assert np.isinf(distance[goal[0] * 40 + goal[1]]), (start, goal)
            unreachable += 1
            continue
        short = simplify_path(blocked, path)
        assert tuple(short.cells[0]) == start and tuple(short.cells[-1]) == goal
        assert len(short.cells) <= len(path.cells)
        for a, b in zip(short.cells, short.cells[1:]):
            crossed = _segment_cells(a, b)
            assert not any(blocked[r, c] for r, c in crossed if 0 <= r < 40 and 0 <= c < 40), (a, b)
        assert short.cost <= path.cost + 1e-9
        checked += 1
        shortened += len(short.cells) < len(path.cells)
    # the draws held paths to check: a run where most draws had no path would prove nothing
    assert checked >= 20 and shortened >= checked // 2, (checked, shortened, unreachable)
