"""The survey split across robots: optimal on small cases (brute force over every share and order),
each viewpoint driven once, its routes priced as it says, its bad input named."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from bimnav.errors import BimnavError
from bimnav.survey import _split_kernels, split_tour, tour_cost

from .oracles import best_split
from .test_tour import metric_costs

DOCKS = {2: [(0, 0), (1, 2)], 3: [(0, 0), (1, 1), (0, 2)]}  # a round trip, one dock to another, a shared dock


@pytest.mark.parametrize("seed", range(10))
def test_the_split_is_optimal_on_six_viewpoints(seed):
    robots = 2 + seed % 2
    costs = metric_costs(9, seed, skew=0.3)
    dwell = np.random.default_rng(seed).uniform(0.0, 3.0, 9) if seed % 3 == 0 else np.zeros(9)
    split = split_tour(costs, DOCKS[robots], dwell=dwell, seed=seed)
    assert split.makespan == pytest.approx(best_split(costs, DOCKS[robots], dwell), rel=1e-9)
    for (start, end), route, cost in zip(DOCKS[robots], split.routes, split.costs):
        assert route[0] == start and route[-1] == end
        assert cost == pytest.approx(tour_cost(costs, route) + dwell[list(route[1:-1])].sum())
    viewpoints = sorted(v for route in split.routes for v in route[1:-1])
    assert viewpoints == [v for v in range(9) if v not in {d for dock in DOCKS[robots] for d in dock}]


@pytest.mark.parametrize("seed", range(4))
def test_the_cut_of_one_path_is_the_best_of_every_cut_and_owner(seed):
    costs = metric_costs(10, seed, skew=0.2)
    starts, ends = np.array([0, 1, 2]), np.array([0, 1, 0])
    seq = np.arange(3, 10)
    dwell = np.zeros(10)
    robots, bounds = _split_kernels.best_cut(np.stack([costs] * 3), dwell, seq, starts, ends)
    got = max(_split_kernels.route_cost(costs, dwell, np.array([starts[k], *seq[bounds[p]:bounds[p + 1]], ends[k]]),
                                        bounds[p + 1] - bounds[p] + 2) for p, k in enumerate(robots))
    best = np.inf
    for owners in itertools.permutations(range(3)):
        for cuts in itertools.combinations_with_replacement(range(len(seq) + 1), 2):
            edges = (0, *cuts, len(seq))
            best = min(best, max(tour_cost(costs, [starts[k], *seq[edges[p]:edges[p + 1]], ends[k]])
                                 for p, k in enumerate(owners)))
    assert got == pytest.approx(best, rel=1e-12)
    assert sorted(robots.tolist()) == [0, 1, 2] and bounds[0] == 0 and bounds[-1] == len(seq)


@pytest.mark.parametrize("seed", range(4))
def test_robots_of_two_speeds_split_by_time_optimally_and_none_is_given_what_it_cannot_reach(seed):
    costs = metric_costs(8, seed, skew=0.2)
    fast = 1.0 + np.random.default_rng(seed).uniform(0.5, 2.0)  # robot 1's speed over robot 0's
    each = np.stack([costs, costs / fast])
    each[1, :, 7] = each[1, 7, :] = np.inf  # robot 1 cannot reach node 7
    each[1, 7, 7] = 0.0
    docks = [(0, 0), (1, 1)]
    split = split_tour(each, docks, seed=seed)
    assert split.makespan == pytest.approx(best_split(each, docks, np.zeros(8)), rel=1e-9)
    assert 7 in split.routes[0] and 7 not in split.routes[1]
    for k, (route, cost) in enumerate(zip(split.routes, split.costs)):
        assert cost == pytest.approx(tour_cost(each[k], route))


def test_a_node_no_robot_reaches_is_named():
    each = np.stack([metric_costs(5, 0, skew=0.0)] * 2)
    each[:, 0, 4] = np.inf
    with pytest.raises(BimnavError, match="node 4 cannot be reached by any robot"):
        split_tour(each, [(0, 0), (0, 0)])


def test_three_robots_beat_one_on_a_long_floor_and_the_same_seed_gives_the_same_split():
    costs = metric_costs(40, 5, skew=0.1)
    alone = split_tour(costs, [(0, 0)])
    three = split_tour(costs, [(0, 0), (0, 0), (0, 0)], seed=1)
    assert three == split_tour(costs, [(0, 0), (0, 0), (0, 0)], seed=1)
    assert three.makespan < 0.5 * alone.makespan
    assert sum(three.costs) >= alone.makespan - 1e-9  # together they drive no less than one round trip's best


def test_a_robot_with_no_viewpoints_stays_at_its_dock():
    costs = metric_costs(4, 0, skew=0.0)
    split = split_tour(costs, [(0, 0), (1, 1), (2, 2), (3, 3)])
    assert split.routes == ((0, 0), (1, 1), (2, 2), (3, 3)) and split.makespan == 0.0


@pytest.mark.parametrize(("docks", "dwell", "message"), [
    ([], None, "1 to 10 robots"),
    ([(0, 7)], None, "dock node 7"),
    ([(0,)], None, "(start, end) pair"),
    ([(0, 0)], np.full(4, -1.0), "dwell must be 4"),
])
def test_bad_input_is_named(docks, dwell, message):
    with pytest.raises(BimnavError, match=message.replace("(", r"\(").replace(")", r"\)")):
        split_tour(np.ones((4, 4)), docks, dwell=dwell)
