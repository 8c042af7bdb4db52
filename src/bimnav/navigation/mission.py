"""The mission runtime: plan, follow, react, report — one control tick at a time.

The runtime is made of parts, as Nav2's navigator is: the mission's state machine
(:mod:`bimnav.navigation.mission_state`: ``IDLE → PLANNING → MOVING → SUCCEEDED``, or ``FAILED`` with a
reason, or ``CANCELED`` by :meth:`MissionRuntime.stop` at the next control tick; ``PAUSED`` until
:meth:`MissionRuntime.resume`), the storey's parts built by a factory
(:mod:`bimnav.navigation.storey_context`: its grid, rooms, route planners, obstacle memory and the
observers of the drive), the driver of a route across storeys (:mod:`bimnav.navigation.storey_driver`:
at the end of each leg the mission is ``CHANGING_STOREY``, the reason saying what the robot does —
rides the lift, waits for the operator's :meth:`MissionRuntime.continue_handover` — then the robot is
put on the next storey and drives on), a path follower (:mod:`bimnav.navigation.following`) and the
recovery policy as a table of named conditions and actions (:mod:`bimnav.navigation.recovery`).
It steers on a :class:`PoseSource`; how a run compares with a simulator's truth is the
simulator's business (:class:`bimnav.sim.TrialScore`).
"""

from __future__ import annotations

import time
from collections.abc import Callable

from bimnav.errors import BimnavError, NoRouteError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid
from bimnav.navigation.cascade import MetricPath, PlanningGrid
from bimnav.navigation.config import MissionConfig
from bimnav.navigation.controller import ControllerConfig
from bimnav.navigation.deviation_finder import DeviationConfig
from bimnav.navigation.deviation_record import DOOR_KINDS
from bimnav.navigation.element_finder import ElementFinderConfig
from bimnav.navigation.following import PathFollower, ProgressChecker, Steering
from bimnav.navigation.mission_records import Goal, MissionReport, TickRecord
from bimnav.navigation.mission_state import TERMINAL, MissionState, MissionStateMachine
from bimnav.navigation.observers import DriveObserver
from bimnav.navigation.recovery_behaviours import ACTIONS, CONDITIONS, RecoveryMemory
from bimnav.navigation.robot_interface import PoseSource, Robot, pose_uncertainty
from bimnav.navigation.route_planners import Mode, PlanRequest, RoutePlanner, as_mode
from bimnav.navigation.site import Site, SiteChange
from bimnav.navigation.storey_context import OnStorey, StoreyContext, StoreyContextFactory
from bimnav.navigation.storey_driver import StoreyChangeDriver
from bimnav.navigation.storeys import StoreySwitch
from bimnav.semantic import RoomRoute

__all__ = ["TERMINAL", "Goal", "MissionReport", "MissionRuntime", "MissionState", "TickRecord"]

