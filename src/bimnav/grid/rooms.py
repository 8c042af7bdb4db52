"""Which room each cell of a storey's grid lies in."""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Sequence

import numpy as np

from bimnav.building import Space
from bimnav.geometry import Pose2D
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


class RoomTrail:
    """Follows a stream of poses (:meth:`observe`): the trail (a point every 5 cm), how far it goes, the
    rooms entered in order (by label, a room counted again only after another) and the entries into the
    rooms ``hazards()`` names at that moment. The simulator scores its truth with it
    (:class:`bimnav.sim.TrialScore`); a real robot, which has no truth, is scored on its estimate."""

    def __init__(self, rooms: RoomIndex, hazards: Callable[[], Collection[str]]):
        self.rooms, self._hazards = rooms, hazards
        self.rooms_visited: list[str] = []
        self.hazard_crossings = 0
        self._trail: list[tuple[float, float]] = []
        self._last_room: int | None = None
        self._length_m = 0.0
        self._set_down = False

    @property
    def distance_m(self) -> float:
        """The trail's length since it began."""
        return self._length_m

    def trail(self) -> np.ndarray:
        """Where the robot went, N×2 world points."""
        return np.array(self._trail, dtype=float).reshape(-1, 2)

    def enter_storey(self, rooms: RoomIndex) -> None:
        """The robot goes on on another storey (its ``rooms``), set down there by a lift, a stair or an
        operator: the way between the two storeys is no distance on the trail."""
        self.rooms, self._last_room, self._set_down = rooms, None, True

    def observe(self, pose: Pose2D) -> None:
        if not self._trail or self._set_down:
            self._trail.append(pose.xy)
            self._set_down = False
        elif (step := math.dist(self._trail[-1], pose.xy)) > 0.05:
            self._length_m += step
            self._trail.append(pose.xy)
        index = self.rooms.index_at(pose.x_m, pose.y_m)
        if index is not None and index != self._last_room:
            room = self.rooms.spaces[index]
            if not self.rooms_visited or self.rooms_visited[-1] != room.label:
                self.rooms_visited.append(room.label)
            if room.id in self._hazards():
                self.hazard_crossings += 1
        self._last_room = index
