"""The cascade (paper §3.3.1, Fig. 6): the room route's waypoints joined by A* on the grid.

Each door passage — from a room's interior point, through the points before, at and after the
door, to the next room's interior point — is searched only within the two rooms the door joins
(plus a margin), and on the whole grid only if that fails. **Basic mode** is the paper's
comparison: one global A* from the robot to a clicked point, blind to semantics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from shapely.geometry import box

from bimnav.building import Building
from bimnav.errors import GridError, NoPathError
from bimnav.grid import GridFrame, GridPath, OccupancyGrid, astar_on_costs, planning_costs
from bimnav.grid.cache import CACHE, digest
from bimnav.grid.inflation import INSCRIBED_RADIUS_M
from bimnav.semantic import RoomRoute, Waypoint

SEARCH_MARGIN_M = 1.0
SNAP_RADIUS_M = 1.5  # a waypoint inside the inflation (a narrow room, a column) moves this far at most


@dataclass
class PlanningGrid:
    """A grid with its planning costs, and for each blocked cell its nearest free one."""

    grid: OccupancyGrid
    costs: np.ndarray
    _nearest: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # planning_costs gives C-contiguous float64 costs of at least 1 (the A* heuristic's scale)
        self.costs = np.ascontiguousarray(self.costs, dtype=np.float64)
        blocked = ~np.isfinite(self.costs)
        self._nearest = CACHE.get(("nearest", blocked.shape, digest(blocked)),
                                   lambda: ndimage.distance_transform_edt(blocked, return_indices=True)[1])
        self.blocked = blocked

    @classmethod
    def from_grid(cls, grid: OccupancyGrid, *, keepout: bool = False,
                  radius_m: float = INSCRIBED_RADIUS_M) -> PlanningGrid:
        """Costs for a robot of inscribed radius ``radius_m`` (a :class:`RobotSpec`'s). The costs of
        grids alike (the same blocked cells, resolution and radius) are made once (``grid.cache``)."""
        blocked = grid.blocked | (grid.keepout if keepout else False)  # what planning_costs inflates
        key = ("costs", blocked.shape, grid.frame.resolution_m, float(radius_m), digest(blocked))
        return cls(grid, CACHE.get(key, lambda: planning_costs(grid, keepout=keepout, radius_m=radius_m)))

    @property
    def frame(self) -> GridFrame:
        return self.grid.frame

    def free_cell_near(self, x: float, y: float, what: str) -> tuple[int, int]:
        """The cell of a world point, moved to the nearest free cell if it is blocked."""
        cell = self.frame.to_cell(x, y)
        if not self.frame.contains(cell):
            x0, y0, x1, y1 = self.frame.bounds
            raise GridError(f"{what} at x={x:.6g} m, y={y:.6g} m is outside the storey's map "
                            f"(x {x0:.1f} to {x1:.1f} m, y {y0:.1f} to {y1:.1f} m)")
        if not self.blocked[cell]:
            return cell
        near = (int(self._nearest[0][cell]), int(self._nearest[1][cell]))
        if np.hypot(near[0] - cell[0], near[1] - cell[1]) * self.frame.resolution_m > SNAP_RADIUS_M:
            raise GridError(f"{what} at x={x:.2f} m, y={y:.2f} m is on an obstacle, with no free cell within "
                            f"{SNAP_RADIUS_M} m")
        return near


@dataclass(frozen=True)
class MetricPath:
    """A world path for the controller, and how it was found."""

    cells: np.ndarray
    points: np.ndarray  # N×2 world (x, y)
    cost: float
    searched_cells: int  # the area of the grids searched, a measure of the work done
    widened: int = 0  # passages that had to be searched on the whole grid

    @property
    def length_m(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum()) if len(self.points) > 1 else 0.0


def plan_cascade(route: RoomRoute, building: Building, planning: PlanningGrid,
                 *, margin_m: float = SEARCH_MARGIN_M) -> MetricPath:
    """Join the route's waypoints with A*, each door passage searched in the rooms it joins.

    A passage is three legs: room interior → before the door (searched in the room left), through
    the door to the point after it (searched around the door), → the next room's interior
    (searched in the room entered). A leg that fails in its window is searched in the two rooms
    together, then on the whole grid.
    """
    waypoints = route.waypoints
    pieces: list[GridPath] = []
    searched = 0
    widened = 0
    for i in range(len(route.doors)):
        chain = waypoints[4 * i: 4 * i + 5]  # room, before, door, after, room
        left, entered = building.space(route.rooms[i]).footprint, building.space(route.rooms[i + 1]).footprint
        legs = (chain[0], chain[1], chain[3], chain[4])  # the door's centre lies between before and after
        cells = [planning.free_cell_near(w.x, w.y, f"waypoint {w.kind} of {w.ref}") for w in legs]
        windows = [[left], [_span(chain[1], chain[3])], [entered]]
        for (a, b), own in zip(zip(cells, cells[1:]), windows):
            for footprints in (own, [left, entered], None):
                window = None if footprints is None else _window(planning.frame, footprints, margin_m)
                try:
                    path = _search(planning, a, b, window)
                except NoPathError:
                    continue
                searched += planning.frame.rows * planning.frame.cols if window is None else _area(window)
                widened += footprints is None
                pieces.append(path)
                break
            else:
                raise NoPathError(f"no free path through door {route.door_labels[i]} from "
                                  f"{route.room_labels[i]} to {route.room_labels[i + 1]}")
    if not pieces:  # a route within one room: nowhere to go
        cell = planning.free_cell_near(waypoints[0].x, waypoints[0].y, "start")
        pieces = [GridPath(np.array([cell]), 0.0, planning.frame)]
    return _join(pieces, planning.frame, searched, widened)


def plan_basic(planning: PlanningGrid, start_xy: Sequence[float], goal_xy: Sequence[float]) -> MetricPath:
    """One A* over the whole grid between two world points (the paper's conventional mode)."""
    start = planning.free_cell_near(start_xy[0], start_xy[1], "start")
    goal = planning.free_cell_near(goal_xy[0], goal_xy[1], "goal")
    path = _search(planning, start, goal, None)
    return _join([path], planning.frame, planning.frame.rows * planning.frame.cols, 0)


def _search(planning: PlanningGrid, start, goal, window) -> GridPath:
    if window is None:
        return astar_on_costs(planning.costs, start, goal, min_cost=1.0, frame=planning.frame)
    r0, r1, c0, c1 = window
    if not all(r0 <= c[0] < r1 and c0 <= c[1] < c1 for c in (start, goal)):
        raise NoPathError("a waypoint lies outside the search window")
    costs = np.ascontiguousarray(planning.costs[r0:r1, c0:c1])
    path = astar_on_costs(costs, (start[0] - r0, start[1] - c0), (goal[0] - r0, goal[1] - c0), min_cost=1.0)
    return GridPath(path.cells + np.array([r0, c0]), path.cost, planning.frame)


def _span(a: Waypoint, b: Waypoint):
    """The box spanned by two waypoints (the approach points either side of a door)."""
    return box(min(a.x, b.x), min(a.y, b.y), max(a.x, b.x), max(a.y, b.y))


def _window(frame: GridFrame, footprints, margin_m: float) -> tuple[int, int, int, int]:
    bounds = np.array([f.bounds for f in footprints])
    low = frame.to_cell(bounds[:, 0].min() - margin_m, bounds[:, 1].min() - margin_m)
    high = frame.to_cell(bounds[:, 2].max() + margin_m, bounds[:, 3].max() + margin_m)
    return (max(0, low[0]), min(frame.rows, high[0] + 1), max(0, low[1]), min(frame.cols, high[1] + 1))


def _area(window) -> int:
    r0, r1, c0, c1 = window
    return (r1 - r0) * (c1 - c0)


def _join(pieces: list[GridPath], frame: GridFrame, searched: int, widened: int) -> MetricPath:
    cells = [pieces[0].cells] + [p.cells[1:] for p in pieces[1:]]
    joined = np.concatenate(cells)
    return MetricPath(joined, frame.to_world(joined), float(sum(p.cost for p in pieces)), searched, widened)
