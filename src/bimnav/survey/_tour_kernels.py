"""Compiled inner loops of the tour solver (numba): an open path from its first node to its last through
every other, improved by Or-opt and 2-opt moves on neighbour lists, and perturbed by segment swaps
(an iterated local search, Lourenço, Martin & Stützle 2003).

The path is an array ``tour`` of node indices with ``tour[0]`` the start and ``tour[-1]`` the end, which
never move; ``pos`` is its inverse. Costs may be asymmetric: no move reverses a stretch of the path
without pricing each of its edges in the new direction (through the prefix sums ``fwd`` and ``bwd``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

EPS = 1e-9  # an improvement smaller than this is rounding, not a better path


@njit(cache=True)
def path_cost(costs, tour):
    total = 0.0
    for i in range(tour.shape[0] - 1):
        total += costs[tour[i], tour[i + 1]]
    return total


@njit(cache=True)
def nearest_neighbour_path(costs, start, end):
    """The greedy path: from ``start``, always on to the cheapest node not visited, ``end`` last."""
    n = costs.shape[0]
    visited = np.zeros(n, np.bool_)
    tour = np.empty(n, np.int64)
    tour[0] = start
    visited[start] = True
    visited[end] = True
    for i in range(1, n - 1):
        u = tour[i - 1]
        best, best_cost = -1, np.inf
        for v in range(n):
            if not visited[v] and (best < 0 or costs[u, v] < best_cost):
                best, best_cost = v, costs[u, v]
        tour[i] = best
        visited[best] = True
    tour[n - 1] = end
    return tour


@njit(cache=True)
def _prefix(costs, tour, pos, fwd, bwd):
    fwd[0] = 0.0
    bwd[0] = 0.0
    for i in range(tour.shape[0] - 1):
        fwd[i + 1] = fwd[i] + costs[tour[i], tour[i + 1]]
        bwd[i + 1] = bwd[i] + costs[tour[i + 1], tour[i]]
    for i in range(tour.shape[0]):
        pos[tour[i]] = i


@njit(cache=True)
def _reverse(tour, a, b):
    while a < b:
        tour[a], tour[b] = tour[b], tour[a]
        a += 1
        b -= 1


@njit(cache=True)
def _move_segment(tour, i, j, after, reverse):
    """Move ``tour[i..j]`` to just after position ``after`` (outside the segment), reversed if asked."""
    seg = tour[i:j + 1].copy()
    if reverse:
        seg = seg[::-1].copy()
    length = j - i + 1
    if after > j:
        tour[i:after - length + 1] = tour[j + 1:after + 1].copy()
        tour[after - length + 1:after + 1] = seg
    else:
        tour[after + 1 + length:j + 1] = tour[after + 1:i].copy()
        tour[after + 1:after + 1 + length] = seg


@njit(cache=True)
def _best_or_opt(costs, tour, pos, fwd, bwd, neigh, u):
    """The best Or-opt move of a segment (1 to 3 nodes) that starts or ends at ``u``, inserted next to
    one of the neighbours of its ends: (gain, i, j, after, reverse); gain 0 when none improves."""
    n = tour.shape[0]
    best = (0.0, 0, 0, 0, False)
    pu = pos[u]
    for length in range(1, 4):
        for i in (pu, pu - length + 1):
            j = i + length - 1
            if i < 1 or j > n - 2:
                continue
            p, q = tour[i - 1], tour[j + 1]
            s0, s1 = tour[i], tour[j]
            removed = costs[p, s0] + costs[s1, q] - costs[p, q]
            inner_fwd = fwd[j] - fwd[i]
            inner_bwd = bwd[j] - bwd[i]
            for end_node in (s0, s1):
                for v in neigh[end_node]:
                    pv = pos[v]
                    for after in (pv, pv - 1):  # v just before the segment, or just after it
                        if after < 0 or after > n - 2 or (i - 1 <= after <= j):
                            continue
                        a, b = tour[after], tour[after + 1]
                        added_fwd = costs[a, s0] + costs[s1, b] - costs[a, b]
                        added_rev = costs[a, s1] + costs[s0, b] - costs[a, b] + inner_bwd - inner_fwd
                        if removed - added_fwd > best[0] + EPS:
                            best = (removed - added_fwd, i, j, after, False)
                        if removed - added_rev > best[0] + EPS:
                            best = (removed - added_rev, i, j, after, True)
    return best


@njit(cache=True)
def _best_two_opt(costs, tour, pos, fwd, bwd, neigh, u):
    """The best reversal of ``tour[a..b]`` that makes ``u → v`` an edge for a neighbour ``v`` of ``u``:
    (gain, a, b); gain 0 when none improves."""
    n = tour.shape[0]
    best = (0.0, 0, 0)
    pu = pos[u]
    for v in neigh[u]:
        pv = pos[v]
        for a, b in ((pu + 1, pv), (pu, pv - 1)):  # u before the stretch, or u its first node
            if a < 1 or b > n - 2 or b <= a:
                continue
            old = costs[tour[a - 1], tour[a]] + costs[tour[b], tour[b + 1]] + fwd[b] - fwd[a]
            new = costs[tour[a - 1], tour[b]] + costs[tour[a], tour[b + 1]] + bwd[b] - bwd[a]
            if old - new > best[0] + EPS:
                best = (old - new, a, b)
    return best


@njit(cache=True)
def workspace(costs, tour):
    """The arrays :func:`local_search` keeps up to date: each node's position, the prefix sums of the
    path's edge costs forwards and backwards, and its stack of active nodes."""
    n = tour.shape[0]
    pos, fwd, bwd = np.empty(n, np.int64), np.empty(n), np.empty(n)
    _prefix(costs, tour, pos, fwd, bwd)
    return pos, fwd, bwd, np.empty(n, np.int64)


