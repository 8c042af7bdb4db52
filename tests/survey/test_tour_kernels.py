"""The tour's compiled moves: a path stays a path with its docks in place, and a local optimum is one."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.survey import _tour_kernels
from bimnav.survey.tour import neighbour_lists


def _one_node_moves(costs: np.ndarray, tour: np.ndarray):
    """Every path made by moving one inner node elsewhere between the docks (plain Python)."""
    inner = list(tour[1:-1])
    for i, node in enumerate(inner):
        rest = inner[:i] + inner[i + 1:]
        for j in range(len(rest) + 1):
            yield [tour[0], *rest[:j], node, *rest[j:], tour[-1]]


def _reversals(tour: np.ndarray):
    for a in range(1, len(tour) - 2):
        for b in range(a + 1, len(tour) - 1):
            yield [*tour[:a], *tour[a:b + 1][::-1], *tour[b + 1:]]


@pytest.mark.parametrize("seed", range(5))
def test_local_search_ends_where_no_node_move_or_reversal_improves(seed):
    rng = np.random.default_rng(seed)
    n = 11  # its neighbour lists hold every other node, so the check below is the whole neighbourhood
    costs = rng.uniform(1.0, 30.0, (n, n))
    tour = np.array([0, *rng.permutation(np.arange(1, n - 1)), n - 1], np.int64)
    before = _tour_kernels.path_cost(costs, tour)
    after = _tour_kernels.local_search(costs, tour, neighbour_lists(costs, n - 1), np.ones(n, bool),
                                       _tour_kernels.workspace(costs, tour))
    assert tour[0] == 0 and tour[-1] == n - 1 and sorted(tour) == list(range(n))
    assert after == pytest.approx(_tour_kernels.path_cost(costs, tour)) and after <= before
    path_cost = lambda path: sum(costs[a, b] for a, b in zip(path, path[1:]))  # noqa: E731
    for other in [*_one_node_moves(costs, tour), *_reversals(tour)]:
        assert path_cost(other) >= after - 1e-9


def test_nearest_neighbour_takes_the_cheapest_next_node():
    costs = np.array([[0, 5, 1, 9], [1, 0, 7, 2], [9, 3, 0, 4], [1, 1, 1, 0]], float)
    assert _tour_kernels.nearest_neighbour_path(costs, 0, 3).tolist() == [0, 2, 1, 3]
