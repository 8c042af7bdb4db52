"""Compiled inner loops of the survey split (numba): the optimal cut of one path into consecutive parts,
one per robot, and the moves between two robots' routes (relocate, swap, 2-opt*) that shorten the longer.

The routes are the rows of ``routes`` (K × capacity): row ``k`` holds ``lens[k]`` nodes, robot ``k``'s
start first and its end last (the same node for a round trip), its viewpoints between. Each robot has
its own matrix (``costs[k]``, K × n × n: robots of different speeds, or grids): a route's cost is the sum
of its robot's matrix's entries along it plus the ``dwell`` of its viewpoints. A move between routes
``a`` and ``b`` is taken when it makes the longer of the two shorter, or keeps it and makes their sum
smaller: the routes' costs, sorted longest first, then fall lexicographically, so the search ends.
"""

from __future__ import annotations

import numpy as np
from numba import njit

EPS = 1e-9  # an improvement smaller than this is rounding


@njit(cache=True)
def route_cost(costs, dwell, route, length):
    total = 0.0
    for i in range(length - 1):
        total += costs[route[i], route[i + 1]]
    for i in range(1, length - 1):
        total += dwell[route[i]]
    return total


@njit(cache=True)
def _chunk(costs, seq, fwd, stay, i, j, start, end):
    """The cost of a route from ``start`` through ``seq[i:j]`` to ``end``."""
    if i == j:
        return costs[start, end]
    return costs[start, seq[i]] + fwd[j - 1] - fwd[i] + stay[j] - stay[i] + costs[seq[j - 1], end]


@njit(cache=True)
def best_cut(costs, dwell, seq, starts, ends):
    """Cut ``seq`` (viewpoints in order) into ``K`` consecutive parts, some maybe empty, and give each to
    one robot (``starts[k]`` → part → ``ends[k]``, priced on ``costs[k]``) so that the longest route is shortest: a dynamic
    programme over the prefixes of ``seq`` and the sets of robots used (``2^K · K · m²`` steps, Prins
    2004's split generalised to robots at several docks). Returns the robot of each part, in order, and
    the part boundaries (K + 1 indices into ``seq``)."""
    m, k_all = seq.shape[0], starts.shape[0]
    fwd = np.zeros((k_all, max(m, 1)))
    stay = np.zeros(m + 1)
    for k in range(k_all):
        for t in range(1, m):
            fwd[k, t] = fwd[k, t - 1] + costs[k, seq[t - 1], seq[t]]
    for t in range(m):
        stay[t + 1] = stay[t] + dwell[seq[t]]
    full = (1 << k_all) - 1
    best = np.full((full + 1, m + 1), np.inf)
    came_robot = np.full((full + 1, m + 1), -1, np.int64)
    came_at = np.zeros((full + 1, m + 1), np.int64)
    best[0, 0] = 0.0
    for mask in range(1, full + 1):
        for j in range(m + 1):
            for k in range(k_all):
                if not mask & (1 << k):
                    continue
                before = mask ^ (1 << k)
                for i in range(j + 1):
                    if best[before, i] == np.inf:
                        continue
                    value = max(best[before, i], _chunk(costs[k], seq, fwd[k], stay, i, j, starts[k], ends[k]))
                    if value < best[mask, j] - EPS:
                        best[mask, j], came_robot[mask, j], came_at[mask, j] = value, k, i
    robots = np.empty(k_all, np.int64)
    bounds = np.empty(k_all + 1, np.int64)
    mask, j = full, m
    for part in range(k_all - 1, -1, -1):
        robots[part] = came_robot[mask, j]
        bounds[part + 1] = j
        j = came_at[mask, j]
        mask ^= 1 << robots[part]
    bounds[0] = 0
    return robots, bounds


@njit(cache=True)
def _prefix(costs, dwell, route, length, fwd, stay):
    """``fwd[i]``: the cost of ``route[0..i]``; ``stay[i]``: the dwell of ``route[1..i]`` (viewpoints only)."""
    fwd[0] = 0.0
    stay[0] = 0.0
    for i in range(1, length):
        fwd[i] = fwd[i - 1] + costs[route[i - 1], route[i]]
        stay[i] = stay[i - 1] + (dwell[route[i]] if i < length - 1 else 0.0)


@njit(cache=True)
def _better(new_a, new_b, old_a, old_b):
    new_max, old_max = max(new_a, new_b), max(old_a, old_b)
    if new_max < old_max - EPS:
        return True
    return new_max <= old_max + EPS and new_a + new_b < old_a + old_b - EPS


