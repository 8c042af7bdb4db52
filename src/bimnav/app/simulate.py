"""``bimnav simulate``: one mission, headless, in the digital twin."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from bimnav.app.twin import digital_twin
from bimnav.building import Building
from bimnav.errors import BimnavError
from bimnav.navigation import MissionReport, MissionRuntime, SiteStore
from bimnav.semantic import RoomPlanner, build_semantic_map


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
    localization: str = "bridge"  # the robot's own estimate ("pf", "naive"), or "truth"


def simulate(building: Building, request: SimulationRequest) -> tuple[MissionReport, MissionRuntime]:
    """Run one mission from the start room's interior point to the goal; return its report."""
    start = building.space(request.start)
    goal = building.space(request.goal)
    hazards = [building.space(h).id for h in request.hazards]
    closed = [building.door(d).id for d in request.closed_doors]
    site = SiteStore(request.state or ":memory:")
    for space_id in hazards:
        site.set_hazard(space_id)
    for door_id in closed:
        site.set_door_closed(door_id)
    if goal.storey != start.storey:
        storeys = {s.id: s.name for s in building.storeys}
        raise BimnavError(f"{goal.label} is on storey {storeys.get(goal.storey)} and {start.label} on "
                          f"{storeys.get(start.storey)}: the simulator drives one storey")
    planner = RoomPlanner(build_semantic_map(building), profile=site.profile(), conditions=site.conditions())
    runtime = digital_twin(building, start, planner, site, seed=request.seed,
                           clock_offset_s=time.time() if request.state else 0.0, localization=request.localization)
    simulator = runtime.robot
    log = None
    if request.log is not None:
        from bimnav.app.mcap_log import MissionLog

        log = MissionLog(request.log)
        log.occupancy(0.0, runtime.grid)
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
        site.close()
    return report, runtime
