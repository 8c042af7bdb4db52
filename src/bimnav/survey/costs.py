"""The travel costs between a survey's poses: least costs on the planning grid's costs, pooled to a
coarser cell, found through the doors: a search from each pose and from each cell of an open door's
opening (a gate) that stops at the gates, so that each explores a room or two, not the floor; Dijkstra
(1959) on the graph of what they found then gives the least costs between the poses, the grid's own
(tests/survey/test_costs.py checks them against A* on the pooled grid).

The planning costs are :func:`bimnav.grid.planning_costs` for the robot (``inf`` within its radius and
a margin of an obstacle, more near walls), times a factor in the hazards' rooms (the grid's ``keepout``
layer; an infinite factor keeps the robot out of them). Closed doors are filled on the grid, so what
lies behind them is unreachable. A cost is in metres, each weighted by the cost of the cells crossed
(1 in the open, more near walls and in hazards).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError
from bimnav.grid import OccupancyGrid, planning_costs
from bimnav.grid.inflation import SAFETY_MARGIN_M
from bimnav.survey import _kernels

TRAVEL_CELL_M = 0.25  # the pooled cell the travel costs are searched on
HAZARD_COST_FACTOR = 4.0  # a hazard's floor costs this many times more to cross


@dataclass(frozen=True, eq=False)
class TravelGrid:
    """Travel costs pooled ``factor`` × ``factor`` fine cells to a cell: a pooled cell costs the least of its
    fine cells (:func:`pool`), and is blocked only where all of them are. ``resolution_m`` is a pooled cell's
    size; ``standable`` the fine cells where the robot's centre may be. The pooled cell is never wider
    than the robot's clearance, so pooling joins no two sides of a wall: a wall with the robot's
    clearance on each side is at least two pooled cells thick. ``gates`` are the flat pooled cells on the
    middle lines of the open doors' openings that the robot may cross."""

    costs: np.ndarray
    factor: int
    resolution_m: float
    standable: np.ndarray
    gates: np.ndarray

    @property
    def fine_shape(self) -> tuple[int, int]:
        return (int(self.standable.shape[0]), int(self.standable.shape[1]))

    def pooled(self, cells: np.ndarray) -> np.ndarray:
        """Fine ``(row, col)`` cells (N×2) → the pooled cells they lie in."""
        return np.asarray(cells, dtype=np.int64).reshape(-1, 2) // self.factor

    def reachable(self, cell: tuple[int, int]) -> np.ndarray:
        """The fine cells whose pooled cells the robot reaches from fine ``cell`` (a boolean array of the
        fine grid's shape). Moves do not cut corners, so this is a 4-connected region."""
        open_ = np.isfinite(self.costs)
        labels, _ = ndimage.label(open_)
        pr, pc = int(cell[0]) // self.factor, int(cell[1]) // self.factor
        if not open_[pr, pc]:
            return np.zeros(self.fine_shape, bool)
        region = labels == labels[pr, pc]
        fine = np.repeat(np.repeat(region, self.factor, axis=0), self.factor, axis=1)
        return fine[: self.fine_shape[0], : self.fine_shape[1]]


