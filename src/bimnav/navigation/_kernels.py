"""Compiled inner loops of the path follower (numba): the pure pursuit's search along its path, what
the depth camera sees on the path ahead, and the collision monitor's footprint sweep; the wall check's
march of a scan's beams through the walls; and the UWB survey's coarse search for a beacon's rough
position.

Each does the arithmetic of the numpy code it replaced, in the same order (``np.linalg.norm`` of a 2-vector
is ``sqrt(dx * dx + dy * dy)``, ``np.cumsum`` a running sum), so that it gives the same floats; the tests
hold them to those numpy versions.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from bimnav.localization._kernels import pairwise_sum


@njit(cache=True)
def pursuit_step(path, along, index, x, y, search_m, lookahead_m):
    """The pure pursuit's progress and target: the path point nearest ``(x, y)`` among those within
    ``search_m`` along the path from ``index`` (the first such, on a tie; never going back), and the
    first point from there on at least ``lookahead_m`` from ``(x, y)`` (the path's end if none is).
    Returns ``(new index, target x, target y)``."""
    n = path.shape[0]
    # np.searchsorted(along, along[index] + search_m, side="right")
    limit = along[index] + search_m
    end = index
    while end < n and along[end] <= limit:
        end += 1
    stop = max(end, index + 1)
    best, best_d = index, np.inf
    for i in range(index, stop):
        dx, dy = path[i, 0] - x, path[i, 1] - y
        d = math.sqrt(dx * dx + dy * dy)
        if d < best_d:
            best, best_d = i, d
    for i in range(best, n):
        dx, dy = path[i, 0] - x, path[i, 1] - y
        if math.sqrt(dx * dx + dy * dy) >= lookahead_m:
            return best, path[i, 0], path[i, 1]
    return best, path[n - 1, 0], path[n - 1, 1]


@njit(cache=True)
def blocking(path, index, x, y, yaw, ranges, angles, front_m, reach_m, corridor_m):
    """The nearest depth range whose point (``front_m`` further out, from ``(x, y)`` heading ``yaw``)
    lies within ``corridor_m`` of the path points ahead of ``index``: those up to the first at which
    the path has run ``reach_m``, and one more; ``inf`` if none is."""
    n = path.shape[0]
    # the points ahead: ahead[: np.searchsorted(np.cumsum(steps), reach_m) + 2]
    count = 0
    run = 0.0
    for i in range(index + 1, n):
        dx, dy = path[i, 0] - path[i - 1, 0], path[i, 1] - path[i - 1, 1]
        run += math.sqrt(dx * dx + dy * dy)
        if run >= reach_m:
            break
        count += 1
    last = min(index + count + 2, n)
    nearest = np.inf
    for k in range(ranges.shape[0]):
        r = ranges[k]
        if not math.isfinite(r):
            continue
        reach = r + front_m
        angle = angles[k] + yaw
        px, py = x + reach * math.cos(angle), y + reach * math.sin(angle)
        gap = np.inf
        for i in range(index, last):
            dx, dy = px - path[i, 0], py - path[i, 1]
            d = math.sqrt(dx * dx + dy * dy)
            if d < gap:
                gap = d
        if gap <= corridor_m and r < nearest:
            nearest = r
    return nearest


@njit(cache=True)
def footprint_touches(ranges, angles, v, w, near_m, half_l, half_w, margin_m, horizon_s, steps):
    """Whether the robot's footprint (``2·half_l`` × ``2·half_w``), driven at ``(v, w)`` along its arc
    and looked at ``steps`` times over ``horizon_s``, would come within ``margin_m`` of a lidar point
    nearer than ``near_m`` (robot frame) — or, when something is within the margin already (a wall
    beside a robot in a tight spot), nearer to a point than the nearest is now: driving along that
    wall, or away from it, is free; closing on it is not. Distances to the footprint are taken per
    axis (``max(|x| − half_l, |y| − half_w)``), so that the margin is a box round the footprint."""
    nearest = math.inf  # the nearest point's distance to the footprint now
    for j in range(ranges.shape[0]):
        r = ranges[j]
        if r < near_m:
            px, py = r * math.cos(angles[j]), r * math.sin(angles[j])
            nearest = min(nearest, max(abs(px) - half_l, abs(py) - half_w))
    limit = min(margin_m, nearest)
    for j in range(ranges.shape[0]):
        r = ranges[j]
        if not r < near_m:
            continue
        px, py = r * math.cos(angles[j]), r * math.sin(angles[j])
        for k in range(1, steps + 1):
            t = horizon_s * k / steps
            yaw = w * t
            if abs(w) > 1e-6:  # along the arc
                x, y = v / w * math.sin(yaw), v / w * (1.0 - math.cos(yaw))
            else:
                x, y = v * t, 0.0
            c, s = math.cos(yaw), math.sin(yaw)
            dx, dy = px - x, py - y
            off = max(abs(c * dx + s * dy) - half_l, abs(-s * dx + c * dy) - half_w)
            if off <= margin_m and off < limit:
                return True
    return False


@njit(cache=True)
def _rough_cost(cx, cy, xy, horizontal, keep, row):
    """One candidate's cost (see :func:`rough_costs`); ``row`` is scratch of ``len(xy)``."""
    for j in range(xy.shape[0]):
        dx, dy = cx - xy[j, 0], cy - xy[j, 1]
        row[j] = abs(math.sqrt(dx * dx + dy * dy) - horizontal[j])
    row.sort()
    return pairwise_sum(row[:keep]) / keep


@njit(cache=True)
def rough_costs(candidates, xy, horizontal, keep):
    """``survey.rough_position``'s cost of each candidate: the mean of the ``keep`` smallest misfits
    ``| |candidate − xy_j| − horizontal_j |`` over the ranges heard (sorted, then numpy's pairwise
    sum over the first ``keep``, divided by ``keep``: ``np.sort(...)[:, :keep].mean(axis=1)``), with no
    candidates × ranges arrays made. Every candidate: the reference of :func:`rough_search`."""
    n = candidates.shape[0]
    out = np.empty(n)
    row = np.empty(xy.shape[0])
    for i in range(n):
        out[i] = _rough_cost(candidates[i, 0], candidates[i, 1], xy, horizontal, keep, row)
    return out


@njit(cache=True)
def rough_search(candidates, xy, horizontal, keep, slack, block_m):
    """:func:`rough_costs` of the candidates that may be the cheapest or within ``slack`` of it, ``inf``
    for the others: the same argmin and the same candidates within ``slack`` of the least cost, each
    of those with the same cost to the bit, for a fraction of the work on a whole floor.

    Branch and bound over blocks of ``block_m``: moving a candidate by ``d`` moves each misfit, and
    so the mean of the smallest ``keep``, by at most ``d`` (the triangle inequality); a block whose
    representative (its member nearest the members' mean) costs ``c``, its members at most ``d``
    from it, holds no member cheaper than ``c − d``. Blocks are opened cheapest bound first, and
    none is once its bound exceeds the least cost found plus ``slack``."""
    n = candidates.shape[0]
    out = np.full(n, np.inf)
    if n == 0:
        return out
    row = np.empty(xy.shape[0])
    x0, y0 = candidates[:, 0].min(), candidates[:, 1].min()
    span = int((candidates[:, 1].max() - y0) / block_m) + 1
    keys = np.empty(n, np.int64)
    for i in range(n):
        keys[i] = int((candidates[i, 0] - x0) / block_m) * span + int((candidates[i, 1] - y0) / block_m)
    order = np.argsort(keys, kind="mergesort")
    starts = [0]
    for k in range(1, n):
        if keys[order[k]] != keys[order[k - 1]]:
            starts.append(k)
    starts.append(n)
    blocks = len(starts) - 1
    bound = np.empty(blocks)
    best = np.inf
    for b in range(blocks):
        first, last = starts[b], starts[b + 1]
        mx, my = 0.0, 0.0
        for k in range(first, last):
            mx += candidates[order[k], 0]
            my += candidates[order[k], 1]
        mx, my = mx / (last - first), my / (last - first)
        rep, near = order[first], np.inf
        for k in range(first, last):
            i = order[k]
            d = math.hypot(candidates[i, 0] - mx, candidates[i, 1] - my)
            if d < near:
                rep, near = i, d
        reach = 0.0
        for k in range(first, last):
            i = order[k]
            reach = max(reach, math.hypot(candidates[i, 0] - candidates[rep, 0], candidates[i, 1] - candidates[rep, 1]))
        out[rep] = _rough_cost(candidates[rep, 0], candidates[rep, 1], xy, horizontal, keep, row)
        best = min(best, out[rep])
        bound[b] = out[rep] - reach
    margin = 1e-9 * (1.0 + abs(best))  # rounding in the costs compared
    for b in np.argsort(bound):
        if bound[b] > best + slack + margin:
            break
        for k in range(starts[b], starts[b + 1]):
            i = order[k]
            if out[i] == np.inf:
                out[i] = _rough_cost(candidates[i, 0], candidates[i, 1], xy, horizontal, keep, row)
                best = min(best, out[i])
    return out


@njit(cache=True)
def wall_crossings(blocked, wall_of, x, y, cos, sin, steps, origin_x, origin_y, resolution):
    """Each beam marched from ``(x, y)`` along ``(cos, sin)`` by ``steps`` (m) over the grid (its cells
    clipped to the grid, as the wall check's numpy did): the step of the first ``blocked`` cell, the wall
    there (``wall_of``, -1: none), and the first step after it off that wall. Returns ``(first, exit,
    label, crossed)``; ``crossed``: a wall was met and left within the steps."""
    n, m = cos.shape[0], steps.shape[0]
    rows, cols = blocked.shape
    first = np.zeros(n, np.int64)
    exit_ = np.zeros(n, np.int64)
    label = np.full(n, -1, np.int32)
    crossed = np.zeros(n, np.bool_)
    for b in range(n):
        met = -1
        for k in range(m):
            r = min(max(int(math.floor((y + sin[b] * steps[k] - origin_y) / resolution)), 0), rows - 1)
            c = min(max(int(math.floor((x + cos[b] * steps[k] - origin_x) / resolution)), 0), cols - 1)
            if met < 0:
                if blocked[r, c]:
                    met, first[b], label[b] = k, k, wall_of[r, c]
                    if label[b] < 0:
                        break
            elif wall_of[r, c] != label[b]:
                exit_[b], crossed[b] = k, True
                break
    return first, exit_, label, crossed
