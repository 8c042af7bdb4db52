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
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from functools import partial
from pathlib import Path

import numpy as np

from bimnav.app.services.fleet import FleetRequest, FleetRun, mission_rooms, traffic_robot
from bimnav.app.services.survey import SurveyRequest, log_path, survey_dock, survey_rooms
from bimnav.app.services.twin import start_pose, twin_site
from bimnav.app.telemetry.mcap_log import MissionLog
from bimnav.building import Building, Space
from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import OccupancyGrid, RoomIndex
from bimnav.navigation import Site, SiteStore
from bimnav.navigation.fleet_traffic import TrafficConfig, floor_passages
from bimnav.navigation.survey_driver import SurveyDriver, SurveyState, floor_shares
from bimnav.survey import SplitSurveyPlan, SurveyOptions, SurveyPlan, plan_split_survey
from bimnav.survey.plan import SurveyStop
from bimnav.survey.split import MAX_ROBOTS
from bimnav.survey.viewpoints import RoomViewpoints

FleetProgress = Callable[[str, int, int, str, float], None]  # (robot, stop, its stops, room label, its share seen)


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
    resumed: list[str] = field(default_factory=list)  # the rooms an earlier, cut-short part of it saw
    log: str | None = None  # its MCAP log's file name, beside the site state (None without one)

    def to_dict(self) -> dict:
        return asdict(self)


