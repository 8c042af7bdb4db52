"""Compiled inner loops of the grid algorithms (numba): A* and line-of-sight checks.

Kept apart so that the readable, validating Python API in ``astar.py`` and ``simplify.py``
stays free of numba's restrictions. Costs are float64 arrays; ``inf`` marks a blocked cell.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)


@njit(cache=True)
def astar_kernel(cost, start, goal, diagonal, h_scale):
    """Exact A* from flat index ``start`` to ``goal``; returns (cost to goal or inf, parent array).

    A move costs its length (1, or √2 diagonally) times the cost of the cell entered; a diagonal
    move needs both cells it passes between to be free. The octile (or, 4-connected, Manhattan)
    distance times the smallest cell cost, ``h_scale``, is a consistent heuristic for that.
    """
    rows, cols = cost.shape
    n = rows * cols
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    gr, gc = goal // cols, goal % cols
    g[start] = 0.0
    # (f, -g, cell): among equal f, expand the deepest first, which keeps open areas cheap
    heap = [(0.0, 0.0, start)]
    n_moves = 8 if diagonal else 4
    drs = np.array([0, 0, 1, -1, 1, 1, -1, -1])
    dcs = np.array([1, -1, 0, 0, 1, -1, 1, -1])
    while len(heap) > 0:
        _, _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = True
        if u == goal:
            break
        ur, uc = u // cols, u % cols
        gu = g[u]
        for k in range(n_moves):
            vr, vc = ur + drs[k], uc + dcs[k]
            if vr < 0 or vr >= rows or vc < 0 or vc >= cols:
                continue
            cv = cost[vr, vc]
            if cv == np.inf:
                continue
            if k >= 4:
                if cost[vr, uc] == np.inf or cost[ur, vc] == np.inf:
                    continue  # no cutting a wall corner
                step = SQRT2
            else:
                step = 1.0
            v = vr * cols + vc
            if closed[v]:
                continue
            ng = gu + step * cv
            if ng < g[v]:
                g[v] = ng
                parent[v] = u
                dr, dc = abs(vr - gr), abs(vc - gc)
                if diagonal:
                    h = (dr + dc + (SQRT2 - 2.0) * min(dr, dc)) * h_scale
                else:
                    h = (dr + dc) * h_scale
                heapq.heappush(heap, (ng + h, -ng, v))
    return g[goal], parent


@njit(cache=True)
def trace_path(parent, start, goal, cols):
    """Cells ``(row, col)`` from start to goal, following parents back from the goal."""
    length = 1
    v = goal
    while v != start:
        v = parent[v]
        length += 1
    out = np.empty((length, 2), np.int64)
    v = goal
    for i in range(length - 1, -1, -1):
        out[i, 0] = v // cols
        out[i, 1] = v % cols
        if i:
            v = parent[v]
    return out


@njit(cache=True)
def line_is_clear(blocked, r0, c0, r1, c1):
    """Whether the segment between two cell centres touches only free cells.

    A supercover traversal (Amanatides & Woo): every cell the segment enters is checked, and
    where it passes exactly through a cell corner both side cells are, so no wall corner is cut.
    """
    dr, dc = r1 - r0, c1 - c0
    n_r, n_c = abs(dr), abs(dc)
    step_r = 1 if dr > 0 else -1
    step_c = 1 if dc > 0 else -1
    r, c = r0, c0
    if blocked[r, c]:
        return False
    i_r, i_c = 0, 0
    while i_r < n_r or i_c < n_c:
        # compare (0.5 + i_c) / n_c with (0.5 + i_r) / n_r without dividing
        decision = (1 + 2 * i_c) * n_r - (1 + 2 * i_r) * n_c
        if decision == 0:
            if blocked[r + step_r, c] or blocked[r, c + step_c]:
                return False
            r += step_r
            c += step_c
            i_r += 1
            i_c += 1
        elif decision < 0:
            c += step_c
            i_c += 1
        else:
            r += step_r
            i_r += 1
        if blocked[r, c]:
            return False
    return True


@njit(cache=True)
def shortcut(blocked, cells):
    """Greedy line-of-sight shortcuts: from each kept cell, jump to the farthest one in sight."""
    n = cells.shape[0]
    keep = np.zeros(n, np.bool_)
    keep[0] = True
    i = 0
    while i < n - 1:
        j = i + 1
        while j + 1 < n and line_is_clear(blocked, cells[i, 0], cells[i, 1], cells[j + 1, 0], cells[j + 1, 1]):
            j += 1
        keep[j] = True
        i = j
    return cells[keep]
