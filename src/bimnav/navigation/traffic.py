"""Traffic between robots on one floor, as plain data: the passages each path claims, their
reservations, and the cycles of robots waiting on each other.

The model is Open-RMF's traffic schedule (``rmf_traffic``): a robot announces what it is about to
occupy and waits, or goes another way, while another holds it. Here what is held is a *passage*, a
stretch of floor too narrow for two robots (:func:`bimnav.grid.passages.narrow_passages`): a robot
reserves the passages ahead of it before it comes near them and gives each back once it is out. The
passages that follow one another closely along a path are one *claim*, reserved all at once or not
at all, so that a robot never waits for one passage while it stands in another (holding while
waiting is what makes a cycle of waits, a deadlock; Coffman et al. 1971). Waits that a reservation
does not explain (a robot that stands in another's way) still make cycles: :func:`find_cycle`
finds one in the wait-for graph, for the fleet to break.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError


@dataclass(frozen=True)
class Claim:
    """Passages a path crosses one after the other, from path index ``start`` to ``end`` (both in)."""

    start: int
    end: int
    passages: frozenset[int]


@dataclass(frozen=True)
class TrafficConfig:
    """How the fleet keeps out of each other's way (distances in metres, times in seconds of robot time)."""

    # narrower floor is a passage for one robot. None: 4.5 robot widths, so that a robot can go round
    # another that stands on a corridor's centre line, as clear of its body as of the walls
    pass_width_m: float | None = None
    buffer_m: float = 0.5  # a passage reaches this far beyond its narrow floor: the robot is wholly out
    reserve_ahead_m: float = 2.0  # a robot reserves a passage this far before it along its path
    join_within_m: float = 3.0  # passages closer than this along a path are reserved together
    blocked_by_robot_m: float = 1.5  # a robot stopped by what is in front waits on a robot this near ahead
    follow_gap_m: float = 2.0  # a robot held behind another going its way drives on once it is this far ahead
    make_way_m: float = 0.9  # a waiting robot in another's way steps this far clear of its path (and of robots)
    make_way_within_m: float = 4.0  # to a spot no further than this
    cycle_patience_s: float = 10.0  # a cycle of waits lasting this long is a deadlock
    max_wait_s: float = 300.0  # no robot waits longer for a passage: its mission fails, saying on whom
    landing_m: float = 1.0  # a lift's landing, held as a passage: the floor this near where a robot takes the car

    def __post_init__(self) -> None:
        if self.join_within_m <= self.reserve_ahead_m:
            raise BimnavError(f"join_within_m ({self.join_within_m} m) must exceed reserve_ahead_m "
                              f"({self.reserve_ahead_m} m): a robot must not wait for a passage while it holds one")

    def passing_width_m(self, robot: RobotSpec) -> float:
        return self.pass_width_m if self.pass_width_m is not None else 4.5 * robot.width_m


def path_claims(labels: Sequence[int] | np.ndarray, step_m: Sequence[float] | np.ndarray, *,
                join_within_m: float) -> list[Claim]:
    """The claims of a path: ``labels`` the passage label of each of its points (0: none), ``step_m``
    the length of each step between points (one fewer); runs of passages less than ``join_within_m``
    apart along the path are one claim.

    >>> path_claims([0, 1, 1, 0, 2, 0, 0, 0, 3, 0], [1.0] * 9, join_within_m=2.5)
    [Claim(start=1, end=4, passages=frozenset({1, 2})), Claim(start=8, end=8, passages=frozenset({3}))]
    """
    labels = np.asarray(labels)
    step_m = np.asarray(step_m, float)
    if len(step_m) != max(len(labels) - 1, 0):
        raise BimnavError(f"a path of {len(labels)} points has {max(len(labels) - 1, 0)} steps, got {len(step_m)}")
    if join_within_m < 0:
        raise BimnavError(f"join_within_m must be ≥ 0, got {join_within_m!r}")
    along = np.concatenate([[0.0], np.cumsum(step_m)])
    claims: list[Claim] = []
    for i in (int(k) for k in np.flatnonzero(labels)):
        if claims and along[i] - along[claims[-1].end] < join_within_m:
            last = claims[-1]
            claims[-1] = Claim(last.start, i, last.passages | {int(labels[i])})
        else:
            claims.append(Claim(i, i, frozenset({int(labels[i])})))
    return claims


