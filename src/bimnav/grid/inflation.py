"""Inflating obstacles by the robot's size, and a cost gradient near walls (as Nav2's inflation layer)."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from bimnav.building.robot_spec import JACKAL
from bimnav.grid.occupancy import OccupancyGrid

INSCRIBED_RADIUS_M = JACKAL.inscribed_radius_m  # the default robot's; callers pass their robot's
SAFETY_MARGIN_M = 0.05
COST_SCALE = 3.0  # extra cost right at the inflation edge, decaying away from it
COST_DECAY_PER_M = 4.0


def obstacle_distance_m(blocked: np.ndarray, resolution_m: float) -> np.ndarray:
    """Distance from each cell to the nearest blocked cell, in metres (0 on blocked cells)."""
    if not blocked.any():
        return np.full(blocked.shape, np.inf)
    return ndimage.distance_transform_edt(~blocked) * resolution_m


def inflate(blocked: np.ndarray, resolution_m: float, radius_m: float) -> np.ndarray:
    """Cells within ``radius_m`` of a blocked cell (the robot's centre cannot be there)."""
    return obstacle_distance_m(blocked, resolution_m) <= radius_m


def planning_costs(
    grid: OccupancyGrid,
    *,
    radius_m: float = INSCRIBED_RADIUS_M,
    margin_m: float = SAFETY_MARGIN_M,
    scale: float = COST_SCALE,
    decay_per_m: float = COST_DECAY_PER_M,
    keepout: bool = False,
) -> np.ndarray:
    """Cell costs for A*: ``inf`` within radius + margin of an obstacle, else
    ``1 + scale · exp(-decay · (d − radius − margin))``, so paths keep off walls where they can.
    With ``keepout``, construction zones are blocked too."""
    blocked = grid.blocked | (grid.keepout if keepout else False)
    distance = obstacle_distance_m(blocked, grid.frame.resolution_m)
    clearance = radius_m + margin_m
    costs = 1.0 + scale * np.exp(-decay_per_m * np.clip(distance - clearance, 0.0, None))
    costs[distance <= clearance] = np.inf
    return costs
