"""``bimnav simulate``: one mission, headless, in the digital twin."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from bimnav.building import Building
from bimnav.building import demo as demo_layout
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.navigation import GroundTruthPose, MissionReport, MissionRuntime, PlanningGrid, SiteStore
from bimnav.semantic import RoomPlanner, build_semantic_map
from bimnav.sim import Simulator, build_world, demo_world


@dataclass(frozen=True)
class SimulationRequest:
    start: str
    goal: str
    mode: str = "semantic"
    hazards: tuple[str, ...] = ()
    closed_doors: tuple[str, ...] = ()
    seed: int = 0
    realtime: bool = False
    log: Path | None = None
    state: Path | None = None
    max_time_s: float = 900.0


def simulate(building: Building, request: SimulationRequest) -> tuple[MissionReport, MissionRuntime]:
    """Run one mission from the start room's interior point to the goal; return its report."""
    start = building.space(request.start)
    goal = building.space(request.goal)
    hazards = [building.space(h).id for h in request.hazards]
    closed = [building.door(d).id for d in request.closed_doors]
    site = SiteStore(request.state) if request.state else None
    if site is not None:
        for space_id in hazards:
            site.set_hazard(space_id)
        for door_id in closed:
            site.set_door_closed(door_id)
        conditions = site.conditions()
        hazards, closed = sorted(conditions.hazards), sorted(conditions.closed_doors)
        planner = RoomPlanner(build_semantic_map(building), profile=site.profile(), conditions=conditions)
    else:
        planner = RoomPlanner(build_semantic_map(building))
        for space_id in hazards:
            planner.set_hazard(space_id)
        for door_id in closed:
            planner.set_door_closed(door_id)
    if goal.storey != start.storey:
        storeys = {s.id: s.name for s in building.storeys}
        raise BimnavError(f"{goal.label} is on storey {storeys.get(goal.storey)} and {start.label} on "
                          f"{storeys.get(start.storey)}: the simulator drives one storey")
    grid = build_occupancy_grid(building, start.storey, hazards=hazards, closed_doors=closed)
    is_demo = building.name == demo_layout.BUILDING_NAME
    world = demo_world(building, grid) if is_demo else build_world(building, grid)
    x, y = grid.frame.to_world([PlanningGrid.from_grid(grid).free_cell_near(*start.interior_point, "the start")])[0]
    simulator = Simulator(world, Pose2D(float(x), float(y), 0.0), seed=request.seed)
    runtime = MissionRuntime(building, grid, simulator, GroundTruthPose(simulator), planner=planner, site=site,
                             truth=simulator.true_pose, clock_offset_s=time.time() if site else 0.0)
    log = None
    if request.log is not None:
        from bimnav.app.mcap_log import MissionLog

        log = MissionLog(request.log)
        log.occupancy(0.0, grid)
    try:
        runtime.move(goal.id, mode=request.mode)
        logged = {"path": None, "scan": None}

        def record(rt: MissionRuntime) -> None:
            log.pose(simulator.time_s, rt.poses.pose())
            if rt.path is not None and rt.path is not logged["path"]:
                logged["path"] = rt.path
                log.path(simulator.time_s, rt.path.points)
            if rt.last_scan is not None and rt.last_scan is not logged["scan"]:
                logged["scan"] = rt.last_scan
                log.scan(rt.last_scan)

        report = runtime.run(max_time_s=request.max_time_s, realtime=request.realtime,
                             on_tick=record if log is not None else None)
    finally:
        if log is not None:
            log.close()
        if site is not None:
            site.close()
    return report, runtime
