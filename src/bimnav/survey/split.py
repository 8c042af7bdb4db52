"""A survey split across several robots: each robot's viewpoints and their order, so that the last robot
back at its dock is back as soon as can be (the makespan; a multi-depot vehicle-routing problem with a
min-max objective).

Each robot starts at its own dock and ends at its own end (the same node for a round trip, as a survey
drives today: from the dock and back to it). The split is built from the one-robot tour
(:func:`bimnav.survey.solve_tour` from the first robot's dock), cut into consecutive parts, one per
robot, by a dynamic programme that gives the shortest longest route of any such cut (Prins 2004's split,
over the robots' docks too); then improved by moves between two routes (a viewpoint relocated to another
route, two swapped, the routes' tails exchanged: 2-opt*) that shorten the longer of the two, each route's
own order by the tour's Or-opt and 2-opt, and rounds of an iterated local search that move a few
viewpoints to other routes at random and search again, keeping what is no worse (Lourenço, Martin &
Stützle 2003). benchmarks/bench_survey.py sets it beside PyVRP's best in 10 s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bimnav.errors import BimnavError
from bimnav.survey import _split_kernels, _tour_kernels
from bimnav.survey.tour import BRIDGE_REACH, cost_matrix, neighbour_lists, solve_tour

MAX_ROBOTS = 10  # the cut's dynamic programme runs over every set of robots: 2^K of them
EPS = 1e-9


@dataclass(frozen=True)
class Split:
    """``routes[k]``: robot ``k``'s nodes from its start to its end; ``costs[k]``: that route's cost (the
    matrix's entries along it plus the dwell of its viewpoints)."""

    routes: tuple[tuple[int, ...], ...]
    costs: tuple[float, ...]

    @property
    def makespan(self) -> float:
        """The cost of the longest route: when the last robot is done."""
        return max(self.costs)


def split_tour(costs: np.ndarray, docks: Sequence[tuple[int, int]], *, dwell: np.ndarray | None = None,
               iterations: int | None = None, seed: int = 0) -> Split:
    """Routes for ``len(docks)`` robots through every node of ``costs`` that is no dock, of least makespan.

    ``costs[a, b]`` is the cost of going from ``a`` to ``b`` (finite, non-negative, maybe asymmetric),
    the same for every robot; or ``costs[k, a, b]`` robot ``k``'s (robots of different speeds: each its
    travel time), with ``inf`` where robot ``k`` cannot go (a node it cannot reach is not given to it;
    every node that is no dock must be reachable by some robot). ``docks[k]`` is robot ``k``'s ``(start,
    end)`` (equal for a round trip; robots may share a dock); ``dwell[v]`` the time spent at node ``v`` in
    the same units (default 0). ``iterations`` rounds of the iterated local search (default: 2 per
    viewpoint and 50 more); the same ``seed`` gives the same split. A heuristic: on small cases it finds
    the optimum (tests/survey/test_split.py checks it by brute force).

    >>> costs = np.array([[0, 9, 1, 9], [9, 0, 9, 1], [1, 9, 0, 9], [9, 1, 9, 0]], float)
    >>> split_tour(costs, [(0, 0), (1, 1)])
    Split(routes=((0, 2, 0), (1, 3, 1)), costs=(2.0, 2.0))
    >>> fast = split_tour(np.stack([costs, costs / 10]), [(0, 0), (1, 1)])  # the second ten times as fast
    >>> fast.routes, round(fast.makespan, 2)
    (((0, 0), (1, 2, 3, 1)), 1.9)
    """
    matrices, stay, starts, ends = _checked(costs, docks, dwell, iterations)
    matrix = matrices  # K × n × n: robot k's matrix is matrices[k]
    n = matrix.shape[1]
    is_dock = np.zeros(n, bool)
    is_dock[starts] = is_dock[ends] = True
    clients = np.flatnonzero(~is_dock)
    robots = len(starts)
    routes = np.zeros((robots, len(clients) + 2), np.int64)
    lens = np.full(robots, 2, np.int64)
    routes[:, 0], routes[:, 1] = starts, ends
    if len(clients):
        _cut(matrix, stay, clients, starts, ends, routes, lens)
    route_costs = np.array([_split_kernels.route_cost(matrix[k], stay, routes[k], lens[k]) for k in range(robots)])
    if len(clients) and robots > 1:
        rounds = 2 * len(clients) + 50 if iterations is None else iterations
        routes, lens, route_costs = _search(matrix, stay, routes, lens, route_costs, rounds,
                                            np.random.default_rng(seed))
    split = Split(tuple(tuple(int(v) for v in routes[k, :lens[k]]) for k in range(robots)),
                  tuple(float(c) for c in route_costs))
    _check_reached(split, np.asarray(costs, dtype=np.float64))
    return split


def _check_reached(split: Split, costs: np.ndarray) -> None:
    """No route goes where its robot cannot (the search found a split without: else one clear error)."""
    for k, route in enumerate(split.routes):
        matrix = costs[k] if costs.ndim == 3 else costs
        for a, b in zip(route[:-1], route[1:]):
            if not np.isfinite(matrix[a, b]):
                raise BimnavError(f"no split found: robot {k} would go from node {a} to node {b}, where it "
                                  "cannot; give the node to a robot that reaches it")


def _matrices(costs, robots: int) -> np.ndarray:
    """Every robot's matrix (K × n × n), checked; where a robot cannot go, a cost no route takes while
    another robot can (a multiple of every finite cost summed)."""
    raw = np.asarray(costs, dtype=np.float64)
    if raw.ndim != 3:
        return np.ascontiguousarray(np.broadcast_to(cost_matrix(raw), (robots, *raw.shape)))
    if raw.shape[0] != robots or raw.shape[1] != raw.shape[2] or raw.shape[1] == 0:
        raise BimnavError(f"each robot's costs must be a square matrix, one per robot ({robots}), got shape "
                          f"{raw.shape}")
    if np.isnan(raw).any() or (raw < 0).any() or np.isneginf(raw).any():
        raise BimnavError("costs must be non-negative (inf where a robot cannot go)")
    finite = np.isfinite(raw)
    big = 1e3 * (raw[finite].sum() + 1.0)
    return np.ascontiguousarray(np.where(finite, raw, big))


def _checked(costs, docks, dwell, iterations):
    if not 1 <= len(docks) <= MAX_ROBOTS:
        raise BimnavError(f"a split is for 1 to {MAX_ROBOTS} robots, got {len(docks)}")
    matrix = _matrices(costs, len(docks))
    n = matrix.shape[1]
    pairs = np.asarray(docks, dtype=np.int64).reshape(len(docks), -1)
    if pairs.shape[1] != 2:
        raise BimnavError(f"each robot's dock is a (start, end) pair of nodes, got {docks!r}")
    bad = pairs[(pairs < 0) | (pairs >= n)]
    if len(bad):
        raise BimnavError(f"dock node {int(bad[0])} is not one of the {n} nodes")
    stay = np.zeros(n) if dwell is None else np.ascontiguousarray(dwell, dtype=np.float64)
    if stay.shape != (n,) or not np.isfinite(stay).all() or (stay < 0).any():
        raise BimnavError(f"dwell must be {n} finite, non-negative times, one per node")
    if iterations is not None and iterations < 0:
        raise BimnavError(f"iterations must be non-negative, got {iterations}")
    raw = np.asarray(costs, dtype=np.float64)
    if raw.ndim == 3:
        docked = set(pairs.ravel().tolist())
        there = np.isfinite(raw[np.arange(len(pairs)), pairs[:, 0], :]) & np.isfinite(raw[np.arange(len(pairs)), :,
                                                                                          pairs[:, 1]])
        alone = [v for v in range(n) if v not in docked and not there[:, v].any()]
        if alone:
            raise BimnavError(f"node {alone[0]} cannot be reached by any robot from its start and back to its end")
    return matrix, stay, np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1])


