"""Scoring a run against the simulator's truth: where the robot really went, how far, what it hit,
which rooms it entered and how often it crossed a construction zone."""

from __future__ import annotations

import math
from collections.abc import Callable, Collection

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.sim.robot import Simulator


class TrialScore:
    """Watches ``simulator`` (every step it is advanced) and keeps the true trail (a point every
    5 cm), the rooms entered in order (by label, a room counted again only after another) and the
    entries into the rooms ``hazards()`` names at that moment."""

    def __init__(self, simulator: Simulator, rooms: RoomIndex, hazards: Callable[[], Collection[str]]):
        self.simulator, self.rooms, self._hazards = simulator, rooms, hazards
        self.rooms_visited: list[str] = []
        self.hazard_crossings = 0
        self._trail: list[tuple[float, float]] = []
        self._last_room: int | None = None
        self._started_distance = simulator.distance_m
        simulator.watch(self.observe)

    @property
    def distance_m(self) -> float:
        """How far the robot truly drove since scoring began."""
        return self.simulator.distance_m - self._started_distance

    @property
    def collisions(self) -> int:
        return self.simulator.collisions

    def trail(self) -> np.ndarray:
        """Where the robot truly went, N×2 world points."""
        return np.array(self._trail, dtype=float).reshape(-1, 2)

    def observe(self, pose: Pose2D) -> None:
        if not self._trail or math.dist(self._trail[-1], pose.xy) > 0.05:
            self._trail.append(pose.xy)
        index = self.rooms.index_at(pose.x_m, pose.y_m)
        if index is not None and index != self._last_room:
            room = self.rooms.spaces[index]
            if not self.rooms_visited or self.rooms_visited[-1] != room.label:
                self.rooms_visited.append(room.label)
            if room.id in self._hazards():
                self.hazard_crossings += 1
        self._last_room = index
