"""The digital twin of one storey, ready to drive: grid, simulated world and robot, mission runtime,
and the score of the run against the simulator's truth."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from bimnav.building import Space
from bimnav.geometry import Pose2D
from bimnav.localization import LocalizedPose
from bimnav.navigation import (
    GroundTruthPose,
    Localization,
    MissionReport,
    MissionRuntime,
    PlanningGrid,
    PoseSource,
    Site,
)
from bimnav.navigation.mission import MissionState
from bimnav.sim import Simulator, TrialScore, scenario_world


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

    def to_dict(self) -> dict:
        out = asdict(self) | {"outcome": self.outcome.value, "rooms_visited": list(self.rooms_visited)}
        for key, digits in (("sim_time_s", 2), ("wall_time_s", 3), ("distance_m", 2), ("explored_area_m2", 1)):
            out[key] = round(out[key], digits)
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
                           s.hazard_crossings, s.collisions, list(s.rooms_visited), m.replans)


def digital_twin(site: Site, start: Space, *, seed: int = 0, clock_offset_s: float = 0.0,
                 localization: str | Localization = Localization.BRIDGE) -> Twin:
    """A runtime driving a simulated robot (the site's robot profile) that stands in ``start``'s
    room, in the world of the building's scenario (the demo building's boxes, beacons and a person
    walking).

    The runtime steers on the robot's own estimate (``localization``: the BIM-aware bridge, the
    particle filter alone or the naive EKF; see :class:`bimnav.localization.LocalizedPose`), and the
    simulator's truth only scores; ``"truth"`` steers on the truth, for planning studies."""
    localization = Localization.parse(localization)
    building = site.building
    grid = site.grid(start.storey)
    world = scenario_world(building, grid)
    planning = PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m)
    x, y = grid.frame.to_world(np.array([planning.free_cell_near(*start.interior_point, "the start")]))[0]
    simulator = Simulator(world, Pose2D(float(x), float(y), 0.0), seed=seed, robot=site.robot)
    poses: PoseSource
    if localization == Localization.TRUTH:
        poses = GroundTruthPose(simulator)
    else:
        poses = LocalizedPose(grid, simulator.true_pose(), mode=localization.value, seed=seed)
    runtime = MissionRuntime(site, grid, simulator, poses, clock_offset_s=clock_offset_s)
    return Twin(site, runtime, simulator, TrialScore(simulator, runtime.rooms, lambda: site.conditions.hazards))