@njit(cache=True)
def local_search(costs, tour, neigh, active, work):
    """Improve ``tour`` in place until no Or-opt or 2-opt move of an active node improves it. ``active``
    holds the nodes to look at first (True); a node whose edges change is looked at again. ``work`` is
    :func:`workspace`'s, for ``tour`` as it is."""
    n = tour.shape[0]
    pos, fwd, bwd, stack = work  # a node is on the stack at most once: while it is active
    top = 0
    for v in range(n):
        if active[v]:
            stack[top] = v
            top += 1
    while top > 0:
        top -= 1
        u = stack[top]
        active[u] = False
        gain_o, i, j, after, reverse = _best_or_opt(costs, tour, pos, fwd, bwd, neigh, u)
        gain_t, a, b = _best_two_opt(costs, tour, pos, fwd, bwd, neigh, u)
        if gain_o <= 0.0 and gain_t <= 0.0:
            continue
        if gain_o >= gain_t:
            touched = (tour[i - 1], tour[i], tour[j], tour[j + 1], tour[after], tour[after + 1])
            _move_segment(tour, i, j, after, reverse)
        else:
            touched = (tour[a - 1], tour[a], tour[b], tour[b + 1], u, u)
            _reverse(tour, a, b)
        _prefix(costs, tour, pos, fwd, bwd)
        for v in touched:
            if not active[v]:
                active[v] = True
                stack[top] = v
                top += 1
        if not active[u]:  # u may have more to gain
            active[u] = True
            stack[top] = u
            top += 1
    return path_cost(costs, tour)


@njit(cache=True)
def iterated_local_search(costs, tour, neigh, iterations, reach, seed):
    """From ``tour`` (improved in place), ``iterations`` rounds of: swap two short stretches of the path
    next to each other (a double bridge that keeps every edge's direction, each stretch up to ``reach``
    nodes), improve by :func:`local_search` around the cut points, and keep the result if it is no
    worse. Returns the best path's cost; ``tour`` ends as that path."""
    np.random.seed(seed)
    n = tour.shape[0]
    active = np.ones(n, np.bool_)
    work = workspace(costs, tour)
    best = local_search(costs, tour, neigh, active, work)
    inner = n - 2  # the nodes between start and end
    if inner < 3:
        return best
    trial = tour.copy()
    for _ in range(iterations):
        p1 = 1 + np.random.randint(0, inner - 2)
        p2 = min(p1 + 1 + np.random.randint(0, reach), n - 2)
        p3 = min(p2 + 1 + np.random.randint(0, reach), n - 1)
        if p2 >= p3:
            continue
        # A B C D → A C B D with B = tour[p1:p2], C = tour[p2:p3]
        trial[:] = tour
        trial[p1:p1 + p3 - p2] = tour[p2:p3]
        trial[p1 + p3 - p2:p3] = tour[p1:p2]
        for k in (p1 - 1, p1, p1 + p3 - p2 - 1, p1 + p3 - p2, p3 - 1, p3):
            if 0 <= k < n:
                active[trial[k]] = True
        _prefix(costs, trial, work[0], work[1], work[2])
        cost = local_search(costs, trial, neigh, active, work)
        if cost <= best + EPS:
            best = cost
            tour[:] = trial
    return best
