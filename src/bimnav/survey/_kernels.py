"""Compiled inner loops of survey planning (numba): the lidar's beams from candidate poses, and the
searches on a cost grid that give the travel costs between poses.

Kept apart so that the validating Python API in ``viewpoints.py`` and ``costs.py`` stays free of
numba's restrictions. Costs are float64 arrays; ``inf`` marks a blocked cell.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SQRT2 = math.sqrt(2.0)


@njit(cache=True)
def beams_visibility(blocked, local, row0, col0, cand_rows, cand_cols, angles, max_cells):
    """Which of a room's cells the beams from each candidate cross: a K×N boolean array.

    ``local`` is the room's bounding box (its corner at ``(row0, col0)`` of ``blocked``) holding each
    cell's index among the room's N free cells, -1 elsewhere. A beam leaves the centre of its candidate's
    cell along its angle and visits every cell its line passes through (Amanatides & Woo 1987), up to
    ``max_cells`` cell lengths, stopping at the first blocked cell; it stops too where it leaves the box,
    as a straight line never comes back into a rectangle it has left.
    """
    rows, cols = local.shape
    n = 0
    for r in range(rows):
        for c in range(cols):
            if local[r, c] >= 0:
                n += 1
    out = np.zeros((cand_rows.shape[0], n), np.bool_)
    for k in range(cand_rows.shape[0]):
        for i in range(angles.shape[0]):
            _cast(blocked, local, row0, col0, cand_rows[k], cand_cols[k], angles[i], max_cells, out[k])
    return out


@njit(cache=True, inline="always")
def _cast(blocked, local, row0, col0, r, c, angle, max_cells, seen):
    dx, dy = math.cos(angle), math.sin(angle)
    step_c = 1 if dx > 0 else -1
    step_r = 1 if dy > 0 else -1
    # distance along the beam (in cell lengths) to the next column / row boundary, and between them
    t_c = 0.5 / abs(dx) if dx != 0 else np.inf
    t_r = 0.5 / abs(dy) if dy != 0 else np.inf
    d_c = 1.0 / abs(dx) if dx != 0 else np.inf
    d_r = 1.0 / abs(dy) if dy != 0 else np.inf
    rows, cols = local.shape
    t = 0.0
    while t <= max_cells:
        lr, lc = r - row0, c - col0
        if lr < 0 or lc < 0 or lr >= rows or lc >= cols or blocked[r, c]:
            return
        index = local[lr, lc]
        if index >= 0:
            seen[index] = True
        if t_c < t_r:
            t = t_c
            t_c += d_c
            c += step_c
        else:
            t = t_r
            t_r += d_r
            r += step_r


@njit(cache=True)
def gate_graph(cost, nodes, is_gate, scale):
    """The edges of the graph whose least costs are the grid's between ``nodes`` (flat cells: the poses
    and the gates, the cells of the door openings): from each node a Dijkstra that expands no gate but
    its source, so that it reaches the nodes of the regions the gates bound and stops there. Any path
    on the grid from one region to another crosses a gate, so the graph's least costs are the grid's.

    A move costs its length (1, or √2 diagonally) times the cost of the cell entered, times ``scale``;
    a diagonal move needs both cells it passes between to be free, as :func:`bimnav.grid.astar`'s.
    Returns the edges as arrays ``(from, to, cost)`` of node indices.

    The queue is a ring of buckets as wide as the cheapest move (Dial 1969; Dinitz 1978): every cell in
    the lowest bucket is final whatever the order it is taken in, since a move out of it lands in a later
    bucket; a cell whose cost drops is filed again and its old entry skipped.
    """
    rows, cols = cost.shape
    n = rows * cols
    lowest, highest = np.inf, 0.0
    for r in range(rows):
        for c in range(cols):
            v = cost[r, c]
            if v < np.inf:
                lowest = min(lowest, v)
                highest = max(highest, v)
    node_of = np.full(n, -1, np.int64)
    for i in range(nodes.shape[0]):
        node_of[nodes[i]] = i
    width = lowest * scale
    ring = int(math.ceil(highest * SQRT2 / lowest)) + 2
    dist = np.full(n, np.inf)
    done = np.zeros(n, np.bool_)
    touched = np.empty(n, np.int64)
    head = np.full(ring, -1, np.int64)
    entry_cell = np.empty(8 * n + 1, np.int64)  # each settled cell files at most 8 entries, the source one
    entry_next = np.empty(8 * n + 1, np.int64)
    frm, to, weight = [], [], []
    drs = np.array([0, 0, 1, -1, 1, 1, -1, -1])
    dcs = np.array([1, -1, 0, 0, 1, -1, 1, -1])
    for a in range(nodes.shape[0]):
        source = nodes[a]
        if cost.flat[source] == np.inf:
            continue
        n_touched = 1
        touched[0] = source
        dist[source] = 0.0
        entry_cell[0], entry_next[0] = source, -1
        head[0] = 0
        used, live, bucket = 1, 1, 0
        while live > 0:
            slot = bucket % ring
            e = head[slot]
            head[slot] = -1
            while e >= 0:
                u = entry_cell[e]
                e = entry_next[e]
                live -= 1
                if done[u] or int(dist[u] / width) != bucket:
                    continue
                done[u] = True
                if node_of[u] >= 0 and u != source:
                    frm.append(a)
                    to.append(node_of[u])
                    weight.append(dist[u])
                    if is_gate[u]:
                        continue  # a gate bounds the regions searched from here
                ur, uc = u // cols, u % cols
                for k in range(8):
                    vr, vc = ur + drs[k], uc + dcs[k]
                    if vr < 0 or vr >= rows or vc < 0 or vc >= cols:
                        continue
                    cv = cost[vr, vc]
                    v = vr * cols + vc
                    if cv == np.inf or done[v]:
                        continue
                    if k >= 4:
                        if cost[vr, uc] == np.inf or cost[ur, vc] == np.inf:
                            continue
                        nd = dist[u] + SQRT2 * cv * scale
                    else:
                        nd = dist[u] + cv * scale
                    if nd < dist[v]:
                        if dist[v] == np.inf:
                            touched[n_touched] = v
                            n_touched += 1
                        dist[v] = nd
                        b = int(nd / width) % ring
                        entry_cell[used], entry_next[used] = v, head[b]
                        head[b] = used
                        used += 1
                        live += 1
            bucket += 1
        for i in range(n_touched):
            dist[touched[i]] = np.inf
            done[touched[i]] = False
    return np.array(frm, np.int64), np.array(to, np.int64), np.array(weight)
