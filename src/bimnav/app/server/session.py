"""One operator session: a building, its site, the robot driven on the storey shown (the digital twin,
or a robot on the ROS 2 wire: :mod:`bimnav.app.services.robot_backends`), the mission runtime and its control loop. The
storey shown is the robot's: a mission that changes storeys takes the session with it."""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from bimnav.app.server.beacons import BeaconPanel
from bimnav.app.server.study import StudyMode
from bimnav.app.server.survey_panel import SurveyPanel
from bimnav.app.services.robot_backends import Drive, RobotBackend, TwinBackend
from bimnav.app.services.twin import Start, start_place, storey_of
from bimnav.errors import BimnavError, BusyError, NoRouteError
from bimnav.geometry import Pose2D
from bimnav.localization import LocalizedPose
from bimnav.navigation import Localization, MissionRuntime, MissionState, Mode, Site
from bimnav.navigation.mission import Goal
from bimnav.navigation.robot_interface import Robot
from bimnav.sim import SensorSpec

if TYPE_CHECKING:
    from bimnav.app.services.survey import SurveyRequest
    from bimnav.building import Building
    from bimnav.grid import RoomTrail
    from bimnav.sim import Simulator


RUNNING = frozenset({MissionState.MOVING, MissionState.PAUSED, MissionState.PLANNING, MissionState.CHANGING_STOREY})


