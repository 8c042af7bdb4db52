"""What the lidar shows that the BIM lacks (boxes, people), remembered as obstacles, and the
detour that keeps a path clear of them."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy import ndimage

from bimnav.errors import NoPathError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, astar_on_costs, planning_costs
from bimnav.navigation.cascade import PlanningGrid


class ObstacleMemory:
    """Scan points that the BIM's walls do not explain, grown by ``margin_m`` (the scan shows only
    an obstacle's near side), remembered on ``grid``'s cells from then on.

    A return explains itself as the BIM's when it lies within what the pose estimate, the lidar and
    the grid make uncertain of an occupied cell: a wall seen through the estimate's error, or on the
    free side of its cell's edge, is the wall (:meth:`tolerance_m`), not a new obstacle beside it.

    ``agents`` says where the other robots of a fleet are (world x, y): a return within
    ``agent_radius_m`` of one is that robot, which will move, so it is not remembered; it is an obstacle
    of the plan made now only."""

    def __init__(self, grid: OccupancyGrid, *, margin_m: float, radius_m: float, range_std_m: float = 0.01):
        self.grid = grid
        self.margin_m = margin_m
        self.radius_m = radius_m
        self.range_std_m = range_std_m
        self.cells = np.zeros(grid.frame.shape, bool)
        self.agents: Callable[[], Sequence[tuple[float, float]]] = tuple
        self.agent_radius_m = 0.0

    def tolerance_m(self, range_m: np.ndarray, *, position_std_m: float, yaw_std_rad: float) -> np.ndarray:
        """How far from the BIM's occupied cells a return ``range_m`` away may lie and still be the
        BIM's: a cell (the grid draws a wall's face anywhere in its edge cells) and three standard
        deviations of where the return lands, from the estimate's position and heading (across the
        beam, growing with the range) and the lidar's own noise."""
        spread = np.sqrt(position_std_m ** 2 + (range_m * yaw_std_rad) ** 2 + self.range_std_m ** 2)
        return self.grid.frame.resolution_m + 3.0 * spread

    def unexplained(self, pose: Pose2D, scan: LaserScan, *, within_m: float, position_std_m: float = 0.0,
                    yaw_std_rad: float = 0.0) -> np.ndarray:
        """The cells (rows, cols) of the returns of ``scan`` (taken at ``pose``) nearer than ``within_m``
        that no occupied cell of the BIM explains."""
        frame = self.grid.frame
        ok = np.isfinite(scan.ranges_m) & (scan.ranges_m < within_m)
        ranges = scan.ranges_m[ok]
        angles = scan.angles_rad[ok] + pose.yaw_rad
        points = np.column_stack([pose.x_m + ranges * np.cos(angles), pose.y_m + ranges * np.sin(angles)])
        cells = frame.to_cells(points)
        inside = frame.inside(cells)
        cells, ranges = cells[inside], ranges[inside]
        if not len(cells):
            return cells
        tolerance = self.tolerance_m(ranges, position_std_m=position_std_m, yaw_std_rad=yaw_std_rad)
        # the occupied cells round the returns (the grid's doors and found elements change: read afresh)
        pad = int(np.ceil(tolerance.max() / frame.resolution_m)) + 2
        low = np.maximum(cells.min(axis=0) - pad, 0)
        high = np.minimum(cells.max(axis=0) + pad + 1, frame.shape)
        window = self.grid.occupied[low[0]:high[0], low[1]:high[1]]
        if not window.any():
            return cells
        to_bim = ndimage.distance_transform_edt(~window) * frame.resolution_m
        # from a point in its cell to an occupied cell's face: the centres' distance less half a cell
        off = to_bim[cells[:, 0] - low[0], cells[:, 1] - low[1]] - frame.resolution_m / 2
        return cells[off > tolerance]

    def remember(self, pose: Pose2D, scan: LaserScan, *, within_m: float, position_std_m: float = 0.0,
                 yaw_std_rad: float = 0.0) -> None:
        """Take in the points of ``scan`` (taken at ``pose``, an estimate that far uncertain) nearer than
        ``within_m`` that the BIM does not explain."""
        cells = self.unexplained(pose, scan, within_m=within_m, position_std_m=position_std_m,
                                 yaw_std_rad=yaw_std_rad)
        frame = self.grid.frame
        agents = np.asarray(self.agents(), float).reshape(-1, 2)
        if len(agents) and len(cells):
            points = frame.to_world(cells)
            near = np.hypot(points[:, None, 0] - agents[None, :, 0], points[:, None, 1] - agents[None, :, 1])
            cells = cells[(near > self.agent_radius_m).all(axis=1)]
        seen = np.zeros(frame.shape, bool)
        seen[cells[:, 0], cells[:, 1]] = True
        grow = int(round(self.margin_m / frame.resolution_m))
        self.cells |= ndimage.binary_dilation(seen, iterations=grow) if grow else seen

    def planning(self, *, keepout: bool) -> PlanningGrid:
        """The planning grid with the remembered obstacles as walls (and the construction zones
        blocked too, with ``keepout``)."""
        saved = self.grid.occupied
        self.grid.occupied = saved | self.cells | self._agent_cells()
        try:
            costs = planning_costs(self.grid, radius_m=self.radius_m, keepout=keepout)
        finally:
            self.grid.occupied = saved
        return PlanningGrid(self.grid, costs)


    def _agent_cells(self) -> np.ndarray:
        """The other robots, as discs of ``agent_radius_m`` on the grid."""
        frame = self.grid.frame
        out = np.zeros(frame.shape, bool)
        n = int(np.ceil(self.agent_radius_m / frame.resolution_m))
        for x, y in self.agents():
            r, c = frame.to_cell(x, y)
            rows, cols = np.mgrid[max(r - n, 0):min(r + n + 1, frame.rows), max(c - n, 0):min(c + n + 1, frame.cols)]
            out[rows, cols] |= np.hypot(rows - r, cols - c) * frame.resolution_m <= self.agent_radius_m
        return out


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
