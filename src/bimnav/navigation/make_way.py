"""Making way: a robot that stands where another must pass steps aside to the nearest spot clear of
the other's path."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

from bimnav.errors import GridError, NoPathError
from bimnav.grid import astar_on_costs
from bimnav.navigation.cascade import MetricPath, PlanningGrid
from bimnav.navigation.route_planners import Mode

if TYPE_CHECKING:
    from bimnav.building import Building
    from bimnav.navigation.mission import MissionRuntime


def aside(planning: PlanningGrid, at_xy: tuple[float, float], keep_clear: np.ndarray, *, clear_m: float,
          within_m: float, off: np.ndarray | None = None, margin_m: float = 0.0) -> MetricPath | None:
    """The path from ``at_xy`` to the free cell nearest it (by the length of the way there, no further
    than ``within_m`` as the crow flies) that lies at least ``clear_m`` from every point of
    ``keep_clear`` (N×2 world points: the other robot's path ahead, and the other robots) and off the
    cells ``off`` marks (the passages, where it would stand in someone's way again), both by ``margin_m``
    more (a robot stops short of its goal by its goal tolerance); None if there is none.

    """
    frame = planning.grid.frame
    try:
        start = planning.free_cell_near(*at_xy, "the robot")
    except GridError:
        return None
    # only the window the spot can lie in, and as far again round it for what it keeps clear of
    reach = int(np.ceil((within_m + clear_m + margin_m) / frame.resolution_m)) + 1
    r0, c0 = max(start[0] - reach, 0), max(start[1] - reach, 0)
    window = (slice(r0, min(start[0] + reach + 1, frame.rows)), slice(c0, min(start[1] + reach + 1, frame.cols)))
    near = np.zeros(frame.shape, bool)[window]
    cells = frame.to_cells(np.asarray(keep_clear, float).reshape(-1, 2)) - (r0, c0)
    cells = cells[(cells >= 0).all(axis=1) & (cells[:, 0] < near.shape[0]) & (cells[:, 1] < near.shape[1])]
    near[cells[:, 0], cells[:, 1]] = True
    spots = ~planning.blocked[window]
    for mask, distance_m in ((near, clear_m + margin_m), (None if off is None else off[window], margin_m)):
        if mask is not None and mask.any():
            spots &= ndimage.distance_transform_edt(~mask) * frame.resolution_m >= max(distance_m, frame.resolution_m)
    rows, cols = np.nonzero(spots)
    rows, cols = rows + r0, cols + c0
    line_m = np.hypot(rows - start[0], cols - start[1]) * frame.resolution_m
    for k in np.argsort(line_m)[:40]:  # the nearest first: the way there is no shorter than the line
        if line_m[k] > within_m:
            break
        try:
            found = astar_on_costs(planning.costs, start, (int(rows[k]), int(cols[k])), min_cost=1.0)
        except NoPathError:
            continue
        return MetricPath(found.cells, frame.to_world(found.cells), found.cost, 0)
    return None


def take_up(runtime: MissionRuntime, goal: str, building: Building) -> None:
    """The leg aside has ended: ``runtime``'s mission to room ``goal`` goes on from where it stepped aside,
    to a room on another storey in the semantic mode (through the rooms and the lifts), else in the leg's
    own, basic mode (straight to the room, round the robot it made way for)."""
    elsewhere = building.space(goal).storey != runtime.grid.storey
    runtime.move(goal, mode=Mode.SEMANTIC if elsewhere else None)