class OperatorSession:
    """Everything the GUI drives, behind one lock; :meth:`start` runs the control loop in a thread.

    The robot comes from ``backend`` (:mod:`bimnav.app.services.robot_backends`): by default the simulated one (the
    digital twin of the building), or a robot on the ROS 2 wire behind the same runtime. It steers on
    its own estimate (``localization``, see :func:`bimnav.app.services.twin.digital_twin`); a simulated robot's
    truth is shown beside it (``simulator``; None for a real robot, which has no truth). A robot on a
    network that goes silent (:meth:`bimnav.app.services.robot_backends.RobotLink.silence`) pauses the mission, which
    the operator resumes with Move once its data flows again.

    Conditions on site change through ``site`` (:class:`bimnav.navigation.Site`), the study task
    through ``study`` (:class:`StudyMode`, the scenario's task), the UWB beacons heard and
    surveyed through ``beacons`` (:class:`BeaconPanel`, with the tag's range bias ``uwb_bias_m``
    and the mounting heights ``beacon_heights_m``, by default the scenario's equipment register).
    """

    drive: Drive  # of the storey shown

    def __init__(self, site: Site, *, start_room: str | None = None, seed: int = 0, speedup: float = 1.0,
                 localization: str | Localization = Localization.BRIDGE, uwb_bias_m: float = SensorSpec.uwb_bias_m,
                 beacon_heights_m: dict[str, float] | None = None, backend: RobotBackend | None = None,
                 lock: threading.RLock | None = None, records_mission: bool = True):
        building = site.building
        scenario = building.scenario
        self.site = site
        self.lock = lock or threading.RLock()  # a fleet's robots share one (:class:`bimnav.app.server.fleet.Fleet`)
        self.backend = backend or TwinBackend()
        self.speedup = 1.0 if self.backend.realtime else speedup
        self.silence: str | None = None  # why the robot counts as silent, while it does
        # called with the runtime after every control tick, in the loop (Foxglove live, recorders)
        self.watchers: list[Callable[[MissionRuntime], None]] = []
        # called when the operator gives the robot a new command (Move, Stop): a fleet's traffic forgets its hold
        self.commanded: list[Callable[[], None]] = []
        self.seed = seed
        self.localization = Localization.parse(localization)
        self.version = 0  # bumped whenever the plan or the site changes, so viewers refetch
        if beacon_heights_m is None and scenario is not None:
            beacon_heights_m = scenario.beacon_heights_m
        self.beacons = BeaconPanel(self, heights_m=beacon_heights_m or {}, bias_m=uwb_bias_m)
        self.study = StudyMode(self, scenario.study if scenario is not None else None)
        self.surveys = SurveyPanel(self)
        self._place(start_place(building, start_room))
        self.trail: deque[tuple[float, float]] = deque(maxlen=4000)
        self.loop_rate_hz = 0.0
        self.stops = 0  # Stop presses so far: a Move that waited for the lock across one of them is void
        # the mission that was running when the last process on this site state stopped (None: none was)
        # (a fleet's first robot alone keeps its mission in the site state, which holds one)
        self.records_mission = records_mission
        self.interrupted = self._interrupted_mission() if records_mission else None
        self._recorded: MissionState | None = None  # the state of the mission last written to the store
        self._thread: threading.Thread | None = None
        self._running = False
        site.subscribe(lambda change: self.bump())

    def _place(self, start: Start) -> None:
        """The robot, the grid and the runtime for the storey of ``start``; the robot in that room (or,
        in a model without rooms, on that storey's free floor)."""
        self.placed = start
        self.storey = storey_of(start)
        if getattr(self, "drive", None) is not None:
            self.drive.close()
        self.drive = self.backend.drive(self.site, start, seed=self.seed, localization=self.localization)
        self.grid = self.drive.runtime.grid

    @property
    def building(self) -> Building:
        return self.site.building

    @property
    def runtime(self) -> MissionRuntime:
        """The mission runtime of the storey shown."""
        return self.drive.runtime

    @property
    def robot(self) -> Robot:
        return self.drive.robot

    @property
    def simulator(self) -> Simulator | None:
        """The simulated robot's truth (None: a real robot, which has none)."""
        return self.drive.simulator

    @property
    def room_score(self) -> RoomTrail | None:
        """The hazard crossings and rooms visited so far (None: this robot keeps no such score)."""
        return self.drive.score

    def _follow_storey(self) -> None:
        """After a change of storeys in the mission: show (and score) the storey the robot is on now."""
        grid = self.runtime.grid
        if grid is self.grid:
            return
        self.grid, self.storey = grid, grid.storey or ""
        self.trail.clear()
        self.beacons.reset()
        self.bump()

    def switch_storey(self, storey: str) -> None:
        """Move the operator (and the simulated robot) to another storey: the robot starts in its
        first room. The robot does not take stairs; a real one would be carried."""
        with self.lock:
            target = self.building.storey(storey)
            rooms = list(self.building.spaces_on(target.id))
            if not rooms:
                raise BimnavError(f"storey {target.name} has no rooms to navigate")
            self.runtime.stop()
            self._place(rooms[0])
            self.trail.clear()
            self.beacons.reset()
            self.bump()

    # -- the mission ----------------------------------------------------------------------------------
    @property
    def moving(self) -> bool:
        """A mission is under way (moving, paused, planning or changing storeys)."""
        return self.runtime.state in RUNNING

    @property
    def busy(self) -> bool:
        """A mission or a survey is under way: another waits for it (:class:`BusyError`)."""
        return self.moving or self.surveys.running

    def start_survey(self, request: SurveyRequest) -> None:
        """Start a whole-floor survey from where the robot stands (:meth:`SurveyPanel.start`); raises
        :class:`BusyError` while a mission or a survey is under way."""
        self.surveys.start(request)

    def plan(self, goal: Goal, *, mode: str | Mode = Mode.SEMANTIC, via: Sequence[str] = ()) -> None:
        """Plan to ``goal`` (a room, or a point in basic mode) through ``via``, without moving.
        Raises :class:`NoRouteError` with the runtime's reason when no path reaches it."""
        with self.lock:  # an unknown goal or via room is an unknown room (404), not a failed mission
            path = self.runtime.plan(goal, mode=mode, via=tuple(via))
            self.bump()
            if path is None:
                raise NoRouteError(self.runtime.reason)

    def move(self, goal: Goal | None = None, *, mode: str | Mode | None = None) -> None:
        """Move along the plan, or to a new ``goal`` (while moving: turn to it at once); a mission
        paused by a silent robot goes on from where it was.

        Stop wins: a Move that arrives while a Stop is being handled, or that waits for the lock while
        one is, is refused rather than undoing the Stop it raced with."""
        stops = self.stops  # read before waiting for the lock: a Stop handled meanwhile voids this Move
        with self.lock:
            if self.stops != stops:
                raise BimnavError("the robot was stopped while this Move waited: press Move again to go")
            if self.silence is not None:
                raise BimnavError(f"{self.silence}: the mission waits until its data comes again")
            if self.surveys.running:
                raise BusyError("a survey is under way: Stop it first")
            for hook in self.commanded:
                hook()
            if goal is None and self.runtime.state == MissionState.PAUSED:
                self.runtime.resume("")
                self.bump()
                return
            self.runtime.move(goal, mode=mode)
            self.interrupted = None  # a new mission: the one cut short by a restart is history
            self.bump()
            self._record_mission()
            if self.runtime.state == MissionState.FAILED:
                raise NoRouteError(self.runtime.reason)

    def stop(self) -> None:
        """Stop now: the robot is told to halt and the mission ends CANCELED before this returns (the
        runtime would do so at its next tick; a viewer asking in between must not see it moving)."""
        with self.lock:
            self.stops += 1
            for hook in self.commanded:
                hook()
            self.surveys.stop()
            if self.runtime.cancel():
                self.bump()
            self._record_mission()

    def continue_handover(self) -> None:
        """The operator has carried the robot to the landing the mission asked for: drive on."""
        with self.lock:
            self.runtime.continue_handover()
            self.bump()

    # -- the mission in the site state: a restart says which one it cut short -------------------------
    def _interrupted_mission(self) -> dict | None:
        last = self.site.store.mission()
        if last is None or last["state"] not in ("RUNNING", "INTERRUPTED"):
            return None
        self.site.store.record_mission(last["goal"], last["mode"], "INTERRUPTED")
        return {"goal": last["goal"], "mode": last["mode"]}

    def _record_mission(self) -> None:
        """Write the mission's state to the store when it changes between running and ended (not each tick)."""
        state = self.runtime.state
        running = state in RUNNING
        if not self.records_mission or state == self._recorded or (not running and self._recorded is None):
            return
        self._recorded = state
        stored = "RUNNING" if running else state.value
        self.site.store.record_mission(self.goal_label(), self.runtime.mode.value, stored)

    def goal_label(self) -> str:
        """Where the mission goes: its room's label (a room driven to in the basic mode too), or the point."""
        route, asked = self.runtime.route, self.runtime.asked
        if route is not None and route.rooms:
            return self.building.space(route.rooms[-1]).label
        if asked is not None and isinstance(asked[0], str):
            return self.building.space(asked[0]).label
        path = self.runtime.path
        return "a point" if path is None else "({:.2f}, {:.2f})".format(*path.points[-1])

    # -- where the robot is ---------------------------------------------------------------------------
    def localize(self, x: float | None, y: float | None, yaw: float | None = None, *,
                 relocalize: bool = False) -> None:
        """The operator's word on the robot's pose (:meth:`set_pose`), or, with ``relocalize``,
        the order to search the whole storey for it (:meth:`relocalize`)."""
        if relocalize:
            self.relocalize()
        elif x is None or y is None:
            raise BimnavError("give x and y (and yaw if you know it), or relocalize: true")
        else:
            self.set_pose(x, y, yaw)

    def set_pose(self, x: float, y: float, yaw: float | None) -> None:
        """The operator says where the robot is (``yaw`` None: keep the estimate's heading)."""
        with self.lock:
            poses = self._estimator()
            cell = self.grid.frame.to_cell(x, y)
            if not self.grid.frame.contains(cell) or self.grid.occupied[cell] or self.grid.unknown[cell]:
                raise BimnavError(f"({x:.2f}, {y:.2f}) is not on the free floor of this storey: "
                                  "the robot cannot stand there")
            heading = poses.pose().yaw_rad if yaw is None else yaw
            poses.set_pose(Pose2D(x, y, heading))
            self.bump()

    def relocalize(self) -> None:
        with self.lock:
            self._estimator().relocalize()
            self.bump()

    def _estimator(self) -> LocalizedPose:
        if not isinstance(self.runtime.poses, LocalizedPose):
            raise BimnavError("the robot steers on the simulator's truth (--localization truth): there is no "
                              "estimate to set")
        return self.runtime.poses

    # -- the control loop -----------------------------------------------------------------------------
    def start(self) -> None:
        self._running = True
        self._thread = threading.Thread(target=self._loop, name="bimnav-control", daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2)
        with self.lock:
            self.drive.close()
            self.backend.close()

    def _loop(self) -> None:
        def rate(hz: float) -> None:
            self.loop_rate_hz = hz
        paced(self._tick, dt_s=self.runtime.dt_s, speedup=self.speedup, lock=self.lock,
              running=lambda: self._running, on_rate=rate)

    def _tick(self, dt_s: float) -> None:
        self._watch_link()
        if self.drive.link is not None and not self.drive.link.ready():
            return  # a robot that never spoke: its placeholder readings would be taken for the first ones
        changing = self.runtime.state == MissionState.CHANGING_STOREY
        self.runtime.tick()  # when no mission moves, it keeps sensing and commands nothing
        self.surveys.step()
        if changing:
            self.bump()  # the reason says which part of the change is going on
            self._follow_storey()
        if self._recorded is not None and not self.surveys.running:  # a survey's legs are kept as its progress
            self._record_mission()
        for watch in self.watchers:
            watch(self.runtime)
        self.beacons.listen(self.robot.uwb_ranges())
        if self.drive.link is not None:
            for pose in self.drive.link.after_tick(self.runtime):  # RViz's 2D Pose Estimate
                try:
                    self.set_pose(pose.x_m, pose.y_m, pose.yaw_rad)
                except BimnavError:  # off the free floor: refused, as the API refuses it
                    continue
        self.drive.advance(dt_s)
        pose = self.runtime.poses.pose()  # the trail the robot believes it drove, as a real one shows
        self.drive.observe(pose)
        if not self.trail or math.dist(self.trail[-1], pose.xy) > 0.05:
            self.trail.append(pose.xy)

    def _watch_link(self) -> None:
        """A robot that went silent: pause its mission (which sends it a stop and nothing after), and say why."""
        link = self.drive.link
        if link is None:
            return
        silence = link.silence()
        if silence is not None and self.runtime.state == MissionState.MOVING:
            self.runtime.pause(f"paused: {silence}")
            self.bump()
        elif silence is None and self.silence is not None and self.runtime.state == MissionState.PAUSED:
            self.runtime.explain("paused: the robot speaks again; Move to go on")
            self.bump()
        self.silence = silence

    def bump(self) -> None:
        self.version += 1


def paced(step: Callable[[float], None], *, dt_s: float, speedup: float, lock: threading.RLock,
          running: Callable[[], bool], on_rate: Callable[[float], None]) -> None:
    """Call ``step(dt_s)`` under ``lock`` every ``dt_s / speedup`` seconds while ``running()``; a step
    that overruns its period delays the next, never crowds them; ``on_rate`` gets the steps per second
    of each second."""
    next_tick = time.perf_counter()
    ticks, window_start = 0, time.perf_counter()
    while running():
        with lock:
            step(dt_s)
        ticks += 1
        now = time.perf_counter()
        if now - window_start >= 1.0:
            on_rate(ticks / (now - window_start))
            ticks, window_start = 0, now
        next_tick += dt_s / speedup
        delay = next_tick - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        else:
            next_tick = time.perf_counter()
