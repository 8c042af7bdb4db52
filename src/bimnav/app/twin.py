"""The digital twin of one storey, ready to drive: grid, simulated world and robot, mission runtime."""

from __future__ import annotations

from bimnav.building import Building, Space
from bimnav.building import demo as demo_layout
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose
from bimnav.navigation import GroundTruthPose, MissionRuntime, PlanningGrid, SiteStore
from bimnav.semantic import RoomPlanner
from bimnav.sim import Simulator, build_world, demo_world


LOCALIZATION = ("bridge", "pf", "naive", "truth")


def digital_twin(building: Building, start: Space, planner: RoomPlanner, site: SiteStore, *, seed: int = 0,
                 clock_offset_s: float = 0.0, localization: str = "bridge") -> MissionRuntime:
    """A runtime driving a simulated robot that stands in ``start``'s room; the demo building comes
    with its boxes, its beacons and a person walking.

    The runtime steers on the robot's own estimate (``localization``: the BIM-aware bridge, the
    particle filter alone or the naive EKF; see :class:`bimnav.localization.LocalizedPose`), and the
    simulator's truth only scores; ``"truth"`` steers on the truth, for planning studies."""
    if localization not in LOCALIZATION:
        raise ValueError(f"localization must be one of {', '.join(LOCALIZATION)}, got {localization!r}")
    conditions = planner.conditions
    grid = build_occupancy_grid(building, start.storey, hazards=sorted(conditions.hazards),
                                closed_doors=sorted(conditions.closed_doors))
    is_demo = building.name == demo_layout.BUILDING_NAME
    world = demo_world(building, grid) if is_demo else build_world(building, grid)
    x, y = grid.frame.to_world([PlanningGrid.from_grid(grid).free_cell_near(*start.interior_point, "the start")])[0]
    simulator = Simulator(world, Pose2D(float(x), float(y), 0.0), seed=seed)
    if localization == "truth":
        poses = GroundTruthPose(simulator)
    else:
        poses = LocalizedPose(grid, simulator.true_pose(), mode=localization, seed=seed)
    return MissionRuntime(building, grid, simulator, poses, planner=planner, site=site,
                          truth=simulator.true_pose, clock_offset_s=clock_offset_s)