@njit(cache=True)
def _best_move(ma, mb, dwell, ra, la, rb, lb, ca, cb, fa, sa, fb, sb, fab, fba):
    """The best move between routes ``ra`` and ``rb`` (costs ``ca``, ``cb``; their robots' matrices ``ma``,
    ``mb``; ``fa``/``fb`` their prefix costs on their own matrix, ``fab`` ``ra``'s on ``mb`` and ``fba``
    ``rb``'s on ``ma``): (kind, i, j, new_a, new_b) with kind 0 for none, 1 relocate ``ra[i]`` to after
    ``rb[j]``, 2 swap ``ra[i]`` and ``rb[j]``, 3 2-opt* (``ra[..i] + rb[j+1..lb-2] + ra[la-1]`` and
    ``rb[..j] + ra[i+1..la-2] + rb[lb-1]``)."""
    best = (0, 0, 0, ca, cb)
    for i in range(1, la - 1):
        u, p, q = ra[i], ra[i - 1], ra[i + 1]
        out_a = ca - ma[p, u] - ma[u, q] + ma[p, q] - dwell[u]
        for j in range(lb - 1):
            x, y = rb[j], rb[j + 1]
            new_b = cb + mb[x, u] + mb[u, y] - mb[x, y] + dwell[u]
            if _better(out_a, new_b, best[3], best[4]):
                best = (1, i, j, out_a, new_b)
            if j >= 1:  # swap u and v = rb[j] in place
                v, vp = rb[j], rb[j - 1]
                new_a = ca - ma[p, u] - ma[u, q] + ma[p, v] + ma[v, q] - dwell[u] + dwell[v]
                swap_b = cb - mb[vp, v] - mb[v, y] + mb[vp, u] + mb[u, y] - dwell[v] + dwell[u]
                if _better(new_a, swap_b, best[3], best[4]):
                    best = (2, i, j, new_a, swap_b)
    for i in range(la - 1):
        for j in range(lb - 1):
            if i == la - 2 and j == lb - 2:
                continue  # both tails empty: nothing changes
            end_a, end_b = ra[la - 1], rb[lb - 1]
            # a: ra[0..i], then rb[j+1..lb-2], then end_a
            if j + 1 <= lb - 2:
                new_a = fa[i] + sa[i] + ma[ra[i], rb[j + 1]] + fba[lb - 2] - fba[j + 1] + sb[lb - 2] - sb[j] \
                    + ma[rb[lb - 2], end_a]
            else:
                new_a = fa[i] + sa[i] + ma[ra[i], end_a]
            if i + 1 <= la - 2:
                new_b = fb[j] + sb[j] + mb[rb[j], ra[i + 1]] + fab[la - 2] - fab[i + 1] + sa[la - 2] - sa[i] \
                    + mb[ra[la - 2], end_b]
            else:
                new_b = fb[j] + sb[j] + mb[rb[j], end_b]
            if _better(new_a, new_b, best[3], best[4]):
                best = (3, i, j, new_a, new_b)
    return best


@njit(cache=True)
def _apply(routes, lens, a, b, kind, i, j):
    ra, rb = routes[a], routes[b]
    la, lb = lens[a], lens[b]
    if kind == 1:
        u = ra[i]
        ra[i:la - 1] = ra[i + 1:la].copy()
        lens[a] = la - 1
        rb[j + 2:lb + 1] = rb[j + 1:lb].copy()
        rb[j + 1] = u
        lens[b] = lb + 1
    elif kind == 2:
        ra[i], rb[j] = rb[j], ra[i]
    else:
        tail_a = ra[i + 1:la - 1].copy()
        tail_b = rb[j + 1:lb - 1].copy()
        end_a, end_b = ra[la - 1], rb[lb - 1]
        ra[i + 1:i + 1 + tail_b.shape[0]] = tail_b
        ra[i + 1 + tail_b.shape[0]] = end_a
        lens[a] = i + 2 + tail_b.shape[0]
        rb[j + 1:j + 1 + tail_a.shape[0]] = tail_a
        rb[j + 1 + tail_a.shape[0]] = end_b
        lens[b] = j + 2 + tail_a.shape[0]


@njit(cache=True)
def inter_route_search(costs, dwell, routes, lens, route_costs):
    """Apply the best move between any two routes until none is taken (``routes``, ``lens`` and
    ``route_costs`` changed in place). Returns how many moves were made."""
    k_all, cap = routes.shape
    fa, sa, fb, sb = np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap)
    fab, fba, scratch = np.empty(cap), np.empty(cap), np.empty(cap)
    moves = 0
    improved = True
    while improved:
        improved = False
        for a in range(k_all):
            for b in range(k_all):
                if a == b:
                    continue
                _prefix(costs[a], dwell, routes[a], lens[a], fa, sa)
                _prefix(costs[b], dwell, routes[b], lens[b], fb, sb)
                _prefix(costs[b], dwell, routes[a], lens[a], fab, scratch)
                _prefix(costs[a], dwell, routes[b], lens[b], fba, scratch)
                kind, i, j, new_a, new_b = _best_move(costs[a], costs[b], dwell, routes[a], lens[a], routes[b],
                                                      lens[b], route_costs[a], route_costs[b], fa, sa, fb, sb, fab,
                                                      fba)
                if kind == 0:
                    continue
                _apply(routes, lens, a, b, kind, i, j)
                route_costs[a] = route_cost(costs[a], dwell, routes[a], lens[a])
                route_costs[b] = route_cost(costs[b], dwell, routes[b], lens[b])
                moves += 1
                improved = True
    return moves
