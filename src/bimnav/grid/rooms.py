"""Which room each cell of a storey's grid lies in."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bimnav.building import Space
from bimnav.grid.frame import GridFrame
from bimnav.grid.occupancy import rasterize


class RoomIndex:
    """The rooms of one storey rasterized on its grid: ``room_at`` a world point, and per room the
    number of its cells. ``of`` holds each cell's index in ``spaces`` (-1: in no room)."""

    def __init__(self, frame: GridFrame, spaces: Sequence[Space]):
        self.frame = frame
        self.spaces = list(spaces)
        self.of = np.full(frame.shape, -1, np.int32)
        for i, space in enumerate(self.spaces):
            self.of[rasterize(frame, [space.footprint])] = i
        self.cells = np.bincount(self.of[self.of >= 0], minlength=len(self.spaces))

    def index_at(self, x: float, y: float) -> int | None:
        cell = self.frame.to_cell(x, y)
        if not self.frame.contains(cell) or self.of[cell] < 0:
            return None
        return int(self.of[cell])

    def room_at(self, x: float, y: float) -> Space | None:
        """The room a world point is in, or None (a wall, outside)."""
        index = self.index_at(x, y)
        return None if index is None else self.spaces[index]