class Reservations:
    """Who holds which passage. A request is all or nothing: granted when no other robot holds any
    of its passages. The passages in ``first_come`` (a lift's car) go in the order they were asked
    for: a robot refused one queues for it, and no robot that asked later is given it first.

    >>> cars = Reservations(first_come={-1})
    >>> cars.request("a", {-1}), cars.request("c", {-1}), cars.request("b", {-1})
    (True, False, False)
    >>> cars.keep_only("a", ()); cars.request("b", {-1}), cars.request("c", {-1})
    (False, True)
    """

    def __init__(self, first_come: Iterable[int] = ()) -> None:
        self.holder: dict[int, str] = {}
        self.first_come = frozenset(first_come)
        self.queue: dict[int, list[str]] = {}  # a first-come passage → who waits for it, in the order they asked
        self._asked: set[tuple[str, int]] = set()  # who asked for which queued passage since :meth:`end_round`

    def request(self, robot: str, passages: Iterable[int]) -> bool:
        """Reserve ``passages`` for ``robot`` if no other robot holds one of them (nor queued before it
        for one that goes first come, first served); whether it did."""
        wanted = set(passages)
        queued = wanted & self.first_come
        self._asked |= {(robot, p) for p in queued}
        if self.blockers(robot, wanted):
            for p in queued:
                if self.holder.get(p) != robot and robot not in self.queue.setdefault(p, []):
                    self.queue[p].append(robot)
            return False
        for p in wanted:
            self.holder[p] = robot
            if robot in self.queue.get(p, ()):
                self.queue[p].remove(robot)
        return True

    def blockers(self, robot: str, passages: Iterable[int]) -> set[str]:
        """The other robots holding one of ``passages``, or queued before ``robot`` for one."""
        out = set()
        for p in passages:
            if self.holder.get(p) == robot:
                continue
            if p in self.holder:
                out.add(self.holder[p])
            line = self.queue.get(p, [])
            out.update(line[:line.index(robot)] if robot in line else line)
        return out

    def end_round(self) -> None:
        """Every robot has asked for what it wants this round: one that no longer asks for a queued
        passage (it went another way, its mission ended) leaves its queue."""
        for p, line in self.queue.items():
            line[:] = [r for r in line if (r, p) in self._asked]
        self._asked = set()

    def held(self, robot: str) -> set[int]:
        return {p for p, r in self.holder.items() if r == robot}

    def keep_only(self, robot: str, passages: Iterable[int]) -> None:
        """Give back what ``robot`` holds except ``passages``."""
        keep = set(passages)
        for p in [p for p, r in self.holder.items() if r == robot and p not in keep]:
            del self.holder[p]


def find_cycle(waits: Mapping[str, Iterable[str]]) -> list[str] | None:
    """A cycle in the wait-for graph (``waits[a]``: the robots ``a`` waits on), as the robots along it
    in order (the first waits on the second, …, the last on the first), or None. Iterative depth-first
    search, nodes visited in sorted order so the answer does not depend on the mapping's.

    >>> find_cycle({"a": ["b"], "b": ["c"], "c": ["a"], "d": ["a"]})
    ['a', 'b', 'c']
    >>> find_cycle({"a": ["b"], "b": []}) is None
    True
    """
    graph = {node: sorted(set(targets)) for node, targets in waits.items()}
    done: set[str] = set()
    for root in sorted(graph):
        if root in done:
            continue
        path: list[str] = [root]
        on_path = {root}
        pending = [iter(graph.get(root, ()))]
        while pending:
            nxt = next(pending[-1], None)
            if nxt is None:
                done.add(path[-1])
                on_path.discard(path.pop())
                pending.pop()
            elif nxt in on_path:
                return path[path.index(nxt):]
            elif nxt not in done:
                path.append(nxt)
                on_path.add(nxt)
                pending.append(iter(graph.get(nxt, ())))
    return None
