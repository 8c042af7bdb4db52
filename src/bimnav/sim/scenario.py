"""Worlds from a building's scenario: its boxes, its walkers and its beacons on the BIM's walls."""

from __future__ import annotations

from collections.abc import Iterable

from bimnav.building import Building
from bimnav.building import demo as layout
from bimnav.building.robot_spec import JACKAL
from bimnav.building.scenario import Scenario
from bimnav.errors import BimnavError
from bimnav.grid import OccupancyGrid, build_occupancy_grid
from bimnav.sim.world import SimWorld, build_world


def scenario_world(building: Building, grid: OccupancyGrid, scenario: Scenario | None = None, *,
                   walkers: bool = True, lidar_height_m: float = JACKAL.lidar_height_m) -> SimWorld:
    """The simulated world of ``building`` (its own scenario by default, if it has one): what the BIM
    has, plus the scenario's boxes, people walking (unless ``walkers`` is false) and beacons; its lidar's
    beams ``lidar_height_m`` above the floor."""
    scenario = scenario or building.scenario
    if scenario is None:
        return build_world(building, grid, lidar_height_m=lidar_height_m)
    return build_world(building, grid, boxes=scenario.boxes, walkers=scenario.walkers if walkers else (),
                       beacons=scenario.beacons, lidar_height_m=lidar_height_m)


def demo_world(building: Building, grid: OccupancyGrid, *, walker: bool = True) -> SimWorld:
    """The demo building with its test-room boxes (1.65 m and 0.70 m high), its four UWB beacons on
    equipment, and a person pacing the east side of CORRIDOR EST."""
    return scenario_world(building, grid, layout.SCENARIO, walkers=walker)


def as_built_world(as_built: Building, grid: OccupancyGrid, *, band_m: tuple[float, float],
                   walkers: bool = True, closed_doors: Iterable[str] | None = None,
                   lidar_height_m: float = JACKAL.lidar_height_m) -> SimWorld:
    """The world of ``as_built``, another model of the floor that ``grid`` maps (the site as built, not as
    designed), on ``grid``'s frame: its walls, glass and scenario, with ``closed_doors`` closed (default:
    ``grid``'s closed doors; a door the planner only keeps out of routes, found blocked by pallets, stands
    open in the world); the robot plans on ``grid`` and drives in this. ``band_m`` is the robot's obstacle
    band (``RobotSpec.obstacle_band_m``), ``lidar_height_m`` its lidar's (``RobotSpec.lidar_height_m``).
    Raises :class:`BimnavError` when the two models' storeys do not line up on one frame."""
    if grid.storey not in {s.id for s in as_built.storeys}:
        raise BimnavError(f"{as_built.source or as_built.name}: no storey {grid.storey!r} (the model planned on "
                          "and the as-built model must share their storeys' GlobalIds)")
    built = build_occupancy_grid(as_built, grid.storey, resolution_m=grid.frame.resolution_m, band_m=band_m,
                                 closed_doors=sorted(set(grid.closed_doors if closed_doors is None else closed_doors)
                                                     & {d.id for d in as_built.doors}))
    if built.frame != grid.frame:
        raise BimnavError(f"{as_built.source or as_built.name}: its storey's extent differs from the model planned "
                          f"on ({built.frame.bounds} against {grid.frame.bounds}): the twin cannot line them up")
    return scenario_world(as_built, built, walkers=walkers, lidar_height_m=lidar_height_m)
