"""Occupancy grids rasterized from the building, and metric planning on them."""

from bimnav.grid.astar import GridPath, astar, astar_on_costs, simplify_path
from bimnav.grid.coverage import mark_seen
from bimnav.grid.frame import GridFrame
from bimnav.grid.inflation import inflate, obstacle_distance_m, planning_costs
from bimnav.grid.occupancy import (
    OccupancyGrid,
    build_occupancy_grid,
    door_opening,
    obstacle_footprints,
    occupancy_percent,
    rasterize,
)
from bimnav.grid.rooms import RoomIndex, RoomTrail

__all__ = [
    "GridFrame",
    "GridPath",
    "OccupancyGrid",
    "RoomIndex",
    "RoomTrail",
    "astar",
    "astar_on_costs",
    "build_occupancy_grid",
    "door_opening",
    "inflate",
    "mark_seen",
    "obstacle_footprints",
    "obstacle_distance_m",
    "occupancy_percent",
    "planning_costs",
    "rasterize",
    "simplify_path",
]
