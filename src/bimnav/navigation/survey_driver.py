"""Drive a planned survey (:class:`bimnav.survey.SurveyPlan`) with a mission runtime, one leg at a time.

Whoever ticks the runtime calls :meth:`SurveyDriver.step` after each tick: the twin's headless loop
(:meth:`SurveyDriver.run`), the operator server's control loop (a simulated robot, or one on the ROS 2
wire, Nav2 driving its legs or not). Each leg is a mission of the basic mode (A* to the stop's pose); a
stop whose room is already seen to its target when the robot gets to it is passed over; a leg that
fails, or runs past ``leg_limit_s`` of driving, is given up with its reason, and the survey goes on with
the next stop. The survey ends when the end dock's leg ends: SUCCEEDED when the robot is back and every
room reached is seen to its target.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping

import numpy as np

from bimnav.grid import OccupancyGrid, RoomIndex
from bimnav.navigation.mission import TERMINAL, MissionRuntime, MissionState
from bimnav.navigation.route_planners import Mode
from bimnav.survey import SurveyPlan, SurveyStop

LEG_LIMIT_S = 300.0  # the driving time one stop may take to reach before the survey gives it up


def floor_shares(grid: OccupancyGrid, rooms: RoomIndex, seen: np.ndarray) -> np.ndarray:
    """Each room's share 0–1 of its free floor that is ``seen`` (in the order of ``rooms.spaces``)."""
    free = ~(grid.occupied | grid.unknown) & (rooms.of >= 0)
    total = np.bincount(rooms.of[free], minlength=len(rooms.spaces))
    got = np.bincount(rooms.of[free & seen], minlength=len(rooms.spaces))
    return np.divide(got, total, out=np.zeros(len(total)), where=total > 0)


class SurveyState(enum.Enum):
    RUNNING = "RUNNING"
    STOPPED = "STOPPED"  # by the operator: the site state keeps it, to resume
    ENDED = "ENDED"  # the end dock's leg is over (whether the robot got there: :attr:`SurveyDriver.home`)


class SurveyDriver:
    """The legs of ``plan`` (its stops after the start dock) driven in order by ``runtime``.

    ``coverage`` is each room's target share; ``earlier`` the rooms an earlier, cut-short part of the
    same survey saw, with their share; ``on_stop`` is called at each stop reached or passed over (to
    keep the survey's progress, to show it). Coverage counts the floor seen from the driver's start: by
    ``runtime``'s lidar, or what ``seen`` returns (the floor a fleet has seen together).
    """

    def __init__(self, runtime: MissionRuntime, plan: SurveyPlan, rooms: RoomIndex, *, coverage: float,
                 leg_limit_s: float = LEG_LIMIT_S, earlier: Mapping[str, float] | None = None,
                 on_stop: Callable[[SurveyDriver], None] | None = None,
                 seen: Callable[[], np.ndarray] | None = None):
        self.runtime, self.plan, self.rooms, self.coverage = runtime, plan, rooms, coverage
        self.leg_limit_s, self.on_stop = leg_limit_s, on_stop
        self.seen = seen if seen is not None else lambda: runtime.coverage.seen
        self.earlier = dict(earlier or {})
        self.stops: tuple[SurveyStop, ...] = plan.stops[1:]
        self.failures: dict[str, str] = {}  # room id ("" for the end dock) → why its stop was not reached
        self.state = SurveyState.RUNNING
        self.next = 0  # the stop being driven to, or to drive to next
        self.started_s = runtime.now_s()
        self._position = {s.id: i for i, s in enumerate(rooms.spaces)}
        self._asked = [self._position[r.room_id] for r in plan.rooms]
        self._driving = False
        self._leg_s = 0.0
        self._scan_at_start = runtime.last_scan
        runtime.forget_coverage()

    # -- what it has done -----------------------------------------------------------------------------
    def shares(self) -> dict[str, float]:
        """Each room asked: the share of its free floor seen (this run, or the earlier part, whichever is more)."""
        share = floor_shares(self.runtime.grid, self.rooms, self.seen())
        return {self.rooms.spaces[i].id: max(float(share[i]), self.earlier.get(self.rooms.spaces[i].id, 0.0))
                for i in self._asked}

    def done(self) -> dict[str, float]:
        """The rooms seen to their target so far, with their share: what a resumed survey need not see again."""
        return {room: round(share, 3) for room, share in self.shares().items() if share >= self.coverage}

    @property
    def blind(self) -> bool:
        """No lidar sweep has come since the start (a robot that publishes no scan): nothing was seen."""
        return self.runtime.last_scan is self._scan_at_start

    @property
    def home(self) -> bool:
        """The end dock's leg succeeded."""
        return self.state == SurveyState.ENDED and "" not in self.failures

    @property
    def current(self) -> SurveyStop | None:
        return self.stops[self.next] if self.next < len(self.stops) else None

    def label(self, stop: SurveyStop) -> str:
        """The room a stop looks at, as a person reads it ("the dock" for the docks)."""
        return self.rooms.spaces[self._position[stop.room_id]].label if stop.room_id else "the dock"

    # -- driving --------------------------------------------------------------------------------------
    def step(self) -> None:
        """After a control tick: end the leg whose mission ended (or that ran too long), and start the next."""
        if self.state != SurveyState.RUNNING:
            return
        runtime = self.runtime
        if self._driving:
            if runtime.state in TERMINAL:
                self._leg_over(runtime.state, runtime.reason)
            elif self._leg_s > self.leg_limit_s:
                runtime.fail(f"not there after {self.leg_limit_s:.0f} s")
                self._leg_over(MissionState.FAILED, runtime.reason)
            else:
                if runtime.state == MissionState.MOVING:
                    self._leg_s += runtime.dt_s
                return
        self._start_leg()

    def stop(self) -> None:
        """The operator's Stop: the leg's mission is canceled, the survey kept to resume."""
        if self.state == SurveyState.RUNNING:
            self.state = SurveyState.STOPPED
            self.runtime.cancel()

    def run(self) -> None:
        """Drive the whole survey headless: tick the runtime, step, advance the robot, until it ends."""
        runtime = self.runtime
        self.step()
        while self.state == SurveyState.RUNNING:
            runtime.tick()
            self.step()
            if self.state == SurveyState.RUNNING:
                runtime.robot.advance(runtime.dt_s)

    def _start_leg(self) -> None:
        while self.next < len(self.stops):
            stop = self.stops[self.next]
            if stop.room_id is not None and self.shares()[stop.room_id] >= self.coverage:
                self._passed()  # seen enough on the way
                continue
            self.runtime.move((stop.pose.x_m, stop.pose.y_m), mode=Mode.BASIC)  # A* to the point
            self._driving, self._leg_s = True, 0.0
            return
        self.state = SurveyState.ENDED

    def _leg_over(self, outcome: MissionState, reason: str) -> None:
        stop = self.stops[self.next]
        if outcome != MissionState.SUCCEEDED:
            self.failures.setdefault(stop.room_id or "",
                                     f"{self.label(stop)}: a viewpoint was not reached: {reason or outcome.value}")
        self._driving = False
        self._passed()

    def _passed(self) -> None:
        self.next += 1
        if self.next >= len(self.stops):
            self.state = SurveyState.ENDED
        if self.on_stop is not None:
            self.on_stop(self)