def travel_grid(grid: OccupancyGrid, robot: RobotSpec, *, cell_m: float = TRAVEL_CELL_M,
                hazard_cost_factor: float = HAZARD_COST_FACTOR) -> TravelGrid:
    """The travel costs of ``grid`` for ``robot`` (see the module's docstring), pooled to cells of about
    ``cell_m`` (a whole number of the grid's cells, at most the robot's clearance; 1 keeps the grid)."""
    if not cell_m > 0 or not hazard_cost_factor >= 1:
        raise BimnavError(f"the travel cell must be positive and the hazard factor at least 1, got {cell_m!r} m "
                          f"and {hazard_cost_factor!r}")
    resolution = grid.frame.resolution_m
    fine = planning_costs(grid, radius_m=robot.inscribed_radius_m)
    if grid.keepout.any():
        fine[grid.keepout] *= hazard_cost_factor
    clearance_cells = int((robot.inscribed_radius_m + SAFETY_MARGIN_M) / resolution)
    factor = max(1, min(round(cell_m / resolution), clearance_cells))
    pooled = pool(fine, factor)
    gates = np.zeros(pooled.shape, bool)
    for door_id, (rows, cols) in grid.door_cells.items():
        if door_id not in grid.closed_doors and len(rows):
            line = _middle_line(rows, cols)
            gates[rows[line] // factor, cols[line] // factor] = True
    gates &= np.isfinite(pooled)
    return TravelGrid(pooled, factor, factor * resolution, np.isfinite(fine), np.flatnonzero(gates))


def _middle_line(rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Which cells of a door's opening lie on its middle line across the passage (the opening's long
    axis through its centre): a line any way through the door crosses, one cell thick."""
    points = np.column_stack([rows, cols]).astype(float)
    centred = points - points.mean(axis=0)
    if len(points) < 2:
        return np.ones(len(points), bool)
    _, vectors = np.linalg.eigh(centred.T @ centred)
    across = centred @ vectors[:, 0]  # along the least spread: the passage's direction
    return np.abs(across) <= 0.5 + 1e-9 if (np.abs(across) <= 0.5 + 1e-9).any() else np.abs(across) <= np.abs(
        across).min() + 1e-9


def pool(costs: np.ndarray, factor: int) -> np.ndarray:
    """The least cost of each ``factor`` × ``factor`` block (``inf`` where all its cells are blocked): a
    path through a block takes its cheapest cells. On Office_A Level 1 at 0.25 m, the pooled costs come
    out some 2–8 % under A*'s on the grid's own cells (benchmarks/bench_survey.py measures it); the mean of a
    block's costs comes out 4–10 % over.

    >>> pool(np.array([[1.5, 3.0, np.inf], [np.inf, 2.0, np.inf]]), 2).tolist()
    [[1.5, inf]]
    """
    rows, cols = costs.shape
    padded = np.full((-(-rows // factor) * factor, -(-cols // factor) * factor), np.inf)
    padded[:rows, :cols] = costs
    blocks = padded.reshape(padded.shape[0] // factor, factor, padded.shape[1] // factor, factor)
    return np.ascontiguousarray(blocks.min(axis=(1, 3)))


def travel_costs(travel: TravelGrid, cells: np.ndarray) -> np.ndarray:
    """The n×n matrix of least travel costs between fine ``cells`` (n×2 ``(row, col)``): ``[a, b]`` from
    ``a`` to ``b``, ``inf`` where ``b`` cannot be reached from ``a``, 0 between cells of one pooled cell.
    See the module's docstring for how."""
    pooled = travel.pooled(cells)
    rows, cols = travel.costs.shape
    if len(pooled) and ((pooled < 0).any() or (pooled[:, 0] >= rows).any() or (pooled[:, 1] >= cols).any()):
        raise BimnavError("a pose lies outside the travel grid")
    flat = pooled[:, 0] * cols + pooled[:, 1]
    poses, inverse = np.unique(flat, return_inverse=True)
    nodes = np.union1d(poses, travel.gates)  # sorted: a pose's node is found by searching for it
    is_gate = np.zeros(rows * cols, bool)
    is_gate[travel.gates] = True
    frm, to, weight = _kernels.gate_graph(travel.costs, nodes, is_gate, travel.resolution_m)
    graph = sparse.csr_matrix((weight, (frm, to)), shape=(len(nodes), len(nodes)))
    at = np.searchsorted(nodes, poses)
    between = csgraph.dijkstra(graph, directed=True, indices=at)[:, at]
    return between[np.ix_(inverse.reshape(-1), inverse.reshape(-1))]


def unreachable_from(costs: np.ndarray, node: int) -> np.ndarray:
    """The nodes that cannot be reached from ``node``, or from which ``node`` cannot be reached back."""
    return np.nonzero(~(np.isfinite(costs[node]) & np.isfinite(costs[:, node])))[0]
