"""The order of a survey's poses: an open path from a start through every pose to an end, of least
summed travel cost (an asymmetric travelling salesman path)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bimnav.errors import BimnavError
from bimnav.survey import _tour_kernels

NEIGHBOURS = 10  # the moves tried from each node reach its cheapest neighbours this many
BRIDGE_REACH = 30  # the swapped stretches of a perturbation are up to this many nodes long


@dataclass(frozen=True)
class Tour:
    """A path over the nodes of a cost matrix: ``order`` from the start to the end, and its ``cost``
    (the sum of the matrix's entries along it)."""

    order: tuple[int, ...]
    cost: float


def tour_cost(costs: np.ndarray, order: tuple[int, ...] | list[int] | np.ndarray) -> float:
    """The sum of ``costs[a, b]`` over the consecutive nodes ``a, b`` of ``order``.

    >>> tour_cost(np.array([[0.0, 1.0], [5.0, 0.0]]), [1, 0])
    5.0
    """
    order = np.asarray(order, dtype=np.int64)
    return float(np.asarray(costs, dtype=float)[order[:-1], order[1:]].sum())


def cost_matrix(costs) -> np.ndarray:
    """``costs`` as a contiguous float64 square matrix, checked: finite, non-negative, not empty."""
    matrix = np.ascontiguousarray(costs, dtype=np.float64)
    n = matrix.shape[0] if matrix.ndim == 2 else 0
    if matrix.ndim != 2 or matrix.shape[1] != n or n == 0:
        raise BimnavError(f"costs must be a square matrix, got shape {np.shape(costs)}")
    if not np.isfinite(matrix).all() or (matrix < 0).any():
        raise BimnavError("costs must be finite and non-negative: leave out the nodes that cannot be reached")
    return matrix


def solve_tour(costs: np.ndarray, start: int, end: int, *, iterations: int | None = None, seed: int = 0) -> Tour:
    """A short open path from node ``start`` through every node of ``costs`` to node ``end``.

    ``costs[a, b]`` is the cost of going from ``a`` to ``b`` (finite, non-negative; it need not equal
    ``costs[b, a]``). ``start`` may equal ``end`` (a round trip from a dock; the node is then left once
    and reached once). The path is built nearest neighbour first, then improved by Or-opt and 2-opt moves
    on neighbour lists and ``iterations`` rounds of an iterated local search (default: 2 per node and
    200 more); the same ``seed`` gives the same path. It is a heuristic: no bound on the gap to the
    best path is proven, though on small cases it finds the optimum (tests/survey/test_tour.py checks it
    against Held–Karp).

    >>> costs = np.array([[0, 1, 9, 9], [9, 0, 1, 9], [9, 9, 0, 1], [1, 9, 9, 0]], float)
    >>> solve_tour(costs, 0, 3)
    Tour(order=(0, 1, 2, 3), cost=3.0)
    """
    matrix = cost_matrix(costs)
    n = matrix.shape[0]
    for name, node in (("start", start), ("end", end)):
        if not 0 <= node < n:
            raise BimnavError(f"{name} node {node} is not one of the {n} nodes")
    if iterations is not None and iterations < 0:
        raise BimnavError(f"iterations must be non-negative, got {iterations}")
    if start == end:
        return _round_trip(matrix, start, iterations=iterations, seed=seed)
    if n <= 2:
        order = (start,) if n == 1 else (start, end)
        return Tour(order, tour_cost(matrix, order))
    tour = _tour_kernels.nearest_neighbour_path(matrix, start, end)
    rounds = 2 * n + 200 if iterations is None else iterations
    cost = _tour_kernels.iterated_local_search(matrix, tour, neighbour_lists(matrix), rounds,
                                               min(BRIDGE_REACH, n), seed)
    return Tour(tuple(int(v) for v in tour), float(cost))


def _round_trip(matrix: np.ndarray, dock: int, *, iterations: int | None, seed: int) -> Tour:
    """A path from ``dock`` back to it: the dock is split into a start and a copy of it as the end."""
    n = matrix.shape[0]
    grown = np.zeros((n + 1, n + 1))
    grown[:n, :n] = matrix
    grown[n, :n] = matrix[dock]
    grown[:n, n] = matrix[:, dock]
    grown[n, dock] = grown[dock, n] = 0.0
    tour = solve_tour(grown, dock, n, iterations=iterations, seed=seed)
    order = tuple(dock if v == n else v for v in tour.order)
    return Tour(order, tour_cost(matrix, order))


def neighbour_lists(costs: np.ndarray, k: int = NEIGHBOURS) -> np.ndarray:
    """For each node, the ``k`` other nodes nearest it either way (by ``costs[a, b] + costs[b, a]``),
    nearest first: an n×k array (fewer columns when there are fewer nodes)."""
    n = costs.shape[0]
    k = max(1, min(k, n - 1))
    both = costs + costs.T
    np.fill_diagonal(both, np.inf)
    nearest = np.argpartition(both, k - 1, axis=1)[:, :k] if k < n - 1 else np.argsort(both, axis=1)[:, :k]
    order = np.take_along_axis(both, nearest, axis=1).argsort(axis=1, kind="stable")
    return np.ascontiguousarray(np.take_along_axis(nearest, order, axis=1), dtype=np.int64)
