"""A whole-floor survey split across several robots in the digital twin: one plan of viewpoints for the
rooms asked, split so that the last robot is back at its dock soonest (:func:`bimnav.survey.plan_split_survey`),
each robot driving its part from its dock and back while the fleet's traffic control keeps them out of each
other's way (:class:`bimnav.app.services.fleet.FleetRun`).

The first robot's dock is the survey's; each other robot docks in the room fit for missions nearest it (a
room whose standing spot is off every passage). The coverage is shared: a viewpoint whose room the fleet
has already seen to its target is passed over, whoever saw it; the record says which robot saw how much
of each room.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace

import numpy as np

from bimnav.app.services.fleet import FleetRequest, FleetRun, mission_rooms
from bimnav.app.services.survey import SurveyRequest, survey_dock, survey_rooms
from bimnav.app.services.twin import start_pose, twin_site
from bimnav.building import Building, Space
from bimnav.errors import BimnavError
from bimnav.grid import RoomIndex
from bimnav.navigation.fleet_traffic import TrafficConfig, floor_passages
from bimnav.navigation.survey_driver import SurveyDriver, SurveyState, floor_shares
from bimnav.survey import SplitSurveyPlan, SurveyOptions, plan_split_survey
from bimnav.survey.split import MAX_ROBOTS


@dataclass(frozen=True)
class RobotPart:
    robot: str
    dock: str
    stops: int  # the viewpoints of its part
    planned_cost: float  # its part's travel cost as planned
    distance_m: float
    sim_time_s: float  # when it was back at its dock (or its last leg ended)
    home: bool
    failures: list[str]


@dataclass(frozen=True)
class FleetRoom:
    id: str
    label: str
    coverage: float  # the share 0–1 of its free floor the fleet saw
    reached: bool
    reason: str  # why not, when not
    seen_by: dict[str, float]  # each robot that saw some of it: the share it saw


@dataclass(frozen=True)
class FleetSurveyResult:
    outcome: str  # SUCCEEDED: every robot back at its dock, every reachable room seen to its target
    robots: list[RobotPart]
    rooms: list[FleetRoom]
    unreachable: dict[str, str]
    planned_makespan: float
    sim_time_s: float  # when the last robot was back
    wall_time_s: float
    robot_collisions: int
    collisions: int
    deadlocks: int
    passage_waits: int
    reason: str = ""
    run: int | None = None  # the run's number in the site state (None without one)

    def to_dict(self) -> dict:
        return asdict(self)


def fleet_docks(building: Building, request: SurveyRequest, robots: int) -> list[Space]:
    """The survey's dock, then for each other robot the room fit for missions whose standing spot lies
    nearest the dock's (straight across), in that order."""
    dock = survey_dock(building, request)
    if not isinstance(dock, Space):
        raise BimnavError(f"{building.name or 'the model'} has no rooms to survey")
    site = twin_site(building, state=None, robot=request.robot, hazards=request.hazards,
                     closed_doors=request.closed_doors)
    try:
        grid = site.grid(dock.storey or "")
        fit = mission_rooms(site, grid.storey or "", floor_passages(grid, site.robot, TrafficConfig(), building.doors))
        home = start_pose(site, grid, dock)
        others = sorted((r for r in fit if r.id != dock.id),
                        key=lambda r: math.dist(start_pose(site, grid, r).xy, home.xy))
    finally:
        site.close()
    if len(others) < robots - 1:
        raise BimnavError(f"{robots} robots need as many rooms to dock in; the storey has {len(others) + 1}")
    return [dock, *others[:robots - 1]]


