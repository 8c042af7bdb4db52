"""The fleet's dispatcher: "any" robot is the free one that bids least; several tasks are assigned as
many as can be, at the least total cost, checked against every assignment there is."""

from __future__ import annotations

import itertools
import random
from dataclasses import replace

import pytest

from bimnav.building.robot_spec import JACKAL, LEGGED
from bimnav.errors import BimnavError
from bimnav.navigation.dispatch import Bid, assign, cheapest_robot, route_cost_s
from bimnav.semantic.route import RoomRoute, StoreyChange


def _brute_cheapest(bids):
    best = None
    for bid in bids:
        if bid.free and bid.cost_s is not None and (best is None or (bid.cost_s, bid.robot) < (best.cost_s, best.robot)):
            best = bid
    return None if best is None else best.robot


def test_the_cheapest_free_robot_that_can_do_it_takes_the_task_over_seeds():
    for seed in range(200):
        rng = random.Random(seed)
        bids = [Bid(f"r{i}", None if rng.random() < 0.25 else round(rng.uniform(0, 100), 1), free=rng.random() < 0.7)
                for i in range(rng.randint(0, 6))]
        assert cheapest_robot(bids) == _brute_cheapest(bids), bids


def test_no_free_robot_that_can_do_it_gives_none():
    assert cheapest_robot([Bid("r1", 3.0, free=False), Bid("r2", None)]) is None
    assert cheapest_robot([]) is None


def test_equal_bids_go_to_the_first_robot_by_name():
    assert cheapest_robot([Bid("r2", 5.0), Bid("r1", 5.0)]) == "r1"


def test_a_bid_that_is_not_a_cost_is_refused_by_name():
    with pytest.raises(BimnavError, match="robot r2: a bid must be a finite cost"):
        cheapest_robot([Bid("r1", 1.0), Bid("r2", float("nan"))])
    with pytest.raises(BimnavError, match="finite cost"):
        assign({"a": {"r1": -1.0}})


def _brute_assign(costs):
    """Of every assignment (each task to one robot or none, each robot once at most): the most tasks
    given, then the least total cost."""
    tasks = sorted(costs)
    robots = sorted({r for bids in costs.values() for r in bids})
    best = (0, 0.0)
    for choice in itertools.product([None, *robots], repeat=len(tasks)):
        taken = [r for r in choice if r is not None]
        if len(taken) != len(set(taken)):
            continue
        pairs = [(t, r) for t, r in zip(tasks, choice) if r is not None]
        if any(costs[t].get(r) is None for t, r in pairs):
            continue
        score = (len(pairs), sum(costs[t][r] for t, r in pairs))
        if score[0] > best[0] or (score[0] == best[0] and score[1] < best[1] - 1e-9):
            best = score
    return best


def test_the_assignment_gives_as_many_tasks_as_can_be_at_the_least_total_cost_over_seeds():
    for seed in range(150):
        rng = random.Random(seed)
        robots = [f"r{i}" for i in range(rng.randint(1, 4))]
        costs = {f"t{k}": {r: round(rng.uniform(0, 50), 1) for r in robots if rng.random() < 0.7}
                 for k in range(rng.randint(1, 4))}
        got = assign(costs)
        assert len(set(got.values())) == len(got)  # a robot takes one task at most
        assert all(costs[t].get(r) is not None for t, r in got.items())  # only what it can do
        assert (len(got), pytest.approx(sum(costs[t][r] for t, r in got.items()))) == _brute_assign(costs), costs


def _route(*kinds: str, length_m: float = 12.0) -> RoomRoute:
    changes = tuple(StoreyChange(0, f"c{i}", kind, kind, "s0", "s1", (0.0, 0.0), (0.0, 0.0))
                    for i, kind in enumerate(kinds))
    return RoomRoute(("a", "b"), ("A", "B"), ("d",), ("D",), (), 0.0, {}, length_m=length_m, storey_changes=changes)


def test_a_route_costs_its_travel_time_and_nothing_for_a_profile_that_cannot_take_its_stair():
    assert route_cost_s(_route(), replace(JACKAL, max_speed_mps=2.0)) == pytest.approx(6.0)
    assert route_cost_s(_route("stair"), JACKAL) is None  # a wheeled robot climbs no stair
    assert route_cost_s(_route("stair"), LEGGED) == pytest.approx(12.0 / LEGGED.max_speed_mps)
    assert route_cost_s(_route("handover"), JACKAL) is not None  # carried by an operator
