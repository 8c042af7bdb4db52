"""A whole-floor survey given to the fleet of one server: to a robot by id, to ``any`` (the free robot whose
tour is cheapest from where it stands), or to ``all`` (or a list of robots), split across them.

A split survey is one plan of viewpoints for the rooms asked, cut so that the last robot is back soonest
(:func:`bimnav.survey.plan_split_survey`, as ``bimnav survey --robots N`` does in the twin): each robot
drives its part in its own session from where it stands and back there, the fleet's traffic control
between them. The coverage is the fleet's: a viewpoint whose room the robots have seen together to its
target is passed over, whoever saw it. When every part has ended the site state gets one survey run,
with each robot's part and who saw how much of each room.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bimnav.app.services.survey import SurveyRequest, SurveyRun, log_path, plan_tour, survey_dock, survey_rooms
from bimnav.app.telemetry.mcap_log import MissionLog
from bimnav.building import Space
from bimnav.errors import BimnavError, BusyError, NoPathError
from bimnav.grid import RoomIndex
from bimnav.navigation.dispatch import Bid, cheapest_robot
from bimnav.navigation.survey_driver import floor_shares
from bimnav.survey import SurveyOptions, SurveyPlan, plan_split_survey
from bimnav.survey.split import MAX_ROBOTS

if TYPE_CHECKING:
    from bimnav.app.server.fleet import Fleet
    from bimnav.app.server.session import OperatorSession

ANY, ALL = "any", "all"
NEAR_ROOM_M = 1.0  # a robot standing in a door takes the room this near for its part's dock


def free(session: OperatorSession) -> bool:
    """Not on a mission or a survey, and not silent."""
    return not session.busy and session.silence is None


def start_survey(fleet: Fleet, request: SurveyRequest, robot: str | Sequence[str] | None) -> list[str]:
    """Start ``request``'s survey on ``robot`` (an id; None: the first robot, today's), on ``any`` free
    robot (its tour the cheapest), or split across ``all`` the free robots or a list of them; the robots
    that took it. An unknown robot: :class:`UnknownRobotError` (404); one busy, or none free:
    :class:`BusyError` (409)."""
    with fleet.lock:
        if robot is None or (isinstance(robot, str) and robot not in (ANY, ALL)):
            name = next(iter(fleet.robots)) if robot is None else robot
            fleet.robot(name).start_survey(request)
            return [name]
        if robot == ANY:
            name, plan = cheapest_surveyor(fleet, request)
            fleet.robot(name).surveys.start(request, plan=plan)
            return [name]
        if robot == ALL:
            names = [n for n, s in fleet.robots.items() if free(s)]
            if not names:
                raise BusyError("no robot is free to survey: every one is busy or silent")
        else:
            names = list(dict.fromkeys(robot))
            sessions = [fleet.robot(name) for name in names]  # an unknown robot: 404 before a busy one's 409
            for name, session in zip(names, sessions):
                if not free(session):
                    raise BusyError(f"robot {name} is busy (a mission or a survey is under way) or silent: "
                                    "Stop it first")
        if len(names) == 1:
            fleet.robot(names[0]).start_survey(request)
            return names
        fleet.survey = FleetSurveyRun(fleet, names, request)
        return names


def cheapest_surveyor(fleet: Fleet, request: SurveyRequest) -> tuple[str, SurveyPlan]:
    """The free robot whose tour of the survey's viewpoints, from where it stands to the dock, takes least
    (its travel cost at its top speed, on its own profile's grid), and that tour. A robot on another
    storey than the dock, one that cannot reach the dock, or one whose tour leaves rooms unreached that
    another's reaches, does not bid."""
    building = fleet.first.building
    dock = survey_dock(building, request)
    if not isinstance(dock, Space):
        raise BimnavError(f"{building.name or 'the model'} has no rooms to survey")
    plans: dict[str, SurveyPlan] = {}
    for name, session in fleet.robots.items():
        runtime = session.runtime
        if not free(session) or runtime.grid.storey != dock.storey:
            continue
        rooms = survey_rooms(building, session.site, request, dock, runtime.now_s())  # an unknown room: 404
        index = RoomIndex(runtime.grid.frame, [s for s in building.spaces if s.storey == runtime.grid.storey])
        try:
            plans[name] = plan_tour(session.site, runtime, request, index, start=runtime.poses.pose(), end=dock,
                                    rooms=[r.id for r in rooms])
        except NoPathError:
            continue
    fewest = min((len(p.unreachable) for p in plans.values()), default=0)
    bids = [Bid(name, plans[name].cost / fleet.robot(name).site.robot.max_speed_mps
                if name in plans and len(plans[name].unreachable) == fewest else None, free=free(s))
            for name, s in fleet.robots.items()]
    chosen = cheapest_robot(bids)
    if chosen is None:
        raise BusyError(f"no robot is free to survey from the dock {dock.label}: every one is busy, silent, on "
                        "another storey, or has no way there")
    return chosen, plans[chosen]


class FleetSurveyRun:
    """A survey split across ``names``, each robot's part driven by its session's survey panel; the fleet's
    control loop calls :meth:`step` after each tick, and the run is recorded once every part has ended."""

    def __init__(self, fleet: Fleet, names: list[str], request: SurveyRequest):
        if not 2 <= len(names) <= MAX_ROBOTS:
            raise BimnavError(f"a survey is split across 2 to {MAX_ROBOTS} robots, got {len(names)}")
        self.fleet, self.names, self.request = fleet, names, request
        self.sessions = {name: fleet.robot(name) for name in names}
        storeys = {s.storey for s in self.sessions.values()}
        if len(storeys) > 1:
            raise BimnavError("a survey split across robots drives one storey: " + ", ".join(
                f"{n} is on {s.building.storey(s.storey).name}" for n, s in self.sessions.items()))
        self.docks = {name: self._room(name, s) for name, s in self.sessions.items()}
        # planned for the widest robot: every robot fits where its viewpoints are
        widest = max(self.sessions.values(), key=lambda s: s.site.robot.width_m)
        site, runtime = widest.site, widest.runtime
        building, grid = site.building, runtime.grid
        first = self.docks[names[0]]
        self.rooms = survey_rooms(building, site, replace(request, dock=first.id), first, runtime.now_s())
        self.index = RoomIndex(grid.frame, [s for s in building.spaces if s.storey == grid.storey])
        ids = [r.id for r in self.rooms]
        self.plan = plan_split_survey(
            grid, self.index, docks=[s.runtime.poses.pose() for s in self.sessions.values()], room_ids=ids,
            coverage=dict.fromkeys(ids, request.coverage), robot=site.robot,
            options=SurveyOptions(coverage=request.coverage, seed=request.seed),
            door_labels={d.id: d.label for d in (*building.doors, *building.openings)},
            fleet=[(s.runtime.grid, s.site.robot) for s in self.sessions.values()])  # in time: each its speed
        self.started_s, self._wall = runtime.now_s(), time.perf_counter()
        self.record: dict | None = None  # once every part has ended
        self.run: int | None = None  # its number in the site state (None: a site state in memory)
        started: list[OperatorSession] = []
        self.parts: dict[str, SurveyRun] = {}  # each robot's part (a robot's next survey is not the split one's)
        try:
            for (name, session), part in zip(self.sessions.items(), self.plan.plans):
                session.surveys.start(replace(request, dock=self.docks[name].id), plan=part, seen=self.seen)
                started.append(session)
                assert session.surveys.run is not None
                self.parts[name] = session.surveys.run
        except BaseException:
            for session in started:
                session.stop()
            raise
        self._open_log(runtime, grid)

    def _open_log(self, runtime, grid) -> None:
        """With a site state in a file, one MCAP log beside it, as one robot's survey keeps: each robot's
        topics under its namespace (``/r1/robot/pose``, ``/r1/scan``, …), the site's map once."""
        path = next(iter(self.sessions.values())).site.store.path
        self.log_path = None if path == ":memory:" else log_path(Path(path), self.started_s)
        self._log: MissionLog | None = None
        self._records: dict[str, Callable] = {}
        if self.log_path is not None:
            self.log_path.parent.mkdir(parents=True, exist_ok=True)
            self._log = MissionLog(self.log_path, offset_s=runtime.clock_offset_s, namespaces=tuple(self.names))
            self._log.occupancy(runtime.robot.time_s, grid)
            self._records = {name: self._log.recorder(name) for name in self.names}

    def _room(self, name: str, session: OperatorSession) -> Space:
        """The room robot ``name`` stands in; in a door (in no room), the nearest within NEAR_ROOM_M."""
        pose = session.runtime.poses.pose()
        room = session.runtime.room_at(pose.x_m, pose.y_m)
        if room is not None:
            return room
        rooms = session.runtime.rooms
        cells = np.argwhere(rooms.of >= 0)
        if len(cells):
            here = np.array(rooms.frame.to_cell(pose.x_m, pose.y_m))
            gap = np.hypot(*(cells - here).T)
            if gap.min() * rooms.frame.resolution_m <= NEAR_ROOM_M:
                row, col = cells[int(np.argmin(gap))]
                return rooms.spaces[int(rooms.of[row, col])]
        raise BimnavError(f"robot {name} stands in no room: a robot's part of a survey starts and ends in one")

    def seen(self) -> np.ndarray:
        """The floor the robots of the survey have seen together."""
        return np.logical_or.reduce([s.runtime.coverage.seen for s in self.sessions.values()])

    @property
    def running(self) -> bool:
        return any(run.running for run in self.parts.values())

    def step(self) -> None:
        """After the fleet's tick: the log's step; once every part has ended (or been stopped), the run's record."""
        if self.record is None:
            for name, record in self._records.items():
                record(self.sessions[name].runtime)
        if self.record is None and not self.running:
            if self._log is not None:
                self._log.close()
                self._log, self._records = None, {}
            self.record = self._record()
            site = next(iter(self.sessions.values())).site
            if site.store.path != ":memory:":
                self.run = site.record_survey_run(self.started_s, self._now(), self.record)
            for session in self.sessions.values():
                session.bump()

    def _now(self) -> float:
        return max(s.runtime.now_s() for s in self.sessions.values())

    def _record(self) -> dict:
        """The run as ``bimnav survey --robots N --json`` gives it: each robot's part, each room's share seen by
        the fleet and by each robot, and what the site knows now."""
        coverage, unreachable = self.request.coverage, dict(self.plan.plans[0].unreachable)
        grid = next(iter(self.sessions.values())).runtime.grid
        ids = [s.id for s in self.index.spaces]
        together = dict(zip(ids, floor_shares(grid, self.index, self.seen()).tolist()))
        each = {n: dict(zip(ids, floor_shares(grid, self.index, s.runtime.coverage.seen).tolist()))
                for n, s in self.sessions.items()}
        parts: list[dict[str, Any]] = []
        failed: dict[str, str] = {}
        for name, part in zip(self.sessions, self.plan.plans):
            run = self.parts[name]
            failed.update(run.driver.failures)
            result = run.result
            # a part's own outcome is its drive's: the rooms are the fleet's, judged below
            outcome = "STOPPED" if result is None else "SUCCEEDED" if run.driver.home else "FAILED"
            parts.append({"robot": name, "dock": self.docks[name].label, "stops": len(part.stops) - 2,
                          "planned_cost": round(part.cost, 2), "home": run.driver.home, "outcome": outcome,
                          "distance_m": None if result is None else result.distance_m,
                          "sim_time_s": round((run.runtime.now_s() - self.started_s) if result is None
                                              else result.sim_time_s, 1),
                          "failures": sorted(run.driver.failures.values())})
        rooms = [{"id": r.id, "label": r.label, "coverage": round(together[r.id], 3),
                  "reached": together[r.id] >= coverage,
                  "reason": "" if together[r.id] >= coverage else unreachable.get(r.id) or failed.get(r.id)
                  or f"{together[r.id]:.1%} of its floor seen, short of {coverage:.0%}",
                  "seen_by": {n: round(s[r.id], 3) for n, s in each.items() if s[r.id] > 0.0}} for r in self.rooms]
        home = all(p["home"] for p in parts)
        met = all(r["reached"] for r in rooms if r["id"] not in unreachable)
        outcome = "SUCCEEDED" if home and met else ("FAILED" if not home else "INCOMPLETE")
        site = next(iter(self.sessions.values())).site
        return {"outcome": outcome,
                "reason": "" if outcome == "SUCCEEDED" else "a robot did not get back to where it started"
                if not home else "a reachable room was not seen to its target",
                "dock": None, "robots": parts, "rooms": rooms, "unreachable": unreachable,
                "planned_makespan": round(self.plan.makespan, 2),
                "distance_m": round(sum(p["distance_m"] or 0.0 for p in parts), 2),
                "sim_time_s": round(self._now() - self.started_s, 1),
                "wall_time_s": round(time.perf_counter() - self._wall, 1),
                "log": None if self.log_path is None else self.log_path.name, "assets": site.assets(),
                "new_elements": site.new_elements(), "deviations": [d.to_dict() for d in site.deviations()]}

    def status(self) -> dict:
        """The split survey as the operator follows it: each robot's part, and the record once it has ended."""
        parts = []
        for name, run in self.parts.items():
            parts.append({"robot": name, "survey": run.status()})
        return {"robots": self.names, "state": "RUNNING" if self.record is None else "ENDED", "parts": parts,
                "result": self.record, "run": self.run}
