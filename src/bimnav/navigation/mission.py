"""The mission runtime: plan, follow, react, report — one control tick at a time.

A mission goes ``IDLE → PLANNING → MOVING → SUCCEEDED``, or ends ``FAILED`` (with a reason)
or ``CANCELED`` (by :meth:`MissionRuntime.stop`, which takes effect at the next control tick);
``PAUSED`` holds the robot until :meth:`resume`. A route across storeys is driven in legs, one per
storey (:mod:`bimnav.navigation.storeys`): at the end of each the mission is ``CHANGING_STOREY`` (the
reason says what the robot does: rides the lift, waits for the operator's :meth:`continue_handover`),
then the runtime takes the new storey's grid, has the robot put there (a :class:`StoreySwitch`) with its
localization started at the connection's landing, and drives on. The runtime is made of parts: route planners
(:mod:`bimnav.navigation.route_planners`), a path follower (:mod:`bimnav.navigation.following`), the
recovery policy as a table (:mod:`bimnav.navigation.recovery`), coverage bookkeeping
(:mod:`bimnav.navigation.coverage`) and the obstacle memory (:mod:`bimnav.navigation.obstacles`).
It steers on a :class:`PoseSource`; how a run compares with a simulator's truth is the
simulator's business (:class:`bimnav.sim.TrialScore`).
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bimnav.errors import BimnavError, GridError, NoPathError, NoRouteError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, RoomIndex
from bimnav.navigation.cascade import MetricPath, PlanningGrid
from bimnav.navigation.config import MissionConfig
from bimnav.navigation.controller import ControllerConfig
from bimnav.navigation.coverage import Coverage
from bimnav.navigation.deviation import DOOR_KINDS
from bimnav.navigation.deviation_finder import DeviationConfig, DeviationFinder
from bimnav.navigation.element_finder import ElementFinder, FindingsConfig
from bimnav.navigation.following import PathFollower, ProgressChecker, Steering
from bimnav.navigation.obstacles import ObstacleMemory, detour
from bimnav.navigation.recovery import Recovery, Timer
from bimnav.navigation.robot import PoseSource, Robot
from bimnav.navigation.route_planners import Mode, PlanRequest, RoutePlanner, as_mode, leg_path, planners_for
from bimnav.navigation.site import Site, SiteChange
from bimnav.navigation.storeys import Leg, Phase, StoreySwitch, landing_pose, phases
from bimnav.semantic import RoomRoute, StoreyChange


class MissionState(enum.StrEnum):
    IDLE = "IDLE"
    PLANNING = "PLANNING"
    MOVING = "MOVING"
    CHANGING_STOREY = "CHANGING_STOREY"  # at a stair, ramp or lift, or waiting to be carried
    PAUSED = "PAUSED"
    SUCCEEDED = "SUCCEEDED"
    FAILED = "FAILED"
    CANCELED = "CANCELED"


TERMINAL = {MissionState.SUCCEEDED, MissionState.FAILED, MissionState.CANCELED}
Goal = str | tuple[float, float]


@dataclass(frozen=True)
class MissionReport:
    """What the runtime knows of how a mission went (its own view: no truth in it)."""

    outcome: MissionState
    reason: str
    sim_time_s: float
    wall_time_s: float
    explored_area_m2: float
    replans: int
    storeys: tuple[str, ...] = ()  # the storeys driven on, in order (GlobalIds)
    connectors: tuple[str, ...] = ()  # the stairs, ramps and lifts taken between them (ids), ``handover:`` if carried


@dataclass
class TickRecord:
    """What one control period knows, filled in as the pipeline needs it."""

    time_s: float  # the robot's clock
    pose: Pose2D
    scan: LaserScan | None  # a sweep new this period, or None
    steering: Steering | None = None


class MissionRuntime:
    """Drives one robot on the ``site``'s building, one storey at a time: on another storey by way of
    ``storeys`` (None: a route that changes storeys is refused)."""

    def __init__(self, site: Site, grid: OccupancyGrid, robot: Robot, pose_source: PoseSource, *,
                 config: MissionConfig = MissionConfig(), clock_offset_s: float = 0.0,
                 planners: dict[Mode, RoutePlanner] | None = None, elements: FindingsConfig | None = None,
                 storeys: StoreySwitch | None = None, deviations: DeviationConfig | None = None):
        self.site, self.building, self.robot = site, site.building, robot
        self.config = config
        self.controller_config = config.controller or ControllerConfig.for_robot(site.robot)
        self.clock_offset_s = clock_offset_s
        if deviations is not None and elements is None:
            elements = FindingsConfig()  # partitions and blocked doors are read from the newly seen elements
        self._given_planners, self._elements_config, self._switch = planners, elements, storeys
        self._deviations_config = deviations
        self._enter(grid, pose_source)
        self._unsubscribe = site.subscribe(self._site_changed)
        self.state = MissionState.IDLE
        self.reason = ""
        self.route: RoomRoute | None = None
        self._path: MetricPath | None = None
        self.mode = Mode.SEMANTIC
        self.replans = 0
        self.last_scan: LaserScan | None = None
        self._follower: PathFollower | None = None
        self._stop_requested = False
        self._goal_xy: tuple[float, float] | None = None
        self._goal: tuple | None = None  # what plan() was asked for, to plan again once relocalized
        self._lost_since: float | None = None
        self._blocked = Timer()
        self._progress = ProgressChecker(config.progress_radius_m)
        self._started_wall = time.perf_counter()
        self._legs: tuple[Leg, ...] = ()  # the legs of a route across storeys, and the one being driven
        self._leg = 0
        self._phases: list[Phase] = []  # what is left of the change of storeys going on
        self._phase_since_s = 0.0
        self._continued = False
        self._storeys: list[str] = [grid.storey or ""]
        self._connectors: list[str] = []
        self._explored_before_m2 = 0.0  # on the storeys left behind

    def _enter(self, grid: OccupancyGrid, pose_source: PoseSource) -> None:
        """What the runtime keeps of one storey: its grid, rooms, planners, coverage, obstacles."""
        site, config = self.site, self.config
        self.grid, self.poses = grid, pose_source
        self.rooms = RoomIndex(grid.frame, [s for s in self.building.spaces if s.storey == grid.storey])
        self.planners = self._given_planners or planners_for(site, self.rooms)
        self.coverage = Coverage(grid, self.rooms, site, scanned_share=config.room_scanned_share)
        self.obstacles = ObstacleMemory(grid, margin_m=config.obstacle_margin_m,
                                        radius_m=site.robot.inscribed_radius_m)
        # with ``elements``: what the lidar keeps seeing where the BIM has free floor becomes site state
        self.elements = None if self._elements_config is None else \
            ElementFinder(site, grid, config=self._elements_config)
        # with ``deviations``: where what the lidar sees contradicts the model (walls, partitions, doors)
        self.deviations = None if self._deviations_config is None else \
            DeviationFinder(site, grid, config=self._deviations_config)
        self.planning = self._planning_grid()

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
        self.mode, self.state, self.reason = mode, MissionState.PLANNING, ""
        request = PlanRequest(self.poses.pose(), goal_room, goal_xy, via_ids, self.now_s(), self.planning)
        try:
            plan = self.planners[mode].plan(request)
        except BimnavError as exc:  # no route, no path, a point off the map: the mission fails, saying so
            self._fail(str(exc))
            return None
        if plan.legs and self._switch is None:
            change = plan.legs[0].change
            assert change is not None and plan.route is not None
            how = "an operator's hand-over" if change.kind == "handover" else f"the {change.kind}"
            self._fail(f"the route to {plan.route.room_labels[-1]} goes from {change.from_storey_name} to "
                       f"{change.to_storey_name} by {how} {change.label}, and this robot drives one storey: "
                       f"send it to {plan.route.room_labels[change.step]} and change storeys there")
            return None
        self.route = plan.route
        self._legs, self._leg = plan.legs, 0
        self._goal_xy, self._goal = goal_xy, (goal, mode, via)
        self.path = plan.path
        if moving:  # a new goal while moving: go there instead, without stopping first
            self._start_following(plan.path)
        else:
            self.state = MissionState.IDLE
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
            self._start_following(self.path)

    def follow(self, path: MetricPath) -> None:
        """Drive along a given path (a survey pattern, say) rather than a planned route."""
        self._new_mission()
        self.route = None
        self._legs = ()
        self.mode = Mode.BASIC
        self._goal_xy = tuple(path.points[-1])
        self._goal = None
        self._start_following(path)

    def stop(self) -> None:
        """Stop: the robot is told to halt at the next control tick, and the mission ends CANCELED."""
        self._stop_requested = True

    def pause(self) -> None:
        if self.state == MissionState.MOVING:
            self.state = MissionState.PAUSED
            self.robot.stop()

    def resume(self) -> None:
        if self.state == MissionState.PAUSED:
            self.state = MissionState.MOVING
            self._progress.reset()  # a pause is not being stuck

    def continue_handover(self) -> None:
        """The operator has carried the robot to the landing on the next storey: drive on from there."""
        if not self.awaiting_operator:
            raise BimnavError("no hand-over is waiting for the operator: nothing to continue")
        self._continued = True

    @property
    def awaiting_operator(self) -> bool:
        """Whether the mission waits for the operator to carry the robot and say Continue."""
        return (self.state == MissionState.CHANGING_STOREY and bool(self._phases)
                and self._phases[0].duration_s is None)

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
        """One control period: sense and bookkeep; then, moving, the recovery table in its order;
        then steer."""
        tick = self._sense()
        if self._stop_requested and self.state not in TERMINAL:
            self.robot.stop()
            self.state, self.reason = MissionState.CANCELED, "stopped by the operator"
            return
        if self.state == MissionState.CHANGING_STOREY:
            self._changing_storey(tick)
            return
        if self.state != MissionState.MOVING:
            return
        stand = False
        for row in self.config.recovery.rows:
            if not self._holds(row, tick):
                continue
            self._act(row, tick)
            if row.then == "end_tick" or self.state != MissionState.MOVING:
                return
            stand = stand or row.then == "stand"
        steering = self._steering(tick)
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
                self._fail(f"not there after {max_time_s:.0f} s")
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

    def room_at(self, x: float, y: float):
        return self.rooms.room_at(x, y)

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
        return MissionReport(self.state, self.reason, self.robot.time_s, time.perf_counter() - self._started_wall,
                             self._explored_before_m2 + self.coverage.explored_m2, self.replans,
                             tuple(self._storeys), tuple(self._connectors))

    def settle_findings(self) -> None:
        """Bring the site's newly seen elements and deviations up to the last scan (they are looked at
        every few scans while the robot goes): at the end of a survey, before its findings are read."""
        if self.elements is not None:
            self.elements.update(self.now_s())
        if self.deviations is not None:
            self.deviations.update(self.now_s())

    def planning_around_obstacles(self, pose: Pose2D, scan: LaserScan | None = None, *,
                                  within_m: float | None = None) -> PlanningGrid:
        """The planning grid with what the lidar shows that the BIM lacks (boxes, people) within
        ``within_m`` (default ``obstacle_memory_m``) of ``pose``, remembered from now on, as obstacles."""
        scan = scan or self.robot.scan()
        if scan is not None:
            self.obstacles.remember(pose, scan, within_m=self.config.obstacle_memory_m if within_m is None
                                    else within_m)
        return self.obstacles.planning(keepout=self.mode == Mode.SEMANTIC)

    # -- the pipeline's steps -----------------------------------------------------------------------
    def _sense(self) -> TickRecord:
        self.poses.update(self.robot)
        pose = self.poses.pose()
        scan = self.robot.scan()
        if scan is not None and (self.last_scan is None or scan.time_s > self.last_scan.time_s):
            self.last_scan = scan
            self.coverage.observe(pose, scan, self.now_s())
            if self.elements is not None:
                self.elements.observe(pose, scan, self.now_s())
            if self.deviations is not None:
                self.deviations.observe(pose, scan, self.now_s())
        else:
            scan = None
        return TickRecord(self.robot.time_s, pose, scan)

    def _steering(self, tick: TickRecord) -> Steering:
        if tick.steering is None:
            tick.steering = self._following.steer(tick.pose, self.robot.obstacle_view(), self.last_scan)
        return tick.steering

    def _holds(self, row: Recovery, tick: TickRecord) -> bool:
        """Whether the row's condition holds now (and has held ``after_s``)."""
        if row.condition == "lost":
            return self.poses.lost
        if row.condition == "found_again":
            return self._lost_since is not None
        if row.condition == "arrived":
            return self._following.arrived(tick.pose)
        if row.condition == "blocked":
            held = self._blocked.held_s(self._steering(tick).blocked, tick.time_s)
            return self._blocked.since_s is not None and held >= row.after_s
        stalled = self._progress.stalled_s(tick.pose, tick.time_s)  # no_progress
        return stalled is not None and stalled >= row.after_s

    def _act(self, row: Recovery, tick: TickRecord) -> None:
        if row.action == "spin":
            self._spin(row, tick)
        elif row.action == "replan":
            self._found_again(tick)
        elif row.action == "succeed":
            self.robot.stop()
            change = self._change_ahead
            if change is None:
                self.state = MissionState.SUCCEEDED
            else:  # at the landing: take the stair, ramp or lift
                self._phases = list(phases(change, self.building, self.config.storey_change))
                self._phase_since_s, self._continued = tick.time_s, False
                self.state, self.reason = MissionState.CHANGING_STOREY, self._phases[0].what
        else:  # detour
            self._progress.reset()
            self._blocked.reset()
            if self.replans >= self.config.recovery.max_detours:
                self._fail("the way stays blocked by an obstacle that is not in the BIM")
                return
            self.replans += 1
            self._rejoin(tick, "blocked by an obstacle that is not in the BIM, and no way around it")

    # -- changing storeys -------------------------------------------------------------------------
    def _changing_storey(self, tick: TickRecord) -> None:
        """Stand while the change's phases pass (robot time), then go on on the next storey."""
        self.robot.send_velocity(0.0, 0.0)
        phase = self._phases[0]
        done = self._continued if phase.duration_s is None else tick.time_s - self._phase_since_s >= phase.duration_s
        if not done:
            return
        self._phases.pop(0)
        self._phase_since_s = tick.time_s
        if self._phases:
            self.reason = self._phases[0].what
            return
        change = self._change_ahead
        assert change is not None and self._switch is not None
        name = change.to_storey_name or change.to_storey
        try:
            grid = self.site.grid(change.to_storey)
            pose = landing_pose(grid, change.end_xy, self.site.robot, self.poses.pose().yaw_rad)
            poses = self._switch(grid, pose)
        except BimnavError as exc:
            self._fail(f"could not put the robot on {name} at {change.label}: {exc}")
            return
        self._explored_before_m2 += self.coverage.explored_m2
        self._enter(grid, poses)
        self.last_scan = None
        self._storeys.append(change.to_storey)
        self._connectors.append(change.connector if change.kind != "handover" else f"handover:{change.connector}")
        self._leg += 1
        self.reason = ""
        try:
            path = leg_path(self._legs[self._leg], self.building, self.planning, pose)
        except BimnavError as exc:
            self._fail(f"on {name}, from {change.label}: {exc}")
            return
        self._start_following(path)

    # -- recoveries ---------------------------------------------------------------------------------
    def _spin(self, row: Recovery, tick: TickRecord) -> None:
        """The localizer has lost the robot: stay put but turn, so the global search gets new views."""
        if self._lost_since is None:
            self._lost_since = tick.time_s
            self.reason = "localization lost: turning on the spot to find where it is"
        if row.give_up_s is not None and tick.time_s - self._lost_since > row.give_up_s:
            self._lost_since = None
            self._fail(f"localization lost for {row.give_up_s:.0f} s: set the robot's pose, or relocalize")
            return
        scan = self.last_scan
        clear = scan is not None and not np.any(scan.ranges_m < self.config.lost_clearance_m)
        self.robot.send_velocity(0.0, self.config.lost_spin_radps if clear else 0.0)

    def _found_again(self, tick: TickRecord) -> None:
        """Localized again, perhaps far from where the robot last thought it was: plan again from
        here to what the mission was asked for, or rejoin the path it was given."""
        self._lost_since = None
        self.reason = ""
        self._progress.reset()
        if self._goal is not None:
            goal, mode, via = self._goal
            self.plan(goal, mode=mode, via=via)
            return
        self._rejoin(tick, "localized again, but no way back to the path from here")

    def _rejoin(self, tick: TickRecord, failure: str) -> None:
        """Follow the rest of the path from where the robot is, round what the lidar shows (see
        :func:`bimnav.navigation.obstacles.detour`); if there is no way, the mission fails with
        ``failure`` and why."""
        pose = tick.pose
        planning = self.planning_around_obstacles(pose, tick.scan)
        try:
            start = planning.free_cell_near(pose.x_m, pose.y_m, "the robot")
            cells = detour(planning, self._following.path.cells[self._following.progress_index:], start,
                           self._leg_goal_xy() or tuple(self._following.path.points[-1]))
        except (GridError, NoPathError) as exc:
            self._fail(f"{failure}: {exc}")
            return
        self._start_following(MetricPath(cells, self.grid.frame.to_world(cells), 0.0, 0))

    @property
    def _change_ahead(self) -> StoreyChange | None:
        """The change of storeys that ends the leg being driven (None: the leg ends at the goal)."""
        return self._legs[self._leg].change if self._leg < len(self._legs) else None

    def _leg_goal_xy(self) -> tuple[float, float] | None:
        """Where the path being followed ends: the landing of the stair, ramp or lift that ends this
        storey's leg, or the goal."""
        change = self._change_ahead
        return change.start_xy if change is not None else self._goal_xy

    # -- internals ---------------------------------------------------------------------------------------
    @property
    def _following(self) -> PathFollower:
        """The path follower of the mission that is MOVING (the recoveries run only then)."""
        if self._follower is None:
            raise BimnavError("no path is being followed")
        return self._follower

    def _planning_grid(self) -> PlanningGrid:
        return PlanningGrid.from_grid(self.grid, radius_m=self.site.robot.inscribed_radius_m)

    def _site_changed(self, change: SiteChange) -> None:
        door_deviation = change.kind == "deviation" and (change.ref or "").split(":")[0] in DOOR_KINDS
        if change.kind in ("door", "element") or door_deviation:  # the grid's cells were filled or freed: the costs follow
            self.planning = self._planning_grid()

    def _new_mission(self) -> None:
        """What one mission counted or was waiting for does not carry over to the next."""
        self._stop_requested = False
        self.replans = 0  # it may plan round what blocks it again
        self._lost_since = None
        self._phases = []
        self._storeys, self._connectors = [self.grid.storey or ""], []

    def _start_following(self, path: MetricPath) -> None:
        """Follow ``path``: a new mission's, or a detour of the one going on (which keeps its count of
        replans: a way that stays blocked ends the mission)."""
        self.path = path
        self._follower = PathFollower(path, self.grid, self.controller_config)
        self.state = MissionState.MOVING
        self._blocked.reset()
        self._progress.reset()

    def _fail(self, reason: str) -> None:
        self.robot.stop()
        self.state = MissionState.FAILED
        self.reason = reason
