"""Several simulated robots in one world: each is in the others' (their lidars and depth cameras see
its body), and two robots touching is a robot-robot collision, counted once per contact. Robots on
different storeys are in different worlds: they neither see nor touch each other."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING

import numpy as np

from bimnav.sim._raycast import WALL

if TYPE_CHECKING:
    from bimnav.sim.simulator import Simulator

CONTACT_CLEARED_M = 0.1  # as a wall contact: a robot that moved this far from where it touched touches anew


def _body_points(length_m: float, width_m: float, spacing_m: float) -> np.ndarray:
    """Points filling a ``length_m`` × ``width_m`` rectangle (robot frame) no more than ``spacing_m`` apart."""
    nx = max(2, int(math.ceil(length_m / spacing_m)) + 1)
    ny = max(2, int(math.ceil(width_m / spacing_m)) + 1)
    gx, gy = np.meshgrid(np.linspace(-length_m / 2, length_m / 2, nx), np.linspace(-width_m / 2, width_m / 2, ny))
    return np.column_stack([gx.ravel(), gy.ravel()])


def _to_world(points: np.ndarray, x: float, y: float, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack([x + points[:, 0] * c - points[:, 1] * s, y + points[:, 0] * s + points[:, 1] * c])


def _inside(points: np.ndarray, x: float, y: float, yaw: float, length_m: float, width_m: float) -> bool:
    """Whether any of the world ``points`` lies on the rectangle of a robot at ``(x, y, yaw)``."""
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = points[:, 0] - x, points[:, 1] - y
    along, across = dx * c + dy * s, -dx * s + dy * c
    return bool(np.any((np.abs(along) <= length_m / 2) & (np.abs(across) <= width_m / 2)))


def _same_storey(a: Simulator, b: Simulator) -> bool:
    return a.world.grid.storey == b.world.grid.storey


class RobotBodies:
    """The robots of one fleet, their bodies in each other's worlds.

    Each simulator keeps its own :class:`~bimnav.sim.world.SimWorld` (the building's cells); while one
    casts its beams the others' bodies are painted on its cells as walls and taken off again after, so
    its lidar and depth camera see them. A step that would put two bodies on each other does not happen
    (the robot stops, as at a wall); each such contact is one of :attr:`collisions`.
    """

    def __init__(self, simulators: Sequence[Simulator]):
        self.simulators = list(simulators)
        self.collisions = 0
        self._contacts: dict[tuple[int, int], tuple[float, float]] = {}
        self._points: dict[int, np.ndarray] = {}
        self._at: dict[int, tuple[tuple, np.ndarray]] = {}
        for simulator in self.simulators:
            simulator.bodies = self

    def add(self, simulator: Simulator) -> None:
        self.simulators.append(simulator)
        simulator.bodies = self

    def others(self, simulator: Simulator) -> Iterator[Simulator]:
        """The other robots on ``simulator``'s storey."""
        return (s for s in self.simulators if s is not simulator and _same_storey(s, simulator))

    def touching(self, simulator: Simulator, x: float, y: float, yaw: float) -> bool:
        """Whether ``simulator``'s robot at ``(x, y, yaw)`` would touch another; a new contact is counted."""
        me = next(i for i, s in enumerate(self.simulators) if s is simulator)  # simulators do not compare
        robot = simulator.robot
        touched = False
        mine = _to_world(simulator._footprint, x, y, yaw)
        for j, other in enumerate(self.simulators):
            if other is simulator:
                continue
            if not _same_storey(other, simulator):  # in another world: a contact there has ended
                self._contacts.pop((me, j), None)
                continue
            st, spec = other.state, other.robot
            pair = (me, j)  # who moved into whom, and where the mover was
            near = math.hypot(st.x - x, st.y - y) <= robot.circumscribed_radius_m + spec.circumscribed_radius_m
            if near and (_inside(mine, st.x, st.y, st.yaw, spec.length_m, spec.width_m)
                         or _inside(_to_world(other._footprint, st.x, st.y, st.yaw), x, y, yaw, robot.length_m,
                                    robot.width_m)):
                touched = True
                if pair not in self._contacts and (j, me) not in self._contacts:
                    self.collisions += 1
                self._contacts[pair] = (x, y)
            elif pair in self._contacts and math.dist(self._contacts[pair], (x, y)) > CONTACT_CLEARED_M:
                del self._contacts[pair]
        return touched

    def _cells(self, simulator: Simulator, frame) -> np.ndarray:
        """The cells ``simulator``'s body covers now (made again only once it has moved)."""
        st = simulator.state
        key = id(simulator)
        made = self._at.get(key)
        if made is None or made[0] != (st.x, st.y, st.yaw, frame):
            if key not in self._points:
                self._points[key] = _body_points(simulator.robot.length_m, simulator.robot.width_m,
                                                 frame.resolution_m / 2)
            cells = frame.to_cells(_to_world(self._points[key], st.x, st.y, st.yaw))
            inside = (cells[:, 0] >= 0) & (cells[:, 1] >= 0) & (cells[:, 0] < frame.rows) & (cells[:, 1] < frame.cols)
            made = ((st.x, st.y, st.yaw, frame), cells[inside])
            self._at[key] = made
        return made[1]

    @contextmanager
    def painted(self, simulator: Simulator, within_m: float = math.inf) -> Iterator[None]:
        """The bodies of the other robots within ``within_m`` on ``simulator``'s world cells, for as
        long as the block runs."""
        world, me = simulator.world, simulator.state
        reach = within_m + simulator.robot.circumscribed_radius_m
        cells = [self._cells(other, world.grid.frame) for other in self.others(simulator)
                 if math.hypot(other.state.x - me.x, other.state.y - me.y) <= reach]
        if not cells:
            yield
            return
        at = np.vstack(cells)
        saved = world.cells[at[:, 0], at[:, 1]].copy()
        world.cells[at[:, 0], at[:, 1]] = WALL
        try:
            yield
        finally:
            world.cells[at[:, 0], at[:, 1]] = saved  # saved before any was painted: a cell met twice too
