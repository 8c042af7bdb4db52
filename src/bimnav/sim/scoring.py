"""Scoring a run against the simulator's truth: where the robot really went, how far, what it hit,
which rooms it entered and how often it crossed a construction zone."""

from __future__ import annotations

from collections.abc import Callable, Collection

from bimnav.grid import RoomIndex, RoomTrail
from bimnav.sim.simulator import Simulator


class TrialScore(RoomTrail):
    """A :class:`bimnav.grid.RoomTrail` of the simulator's true pose, observed every step it is
    advanced; its distance and collisions the simulator's own."""

    def __init__(self, simulator: Simulator, rooms: RoomIndex, hazards: Callable[[], Collection[str]]):
        super().__init__(rooms, hazards)
        self.simulator = simulator
        self._started_distance = simulator.distance_m
        simulator.watch(self.observe)

    @property
    def distance_m(self) -> float:
        """How far the robot truly drove since scoring began."""
        return self.simulator.distance_m - self._started_distance

    @property
    def collisions(self) -> int:
        return self.simulator.collisions
