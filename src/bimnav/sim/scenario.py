"""Worlds from a building's scenario: its boxes, its walkers and its beacons on the BIM's walls."""

from __future__ import annotations

from bimnav.building import Building
from bimnav.building import demo as layout
from bimnav.building.scenario import Scenario
from bimnav.grid import OccupancyGrid
from bimnav.sim.world import SimWorld, build_world


def scenario_world(building: Building, grid: OccupancyGrid, scenario: Scenario | None = None, *,
                   walkers: bool = True) -> SimWorld:
    """The simulated world of ``building`` (its own scenario by default, if it has one): what the BIM
    has, plus the scenario's boxes, people walking (unless ``walkers`` is false) and beacons."""
    scenario = scenario or building.scenario
    if scenario is None:
        return build_world(building, grid)
    return build_world(building, grid, boxes=scenario.boxes, walkers=scenario.walkers if walkers else (),
                       beacons=scenario.beacons)


def demo_world(building: Building, grid: OccupancyGrid, *, walker: bool = True) -> SimWorld:
    """The demo building with its test-room boxes (1.65 m and 0.70 m high), its four UWB beacons on
    equipment, and a person pacing the east side of CORRIDOR EST."""
    return scenario_world(building, grid, layout.SCENARIO, walkers=walker)
