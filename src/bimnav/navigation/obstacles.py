"""What the lidar shows that the BIM lacks (boxes, people), remembered as obstacles, and the
detour that keeps a path clear of them."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from bimnav.errors import NoPathError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, astar_on_costs, planning_costs
from bimnav.navigation.cascade import PlanningGrid


class ObstacleMemory:
    """Scan points that the BIM's walls do not explain, grown by ``margin_m`` (the scan shows only
    an obstacle's near side), remembered on ``grid``'s cells from then on."""

    def __init__(self, grid: OccupancyGrid, *, margin_m: float, radius_m: float):
        self.grid = grid
        self.margin_m = margin_m
        self.radius_m = radius_m
        self.cells = np.zeros(grid.frame.shape, bool)

    def remember(self, pose: Pose2D, scan: LaserScan, *, within_m: float) -> None:
        """Take in the points of ``scan`` (taken at ``pose``) nearer than ``within_m``."""
        frame = self.grid.frame
        ok = np.isfinite(scan.ranges_m) & (scan.ranges_m < within_m)
        angles = scan.angles_rad[ok] + pose.yaw_rad
        points = np.column_stack([pose.x_m + scan.ranges_m[ok] * np.cos(angles),
                                  pose.y_m + scan.ranges_m[ok] * np.sin(angles)])
        cells = frame.to_cells(points)
        cells = cells[frame.inside(cells)]
        unexplained = ~self.grid.occupied[cells[:, 0], cells[:, 1]]
        seen = np.zeros(frame.shape, bool)
        seen[cells[unexplained, 0], cells[unexplained, 1]] = True
        grow = int(round(self.margin_m / frame.resolution_m))
        self.cells |= ndimage.binary_dilation(seen, iterations=grow) if grow else seen

    def planning(self, *, keepout: bool) -> PlanningGrid:
        """The planning grid with the remembered obstacles as walls (and the construction zones
        blocked too, with ``keepout``)."""
        saved = self.grid.occupied
        self.grid.occupied = saved | self.cells
        try:
            costs = planning_costs(self.grid, radius_m=self.radius_m, keepout=keepout)
        finally:
            self.grid.occupied = saved
        return PlanningGrid(self.grid, costs)


def detour(planning: PlanningGrid, rest: np.ndarray, start: tuple[int, int],
           goal_xy: tuple[float, float]) -> np.ndarray:
    """The cells of ``rest`` (the path still to go), with every stretch that ``planning`` now blocks
    replaced by an A* detour from the free point before it to the free point after it, starting
    at ``start``: the detour keeps the room route, or the survey loop, it was on. A path that ends
    blocked ends at the goal's nearest free cell instead. Raises :class:`NoPathError` when the
    obstacles cut off the end of the path."""
    free = np.isfinite(planning.costs[rest[:, 0], rest[:, 1]])
    pieces, here, i, arrives = [np.array([start])], start, 0, False
    while i < len(rest):
        if not free[i:].any():  # the path ends among the obstacles
            pieces.append(astar_on_costs(planning.costs, here, planning.free_cell_near(*goal_xy, "the goal"),
                                         min_cost=1.0).cells[1:])
            arrives = True
            break
        run = i + int(np.argmax(free[i:]))  # the next free stretch of the path …
        end = run + (int(np.argmin(free[run:])) if not free[run:].all() else len(rest) - run)
        try:  # … joined from where the robot is, or the last stretch ends
            pieces.append(astar_on_costs(planning.costs, here, tuple(rest[run]), min_cost=1.0).cells[1:])
        except NoPathError:  # a stretch the obstacles cut off: on to the next
            i = end
            continue
        pieces.append(rest[run + 1:end])
        here, i, arrives = tuple(rest[end - 1]), end, end == len(rest)
    if not arrives:  # joining only what comes before the cut would end the mission short of its goal
        raise NoPathError("what the lidar shows cuts off the rest of the path")
    return np.vstack([piece for piece in pieces if len(piece)])