class MissionRuntime(OnStorey):
    """Drives one robot on the ``site``'s building, one storey at a time: on another storey by way of
    ``storeys`` (None: a route that changes storeys is refused)."""

    def __init__(self, site: Site, grid: OccupancyGrid, robot: Robot, pose_source: PoseSource, *,
                 config: MissionConfig = MissionConfig(), clock_offset_s: float = 0.0,
                 planners: dict[Mode, RoutePlanner] | None = None, elements: ElementFinderConfig | None = None,
                 storeys: StoreySwitch | None = None, deviations: DeviationConfig | None = None):
        self.site, self.building, self.robot = site, site.building, robot
        self.config = config
        self.controller_config = config.controller or ControllerConfig.for_robot(site.robot)
        self.clock_offset_s = clock_offset_s
        self._factory = StoreyContextFactory(site, config, planners=planners, elements=elements,
                                             deviations=deviations)
        self._storey: StoreyContext = self._factory(grid, pose_source)
        self._unsubscribe = site.subscribe(self._site_changed)
        self.machine = MissionStateMachine()
        self.storey_change = StoreyChangeDriver(self.building, config.storey_change, storeys, grid.storey or "")
        self.memory = RecoveryMemory(ProgressChecker(config.progress_radius_m))
        self.route: RoomRoute | None = None
        self._path: MetricPath | None = None
        self.mode = Mode.SEMANTIC
        self.replans = 0
        self.last_scan: LaserScan | None = None
        self._follower: PathFollower | None = None
        self._stop_requested = False
        self._goal_xy: tuple[float, float] | None = None
        self.asked: tuple | None = None  # what plan() was asked for (goal, mode, via), to plan again once relocalized
        self._attached: list[DriveObserver] = []
        self._started_wall = time.perf_counter()

    # -- the state ------------------------------------------------------------------------------------
    @property
    def state(self) -> MissionState:
        return self.machine.state

    @property
    def reason(self) -> str:
        return self.machine.reason

    # -- commands -------------------------------------------------------------------------------------
    def plan(self, goal: Goal, *, mode: str | Mode = Mode.SEMANTIC, via: tuple[str, ...] = ()) -> MetricPath | None:
        """Plan to a room (GlobalId, Name or LongName) or a point without moving, through the rooms
        ``via`` in order (semantic mode); the plan waits for :meth:`move`. Returns the path, or None
        with the mission FAILED and the reason set. Raises :class:`NoRouteError` for the semantic mode on
        a storey without rooms, where only the basic mode drives."""
        mode = as_mode(mode)
        if mode == Mode.SEMANTIC and not self.rooms.spaces:
            raise NoRouteError("the semantic mode plans through rooms, and this storey has none (no "
                               "IfcSpace, and none could be derived from its walls and doors): drive in the basic "
                               "mode, to a point on the map")
        if isinstance(goal, str):  # an unknown room is the caller's mistake, not a failed mission
            target = self.building.space(goal)
            goal_room, goal_xy = target.id, target.interior_point
        else:
            goal_room, goal_xy = None, (float(goal[0]), float(goal[1]))
        via_ids = tuple(self.building.space(v).id for v in via)
        if self.state == MissionState.CHANGING_STOREY:
            raise BimnavError(f"the robot is changing storeys ({self.reason}): give it a new goal once it is "
                              "on the next storey, or Stop")
        moving = self.state == MissionState.MOVING
        self.mode = mode
        self.machine.plan()
        request = PlanRequest(self.poses.pose(), goal_room, goal_xy, via_ids, self.now_s(), self.planning)
        try:
            plan = self._storey.planners[mode].plan(request)
        except BimnavError as exc:  # no route, no path, a point off the map: the mission fails, saying so
            self.fail(str(exc))
            return None
        refusal = self.storey_change.refusal(plan)
        if refusal is not None:
            self.fail(refusal)
            return None
        self.route = plan.route
        self.storey_change.drive(plan.legs)
        self._goal_xy, self.asked = goal_xy, (goal, mode, via)
        self.path = plan.path
        if moving:  # a new goal while moving: go there instead, without stopping first
            self.start_following(plan.path)
        else:
            self.machine.planned()
        return plan.path

    def move(self, goal: Goal | None = None, *, mode: str | Mode | None = None) -> None:
        """Start moving: to ``goal`` (planning first), or along the plan made by :meth:`plan`.
        Called while moving with a new goal, the robot turns to it at once."""
        self._new_mission()
        if goal is not None:
            if self.plan(goal, mode=mode or self.mode) is None:
                return
        if self.state != MissionState.MOVING:
            if self.path is None:
                raise BimnavError("nothing to move along: plan a route first")
            self.start_following(self.path)

    def follow(self, path: MetricPath) -> None:
        """Drive along a given path (a survey pattern, say) rather than a planned route."""
        self._new_mission()
        self.route = None
        self.storey_change.drive(())
        self.mode = Mode.BASIC
        self._goal_xy = tuple(path.points[-1])
        self.asked = None
        self.start_following(path)

    def stop(self) -> None:
        """Stop: the robot is told to halt at the next control tick, and the mission ends CANCELED."""
        self._stop_requested = True

    def cancel(self) -> bool:
        """Stop now: a mission going on (moving, paused, changing storeys) ends CANCELED before this
        returns, the robot told to halt; True if one did. Otherwise as :meth:`stop`."""
        self.stop()
        if self.state not in (MissionState.MOVING, MissionState.PAUSED, MissionState.CHANGING_STOREY):
            return False
        self.robot.stop()
        self.machine.cancel("stopped by the operator")
        return True

    def pause(self, reason: str | None = None) -> None:
        """Hold a moving robot until :meth:`resume` (``reason``: why, for the operator)."""
        if self.state == MissionState.MOVING:
            self.machine.pause(reason)
            self.robot.stop()

    def resume(self, reason: str | None = None) -> None:
        if self.state == MissionState.PAUSED:
            self.machine.resume(reason)
            self.memory.progress.reset()  # a pause is not being stuck

    def explain(self, reason: str) -> None:
        """Say why the mission is as it is, for the operator (a paused robot that speaks again)."""
        self.machine.explain(reason)

    def continue_handover(self) -> None:
        """The operator has carried the robot to the landing on the next storey: drive on from there."""
        if not self.awaiting_operator:
            raise BimnavError("no hand-over is waiting for the operator: nothing to continue")
        self.storey_change.continue_handover()

    @property
    def awaiting_operator(self) -> bool:
        """Whether the mission waits for the operator to carry the robot and say Continue."""
        return self.state == MissionState.CHANGING_STOREY and self.storey_change.awaiting_operator

    def attach(self, observer: DriveObserver) -> Callable[[], None]:
        """Feed ``observer`` each tick's pose and new sweep, after the storey's own observers, on
        every storey from now on; returns the function that detaches it."""
        self._attached.append(observer)

        def detach() -> None:  # by identity: observers need not compare
            self._attached[:] = [o for o in self._attached if o is not observer]

        return detach

    def forget_coverage(self) -> None:
        """Count the floor seen on this storey from now on only."""
        self.coverage.seen[:] = False

    def close(self) -> None:
        """Stop listening to the site (a runtime replaced by another, on another storey say)."""
        self._unsubscribe()

    # -- the control loop -----------------------------------------------------------------------------
    @property
    def dt_s(self) -> float:
        return 1.0 / self.config.control_rate_hz

    def now_s(self) -> float:
        return self.clock_offset_s + self.robot.time_s

    def tick(self) -> None:
        """One control period: sense and feed the observers; then, moving, the recovery table in its
        order; then steer."""
        tick = self._sense()
        if self._stop_requested and self.state not in TERMINAL:
            self.robot.stop()
            self.machine.cancel("stopped by the operator")
            return
        if self.state == MissionState.CHANGING_STOREY:
            self._changing_storey(tick)
            return
        if self.state != MissionState.MOVING:
            return
        stand = False
        for row in self.config.recovery.rows:
            if not CONDITIONS[row.condition](self, row, tick):
                continue
            ACTIONS[row.action](self, row, tick)
            if row.then == "end_tick" or self.state != MissionState.MOVING:
                return
            stand = stand or row.then == "stand"
        steering = self.steering(tick)
        self.robot.send_velocity(*((0.0, 0.0) if stand else (steering.v_mps, steering.w_radps)))

    def run(self, *, max_time_s: float = 900.0, on_tick: Callable[[MissionRuntime], None] | None = None,
            realtime: bool = False) -> MissionReport:
        """Tick until the mission ends (or ``max_time_s`` of robot time passes: FAILED)."""
        started = self.robot.time_s
        wall_start = self._started_wall = time.perf_counter()
        while self.state not in TERMINAL:
            self.tick()
            if on_tick is not None:
                on_tick(self)
            if self.state in TERMINAL:
                break
            if self.robot.time_s - started > max_time_s:
                self.fail(f"not there after {max_time_s:.0f} s")
                break
            self.robot.advance(self.dt_s)
            if realtime:
                ahead = (self.robot.time_s - started) - (time.perf_counter() - wall_start)
                if ahead > 0:
                    time.sleep(ahead)
        return self.report()

    # -- what it knows ------------------------------------------------------------------------------
    @property
    def path(self) -> MetricPath | None:
        """The metric path being followed (or planned)."""
        return self._path

    @path.setter
    def path(self, path: MetricPath) -> None:
        self._path = path
        self.poses.set_path(path.points)  # a localizer may look ahead along it

    @property
    def follower(self) -> PathFollower:
        """The path follower of the mission that is MOVING (the recoveries run only then)."""
        if self._follower is None:
            raise BimnavError("no path is being followed")
        return self._follower

    def progress(self) -> dict:
        """Where the robot is and what comes next, for the operator."""
        pose = self.poses.pose()
        room = self.room_at(pose.x_m, pose.y_m)
        next_door = None
        if self.route is not None and room is not None and room.id in self.route.rooms:
            i = self.route.rooms.index(room.id)
            next_door = self.route.door_labels[i] if i < len(self.route.doors) else None
        remaining = self._follower.remaining_m if self._follower is not None else 0.0
        return {"state": self.state.value, "reason": self.reason, "room": room.label if room else None,
                "next_door": next_door, "remaining_m": round(remaining, 2), "storey": self.grid.storey,
                "awaiting_operator": self.awaiting_operator}

    def report(self) -> MissionReport:
        driver = self.storey_change
        return MissionReport(self.state, self.reason, self.robot.time_s, time.perf_counter() - self._started_wall,
                             driver.explored_before_m2 + self.coverage.explored_m2, self.replans,
                             tuple(driver.storeys), tuple(driver.connectors))

    def settle_findings(self) -> None:
        """Bring what the observers found up to the last scan (the newly seen elements and deviations
        are looked at every few scans while the robot goes): at the end of a survey, before its
        findings are read."""
        for observer in self._observers():
            observer.settle(self.now_s())

    def planning_around_obstacles(self, pose: Pose2D, scan: LaserScan | None = None, *,
                                  within_m: float | None = None) -> PlanningGrid:
        """The planning grid with what the lidar shows that the BIM lacks (boxes, people) within
        ``within_m`` (default ``obstacle_memory_m``) of ``pose``, remembered from now on, as obstacles;
        a wall seen as far off as the estimate is uncertain (at most ``pose_std``) is the wall."""
        scan = scan or self.robot.scan()
        if scan is not None:
            at_most = self.config.pose_std
            position_std_m, yaw_std_rad = pose_uncertainty(self.poses, at_most)
            self.obstacles.remember(pose, scan, within_m=self.config.obstacle_memory_m if within_m is None
                                    else within_m, position_std_m=min(position_std_m, at_most[0]),
                                    yaw_std_rad=min(yaw_std_rad, at_most[1]))
        return self.obstacles.planning(keepout=self.mode == Mode.SEMANTIC)

    def leg_goal_xy(self) -> tuple[float, float] | None:
        """Where the path being followed ends: the landing of the stair, ramp or lift that ends this
        storey's leg, or the goal."""
        return self.storey_change.leg_goal_xy(self._goal_xy)

    # -- the pipeline's steps -----------------------------------------------------------------------
    def steering(self, tick: TickRecord) -> Steering:
        """What the follower commands this tick (worked out once per tick)."""
        if tick.steering is None:
            tick.steering = self.follower.steer(tick.pose, self.robot.obstacle_view(), self.last_scan)
        return tick.steering

    def start_following(self, path: MetricPath) -> None:
        """Follow ``path``: a new mission's, or a detour of the one going on (which keeps its count of
        replans: a way that stays blocked ends the mission)."""
        self.path = path
        self._follower = PathFollower(path, self.grid, self.controller_config)
        if self.state != MissionState.MOVING:
            self.machine.start()
        self.memory.reset_motion()

    def fail(self, reason: str) -> None:
        """End the mission FAILED, saying why; the robot is told to halt."""
        self.robot.stop()
        self.machine.fail(reason)

    def _observers(self) -> list[DriveObserver]:
        return self._storey.observers + self._attached

    def _sense(self) -> TickRecord:
        self.poses.update(self.robot)
        pose = self.poses.pose()
        scan = self.robot.scan()
        if scan is not None and (self.last_scan is None or scan.time_s > self.last_scan.time_s):
            self.last_scan = scan
        else:
            scan = None
        for observer in self._observers():
            observer.observe(pose, scan, self.now_s())
        return TickRecord(self.robot.time_s, pose, scan)

    def _changing_storey(self, tick: TickRecord) -> None:
        """Stand while the change's phases pass (robot time), then go on on the next storey."""
        self.robot.send_velocity(0.0, 0.0)
        driver = self.storey_change
        step = driver.advance(tick.time_s)
        if step == "next_phase":
            self.machine.explain(driver.phase)
        if step != "done":
            return
        change = driver.change_ahead
        assert change is not None
        name = change.to_storey_name or change.to_storey
        try:
            grid, pose, poses = driver.put_robot(self.site, self.poses.pose().yaw_rad)
        except BimnavError as exc:
            self.fail(f"could not put the robot on {name} at {change.label}: {exc}")
            return
        driver.landed(self.coverage.explored_m2)
        self._storey = self._factory(grid, poses)
        self.last_scan = None
        self.machine.explain("")
        try:
            path = driver.leg_path(self.planning, pose)
        except BimnavError as exc:
            self.fail(f"on {name}, from {change.label}: {exc}")
            return
        self.start_following(path)

    def _site_changed(self, change: SiteChange) -> None:
        door_deviation = change.kind == "deviation" and (change.ref or "").split(":")[0] in DOOR_KINDS
        if change.kind in ("door", "element") or door_deviation:  # the grid's cells were filled or freed: the costs follow
            self._storey.planning = self._factory.planning_grid(self.grid)

    def _new_mission(self) -> None:
        """What one mission counted or was waiting for does not carry over to the next."""
        self._stop_requested = False
        self.replans = 0  # it may plan round what blocks it again
        self.memory.lost_since_s = None
        self.storey_change.new_mission(self.grid.storey or "")
