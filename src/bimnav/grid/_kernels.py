"""Compiled inner loops of the grid algorithms (numba): A* and line-of-sight checks.

Kept apart so that the readable, validating Python API in ``astar.py`` and ``simplify.py``
stays free of numba's restrictions. Costs are float64 arrays; ``inf`` marks a blocked cell.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit, types
from numba.typed import Dict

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


@njit(cache=True, inline="always")
def _beam_step(x0, y0, dx, dy, res, k, rows, cols):
    """The cell (row, col) of a beam's ``k``-th step of ``res`` from ``(x0, y0)`` along ``(dx, dy)``,
    or (-1, -1) once it has left the grid."""
    cx = int(math.floor((x0 + dx * k * res) / res))
    cy = int(math.floor((y0 + dy * k * res) / res))
    if cx < 0 or cy < 0 or cx >= cols or cy >= rows:
        return -1, -1
    return cy, cx


@njit(cache=True)
def mark_seen_kernel(seen, free, x0, y0, res, angles, ranges, max_range, marked):
    """Mark the free cells each beam crossed (up to its return, or its maximum range); the flat index of
    each cell newly marked goes into ``marked`` (as long as ``seen`` has cells), in the order marked.
    Returns how many were."""
    rows, cols = seen.shape
    count = 0
    for i in range(angles.shape[0]):
        reach = ranges[i] if ranges[i] < max_range else max_range
        dx, dy = math.cos(angles[i]), math.sin(angles[i])
        for k in range(int(reach / res)):
            cy, cx = _beam_step(x0, y0, dx, dy, res, k, rows, cols)
            if cy < 0:
                break
            if free[cy, cx] and not seen[cy, cx]:
                seen[cy, cx] = True
                marked[count] = cy * cols + cx
                count += 1
    return count


@njit(cache=True)
def mark_seen_rooms_kernel(todo, seen, of, room_seen, x0, y0, res, angles, ranges, max_range):
    """:func:`mark_seen_kernel` (the same cells, by the same steps) on ``todo``, the free cells not yet
    seen (one array to read per step, not two): each cell it marks leaves ``todo``, joins ``seen`` and
    counts in ``room_seen`` for its room ``of`` (-1: none). Returns how many cells were new."""
    rows, cols = seen.shape
    count = 0
    for i in range(angles.shape[0]):
        reach = ranges[i] if ranges[i] < max_range else max_range
        dx, dy = math.cos(angles[i]), math.sin(angles[i])
        for k in range(int(reach / res)):
            cy, cx = _beam_step(x0, y0, dx, dy, res, k, rows, cols)
            if cy < 0:
                break
            if todo[cy, cx]:
                todo[cy, cx] = False
                seen[cy, cx] = True
                count += 1
                room = of[cy, cx]
                if room >= 0:
                    room_seen[room] += 1
    return count


# -- Jump point search (Harabor & Grastien 2011), for uniform costs and no corner cutting --------
# The grid arrives padded with a blocked border, so no step needs a bounds check; cells are
# (x = col, y = row) as in the literature. A diagonal step needs both of the cells it passes
# between free; a straight jump stops where a cell beside it opens up behind a wall (a "forced
# neighbour" under that rule: only the current cell leads there at the least cost). Vertical jumps
# scan the transposed grid, so that every scan reads memory in order.


@njit(cache=True)
def _scan(a, r, c, d, gr, gc):
    """Along row ``r`` of ``a`` from column ``c`` in step ``d``: the column of the next jump point
    (the goal, or a cell with a forced neighbour), or -1 at a wall."""
    row, up, down = a[r], a[r - 1], a[r + 1]
    while True:
        c += d
        if row[c]:
            return -1
        if r == gr and c == gc:
            return c
        if (not up[c] and up[c - d]) or (not down[c] and down[c - d]):
            return c


@njit(cache=True)
def _jump(blocked, transposed, x, y, dx, dy, gx, gy):
    """The next jump point from (x, y) along (dx, dy), as a flat index of the padded grid, or -1."""
    cols = blocked.shape[1]
    if dy == 0:
        found = _scan(blocked, y, x, dx, gy, gx)
        return -1 if found < 0 else y * cols + found
    if dx == 0:
        found = _scan(transposed, x, y, dy, gx, gy)
        return -1 if found < 0 else found * cols + x
    while True:
        if blocked[y, x + dx] or blocked[y + dy, x]:
            return -1  # no cutting the corner
        x += dx
        y += dy
        if blocked[y, x]:
            return -1
        if x == gx and y == gy:
            return y * cols + x
        if _scan(blocked, y, x, dx, gy, gx) != -1 or _scan(transposed, x, y, dy, gx, gy) != -1:
            return y * cols + x


@njit(cache=True)
def jps_kernel(blocked, transposed, start, goal):
    """Exact shortest path cost, and the jump points of the path from goal back to start, on a
    uniform-cost 8-connected grid.

    ``blocked`` is padded with a blocked border and ``transposed`` is its transpose; ``start`` and
    ``goal`` are flat indices of the padded grid. The search's state is kept for the jump points it
    reaches only (a hash map to slots of small arrays), not for every cell: a corner-to-corner search
    of a 10,000² site reaches some 40,000 of its 100 million cells.
    """
    cols = blocked.shape[1]
    gx, gy = goal % cols, goal // cols
    slot_of = Dict.empty(key_type=types.int64, value_type=types.int64)
    g = np.empty(1024)
    parent = np.empty(1024, np.int64)
    closed = np.zeros(1024, np.bool_)
    slot_of[start] = 0
    g[0] = 0.0
    parent[0] = -1
    used = 1
    heap = [(0.0, 0.0, start)]
    dirs_x = np.empty(8, np.int64)
    dirs_y = np.empty(8, np.int64)
    while len(heap) > 0:
        _, _, u = heapq.heappop(heap)
        su = slot_of[u]
        if closed[su]:
            continue
        closed[su] = True
        if u == goal:
            break
        x, y = u % cols, u // cols
        count = 0
        if u == start:  # every direction the corner rule allows
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    if (dx == 0 and dy == 0) or blocked[y + dy, x + dx]:
                        continue
                    if dx != 0 and dy != 0 and (blocked[y, x + dx] or blocked[y + dy, x]):
                        continue
                    dirs_x[count] = dx
                    dirs_y[count] = dy
                    count += 1
        else:
            p = parent[su]
            px, py = p % cols, p // cols
            dx = (x > px) - (x < px)
            dy = (y > py) - (y < py)
            if dx != 0 and dy != 0:
                # a diagonal move has no forced neighbours when corners cannot be cut
                vertical = not blocked[y + dy, x]
                horizontal = not blocked[y, x + dx]
                if vertical:
                    dirs_x[count] = 0
                    dirs_y[count] = dy
                    count += 1
                if horizontal:
                    dirs_x[count] = dx
                    dirs_y[count] = 0
                    count += 1
                if vertical and horizontal and not blocked[y + dy, x + dx]:
                    dirs_x[count] = dx
                    dirs_y[count] = dy
                    count += 1
            else:
                # a straight move: ahead is natural; a side cell is forced when the cell behind it
                # is blocked (else the parent reaches it diagonally, cheaper), and so is the
                # diagonal past it
                ahead = not blocked[y + dy, x + dx]
                if ahead:
                    dirs_x[count] = dx
                    dirs_y[count] = dy
                    count += 1
                for side in (-1, 1):
                    sx, sy = (0, side) if dx != 0 else (side, 0)
                    if not blocked[y + sy, x + sx] and blocked[y + sy - dy, x + sx - dx]:
                        dirs_x[count] = sx
                        dirs_y[count] = sy
                        count += 1
                        if ahead and not blocked[y + dy + sy, x + dx + sx]:
                            dirs_x[count] = dx + sx
                            dirs_y[count] = dy + sy
                            count += 1
        gu = g[su]
        for k in range(count):
            j = _jump(blocked, transposed, x, y, dirs_x[k], dirs_y[k], gx, gy)
            if j < 0:
                continue
            sj = slot_of[j] if j in slot_of else -1
            if sj >= 0 and closed[sj]:
                continue
            jx, jy = j % cols, j // cols
            ax, ay = abs(jx - x), abs(jy - y)
            ng = gu + (SQRT2 * ax if ax == ay else float(ax + ay))
            if sj < 0 or ng < g[sj]:
                if sj < 0:
                    if used == g.shape[0]:
                        g = np.concatenate((g, np.empty(used)))
                        parent = np.concatenate((parent, np.empty(used, np.int64)))
                        closed = np.concatenate((closed, np.zeros(used, np.bool_)))
                    sj = used
                    slot_of[j] = sj
                    used += 1
                g[sj] = ng
                parent[sj] = u
                hx, hy = abs(jx - gx), abs(jy - gy)
                heapq.heappush(heap, (ng + hx + hy + (SQRT2 - 2.0) * min(hx, hy), -ng, j))
    sg = slot_of[goal] if goal in slot_of else -1
    if sg < 0 or not closed[sg]:
        return np.inf, np.empty(0, np.int64)
    chain = [goal]
    v = goal
    while v != start:
        v = parent[slot_of[v]]
        chain.append(v)
    return g[sg], np.array(chain)


@njit(cache=True)
def trace_jumps(chain, cols):
    """Every cell (row, col) of the path through the jump points ``chain`` (goal back to start, as
    :func:`jps_kernel` gives them), start to goal, in padded coordinates of a grid ``cols`` wide."""
    total = 1
    for k in range(chain.shape[0] - 1):  # count the cells: each hop is a straight or diagonal run
        v, p = chain[k], chain[k + 1]
        total += max(abs(v % cols - p % cols), abs(v // cols - p // cols))
    out = np.empty((total, 2), np.int64)
    i = total - 1
    v = chain[0]
    out[i, 0] = v // cols
    out[i, 1] = v % cols
    for k in range(chain.shape[0] - 1):
        v, p = chain[k], chain[k + 1]
        vx, vy, px, py = v % cols, v // cols, p % cols, p // cols
        sx = (vx > px) - (vx < px)
        sy = (vy > py) - (vy < py)
        for step in range(1, max(abs(vx - px), abs(vy - py)) + 1):
            i -= 1
            out[i, 0] = vy - sy * step
            out[i, 1] = vx - sx * step
    return out
