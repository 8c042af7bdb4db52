"""``bimnav simulate``: one mission, headless, in the digital twin."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from bimnav.app.services.twin import TrialReport, Twin, digital_twin, twin_site
from bimnav.building import Building
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import NoRouteError
from bimnav.navigation import Localization, MissionRuntime, MissionState, Mode
from bimnav.navigation.deviation_finder import DeviationConfig
from bimnav.navigation.element_finder import ElementFinderConfig


@dataclass(frozen=True)
class SimulationRequest:
    start: str
    goal: str
    mode: Mode = Mode.SEMANTIC
    hazards: tuple[str, ...] = ()
    closed_doors: tuple[str, ...] = ()
    seed: int = 0
    realtime: bool = False
    log: Path | None = None
    state: Path | None = None
    max_time_s: float = 900.0
    localization: Localization = Localization.BRIDGE
    robot: RobotSpec = JACKAL
    world: Building | None = None  # the floor as built, when it differs from the model planned on
    out_of_service: tuple[str, ...] = ()  # stairs, ramps, lifts
    allow_handover: bool = False  # headless, the simulated operator carries the robot as soon as asked


def simulate(building: Building, request: SimulationRequest) -> tuple[TrialReport, Twin]:
    """Run one mission from the start room's interior point to the goal (on another storey, by the
    stairs, ramps and lifts the robot takes); return its report. Raises :class:`NoRouteError` when no
    way to the goal can be planned (the closed doors, the hazards, a storey the robot cannot reach)."""
    start = building.space(request.start)
    goal = building.space(request.goal)
    site = twin_site(building, state=request.state, robot=request.robot, hazards=request.hazards,
                     closed_doors=request.closed_doors)
    try:
        for connection in request.out_of_service:
            site.set_out_of_service(connection)
        site.set_handover_allowed(request.allow_handover)
        twin = digital_twin(site, start, seed=request.seed, localization=request.localization,
                            clock_offset_s=time.time() if request.state else 0.0, world=request.world,
                            elements=ElementFinderConfig() if request.world is not None else None,
                            deviations=DeviationConfig() if request.world is not None else None)
        twin.runtime.move(goal.id, mode=request.mode)
        if twin.runtime.state == MissionState.FAILED:  # planned, no way found: there is no mission to drive
            raise NoRouteError(twin.runtime.reason)
        if request.log is None:
            return _settled(twin, twin.run(max_time_s=request.max_time_s, realtime=request.realtime,
                                           on_tick=_carry)), twin
        from bimnav.app.telemetry.mcap_log import MissionLog

        with MissionLog(request.log) as log:
            log.occupancy(0.0, twin.grid)
            record = log.recorder()

            def tick(runtime: MissionRuntime) -> None:
                _carry(runtime)
                record(runtime)
            return _settled(twin, twin.run(max_time_s=request.max_time_s, realtime=request.realtime,
                                           on_tick=tick)), twin
    finally:
        site.close()


def _carry(runtime: MissionRuntime) -> None:
    """Headless, the operator a hand-over asks for is simulated too: it carries the robot at once."""
    if runtime.awaiting_operator:
        runtime.continue_handover()


def _settled(twin: Twin, report: TrialReport) -> TrialReport:
    """The report with the findings brought up to the mission's last scan."""
    twin.runtime.settle_findings()
    return twin.report() if twin.runtime.elements is not None else report
