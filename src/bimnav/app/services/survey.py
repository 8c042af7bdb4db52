"""``bimnav survey``: a whole-floor survey in the digital twin.

The robot leaves its dock, drives to the viewpoints :func:`bimnav.survey.plan_survey` chose for each room
(the poses from which the lidar sees the room's target share of free floor, in the order that drives the
least), and comes back to the dock. A viewpoint whose room is already seen to its target when the robot
gets there is passed over; a room the robot could not reach is reported with why, never left out. The
coverage of a room is the share of its free floor cells the lidar's beams crossed during the run.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from bimnav.app.services.twin import Twin, digital_twin, start_place, start_pose, twin_site
from bimnav.building import Building, Space
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError, UnknownRoomError
from bimnav.grid import RoomIndex
from bimnav.navigation import Localization, MissionState, Mode, Site
from bimnav.navigation.deviation_finder import DeviationConfig
from bimnav.navigation.element_finder import ElementFinderConfig
from bimnav.survey import SurveyOptions, SurveyPlan, plan_survey

LEG_LIMIT_S = 300.0  # the simulated time one viewpoint may take to reach before the survey gives it up
HOUR_S = 3600.0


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
    collisions: int
    rooms: list[RoomResult]
    resumed: list[str] = field(default_factory=list)  # the rooms an earlier, cut-short part of it saw
    new_elements: list[dict] = field(default_factory=list)
    deviations: list[dict] = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)


Progress = Callable[[int, int, str, float], None]  # (stop, stops, room label, its coverage so far)


def run_survey(building: Building, request: SurveyRequest, *, progress: Progress | None = None) -> SurveyResult:
    """Plan and drive the survey ``request`` asks in the twin; the site state (``request.state``) learns
    which rooms were scanned, and what the robot found."""
    if not 0.0 < request.coverage <= 1.0:
        raise BimnavError(f"the coverage target is a share of the floor, in (0, 1]: got {request.coverage}")
    dock = _dock(building, request)
    if not isinstance(dock, Space):
        raise BimnavError(f"{building.name or 'the model'} has no rooms to survey")
    site = twin_site(building, state=request.state, robot=request.robot, hazards=request.hazards,
                     closed_doors=request.closed_doors)
    try:
        clock_offset_s = time.time() if request.state else 0.0
        rooms = _rooms(building, site, request, dock, clock_offset_s)
        earlier = _earlier(site, request, rooms, dock)
        twin = digital_twin(site, dock, seed=request.seed, localization=request.localization, world=request.world,
                            clock_offset_s=clock_offset_s, elements=ElementFinderConfig(), deviations=DeviationConfig())
        index = RoomIndex(twin.grid.frame, [s for s in building.spaces if s.storey == twin.grid.storey])
        todo = [r.id for r in rooms if r.id not in earlier]
        plan = plan_survey(twin.grid, index, start=start_pose(site, twin.grid, dock), room_ids=todo,
                           coverage={r: request.coverage for r in todo}, robot=site.robot,
                           options=SurveyOptions(coverage=request.coverage, seed=request.seed))
        started, started_s = time.perf_counter(), clock_offset_s + twin.simulator.time_s
        asked = {"rooms": [r.id for r in rooms], "coverage": request.coverage, "dock": dock.id}
        failures = _drive(twin, plan, index, request, progress, lambda done: site.store.record_survey_progress(
            asked, started_s, earlier | done) if request.state else None)
        twin.runtime.settle_findings()
        result = _result(twin, plan, index, rooms, dock, failures, request, time.perf_counter() - started, earlier)
        if request.state is None:
            return result
        run = site.record_survey_run(started_s, clock_offset_s + twin.simulator.time_s,
                                     result.to_dict() | {"assets": site.assets()})
        return replace(result, run=run)
    finally:
        site.close()


def _dock(building: Building, request: SurveyRequest):
    """The dock asked; else the model's start room, or with ``storey`` the first room of that storey when the
    start room is elsewhere."""
    dock = start_place(building, request.dock)
    if request.dock is None and request.storey:
        storey = building.storey(request.storey).id
        there = [s for s in building.spaces if s.storey == storey]
        if there and (not isinstance(dock, Space) or dock.storey != storey):
            return there[0]
    return dock


def _rooms(building: Building, site: Site, request: SurveyRequest, dock: Space, clock_offset_s: float) -> list[Space]:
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
    if (plan["rooms"], plan["coverage"], plan["dock"]) != ([r.id for r in rooms], request.coverage, dock.id):
        raise BimnavError("--resume: the survey cut short in the site state asked other rooms, coverage or dock "
                          f"({len(plan['rooms'])} rooms to {plan['coverage']:.0%} from the dock "
                          f"{site.building.space(plan['dock']).label})")
    return {room: float(share) for room, share in held["done"].items()}


def _coverage(twin: Twin, index: RoomIndex) -> np.ndarray:
    """Per room of ``index``, the share of its free cells seen so far."""
    grid = twin.grid
    free = ~(grid.occupied | grid.unknown) & (index.of >= 0)
    rooms = len(index.spaces)
    total = np.bincount(index.of[free], minlength=rooms)
    seen = np.bincount(index.of[free & twin.runtime.coverage.seen], minlength=rooms)
    return np.divide(seen, total, out=np.zeros(rooms), where=total > 0)


def _drive(twin: Twin, plan: SurveyPlan, index: RoomIndex, request: SurveyRequest, progress: Progress | None,
           keep: Callable[[dict[str, float]], None]) -> dict[str, str]:
    """Drive the plan's stops, the end dock last; the rooms whose viewpoint could not be reached, with why.
    After each stop, ``keep`` is given the rooms of the plan seen to their target so far."""
    position = {s.id: i for i, s in enumerate(index.spaces)}
    asked = [position[r.room_id] for r in plan.rooms]
    failures: dict[str, str] = {}
    stops = plan.stops[1:]
    for number, stop in enumerate(stops, 1):
        room = stop.room_id
        shares = _coverage(twin, index)
        keep({index.spaces[i].id: round(float(shares[i]), 3) for i in asked if shares[i] >= request.coverage})
        if room is not None and shares[position[room]] >= request.coverage:
            continue  # seen enough on the way
        twin.runtime.move((stop.pose.x_m, stop.pose.y_m), mode=Mode.BASIC)  # A* to the point
        report = twin.run(max_time_s=request.leg_limit_s)
        label = index.spaces[position[room]].label if room is not None else "the dock"
        if report.outcome != MissionState.SUCCEEDED:
            failures[room or ""] = f"{label}: a viewpoint was not reached: {report.reason or report.outcome.value}"
        if progress is not None:
            progress(number, len(stops), label, float(_coverage(twin, index)[position[room]]) if room else 1.0)
    return failures


def _result(twin: Twin, plan: SurveyPlan, index: RoomIndex, rooms: list[Space], dock: Space,
            failures: dict[str, str], request: SurveyRequest, wall_s: float, earlier: dict[str, float]) -> SurveyResult:
    shares = _coverage(twin, index)
    position = {s.id: i for i, s in enumerate(index.spaces)}
    planned = {r.room_id: r for r in plan.rooms}
    results = []
    for room in rooms:
        share = max(float(shares[position[room.id]]) if room.id in position else 0.0, earlier.get(room.id, 0.0))
        reached = share >= request.coverage
        reason = "" if reached else (plan.unreachable.get(room.id) or failures.get(room.id)
                                     or (planned[room.id].reason if room.id in planned else "")
                                     or f"{share:.0%} of its floor seen, short of {request.coverage:.0%}")
        results.append(RoomResult(room.id, room.label, round(share, 3), reached, reason))
    home = "" not in failures
    reachable_met = all(r.reached for r in results if r.id not in plan.unreachable)
    outcome = "SUCCEEDED" if home and reachable_met else ("FAILED" if not home else "INCOMPLETE")
    reason = failures.get("", "") if not home else ("" if reachable_met else "a reachable room was not seen to its target")
    return SurveyResult(outcome, reason, None, dock.label, round(twin.score.distance_m, 2),
                        round(twin.simulator.time_s, 1), round(wall_s, 1), twin.score.collisions, results,
                        sorted(earlier), twin.site.new_elements(), [d.to_dict() for d in twin.site.deviations()])
