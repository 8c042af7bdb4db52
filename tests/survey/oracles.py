"""Independent answers for the survey tests: what a beam crosses by plane geometry (shapely), the best
open path by Held–Karp, and the least grid costs by A* from bimnav.grid."""

from __future__ import annotations

import itertools
import math

import numpy as np
import shapely
from shapely.geometry import LineString, box
from shapely.ops import substring

from bimnav.grid import GridFrame, RoomIndex


def cell_boxes(frame: GridFrame, cells: np.ndarray) -> np.ndarray:
    """Shapely squares of the cells (N×2 ``(row, col)``), world metres."""
    x0 = frame.origin_x_m + cells[:, 1] * frame.resolution_m
    y0 = frame.origin_y_m + cells[:, 0] * frame.resolution_m
    return shapely.box(x0, y0, x0 + frame.resolution_m, y0 + frame.resolution_m)


def seen_by_geometry(rooms: RoomIndex, index: int, blocked: np.ndarray, poses: list[tuple[float, float]],
                     beams: int, range_m: float) -> np.ndarray:
    """The free cells of room ``index`` that the beams from ``poses`` cross (N×2 cells), each beam a
    segment cut where it first runs into a blocked cell, a cell counted where a beam runs through it for
    a positive length (a beam through a corner alone crosses neither cell)."""
    frame = rooms.frame
    rows, cols = np.nonzero(rooms.of == index)
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    window = np.argwhere(np.ones((r1 - r0, c1 - c0), bool)) + (r0, c0)
    inside_blocked = blocked[window[:, 0], window[:, 1]]
    free = window[~inside_blocked & (rooms.of[window[:, 0], window[:, 1]] == index)]
    walls = window[inside_blocked]
    free_boxes, wall_boxes = cell_boxes(frame, free), cell_boxes(frame, walls)
    free_tree, wall_tree = shapely.STRtree(free_boxes), shapely.STRtree(wall_boxes)
    x_lo, y_lo = frame.origin_x_m + c0 * frame.resolution_m, frame.origin_y_m + r0 * frame.resolution_m
    area = box(x_lo, y_lo, x_lo + (c1 - c0) * frame.resolution_m, y_lo + (r1 - r0) * frame.resolution_m)
    seen = np.zeros(len(free), bool)
    for x, y in poses:
        for angle in np.linspace(0.0, 2 * math.pi, beams, endpoint=False):
            beam = LineString([(x, y), (x + range_m * math.cos(angle), y + range_m * math.sin(angle))])
            beam = beam.intersection(area)
            if beam.is_empty or beam.length == 0:
                continue
            hits = wall_tree.query(beam)
            crossing = shapely.intersection(wall_boxes[hits], beam)
            long_enough = shapely.length(crossing) > 1e-9
            if long_enough.any():
                start = shapely.line_locate_point(beam, shapely.get_point(crossing[long_enough], 0))
                ends = shapely.line_locate_point(beam, shapely.get_point(crossing[long_enough], -1))
                beam = substring(beam, 0.0, float(np.minimum(start, ends).min()))
            candidates = free_tree.query(beam)
            through = shapely.length(shapely.intersection(free_boxes[candidates], beam)) > 1e-9
            seen[candidates[through]] = True
    return free[seen]


def held_karp(costs: np.ndarray, start: int, end: int) -> float:
    """The least cost of an open path from ``start`` through every node to ``end`` (Held & Karp 1962);
    ``start == end`` asks for a round trip."""
    n = len(costs)
    inner = [v for v in range(n) if v not in (start, end)]
    if not inner:
        return 0.0 if start == end else float(costs[start, end])
    best: dict[tuple[frozenset, int], float] = {(frozenset([v]), v): float(costs[start, v]) for v in inner}
    for size in range(2, len(inner) + 1):
        for subset in itertools.combinations(inner, size):
            chosen = frozenset(subset)
            for last in subset:
                rest = chosen - {last}
                best[chosen, last] = min(best[rest, k] + float(costs[k, last]) for k in rest)
    everything = frozenset(inner)
    return min(best[everything, last] + float(costs[last, end]) for last in inner)


def best_split(costs: np.ndarray, docks: list[tuple[int, int]], dwell: np.ndarray) -> float:
    """The least makespan of routes from each robot's start through its share of the nodes that are no
    dock to its end, by trying every share of the nodes and every order of each share. ``costs`` is
    every robot's matrix, or one per robot (``costs[k]``; inf where robot ``k`` cannot go)."""
    taken = {v for dock in docks for v in dock}
    each = costs if costs.ndim == 3 else np.stack([costs] * len(docks))
    nodes = [v for v in range(each.shape[1]) if v not in taken]
    memo: dict[tuple[int, tuple[int, ...]], float] = {}

    def route(k: int, share: tuple[int, ...]) -> float:
        if (k, share) not in memo:
            start, end = docks[k]
            memo[k, share] = min(sum(each[k, a, b] for a, b in itertools.pairwise((start, *order, end)))
                                 + sum(dwell[v] for v in order) for order in itertools.permutations(share))
        return memo[k, share]

    return min(max(route(k, tuple(v for v, a in zip(nodes, owners) if a == k)) for k in range(len(docks)))
               for owners in itertools.product(range(len(docks)), repeat=len(nodes)))
