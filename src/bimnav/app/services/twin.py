"""The digital twin, ready to drive: grid, simulated world and robot, mission runtime, and the score of
the run against the simulator's truth. Its world is one storey's; a mission that changes storeys has the
next storey's world built and the simulated robot set down in it at the connection's landing."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from shapely.geometry import Point

from bimnav.building import Building, Space, Storey
from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import OccupancyGrid, RoomIndex
from bimnav.localization import LocalizedPose
from bimnav.navigation import (
    GroundTruthPose,
    Localization,
    MissionReport,
    MissionRuntime,
    PlanningGrid,
    PoseSource,
    Site,
    SiteStore,
)
from bimnav.navigation.deviation_finder import DeviationConfig
from bimnav.navigation.element_finder import ElementFinderConfig
from bimnav.navigation.mission import MissionState
from bimnav.navigation.storeys import StoreySwitch
from bimnav.sim import Simulator, TrialScore, as_built_world

Start = Space | Storey  # the room a robot is put in, or a storey with no rooms (its free floor)


def storey_of(start: Start) -> str:
    """The id of the storey a :data:`Start` is on."""
    return start.id if isinstance(start, Storey) else start.storey or ""


def start_name(start: Start) -> str:
    """A :data:`Start` as a person reads it: the room's label, or the storey's name."""
    return f"storey {start.name}" if isinstance(start, Storey) else start.label


@dataclass(frozen=True)
class TrialReport:
    """A mission in the twin: the runtime's own report and the truth's score."""

    outcome: MissionState
    reason: str
    sim_time_s: float
    wall_time_s: float
    distance_m: float
    explored_area_m2: float
    hazard_crossings: int
    collisions: int
    rooms_visited: list[str]
    replans: int
    new_elements: list[dict] = field(default_factory=list)  # what the robot saw that the model lacks
    storeys: list[str] = field(default_factory=list)  # the storeys it drove on, in order (GlobalIds)
    connectors: list[str] = field(default_factory=list)  # the stairs, ramps, lifts (or hand-overs) between them
    deviations: list[dict] = field(default_factory=list)  # where what it saw contradicts the model

    def to_dict(self) -> dict:
        out = asdict(self) | {"outcome": self.outcome.value, "rooms_visited": list(self.rooms_visited),
                              "storeys": list(self.storeys), "connectors": list(self.connectors)}
        for key, digits in (("sim_time_s", 2), ("wall_time_s", 3), ("distance_m", 2), ("explored_area_m2", 1)):
            out[key] = round(getattr(self, key), digits)
        return out


@dataclass
class Twin:
    site: Site
    runtime: MissionRuntime
    simulator: Simulator
    score: TrialScore

    @property
    def grid(self):
        return self.runtime.grid

    def run(self, **options) -> TrialReport:
        """:meth:`MissionRuntime.run`, scored."""
        return self.report(self.runtime.run(**options))

    def report(self, mission: MissionReport | None = None) -> TrialReport:
        m = mission or self.runtime.report()
        s = self.score
        return TrialReport(m.outcome, m.reason, m.sim_time_s, m.wall_time_s, s.distance_m, m.explored_area_m2,
                           s.hazard_crossings, s.collisions, list(s.rooms_visited), m.replans,
                           self.site.new_elements(), list(m.storeys), list(m.connectors),
                           [d.to_dict() for d in self.site.deviations()])


def twin_site(building: Building, *, state: Path | None, robot: RobotSpec, hazards: Iterable[str] = (),
              closed_doors: Iterable[str] = ()) -> Site:
    """The site a headless run in the twin works on: the state file's (or one in memory), with the run's own
    construction zones and closed doors added."""
    site = Site(building, store=SiteStore(state or ":memory:"), robot=robot)
    try:
        for room in hazards:
            site.set_hazard(room)
        for door in closed_doors:
            site.set_door_closed(door)
    except BaseException:
        site.close()
        raise
    return site


def start_place(building: Building, start_room: str | None) -> Start:
    """``start_room`` when given; else the scenario's; else the first room of the lowest storey. In a
    model with no rooms at all (no IfcSpace, and none could be derived), the lowest storey that has
    walls, where only the basic mode (A* to a point) can drive."""
    rooms = [s for s in building.spaces if s.storey is not None]
    scenario = building.scenario
    if start_room is None and scenario is not None:
        start_room = scenario.start_room
    if start_room is not None:
        return building.space(start_room)
    if rooms:
        return min(rooms, key=lambda s: building.storey(s.storey or "").elevation_m)
    walled = {w.storey for w in building.walls}
    storeys = sorted((s for s in building.storeys if s.id in walled), key=lambda s: s.elevation_m)
    if not storeys:
        raise BimnavError(f"{building.name} has no rooms and no walls on any storey: nothing to navigate")
    return storeys[0]


def start_pose(site: Site, grid: OccupancyGrid, start: Start) -> Pose2D:
    """Where a robot put in ``start``'s room stands on ``grid`` (its storey's): the free cell nearest the
    room's interior point where the robot can turn on the spot (or, in a room too tight for that, where
    it fits), facing +x; on a storey without rooms, the free cell nearest the middle of its mapped
    floor. The twin starts there and the operator side assumes it."""
    if isinstance(start, Space):
        near, inside = start.interior_point, start.footprint
    else:
        rows, cols = np.nonzero(~grid.unknown)
        near, inside = tuple(grid.frame.to_world(np.array([[np.median(rows), np.median(cols)]]))[0]), None
    for radius in (site.robot.circumscribed_radius_m, site.robot.inscribed_radius_m):
        planning = PlanningGrid.from_grid(grid, radius_m=radius)
        x, y = grid.frame.to_world(np.array([planning.free_cell_near(*near, "the start")]))[0]
        pose = Pose2D(float(x), float(y), 0.0)
        if inside is None or inside.contains(Point(pose.x_m, pose.y_m)):
            break
    return pose


def simulated_robot(site: Site, grid: OccupancyGrid, start: Start, *, seed: int = 0,
                    world: Building | None = None) -> Simulator:
    """The site's robot, simulated at :func:`start_pose` in the world of the building's scenario on
    ``grid`` (the demo building's boxes, beacons and a person walking), or in ``world``, another model
    of the same floor (the site as built, which the robot plans on the design of)."""
    return Simulator(_world(site, grid, world), start_pose(site, grid, start), seed=seed, robot=site.robot)


def _world(site: Site, grid: OccupancyGrid, world: Building | None):
    """The simulated world on ``grid``'s frame: ``world`` (by default the building itself, with its
    scenario) with the doors closed by hand or too narrow for the robot closed. What the site found is
    not the world's: a door a deviation found blocked stands open (the pallets before it are the world's
    own, and may be gone), and the elements found on an earlier run stand only where the world has them."""
    closed = site.store.closed_doors() | set(site.planner.map.impassable)
    return as_built_world(site.building if world is None else world, grid, band_m=site.robot.obstacle_band_m,
                          closed_doors=closed, lidar_height_m=site.robot.lidar_height_m)


def _pose_source(localization: Localization, grid: OccupancyGrid, simulator: Simulator, start: Pose2D,
                 seed: int) -> PoseSource:
    if localization == Localization.TRUTH:
        return GroundTruthPose(simulator)
    return LocalizedPose(grid, start, mode=localization.value, seed=seed)


def twin_storeys(site: Site, simulator: Simulator, score: TrialScore, *, seed: int = 0,
                 localization: Localization = Localization.BRIDGE, world: Building | None = None) -> StoreySwitch:
    """How the twin changes storeys: the next storey's world (its scenario's, or ``world``'s), the
    simulated robot set down in it, the score's rooms that storey's, the localization started there."""
    def switch(grid: OccupancyGrid, pose: Pose2D) -> PoseSource:
        simulator.place(_world(site, grid, world), pose)
        score.enter_storey(RoomIndex(grid.frame, [s for s in site.building.spaces if s.storey == grid.storey]))
        return _pose_source(localization, grid, simulator, pose, seed)
    return switch


def digital_twin(site: Site, start: Start, *, seed: int = 0, clock_offset_s: float = 0.0,
                 localization: str | Localization = Localization.BRIDGE, world: Building | None = None,
                 elements: ElementFinderConfig | None = None, deviations: DeviationConfig | None = None) -> Twin:
    """A runtime driving a simulated robot (the site's robot profile) that stands in ``start``'s
    room, in the world of the building's scenario (the demo building's boxes, beacons and a person
    walking).

    The runtime steers on the robot's own estimate (``localization``: the BIM-aware bridge, the
    particle filter alone or the naive EKF; see :class:`bimnav.localization.LocalizedPose`), and the
    simulator's truth only scores; ``"truth"`` steers on the truth, for planning studies. With a ``world``
    the robot drives in that model of the floor (see :func:`simulated_robot`); ``elements`` has the
    runtime record what it sees that the model lacks (:mod:`bimnav.navigation.element_finder`), ``deviations``
    where what it sees contradicts the model (:mod:`bimnav.navigation.deviation_finder`)."""
    localization = Localization.parse(localization)
    grid = site.grid(storey_of(start))
    simulator = simulated_robot(site, grid, start, seed=seed, world=world)
    poses = _pose_source(localization, grid, simulator, simulator.true_pose(), seed)
    rooms = RoomIndex(grid.frame, [s for s in site.building.spaces if s.storey == grid.storey])
    score = TrialScore(simulator, rooms, lambda: site.conditions.hazards)
    storeys = twin_storeys(site, simulator, score, seed=seed, localization=localization, world=world)
    runtime = MissionRuntime(site, grid, simulator, poses, clock_offset_s=clock_offset_s, elements=elements,
                             storeys=storeys, deviations=deviations)
    return Twin(site, runtime, simulator, score)
