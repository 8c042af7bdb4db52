"""Where a grid sits in the world: the one place that converts world points and grid cells.

World points are ``(x, y)`` in metres; cells are ``(row, col)`` with row 0 at the lowest y and
col 0 at the lowest x, so that row grows with y (a map image flips this when it is written).
A cell's world position is its centre.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bimnav.errors import GridError

RESOLUTION_M = 0.05  # the cell size of a storey's grid unless asked otherwise: 5 cm, as Nav2's maps often are


@dataclass(frozen=True)
class GridFrame:
    """A grid of ``rows`` × ``cols`` square cells of ``resolution_m``, its cell (0, 0) at the origin.

    >>> frame = GridFrame(origin_x_m=-1.0, origin_y_m=2.0, resolution_m=0.5, rows=4, cols=6)
    >>> frame.to_cell(0.2, 2.9)  # row from y, col from x
    (1, 2)
    >>> frame.to_world([(1, 2)]).tolist()  # back to the centre of that cell
    [[0.25, 2.75]]
    >>> frame.to_cell(100.0, 0.0), frame.contains(frame.to_cell(100.0, 0.0))  # just outside, never wrapped
    ((-1, 6), False)
    """

    origin_x_m: float  # world x of the lower-left corner of cell (0, 0)
    origin_y_m: float
    resolution_m: float
    rows: int
    cols: int

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x_min, y_min, x_max, y_max)`` of the area the grid covers, world metres."""
        return (self.origin_x_m, self.origin_y_m, self.origin_x_m + self.cols * self.resolution_m,
                self.origin_y_m + self.rows * self.resolution_m)

    def to_cell(self, x: float, y: float) -> tuple[int, int]:
        """The cell containing world point ``(x, y)`` (it may lie outside the grid: a point far
        outside, or not a number, gives a cell just outside it)."""
        return (_index((y - self.origin_y_m) / self.resolution_m, self.rows),
                _index((x - self.origin_x_m) / self.resolution_m, self.cols))

    def to_cells(self, points: np.ndarray) -> np.ndarray:
        """N×2 world points → N×2 ``(row, col)`` cells."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        rows = np.floor((points[:, 1] - self.origin_y_m) / self.resolution_m)
        cols = np.floor((points[:, 0] - self.origin_x_m) / self.resolution_m)
        return np.column_stack([rows, cols]).astype(np.int64)

    def to_world(self, cells: np.ndarray) -> np.ndarray:
        """N×2 ``(row, col)`` cells → N×2 world points at the cell centres."""
        cells = np.asarray(cells, dtype=float).reshape(-1, 2)
        x = self.origin_x_m + (cells[:, 1] + 0.5) * self.resolution_m
        y = self.origin_y_m + (cells[:, 0] + 0.5) * self.resolution_m
        return np.column_stack([x, y])

    def contains(self, cell: tuple[int, int]) -> bool:
        return 0 <= cell[0] < self.rows and 0 <= cell[1] < self.cols

    def inside(self, cells: np.ndarray) -> np.ndarray:
        """For N×2 ``(row, col)`` cells, which lie on the grid (:meth:`contains`, for many at once)."""
        return (cells[:, 0] >= 0) & (cells[:, 0] < self.rows) & (cells[:, 1] >= 0) & (cells[:, 1] < self.cols)

    def check(self, cell: tuple[int, int], what: str) -> None:
        if not self.contains(cell):
            x, y = self.to_world(np.array([cell]))[0]
            raise GridError(f"{what} {tuple(cell)} (x={x:.2f} m, y={y:.2f} m) is outside the "
                            f"{self.rows}×{self.cols} grid")


def _index(value: float, size: int) -> int:
    if not np.isfinite(value):
        return -1
    return int(np.floor(min(max(value, -1.0), float(size))))