def _cut(matrix, stay, clients, starts, ends, routes, lens) -> None:
    """The one-robot tour from the first dock through every viewpoint, cut at its best into the routes."""
    nodes = np.concatenate([[starts[0]], clients, [ends[0]]])
    cheapest = matrix.min(axis=0)  # between two viewpoints, the fastest robot's cost
    tour = solve_tour(cheapest[np.ix_(nodes, nodes)], 0, len(nodes) - 1)
    seq = np.ascontiguousarray(nodes[list(tour.order[1:-1])])
    robots, bounds = _split_kernels.best_cut(matrix, stay, seq, starts, ends)
    for part, k in enumerate(robots):
        stretch = seq[bounds[part]:bounds[part + 1]]
        routes[k, 1:1 + len(stretch)] = stretch
        routes[k, 1 + len(stretch)] = ends[k]
        lens[k] = len(stretch) + 2


def _search(matrix, stay, routes, lens, route_costs, rounds, rng):
    """Local search, then ``rounds`` of perturbation and local search, keeping the best split seen; then
    each of its routes' orders searched as the one-robot tour is."""
    _local(matrix, stay, routes, lens, route_costs, rng)
    best = (routes.copy(), lens.copy(), route_costs.copy())
    for _ in range(rounds):
        routes, lens, route_costs = best[0].copy(), best[1].copy(), best[2].copy()
        _perturb(matrix, stay, routes, lens, rng)
        route_costs[:] = [_split_kernels.route_cost(matrix[k], stay, routes[k], lens[k]) for k in range(len(lens))]
        _local(matrix, stay, routes, lens, route_costs, rng)
        if _no_worse(route_costs, best[2]):
            best = (routes, lens, route_costs)
    routes, lens, route_costs = best
    _local(matrix, stay, routes, lens, route_costs, rng, rounds=2 * routes.shape[1] + 200)
    return routes, lens, route_costs


