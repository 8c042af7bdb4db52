"""The tour: optimal on small cases (Held–Karp), asymmetric costs priced each way, docks kept in place."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.errors import BimnavError
from bimnav.survey import solve_tour, tour_cost

from .oracles import held_karp


def metric_costs(n: int, seed: int, *, skew: float) -> np.ndarray:
    """Plane distances between random points, each direction scaled by its own factor in [1, 1 + skew]."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(0.0, 20.0, (n, 2))
    return np.linalg.norm(points[:, None] - points[None], axis=2) * rng.uniform(1.0, 1.0 + skew, (n, n))


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("skew", [0.0, 0.5])
def test_the_tour_is_optimal_on_nine_poses_between_two_docks(seed, skew):
    costs = metric_costs(11, seed, skew=skew)
    tour = solve_tour(costs, 0, 10, seed=seed)
    assert tour.order[0] == 0 and tour.order[-1] == 10 and sorted(tour.order) == list(range(11))
    assert tour.cost == pytest.approx(tour_cost(costs, tour.order))
    assert tour.cost == pytest.approx(held_karp(costs, 0, 10), rel=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_the_tour_is_optimal_on_random_costs_that_obey_no_triangle(seed):
    costs = np.random.default_rng(seed).uniform(1.0, 100.0, (9, 9))
    tour = solve_tour(costs, 3, 5, seed=seed)
    assert tour.cost == pytest.approx(held_karp(costs, 3, 5), rel=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_a_round_trip_from_one_dock_is_optimal(seed):
    costs = metric_costs(10, seed, skew=0.3)
    tour = solve_tour(costs, 2, 2, seed=seed)
    assert tour.order[0] == tour.order[-1] == 2 and sorted(tour.order[:-1]) == list(range(10))
    assert tour.cost == pytest.approx(held_karp(costs, 2, 2), rel=1e-9)


def test_one_way_costs_are_followed_in_their_cheap_direction():
    n = 8
    costs = np.full((n, n), 50.0)
    for v in range(n - 1):
        costs[v, v + 1] = 1.0  # cheap only forwards: 0 → 1 → … → 7
    tour = solve_tour(costs, 0, n - 1)
    assert tour.order == tuple(range(n)) and tour.cost == n - 1
    reverse = tour_cost(costs, tour.order[::-1])
    assert reverse == 50.0 * (n - 1)


def test_the_same_seed_gives_the_same_tour_and_a_long_one_beats_nearest_neighbour():
    costs = metric_costs(120, 7, skew=0.2)
    first, again = solve_tour(costs, 0, 1, seed=3), solve_tour(costs, 0, 1, seed=3)
    assert first == again
    greedy = solve_tour(costs, 0, 1, iterations=0)
    assert first.cost <= greedy.cost
    lower = costs.min(axis=0).sum() - costs[:, 0].min()  # every node but the start is entered once
    assert first.cost >= lower


@pytest.mark.parametrize("bad", [np.array([[0.0, np.inf], [1.0, 0.0]]), np.array([[0.0, -1.0], [1.0, 0.0]]),
                                 np.zeros((2, 3))])
def test_costs_that_are_not_a_finite_square_are_refused(bad):
    with pytest.raises(BimnavError):
        solve_tour(bad, 0, 1)


def test_one_or_two_nodes_are_their_own_tour():
    assert solve_tour(np.zeros((1, 1)), 0, 0).order == (0, 0)
    assert solve_tour(np.array([[0.0, 2.0], [3.0, 0.0]]), 1, 0).order == (1, 0)
