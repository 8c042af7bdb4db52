"""The traffic schedule's pure parts against brute force: the claims a path makes, the reservations'
mutual exclusion, and the cycles of the wait-for graph."""

from __future__ import annotations

import itertools
import random

import numpy as np
import pytest

from bimnav.errors import BimnavError
from bimnav.navigation.traffic import Reservations, find_cycle, path_claims


def _claims_by_brute_force(labels, step_m, join_within_m):
    """Every pair of passage points closer than ``join_within_m`` along the path joined, then the
    groups of points joined by chains of such pairs (which, along a line, are runs)."""
    along = [0.0] + list(itertools.accumulate(step_m))
    points = [i for i, label in enumerate(labels) if label]
    groups: list[list[int]] = []
    for i in points:
        if groups and along[i] - along[groups[-1][-1]] < join_within_m:
            groups[-1].append(i)
        else:
            groups.append([i])
    return [(g[0], g[-1], {labels[i] for i in g}) for g in groups]


@pytest.mark.parametrize("seed", range(5))
def test_a_paths_claims_are_the_runs_of_passages_close_along_it(seed):
    rng = random.Random(seed)
    for _ in range(60):
        n = rng.randrange(0, 25)
        labels = [rng.choice([0, 0, 0, 1, 2, 3]) for _ in range(n)]
        step_m = [rng.uniform(0.05, 1.5) for _ in range(max(n - 1, 0))]
        join = rng.uniform(0.0, 3.0)
        got = [(c.start, c.end, set(c.passages)) for c in path_claims(labels, step_m, join_within_m=join)]
        assert got == _claims_by_brute_force(labels, step_m, join)


def test_claims_refuse_steps_that_do_not_fit_the_path():
    with pytest.raises(BimnavError, match="3 points has 2 steps"):
        path_claims([0, 1, 0], [1.0], join_within_m=1.0)
    with pytest.raises(BimnavError, match="join_within_m"):
        path_claims([0, 1], [1.0], join_within_m=-1.0)


@pytest.mark.parametrize("seed", range(5))
def test_reservations_are_all_or_nothing_and_never_shared(seed):
    rng = random.Random(seed)
    reservations = Reservations()
    held: dict[str, set[int]] = {r: set() for r in "abc"}  # the oracle: plain sets
    for _ in range(300):
        robot = rng.choice("abc")
        passages = set(rng.sample(range(6), rng.randrange(1, 4)))
        if rng.random() < 0.6:
            others = set().union(*(h for r, h in held.items() if r != robot))
            expected = not (passages & others)
            assert reservations.request(robot, passages) == expected
            if expected:
                held[robot] |= passages
            else:
                assert reservations.blockers(robot, passages) == {
                    r for r, h in held.items() if r != robot and h & passages}
        else:
            reservations.keep_only(robot, passages)
            held[robot] &= passages
        for r in "abc":
            assert reservations.held(r) == held[r]


def _has_cycle_by_brute_force(graph: dict[str, list[str]]) -> bool:
    """Some ordering of some of the nodes is a closed walk of the graph's edges."""
    nodes = sorted(graph)
    for size in range(1, len(nodes) + 1):
        for chosen in itertools.permutations(nodes, size):
            if all(chosen[(i + 1) % size] in graph[chosen[i]] for i in range(size)):
                return True
    return False


@pytest.mark.parametrize("seed", range(5))
def test_find_cycle_finds_one_exactly_when_the_wait_for_graph_has_one(seed):
    rng = np.random.default_rng(seed)
    for _ in range(80):
        nodes = [f"r{i}" for i in range(int(rng.integers(1, 6)))]
        graph = {n: [m for m in nodes if rng.random() < 0.25] for n in nodes}
        cycle = find_cycle(graph)
        assert (cycle is not None) == _has_cycle_by_brute_force(graph)
        if cycle is not None:
            assert len(set(cycle)) == len(cycle)
            assert all(cycle[(i + 1) % len(cycle)] in graph[cycle[i]] for i in range(len(cycle)))


def test_a_robot_waiting_on_one_that_waits_on_nobody_is_no_cycle():
    assert find_cycle({"r1": {"r2"}, "r2": set(), "r3": {"r1", "r2"}}) is None
    assert find_cycle({"r1": {"r2"}, "r2": {"r3"}, "r3": {"r1"}}) == ["r1", "r2", "r3"]
