"""A whole-floor survey, planned and driven: headless in the digital twin (``bimnav survey``), or by the
operator server on its robot (the twin, or one on the ROS 2 wire).

The robot leaves its dock (or, in the server, where it stands), drives to the viewpoints
:func:`bimnav.survey.plan_survey` chose for each room (the poses from which the lidar sees the room's target
share of free floor, in the order that drives the least), and comes back to the dock. A viewpoint whose
room is already seen to its target when the robot gets there is passed over; a room the robot could not
reach is reported with why, never left out. The coverage of a room is the share of its free floor cells
the lidar's beams crossed during the run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Protocol

import numpy as np

from bimnav.app.services.twin import digital_twin, start_place, start_pose, twin_site
from bimnav.app.telemetry.mcap_log import MissionLog
from bimnav.building import Building, Space
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError, UnknownRoomError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.navigation import Localization, MissionRuntime, Site
from bimnav.navigation.deviation_finder import DeviationConfig
from bimnav.navigation.element_finder import ElementFinderConfig
from bimnav.navigation.survey_driver import LEG_LIMIT_S, SurveyDriver, SurveyState
from bimnav.survey import SurveyOptions, SurveyPlan, plan_survey

HOUR_S = 3600.0
NO_SCAN = "no lidar scan came from the robot during the survey: none of its floor was seen"


@dataclass(frozen=True)
class SurveyRequest:
    """What to survey: ``rooms`` (names or GlobalIds; none: every room of the storey), on ``storey`` (by
    default the dock's), only those not scanned for ``stale_hours``; each to ``coverage`` of its free
    floor; from and back to ``dock`` (a room; by default the scenario's start room)."""

    rooms: tuple[str, ...] = ()
    storey: str | None = None
    stale_hours: float | None = None
    coverage: float = 0.9
    dock: str | None = None
    world: Building | None = None  # the floor as built, when it differs from the model planned on
    hazards: tuple[str, ...] = ()
    closed_doors: tuple[str, ...] = ()
    seed: int = 0
    state: Path | None = None
    localization: Localization = Localization.BRIDGE
    robot: RobotSpec = JACKAL
    leg_limit_s: float = LEG_LIMIT_S
    resume: bool = False  # go on with the survey the site state holds as cut short: its rooms not yet seen


@dataclass(frozen=True)
class RoomResult:
    id: str
    label: str
    coverage: float  # the share 0–1 of the room's free floor the lidar saw
    reached: bool  # its target share was seen
    reason: str  # why not, when not


@dataclass(frozen=True)
class SurveyResult:
    outcome: str  # SUCCEEDED: back at the dock, every reachable room seen to its target; else INCOMPLETE / FAILED
    reason: str
    run: int | None  # the run's number in the site state (None without one)
    dock: str
    distance_m: float
    sim_time_s: float
    wall_time_s: float
    collisions: int | None  # None: a real robot, whose collisions no truth counts
    rooms: list[RoomResult]
    resumed: list[str] = field(default_factory=list)  # the rooms an earlier, cut-short part of it saw
    new_elements: list[dict] = field(default_factory=list)
    deviations: list[dict] = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)


Progress = Callable[[int, int, str, float], None]  # (stop, stops, room label, its coverage so far)


class Score(Protocol):
    """A simulated robot's truth, so far (:class:`bimnav.sim.TrialScore`)."""

    @property
    def distance_m(self) -> float: ...

    @property
    def collisions(self) -> int: ...


class _Odometer:
    """The distance driven since the start: by the truth (``score``) where there is one, else by the estimate."""

    def __init__(self, runtime: MissionRuntime, score: Score | None):
        self.runtime, self.score = runtime, score
        self._start = (score.distance_m, score.collisions) if score is not None else (0.0, 0)
        self._estimated, self._last = 0.0, runtime.poses.pose().xy

    def step(self) -> None:
        if self.score is None:
            xy = self.runtime.poses.pose().xy
            self._estimated += math.dist(xy, self._last)
            self._last = xy

    @property
    def metres(self) -> float:
        return self.score.distance_m - self._start[0] if self.score is not None else self._estimated

    @property
    def collisions(self) -> int | None:
        """Collisions since the start (None: a real robot, whose collisions no truth counts)."""
        return self.score.collisions - self._start[1] if self.score is not None else None


class SurveyRun:
    """A survey under way on ``runtime`` (the robot on the survey's storey, standing at ``start``): the
    rooms ``request`` asks, their viewpoints and the tour planned, the legs driven by a
    :class:`SurveyDriver`; its progress kept in the site state after each stop (what a survey cut short
    resumes from), its MCAP log beside the site state, and, when it ends, its record.

    Whoever ticks the runtime calls :meth:`step` after each tick (:func:`run_survey` headless, the operator
    server in its control loop); :attr:`result` is set once the survey has ended.

    A robot's part of a survey split across a fleet comes with its ``plan`` made (from ``start`` to its
    end), and with ``seen``, the floor the fleet has seen together: a viewpoint whose room the fleet has
    seen to its target is passed over.
    """

    def __init__(self, site: Site, runtime: MissionRuntime, request: SurveyRequest, *, start: Pose2D,
                 score: Score | None = None, progress: Progress | None = None, plan: SurveyPlan | None = None,
                 seen: Callable[[], np.ndarray] | None = None):
        if not 0.0 < request.coverage <= 1.0:
            raise BimnavError(f"the coverage target is a share of the floor, in (0, 1]: got {request.coverage}")
        building = site.building
        dock = survey_dock(building, request)
        if not isinstance(dock, Space):
            raise BimnavError(f"{building.name or 'the model'} has no rooms to survey")
        if dock.storey != runtime.grid.storey:
            raise BimnavError(f"the dock {dock.label} is on storey {building.storey(dock.storey or '').name}, the robot "
                              f"on {building.storey(runtime.grid.storey or '').name}: a survey drives the robot's storey")
        self.site, self.runtime, self.request, self.dock, self.progress = site, runtime, request, dock, progress
        self.rooms = survey_rooms(building, site, request, dock, runtime.now_s())
        self.earlier = _earlier(site, request, self.rooms, dock)
        self.index = RoomIndex(runtime.grid.frame, [s for s in building.spaces if s.storey == runtime.grid.storey])
        self.plan = plan or plan_tour(site, runtime, request, self.index, start=start, end=dock,
                                      rooms=[r.id for r in self.rooms if r.id not in self.earlier])
        self.asked = {"rooms": [r.id for r in self.rooms], "coverage": request.coverage, "dock": dock.id}
        self.driver = SurveyDriver(runtime, self.plan, self.index, coverage=request.coverage,
                                   leg_limit_s=request.leg_limit_s, earlier=self.earlier, on_stop=self._stopped,
                                   seen=seen)
        self.started_s, self._wall = runtime.now_s(), time.perf_counter()
        self._distance = _Odometer(runtime, score)
        self.log_path = log_path(request.state, self.started_s) if request.state is not None else None
        self._log = None
        if self.log_path is not None:
            self.log_path.parent.mkdir(parents=True, exist_ok=True)
            self._log = MissionLog(self.log_path, offset_s=runtime.clock_offset_s)
            self._record_log = self._log.recorder()
            self._log.occupancy(runtime.robot.time_s, runtime.grid)
        self.result: SurveyResult | None = None
        self._keep()

    @property
    def running(self) -> bool:
        return self.driver.state == SurveyState.RUNNING

    def step(self) -> None:
        """After a control tick: the driver's step, the log's, and the record once the survey has ended."""
        if self.result is not None:
            return
        self._distance.step()
        if self._log is not None:
            self._record_log(self.runtime)
        self.driver.step()
        if self.driver.state == SurveyState.ENDED:
            self.result = self._finish()

    def stop(self) -> None:
        """The operator's Stop: the survey is kept in the site state as cut short, for a resume."""
        self.driver.stop()
        self._close_log()

    def run(self) -> SurveyResult:
        """Drive it to its end, headless."""
        runtime = self.runtime
        self.step()
        while self.result is None and self.running:
            runtime.tick()
            self.step()
            if self.result is None:
                runtime.robot.advance(runtime.dt_s)
        assert self.result is not None
        return self.result

    def status(self) -> dict:
        """The survey as the operator follows it: rooms done and left, each room's share seen, time left."""
        shares = self.driver.shares()
        driver = self.driver
        elapsed = self.runtime.now_s() - self.started_s
        stops_done = driver.next
        left = len(driver.stops) - stops_done
        time_left = None if stops_done == 0 else round(elapsed / stops_done * left, 1)
        blind = NO_SCAN if stops_done > 0 and driver.blind else ""  # a stop driven to, and still nothing seen
        rooms = [{"id": r.id, "label": r.label, "coverage": round(shares.get(r.id, self.earlier.get(r.id, 0.0)), 3),
                  "done": (done := shares.get(r.id, self.earlier.get(r.id, 0.0)) >= self.request.coverage),
                  "reason": self.plan.unreachable.get(r.id) or driver.failures.get(r.id) or ("" if done else blind)}
                 for r in self.rooms]
        current = driver.current
        return {"state": "ENDED" if self.result is not None else driver.state.value,
                "dock": self.dock.label, "coverage_target": self.request.coverage,
                "stop": min(stops_done + 1, len(driver.stops)), "stops": len(driver.stops),
                "room": driver.label(current) if current and current.room_id else None,
                "rooms_done": sum(r["done"] for r in rooms), "rooms_left": sum(not r["done"] for r in rooms),
                "elapsed_s": round(elapsed, 1), "time_left_s": time_left, "rooms": rooms,
                "result": None if self.result is None else self.result.to_dict()}

    def _stopped(self, driver: SurveyDriver) -> None:
        self._keep()
        if self.progress is not None and driver.next > 0:
            stop = driver.stops[driver.next - 1]
            share = driver.shares()[stop.room_id] if stop.room_id else 1.0
            self.progress(driver.next, len(driver.stops), driver.label(stop), share)

    def _keep(self) -> None:
        if self.request.state is not None:
            self.site.store.record_survey_progress(self.asked, self.started_s, self.earlier | self.driver.done())

    def _close_log(self) -> None:
        if self._log is not None:
            self._log.close()
            self._log = None

    def _finish(self) -> SurveyResult:
        self._close_log()
        self.runtime.settle_findings()
        result = self._result(time.perf_counter() - self._wall)
        if self.request.state is None:
            return result
        record = result.to_dict() | {"assets": self.site.assets(),
                                     "log": None if self.log_path is None else self.log_path.name}
        return replace(result, run=self.site.record_survey_run(self.started_s, self.runtime.now_s(), record))

    def _result(self, wall_s: float) -> SurveyResult:
        driver, request = self.driver, self.request
        shares = driver.shares()
        planned = {r.room_id: r for r in self.plan.rooms}
        results = []
        for room in self.rooms:
            share = shares.get(room.id, self.earlier.get(room.id, 0.0))
            reached = share >= request.coverage
            short = NO_SCAN if driver.blind else f"{share:.1%} of its floor seen, short of {request.coverage:.0%}"
            reason = "" if reached else (self.plan.unreachable.get(room.id) or driver.failures.get(room.id)
                                         or (planned[room.id].reason if room.id in planned else "") or short)
            results.append(RoomResult(room.id, room.label, round(share, 3), reached, reason))
        reachable_met = all(r.reached for r in results if r.id not in self.plan.unreachable)
        outcome = "SUCCEEDED" if driver.home and reachable_met else ("FAILED" if not driver.home else "INCOMPLETE")
        reason = driver.failures.get("", "") if not driver.home else \
            ("" if reachable_met else NO_SCAN if driver.blind else "a reachable room was not seen to its target")
        return SurveyResult(outcome, reason, None, self.dock.label, round(self._distance.metres, 2),
                            round(self.runtime.now_s() - self.started_s, 1), round(wall_s, 1),
                            self._distance.collisions, results, sorted(self.earlier), self.site.new_elements(),
                            [d.to_dict() for d in self.site.deviations()])


def plan_tour(site: Site, runtime: MissionRuntime, request: SurveyRequest, index: RoomIndex, *, start: Pose2D,
              end: Space, rooms: Sequence[str]) -> SurveyPlan:
    """The tour of ``rooms``' viewpoints for ``runtime``'s robot (``site``'s profile, on its grid) from
    ``start`` to the dock ``end``, as ``request`` asks."""
    building = site.building
    return plan_survey(runtime.grid, index, start=start, end=start_pose(site, runtime.grid, end), room_ids=rooms,
                       coverage=dict.fromkeys(rooms, request.coverage), robot=site.robot,
                       options=SurveyOptions(coverage=request.coverage, seed=request.seed),
                       door_labels={d.id: d.label for d in (*building.doors, *building.openings)})


def run_survey(building: Building, request: SurveyRequest, *, progress: Progress | None = None) -> SurveyResult:
    """Plan and drive the survey ``request`` asks in the twin, from its dock; the site state
    (``request.state``) learns which rooms were scanned, and what the robot found."""
    dock = survey_dock(building, request)
    if not isinstance(dock, Space):
        raise BimnavError(f"{building.name or 'the model'} has no rooms to survey")
    site = twin_site(building, state=request.state, robot=request.robot, hazards=request.hazards,
                     closed_doors=request.closed_doors)
    try:
        twin = digital_twin(site, dock, seed=request.seed, localization=request.localization, world=request.world,
                            clock_offset_s=time.time() if request.state else 0.0, elements=ElementFinderConfig(),
                            deviations=DeviationConfig())
        return SurveyRun(site, twin.runtime, request, start=start_pose(site, twin.grid, dock), score=twin.score,
                         progress=progress).run()
    finally:
        site.close()


def log_path(state: Path, started_s: float) -> Path:
    """Where a run's MCAP log goes: beside the site state, named by the run's start (UTC)."""
    stamp = datetime.fromtimestamp(started_s, UTC).strftime("%Y%m%dT%H%M%SZ")
    folder = state.parent / f"{state.stem}-surveys"
    path, n = folder / f"survey-{stamp}.mcap", 1
    while path.exists():  # two runs in one second
        n += 1
        path = folder / f"survey-{stamp}-{n}.mcap"
    return path


def survey_dock(building: Building, request: SurveyRequest):
    """The dock asked; else the model's start room, or with ``storey`` the first room of that storey when the
    start room is elsewhere."""
    dock = start_place(building, request.dock)
    if request.dock is None and request.storey:
        storey = building.storey(request.storey).id
        there = [s for s in building.spaces if s.storey == storey]
        if there and (not isinstance(dock, Space) or dock.storey != storey):
            return there[0]
    return dock


def survey_rooms(building: Building, site: Site, request: SurveyRequest, dock: Space, clock_offset_s: float) -> list[Space]:
    """The rooms asked, on the dock's storey."""
    storey = building.storey(request.storey).id if request.storey else dock.storey
    if storey != dock.storey:
        raise BimnavError(f"the dock {dock.label} is on another storey than {request.storey!r}: a survey drives one "
                          f"storey, from a dock on it (--dock)")
    if request.rooms:
        rooms = [building.space(name) for name in request.rooms]
        elsewhere = [r.label for r in rooms if r.storey != storey]
        if elsewhere:
            raise UnknownRoomError(f"not on the survey's storey: {', '.join(elsewhere)}")
    else:
        rooms = [s for s in building.spaces if s.storey == storey]
    if request.stale_hours is not None:
        now = clock_offset_s
        scanned = site.conditions.last_scanned_s
        rooms = [r for r in rooms if r.id not in scanned or now - scanned[r.id] >= request.stale_hours * HOUR_S]
    return list(dict.fromkeys(rooms))


def _earlier(site: Site, request: SurveyRequest, rooms: list[Space], dock: Space) -> dict[str, float]:
    """With ``resume``, the rooms the survey cut short in the site state saw (its share of each); it must be
    this survey: the same rooms, coverage and dock."""
    if not request.resume:
        return {}
    held = site.store.survey_progress()
    if held is None:
        raise BimnavError("--resume: the site state holds no survey cut short")
    plan = held["plan"]
    if "robots" in plan:
        raise BimnavError(f"--resume: the survey cut short in the site state was split across {len(plan['robots'])} "
                          f"robots: resume it with --robots {len(plan['robots'])}")
    if (plan["rooms"], plan["coverage"], plan["dock"]) != ([r.id for r in rooms], request.coverage, dock.id):
        raise BimnavError("--resume: the survey cut short in the site state asked other rooms, coverage or dock "
                          f"({len(plan['rooms'])} rooms to {plan['coverage']:.0%} from the dock "
                          f"{site.building.space(plan['dock']).label})")
    return {room: float(share) for room, share in held["done"].items()}