def fleet_docks(building: Building, request: SurveyRequest, robots: int) -> list[Space]:
    """The survey's dock, then for each other robot the room fit for missions (for ``request``'s robot,
    the first's) whose standing spot lies nearest the dock's (straight across), in that order."""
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
    to :meth:`run`; each robot of its own profile in ``profiles`` (r1's first; none: each is
    ``request.robot``). The split weighs each robot's travel time on its own grid
    (:func:`bimnav.survey.plan_split_survey`'s ``fleet``); with ``request.resume``, each robot goes on
    with the stops of its part the site state holds as not reached (:func:`held_split`)."""

    def __init__(self, building: Building, request: SurveyRequest, robots: int,
                 profiles: tuple[RobotSpec, ...] = (), *, progress: FleetProgress | None = None):
        if not 1 <= robots <= MAX_ROBOTS:
            raise BimnavError(f"a survey is split across 1 to {MAX_ROBOTS} robots, got {robots}")
        if not 0.0 < request.coverage <= 1.0:
            raise BimnavError(f"the coverage target is a share of the floor, in (0, 1]: got {request.coverage}")
        if profiles and len(profiles) != robots:
            raise BimnavError(f"{robots} robots need as many profiles, got {len(profiles)}")
        held = held_split(request, robots) if request.resume else None
        widest = traffic_robot(profiles or (request.robot,))
        self.request, self.progress = request, progress
        self.docks = [building.space(d) for d in held["plan"]["docks"]] if held else \
            fleet_docks(building, request, robots)
        self.fleet = FleetRun(building, FleetRequest(
            robots=robots, missions=0, storey=self.docks[0].storey, seed=request.seed,
            localization=request.localization, robot=request.robot, profiles=profiles, hazards=request.hazards,
            closed_doors=request.closed_doors, starts=tuple(d.id for d in self.docks), state=request.state,
            clock_offset_s=time.time() if request.state else 0.0))
        site, grid = self.fleet.site, self.fleet.grid
        try:
            first = next(iter(self.fleet.runtimes.values()))
            self.index = RoomIndex(grid.frame, [s for s in building.spaces if s.storey == grid.storey])
            if held is not None:
                self.rooms = [building.space(r) for r in held["plan"]["rooms"]]
                self.earlier = {room: float(share) for room, share in held["done"].items()}
                self.plan: SplitSurveyPlan = resumed_plan(held["plan"], site, grid, self.docks, self.index)
            else:
                self.rooms = survey_rooms(building, site, request, self.docks[0], first.now_s())
                self.earlier = {}
                wide = site.for_robot(widest)  # the viewpoints: where every robot fits
                self.plan = plan_split_survey(
                    wide.grid(grid.storey or ""), self.index, docks=[start_pose(site, grid, d) for d in self.docks],
                    room_ids=[r.id for r in self.rooms], coverage={r.id: request.coverage for r in self.rooms},
                    robot=widest, options=SurveyOptions(coverage=request.coverage, seed=request.seed),
                    door_labels={d.id: d.label for d in (*building.doors, *building.openings)},
                    fleet=[(rt.grid, rt.site.robot) for rt in self.fleet.runtimes.values()])
            self.drivers = {name: SurveyDriver(rt, part, self.index, coverage=request.coverage,
                                               leg_limit_s=request.leg_limit_s, seen=self.seen, earlier=self.earlier,
                                               on_stop=partial(self._stopped, name))
                            for (name, rt), part in zip(self.fleet.runtimes.items(), self.plan.plans)}
            self.started_s = first.now_s()  # the Unix time, with a site state
            self.log_path = log_path(request.state, self.started_s) if request.state is not None else None
            self._log: MissionLog | None = None
            if self.log_path is not None:  # one log, each robot's topics under its namespace
                self.log_path.parent.mkdir(parents=True, exist_ok=True)
                self._log = MissionLog(self.log_path, offset_s=first.clock_offset_s, namespaces=tuple(self.drivers))
                self._log.occupancy(first.robot.time_s, grid)
            self._keep()
        except BaseException:
            self._close_log()
            site.close()
            raise

    def _stopped(self, name: str, driver: SurveyDriver) -> None:
        """A stop of robot ``name``'s part reached or passed over: the progress kept, and told."""
        self._keep()
        if self.progress is not None and driver.next > 0:
            stop = driver.stops[driver.next - 1]
            self.progress(name, driver.next, len(driver.stops), driver.label(stop),
                          driver.shares()[stop.room_id] if stop.room_id else 1.0)

    def _keep(self) -> None:
        """The survey as it stands, in the site state: what a resume goes on with (each robot's stops left)."""
        if self.request.state is None:
            return
        parts = {name: {"cost": round(part.cost, 2), "left": [[s.room_id, round(s.pose.x_m, 3), round(s.pose.y_m, 3)]
                                                              for s in d.stops[d.next:] if s.room_id is not None]}
                 for (name, d), part in zip(self.drivers.items(), self.plan.plans)}
        asked = {"rooms": [r.id for r in self.rooms], "coverage": self.request.coverage, "dock": self.docks[0].id,
                 "robots": list(self.drivers), "docks": [d.id for d in self.docks], "parts": parts,
                 "unreachable": dict(self.plan.plans[0].unreachable)}
        done = next(iter(self.drivers.values())).done()  # the fleet's, the earlier part's with it
        self.fleet.site.store.record_survey_progress(asked, self.started_s, self.earlier | done)

    def _close_log(self) -> None:
        log, self._log = getattr(self, "_log", None), None
        if log is not None:
            log.close()

    def seen(self) -> np.ndarray:
        """The floor the fleet has seen together."""
        return np.logical_or.reduce([rt.coverage.seen for rt in self.fleet.runtimes.values()])

    def run(self) -> FleetSurveyResult:
        """Tick every robot, the traffic and the drivers until each robot's survey has ended; then close the site."""
        try:
            return self._run()
        finally:
            self._close_log()
            self.fleet.site.close()

    def _run(self) -> FleetSurveyResult:
        fleet, wall = self.fleet, time.perf_counter()
        runtimes, twins = fleet.runtimes, fleet.twins
        dt = next(iter(runtimes.values())).dt_s
        ended: dict[str, float] = {}
        now = 0.0
        log = self._log
        records = {name: log.recorder(name) for name in runtimes} if log is not None else {}
        for driver in self.drivers.values():
            driver.step()
        while len(ended) < len(self.drivers):
            fleet.traffic.step(now)
            for runtime in runtimes.values():
                runtime.tick()
            for name, record in records.items():
                record(runtimes[name])
            for name, driver in self.drivers.items():
                driver.step()
                if driver.state != SurveyState.RUNNING and name not in ended:
                    ended[name] = now
            for twin in twins.values():
                twin.simulator.advance(dt)
            now += dt
        self._close_log()
        result = self._result(ended, time.perf_counter() - wall)
        if self.request.state is None:
            return result
        for runtime in runtimes.values():
            runtime.settle_findings()
        first = next(iter(runtimes.values()))
        record = result.to_dict() | {"assets": fleet.site.assets(), "new_elements": fleet.site.new_elements(),
                                     "deviations": [d.to_dict() for d in fleet.site.deviations()]}
        return replace(result, run=fleet.site.record_survey_run(self.started_s, first.now_s(), record))

    def _result(self, ended: dict[str, float], wall_s: float) -> FleetSurveyResult:
        fleet, coverage = self.fleet, self.request.coverage
        parts = [RobotPart(name, dock.label, len(part.stops) - 2, round(part.cost, 2),
                           round(fleet.twins[name].simulator.distance_m, 2), round(ended[name], 1),
                           self.drivers[name].home, sorted(self.drivers[name].failures.values()))
                 for (name, part), dock in zip(zip(self.drivers, self.plan.plans), self.docks)]
        ids = [s.id for s in self.index.spaces]
        together = {room: max(share, self.earlier.get(room, 0.0))
                    for room, share in zip(ids, floor_shares(fleet.grid, self.index, self.seen()).tolist())}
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
            fleet.traffic.deadlocks, fleet.traffic.passage_waits, reason, resumed=sorted(self.earlier),
            log=None if self.log_path is None else self.log_path.name)