class FleetSurvey:
    """The survey ``request`` asks, split across ``robots`` twins standing at :func:`fleet_docks`, ready
    to :meth:`run`."""

    def __init__(self, building: Building, request: SurveyRequest, robots: int):
        if not 1 <= robots <= MAX_ROBOTS:
            raise BimnavError(f"a survey is split across 1 to {MAX_ROBOTS} robots, got {robots}")
        if not 0.0 < request.coverage <= 1.0:
            raise BimnavError(f"the coverage target is a share of the floor, in (0, 1]: got {request.coverage}")
        self.request, self.docks = request, fleet_docks(building, request, robots)
        self.fleet = FleetRun(building, FleetRequest(
            robots=robots, missions=0, storey=self.docks[0].storey, seed=request.seed,
            localization=request.localization, robot=request.robot, hazards=request.hazards,
            closed_doors=request.closed_doors, starts=tuple(d.id for d in self.docks), state=request.state,
            clock_offset_s=time.time() if request.state else 0.0))
        site, grid = self.fleet.site, self.fleet.grid
        try:
            now_s = next(iter(self.fleet.runtimes.values())).now_s()  # the Unix time, with a site state
            self.rooms = survey_rooms(building, site, request, self.docks[0], now_s)
            self.index = RoomIndex(grid.frame, [s for s in building.spaces if s.storey == grid.storey])
            self.plan: SplitSurveyPlan = plan_split_survey(
                grid, self.index, docks=[start_pose(site, grid, d) for d in self.docks],
                room_ids=[r.id for r in self.rooms], coverage={r.id: request.coverage for r in self.rooms},
                robot=site.robot, options=SurveyOptions(coverage=request.coverage, seed=request.seed),
                door_labels={d.id: d.label for d in (*building.doors, *building.openings)})
            self.drivers = {name: SurveyDriver(rt, part, self.index, coverage=request.coverage,
                                               leg_limit_s=request.leg_limit_s, seen=self.seen)
                            for (name, rt), part in zip(self.fleet.runtimes.items(), self.plan.plans)}
        except BaseException:
            site.close()
            raise

    def seen(self) -> np.ndarray:
        """The floor the fleet has seen together."""
        return np.logical_or.reduce([rt.coverage.seen for rt in self.fleet.runtimes.values()])

    def run(self) -> FleetSurveyResult:
        """Tick every robot, the traffic and the drivers until each robot's survey has ended; then close the site."""
        try:
            return self._run()
        finally:
            self.fleet.site.close()

    def _run(self) -> FleetSurveyResult:
        fleet, wall = self.fleet, time.perf_counter()
        runtimes, twins = fleet.runtimes, fleet.twins
        dt = next(iter(runtimes.values())).dt_s
        ended: dict[str, float] = {}
        now = 0.0
        for driver in self.drivers.values():
            driver.step()
        while len(ended) < len(self.drivers):
            fleet.traffic.step(now)
            for runtime in runtimes.values():
                runtime.tick()
            for name, driver in self.drivers.items():
                driver.step()
                if driver.state != SurveyState.RUNNING and name not in ended:
                    ended[name] = now
            for twin in twins.values():
                twin.simulator.advance(dt)
            now += dt
        result = self._result(ended, time.perf_counter() - wall)
        if self.request.state is None:
            return result
        for runtime in runtimes.values():
            runtime.settle_findings()
        first = next(iter(runtimes.values()))
        record = result.to_dict() | {"assets": fleet.site.assets(), "new_elements": fleet.site.new_elements(),
                                     "deviations": [d.to_dict() for d in fleet.site.deviations()]}
        return replace(result, run=fleet.site.record_survey_run(first.clock_offset_s, first.now_s(), record))

    def _result(self, ended: dict[str, float], wall_s: float) -> FleetSurveyResult:
        fleet, coverage = self.fleet, self.request.coverage
        parts = [RobotPart(name, dock.label, len(part.stops) - 2, round(part.cost, 2),
                           round(fleet.twins[name].simulator.distance_m, 2), round(ended[name], 1),
                           self.drivers[name].home, sorted(self.drivers[name].failures.values()))
                 for (name, part), dock in zip(zip(self.drivers, self.plan.plans), self.docks)]
        ids = [s.id for s in self.index.spaces]
        together = dict(zip(ids, floor_shares(fleet.grid, self.index, self.seen()).tolist()))
        each = {name: dict(zip(ids, floor_shares(fleet.grid, self.index, rt.coverage.seen).tolist()))
                for name, rt in fleet.runtimes.items()}
        unreachable = self.plan.plans[0].unreachable
        failed = {room: why for d in self.drivers.values() for room, why in d.failures.items()}
        rooms = [FleetRoom(r.id, r.label, round(together[r.id], 3), together[r.id] >= coverage,
                           "" if together[r.id] >= coverage else unreachable.get(r.id) or failed.get(r.id)
                           or f"{together[r.id]:.1%} of its floor seen, short of {coverage:.0%}",
                           {name: round(s[r.id], 3) for name, s in each.items() if s[r.id] > 0.0})
                 for r in self.rooms]
        met = all(r.reached for r in rooms if r.id not in unreachable)
        home = all(p.home for p in parts)
        outcome = "SUCCEEDED" if home and met else ("FAILED" if not home else "INCOMPLETE")
        reason = "" if outcome == "SUCCEEDED" else (
            "a robot did not get back to its dock" if not home else "a reachable room was not seen to its target")
        return FleetSurveyResult(
            outcome, parts, rooms, dict(unreachable), round(self.plan.makespan, 2), round(max(ended.values()), 1),
            round(wall_s, 1), fleet.bodies.collisions, sum(t.simulator.collisions for t in fleet.twins.values()),
            fleet.traffic.deadlocks, fleet.traffic.passage_waits, reason)


def run_fleet_survey(building: Building, request: SurveyRequest, robots: int) -> FleetSurveyResult:
    """Plan the survey ``request`` asks, split across ``robots`` robots, and drive it in the twin."""
    return FleetSurvey(building, request, robots).run()
