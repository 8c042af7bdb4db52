"""Which robot of a fleet takes a task: the free robot that does it cheapest, as Open-RMF's dispatcher
awards a task to the lowest bid of its fleet adapters.

A robot bids the cost of the task from where its estimate puts it (its travel, in seconds); one whose
profile cannot do the route (a stair it does not climb, no way at all) makes no bid, and a busy or silent
robot is not free. Pure: the bids in, the award out.

>>> cheapest_robot([Bid("r1", 40.0), Bid("r2", 25.0), Bid("r3", 10.0, free=False), Bid("r4", None)])
'r2'
>>> assign({"a": {"r1": 5.0, "r2": 1.0}, "b": {"r1": 2.0, "r2": 3.0}})
{'a': 'r2', 'b': 'r1'}
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError
from bimnav.semantic.route import RoomRoute


@dataclass(frozen=True)
class Bid:
    """What ``robot`` asks to do a task: ``cost_s`` (None: it cannot), while it is ``free`` (no mission,
    no survey, not silent)."""

    robot: str
    cost_s: float | None
    free: bool = True


def route_cost_s(route: RoomRoute, robot: RobotSpec) -> float | None:
    """The travel time of ``route`` for ``robot`` (its length at the robot's top speed), or None where its
    profile cannot take one of the route's changes of storey (:attr:`RobotSpec.climbs`; a hand-over, where
    an operator carries it, any robot can)."""
    if any(c.kind != "handover" and c.kind not in robot.climbs for c in route.storey_changes):
        return None
    return route.length_m / robot.max_speed_mps


def cheapest_robot(bids: Iterable[Bid]) -> str | None:
    """The free robot of the least cost (of equal costs, the first by name); None when no free robot bids."""
    offers = [b for b in bids if b.free and b.cost_s is not None]
    for bid in offers:
        if not math.isfinite(bid.cost_s or 0.0) or (bid.cost_s or 0.0) < 0:
            raise BimnavError(f"robot {bid.robot}: a bid must be a finite cost of 0 s or more, got {bid.cost_s!r}")
    if not offers:
        return None
    return min(offers, key=lambda b: (b.cost_s, b.robot)).robot


def assign(costs: Mapping[str, Mapping[str, float | None]]) -> dict[str, str]:
    """Tasks to robots, each robot one task at most: as many tasks given as can be, and of those
    assignments the one of least total cost. ``costs[task][robot]`` is the robot's bid for the task
    (None or absent: it cannot do it); a busy robot is left out by the caller. Returns task → robot.

    The assignment problem, solved by SciPy's ``linear_sum_assignment`` (Crouse 2016, "On implementing
    2D rectangular assignment algorithms"); a pair the robot cannot do costs more than every possible pair
    together, so that the solver gives as few of them as it can, and they are then dropped."""
    tasks = sorted(costs)
    robots = sorted({r for bids in costs.values() for r in bids})
    if not tasks or not robots:
        return {}
    given = [c for bids in costs.values() for c in bids.values() if c is not None]
    for cost in given:
        if not math.isfinite(cost) or cost < 0:
            raise BimnavError(f"a bid must be a finite cost of 0 s or more, got {cost!r}")
    cannot = 1.0 + sum(given)
    matrix = np.full((len(tasks), len(robots)), cannot)
    for i, task in enumerate(tasks):
        for j, robot in enumerate(robots):
            bid = costs[task].get(robot)
            if bid is not None:
                matrix[i, j] = bid
    rows, cols = linear_sum_assignment(matrix)
    return {tasks[i]: robots[j] for i, j in zip(rows, cols) if costs[tasks[i]].get(robots[j]) is not None}