def run_fleet_survey(building: Building, request: SurveyRequest, robots: int, profiles: tuple[RobotSpec, ...] = (),
                     *, progress: FleetProgress | None = None) -> FleetSurveyResult:
    """Plan the survey ``request`` asks, split across ``robots`` robots (each of its profile in
    ``profiles``, when given), and drive it in the twin; ``progress`` is told each stop of each robot."""
    return FleetSurvey(building, request, robots, profiles, progress=progress).run()


def split_robots(state: Path | None) -> int | None:
    """How many robots the survey the site state holds as cut short was split across (None: none held, or
    one robot's)."""
    if state is None or not state.is_file():
        return None
    store = SiteStore(state)
    try:
        held = store.survey_progress()
    finally:
        store.close()
    return len(held["plan"]["robots"]) if held is not None and "robots" in held["plan"] else None


def held_split(request: SurveyRequest, robots: int) -> dict:
    """The split survey the site state holds as cut short, to resume with ``robots`` robots; one line
    naming what does not fit (none held, one robot's, another number of robots, another coverage)."""
    held = None
    if request.state is not None and request.state.is_file():
        store = SiteStore(request.state)
        try:
            held = store.survey_progress()
        finally:
            store.close()
    if held is None:
        raise BimnavError("--resume: the site state holds no survey cut short")
    plan = held["plan"]
    if "robots" not in plan:
        raise BimnavError("--resume: the survey cut short in the site state is one robot's: resume it without --robots")
    if len(plan["robots"]) != robots:
        raise BimnavError(f"--resume: the survey cut short in the site state was split across {len(plan['robots'])} "
                          f"robots: resume it with --robots {len(plan['robots'])}")
    if plan["coverage"] != request.coverage:
        raise BimnavError(f"--resume: the survey cut short in the site state asked {plan['coverage']:.0%} of each room, "
                          f"not {request.coverage:.0%}")
    return held


def resumed_plan(held: dict, site: Site, grid: OccupancyGrid, docks: list[Space], index: RoomIndex) -> SplitSurveyPlan:
    """Each robot's part as a split survey cut short left it (``held``, its progress in the site state):
    from its dock through the stops it had not reached, in their order, and back."""
    labels = {space.id: space.label for space in index.spaces}
    rooms = tuple(RoomViewpoints(room, labels.get(room, room), held["coverage"],
                                 np.zeros((0, 2), np.int64), (), 0.0, 0.0, 0) for room in held["rooms"])
    plans = []
    for name, dock in zip(held["robots"], docks):
        home = start_pose(site, grid, dock)
        at_dock = SurveyStop(None, home, grid.frame.to_cell(home.x_m, home.y_m))
        part = held["parts"][name]
        left = tuple(SurveyStop(room, Pose2D(x, y), grid.frame.to_cell(x, y)) for room, x, y in part["left"])
        plans.append(SurveyPlan((at_dock, *left, at_dock), part["cost"], rooms, held["unreachable"]))
    return SplitSurveyPlan(tuple(plans), max(p.cost for p in plans))