def _no_worse(trial: np.ndarray, best: np.ndarray) -> bool:
    """Makespan first, then the summed cost (the slack the other routes leave)."""
    if trial.max() < best.max() - EPS:
        return True
    return bool(trial.max() <= best.max() + EPS and trial.sum() <= best.sum() + EPS)


def _perturb(matrix, stay, routes, lens, rng) -> None:
    """Move one to three viewpoints, the first from the longest route, each to its cheapest place in
    another route drawn at random."""
    robots = len(lens)
    longest = int(np.argmax([_split_kernels.route_cost(matrix[k], stay, routes[k], lens[k]) for k in range(robots)]))
    for move in range(1 + int(rng.integers(3))):
        source = longest if move == 0 else int(rng.integers(robots))
        if lens[source] <= 2:
            continue
        i = 1 + int(rng.integers(lens[source] - 2))
        target = (source + 1 + int(rng.integers(robots - 1))) % robots
        u = routes[source, i]
        routes[source, i:lens[source] - 1] = routes[source, i + 1:lens[source]].copy()
        lens[source] -= 1
        route = routes[target, :lens[target]]
        into = matrix[target]
        added = into[route[:-1], u] + into[u, route[1:]] - into[route[:-1], route[1:]]
        j = int(np.argmin(added))
        routes[target, j + 2:lens[target] + 1] = routes[target, j + 1:lens[target]].copy()
        routes[target, j + 1] = u
        lens[target] += 1


def _local(matrix, stay, routes, lens, route_costs, rng, *, rounds: int = 0, passes: int = 10) -> None:
    """Moves between routes and each route's own order (with ``rounds`` of the tour's iterated local
    search), in turn, until neither improves (at most ``passes`` times)."""
    for _ in range(passes):
        _split_kernels.inter_route_search(matrix, stay, routes, lens, route_costs)
        reordered = False
        for k in range(len(lens)):
            reordered |= _reorder(matrix, stay, routes, lens, route_costs, k, rounds, int(rng.integers(2**31)))
        if not reordered:
            return


def _reorder(matrix, stay, routes, lens, route_costs, k: int, rounds: int, seed: int) -> bool:
    """Improve route ``k``'s order by the tour's search (its docks kept); whether it got shorter."""
    nodes = routes[k, :lens[k]].copy()
    if len(nodes) < 5:
        return False
    sub = np.ascontiguousarray(matrix[k][np.ix_(nodes, nodes)])
    order = np.arange(len(nodes))
    before = float(_tour_kernels.path_cost(sub, order))
    after = _tour_kernels.iterated_local_search(sub, order, neighbour_lists(sub), rounds,
                                                min(BRIDGE_REACH, len(nodes)), seed)
    if after >= before - EPS:
        return False
    routes[k, :lens[k]] = nodes[order]
    route_costs[k] = _split_kernels.route_cost(matrix[k], stay, routes[k], lens[k])
    return True
