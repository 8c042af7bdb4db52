"""The mission runtime: plan, follow, react, report — one control tick at a time.

A mission goes ``IDLE → PLANNING → MOVING → SUCCEEDED``, or ends ``FAILED`` (with a reason)
or ``CANCELED`` (by :meth:`MissionRuntime.stop`, which takes effect at the next control tick);
``PAUSED`` holds the robot until :meth:`resume`. The runtime steers on a :class:`PoseSource`
and never on the simulator's truth, which it only uses, when given, to score.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from bimnav.building import Building
from bimnav.errors import BimnavError, GridError, NoPathError, NoRouteError
from bimnav.geometry import Pose2D
from bimnav.grid import OccupancyGrid, astar_on_costs, mark_seen, planning_costs, rasterize
from bimnav.navigation.cascade import MetricPath, PlanningGrid, plan_basic, plan_cascade
from bimnav.navigation.controller import ControllerConfig, PurePursuit, touches
from bimnav.navigation.robot import PoseSource, Robot
from bimnav.navigation.site_store import SiteStore
from bimnav.semantic import RoomPlanner, RoomRoute


class MissionState(str, enum.Enum):
    IDLE = "IDLE"
    PLANNING = "PLANNING"
    MOVING = "MOVING"
    PAUSED = "PAUSED"
    SUCCEEDED = "SUCCEEDED"
    FAILED = "FAILED"
    CANCELED = "CANCELED"


TERMINAL = {MissionState.SUCCEEDED, MissionState.FAILED, MissionState.CANCELED}


@dataclass(frozen=True)
class MissionConfig:
    control_rate_hz: float = 20.0
    room_scanned_share: float = 0.3  # a room counts as scanned once the lidar has seen this much of its floor
    blocked_replan_s: float = 2.0  # stopped by an unknown obstacle this long: plan around it
    obstacle_memory_m: float = 3.0  # scan points this close that the BIM does not explain become obstacles
    obstacle_margin_m: float = 0.15
    max_replans: int = 5
    # Nav2's SimpleProgressChecker: not this far from where it was this long ago, the robot is stuck
    # (against something its cameras do not see, say) and plans around what its lidar shows
    progress_radius_m: float = 0.5
    progress_timeout_s: float = 10.0
    # a localizer that has lost the robot: no driving on a pose nobody trusts — turn on the spot
    # (every 0.2 rad is a new view for the search) where nothing is this near, and give up after a while
    lost_spin_radps: float = 0.4
    lost_clearance_m: float = 0.45
    lost_timeout_s: float = 60.0
    controller: ControllerConfig = field(default_factory=ControllerConfig)


@dataclass(frozen=True)
class MissionReport:
    outcome: str
    reason: str
    sim_time_s: float
    wall_time_s: float
    distance_m: float
    explored_area_m2: float
    hazard_crossings: int
    collisions: int
    rooms_visited: list[str]
    replans: int

    def to_dict(self) -> dict:
        return {
            "outcome": self.outcome, "reason": self.reason, "sim_time_s": round(self.sim_time_s, 2),
            "wall_time_s": round(self.wall_time_s, 3), "distance_m": round(self.distance_m, 2),
            "explored_area_m2": round(self.explored_area_m2, 1), "hazard_crossings": self.hazard_crossings,
            "collisions": self.collisions, "rooms_visited": self.rooms_visited, "replans": self.replans,
        }


class MissionRuntime:
    """Drives one robot on one storey of a building."""

    def __init__(self, building: Building, grid: OccupancyGrid, robot: Robot, pose_source: PoseSource, *,
                 planner: RoomPlanner, site: SiteStore | None = None, config: MissionConfig = MissionConfig(),
                 truth: Callable[[], Pose2D] | None = None, clock_offset_s: float = 0.0):
        self.building, self.grid, self.robot, self.poses = building, grid, robot, pose_source
        if hasattr(pose_source, "path_ahead"):  # a localizer that looks ahead along the plan (the bridge's trigger)
            pose_source.path_ahead = self.path_points
        self.planner, self.site, self.config = planner, site, config
        self.truth = truth
        self.clock_offset_s = clock_offset_s
        self.planning = PlanningGrid.from_grid(grid)
        self.state = MissionState.IDLE
        self.reason = ""
        self.route: RoomRoute | None = None
        self.path: MetricPath | None = None
        self.mode = "semantic"
        self._controller: PurePursuit | None = None
        self._stop_requested = False
        self._spaces = [s for s in building.spaces if s.storey == grid.storey]
        self._room_of = np.full(grid.frame.shape, -1, np.int32)
        for i, space in enumerate(self._spaces):
            self._room_of[rasterize(grid.frame, [space.footprint])] = i
        self._room_cells = np.bincount(self._room_of[self._room_of >= 0], minlength=len(self._spaces))
        self.seen = np.zeros(grid.frame.shape, bool)
        self._free = ~(grid.occupied | grid.unknown)
        self._scanned_rooms: set[int] = set()
        self._scans_since_coverage = 0
        self._blocked_since: float | None = None
        self._obstacles = np.zeros(grid.frame.shape, bool)
        self._goal_xy: tuple[float, float] | None = None
        self._goal: tuple | None = None  # what plan() was asked for, to plan again once relocalized
        self._lost_since: float | None = None
        self._progress: tuple[float, float, float] | None = None  # (x, y, time) the progress checker measures from
        self.replans = 0
        self.last_scan = None
        self.rooms_visited: list[str] = []
        self.hazard_crossings = 0
        self._trail: list[tuple[float, float]] = []  # where the robot truly went, every 5 cm
        self._last_room: int | None = None
        self._started_wall = time.perf_counter()
        self._started_distance = getattr(robot, "distance_m", 0.0)

    # -- commands -------------------------------------------------------------------------------------
    def plan(self, goal: str | tuple[float, float], *, mode: str = "semantic", via: tuple[str, ...] = ()) -> MetricPath | None:
        """Plan to a room (GlobalId, Name or LongName) or a point without moving, through the rooms
        ``via`` in order (semantic mode); the plan waits for :meth:`move`. Returns the path, or None
        with the mission FAILED and the reason set."""
        if mode not in ("semantic", "basic"):
            raise BimnavError(f"mode must be 'semantic' or 'basic', got {mode!r}")
        if isinstance(goal, str):  # an unknown room is the caller's mistake, not a failed mission
            target = self.building.space(goal)
            goal_xy = target.interior_point
        else:
            target, goal_xy = None, (float(goal[0]), float(goal[1]))
        moving = self.state == MissionState.MOVING
        self.mode = mode
        self.state = MissionState.PLANNING
        self.reason = ""
        pose = self.poses.pose()
        try:
            if mode == "semantic":
                if target is None:
                    raise BimnavError("semantic mode plans to a room: give a room, not a point")
                here = self.room_at(pose.x_m, pose.y_m)
                if here is None:
                    raise BimnavError(f"the robot at x={pose.x_m:.2f}, y={pose.y_m:.2f} is in no room")
                self.route = self.planner.route(here.id, target.id, now_s=self.now_s(),
                                                via=[self.building.space(v).id for v in via])
                path = self._from_here(pose, plan_cascade(self.route, self.building, self.planning))
            else:
                self.route = None
                path = plan_basic(self.planning, (pose.x_m, pose.y_m), goal_xy)
        except (NoRouteError, NoPathError, GridError, BimnavError) as exc:
            self._fail(str(exc))
            return None
        self._goal_xy = goal_xy
        self._goal = (goal, mode, via)
        self.path = path
        if moving:  # a new goal while moving: go there instead, without stopping first
            self._start_following(path)
        else:
            self.state = MissionState.IDLE
        return path

    def move(self, goal: str | tuple[float, float] | None = None, *, mode: str | None = None) -> None:
        """Start moving: to ``goal`` (planning first), or along the plan made by :meth:`plan`.
        Called while moving with a new goal, the robot turns to it at once."""
        self._new_mission()
        if goal is not None:
            if self.plan(goal, mode=mode or self.mode) is None:
                return
        elif self.path is None:
            raise BimnavError("nothing to move along: plan a route first")
        if self.state != MissionState.MOVING:
            self._start_following(self.path)

    def follow(self, path: MetricPath) -> None:
        """Drive along a given path (a survey pattern, say) rather than a planned route."""
        self._new_mission()
        self.route = None
        self.mode = "basic"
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
            self._progress = None  # a pause is not being stuck

    # -- the control loop -----------------------------------------------------------------------------
    @property
    def dt_s(self) -> float:
        return 1.0 / self.config.control_rate_hz

    def now_s(self) -> float:
        return self.clock_offset_s + self.robot.time_s

    def tick(self) -> None:
        """One control period: sense, bookkeep, steer."""
        self.poses.update(self.robot)
        pose = self.poses.pose()
        scan = self.robot.scan()
        if scan is not None and (self.last_scan is None or scan.time_s > self.last_scan.time_s):
            self.last_scan = scan
            self._cover(pose, scan)
        else:
            scan = None
        self._score()
        if self._stop_requested and self.state not in TERMINAL:
            self.robot.stop()
            self.state = MissionState.CANCELED
            self.reason = "stopped by the operator"
            return
        if self.state != MissionState.MOVING:
            return
        if getattr(self.poses, "lost", False):
            self._search_in_place()
            return
        if self._lost_since is not None:
            self._found_again(pose, scan)
            if self.state != MissionState.MOVING:
                return
        controller = self._controller
        if controller.goal_reached(pose):
            self.robot.stop()
            self.state = MissionState.SUCCEEDED
            return
        view = self.robot.obstacle_view()
        cell = self.grid.frame.to_cell(pose.x_m, pose.y_m)
        speed = float(self.grid.speed[cell]) if self.grid.frame.contains(cell) else 1.0
        ahead = controller.blocking_m(pose, view)
        v, w = controller.command(pose, speed_factor=speed, obstacle_m=ahead)
        v, w, held = self._monitored(v, w)
        if ahead <= controller.config.stop_distance_m or held:
            self._blocked_since = self._blocked_since if self._blocked_since is not None else self.robot.time_s
            if self.robot.time_s - self._blocked_since >= self.config.blocked_replan_s:
                self._replan_around(pose, scan)
        else:
            self._blocked_since = None
        if self._progress is None or math.dist(self._progress[:2], pose.xy) > self.config.progress_radius_m:
            self._progress = (pose.x_m, pose.y_m, self.robot.time_s)
        elif self.robot.time_s - self._progress[2] > self.config.progress_timeout_s:
            self._progress = None
            self._replan_around(pose, scan)
            if self.state != MissionState.MOVING:
                return
            v, w = 0.0, 0.0  # the new path's commands start next period
        self.robot.send_velocity(v, w)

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
                self.robot.stop()
                self._fail(f"not there after {max_time_s:.0f} s")
                break
            self.robot.advance(self.dt_s)
            if realtime:
                ahead = (self.robot.time_s - started) - (time.perf_counter() - wall_start)
                if ahead > 0:
                    time.sleep(ahead)
        return self.report()

    # -- progress and metrics ---------------------------------------------------------------------------
    def trail(self) -> np.ndarray:
        """The robot's path so far (the truth where there is one), N×2."""
        return np.array(self._trail, dtype=float).reshape(-1, 2)

    def path_points(self) -> np.ndarray | None:
        """The metric path being followed, N×2 world points, or None."""
        return self.path.points if self.path is not None else None

    def room_at(self, x: float, y: float):
        cell = self.grid.frame.to_cell(x, y)
        if not self.grid.frame.contains(cell) or self._room_of[cell] < 0:
            return None
        return self._spaces[int(self._room_of[cell])]

    def progress(self) -> dict:
        """Where the robot is and what comes next, for the operator."""
        pose = self.poses.pose()
        room = self.room_at(pose.x_m, pose.y_m)
        next_door = None
        if self.route is not None and room is not None and room.id in self.route.rooms:
            i = self.route.rooms.index(room.id)
            next_door = self.route.door_labels[i] if i < len(self.route.doors) else None
        remaining = self._controller.remaining_m if self._controller is not None else 0.0
        return {"state": self.state.value, "reason": self.reason, "room": room.label if room else None,
                "next_door": next_door, "remaining_m": round(remaining, 2)}

    def report(self) -> MissionReport:
        distance = getattr(self.robot, "distance_m", 0.0) - self._started_distance
        collisions = getattr(self.robot, "collisions", 0)
        area = float(self.seen.sum()) * self.grid.frame.resolution_m ** 2
        return MissionReport(self.state.value, self.reason, self.robot.time_s,
                             time.perf_counter() - self._started_wall, distance, area, self.hazard_crossings,
                             collisions, list(self.rooms_visited), self.replans)

    # -- internals ---------------------------------------------------------------------------------------
    def _from_here(self, pose: Pose2D, path: MetricPath) -> MetricPath:
        """The route's path starts at the room's centre: lead the robot there from where it is."""
        start = self.planning.free_cell_near(pose.x_m, pose.y_m, "the robot")
        lead = astar_on_costs(self.planning.costs, start, tuple(path.cells[0]), min_cost=1.0)
        cells = np.vstack([lead.cells[:-1], path.cells])
        return MetricPath(cells, self.grid.frame.to_world(cells), lead.cost + path.cost, path.searched_cells,
                          path.widened)

    def _new_mission(self) -> None:
        """What one mission counted or was waiting for does not carry over to the next."""
        self._stop_requested = False
        self.replans = 0  # it may plan round what blocks it again
        self._lost_since = None

    def _start_following(self, path: MetricPath) -> None:
        """Follow ``path``: a new mission's, or a detour of the one going on (which keeps its count of
        replans: a way that stays blocked ends the mission)."""
        self.path = path
        self._controller = PurePursuit(path.points, self.config.controller)
        self.state = MissionState.MOVING
        self._blocked_since = None
        self._progress = None

    def _fail(self, reason: str) -> None:
        self.robot.stop()
        self.state = MissionState.FAILED
        self.reason = reason

    def _cover(self, pose: Pose2D, scan) -> None:
        """The lidar's view: floor seen, and rooms whose floor is seen enough are marked scanned."""
        frame = self.grid.frame
        mark_seen(self.seen, self._free, frame, pose.x_m, pose.y_m, scan.angles_rad + pose.yaw_rad,
                  scan.ranges_m, scan.range_max_m)
        self._scans_since_coverage += 1
        if self._scans_since_coverage < 10:  # once a second at 10 Hz
            return
        self._scans_since_coverage = 0
        seen = np.bincount(self._room_of[self.seen & (self._room_of >= 0)], minlength=len(self._spaces))
        for i in np.nonzero(seen >= self.config.room_scanned_share * np.maximum(self._room_cells, 1))[0]:
            if int(i) in self._scanned_rooms:
                continue
            self._scanned_rooms.add(int(i))
            space = self._spaces[int(i)]
            self.planner.mark_scanned(space.id, self.now_s())
            if self.site is not None:
                self.site.mark_scanned(space.id, self.now_s())

    def _score(self) -> None:
        pose = self.truth() if self.truth is not None else self.poses.pose()
        if not self._trail or math.dist(self._trail[-1], pose.xy) > 0.05:
            self._trail.append(pose.xy)
        room = self.room_at(pose.x_m, pose.y_m)
        index = None if room is None else self._spaces.index(room)
        if index is not None and index != self._last_room:
            if not self.rooms_visited or self.rooms_visited[-1] != room.label:
                self.rooms_visited.append(room.label)
            if room.id in self.planner.conditions.hazards:
                self.hazard_crossings += 1
        self._last_room = index

    def _monitored(self, v: float, w: float) -> tuple[float, float, bool]:
        """The command, or the nearest one whose footprint touches nothing the lidar sees: slower,
        turning on the spot, backing off a little, or standing still. Whether it is held from going
        on (slower is still going on)."""
        config = self._controller.config
        for rank, candidate in enumerate(((v, w), (v / 2, w), (0.0, w), (-0.1, 0.0))):
            if not touches(self.last_scan, *candidate, config):
                return (*candidate, rank >= 2)
        return 0.0, 0.0, True

    def _search_in_place(self) -> None:
        """The localizer has lost the robot: stay put but turn, so the global search gets new views."""
        now = self.robot.time_s
        if self._lost_since is None:
            self._lost_since = now
            self.reason = "localization lost: turning on the spot to find where it is"
        if now - self._lost_since > self.config.lost_timeout_s:
            self._lost_since = None
            self._fail(f"localization lost for {self.config.lost_timeout_s:.0f} s: set the robot's pose, "
                       "or relocalize")
            return
        scan = self.last_scan
        clear = scan is not None and not np.any(scan.ranges_m < self.config.lost_clearance_m)
        self.robot.send_velocity(0.0, self.config.lost_spin_radps if clear else 0.0)

    def _found_again(self, pose: Pose2D, scan) -> None:
        """Localized again, perhaps far from where the robot last thought it was: plan again from
        here to what the mission was asked for, or rejoin the path it was given."""
        self._lost_since = None
        self.reason = ""
        self._progress = None
        if self._goal is not None:
            goal, mode, via = self._goal
            self.plan(goal, mode=mode, via=via)
            return
        self._rejoin(pose, scan, "localized again, but no way back to the path from here")

    def _replan_around(self, pose: Pose2D, scan) -> None:
        """Something the BIM lacks blocks the way: remember it, and plan around it."""
        self._blocked_since = None
        if self.replans >= self.config.max_replans:
            self._fail("the way stays blocked by an obstacle that is not in the BIM")
            return
        self.replans += 1
        self._rejoin(pose, scan, "blocked by an obstacle that is not in the BIM, and no way around it")

    def _rejoin(self, pose: Pose2D, scan, failure: str) -> None:
        """Follow the rest of the path from where the robot is, round what the lidar shows (see
        :meth:`_detour`); if there is no way, the mission fails with ``failure`` and why."""
        planning = self.planning_around_obstacles(pose, scan)
        try:
            start = planning.free_cell_near(pose.x_m, pose.y_m, "the robot")
            cells = self._detour(planning, start)
        except (GridError, NoPathError) as exc:
            self._fail(f"{failure}: {exc}")
            return
        self._start_following(MetricPath(cells, self.grid.frame.to_world(cells), 0.0, 0))

    def planning_around_obstacles(self, pose: Pose2D, scan=None, *, within_m: float | None = None) -> PlanningGrid:
        """The planning grid with what the lidar shows that the BIM lacks (boxes, people) within
        ``within_m`` (default ``obstacle_memory_m``) of ``pose``, remembered from now on, as obstacles."""
        scan = scan or self.robot.scan()
        frame = self.grid.frame
        if scan is not None:
            reach = self.config.obstacle_memory_m if within_m is None else within_m
            ok = np.isfinite(scan.ranges_m) & (scan.ranges_m < reach)
            angles = scan.angles_rad[ok] + pose.yaw_rad
            points = np.column_stack([pose.x_m + scan.ranges_m[ok] * np.cos(angles),
                                      pose.y_m + scan.ranges_m[ok] * np.sin(angles)])
            cells = frame.to_cells(points)
            inside = (cells[:, 0] >= 0) & (cells[:, 0] < frame.rows) & (cells[:, 1] >= 0) & (cells[:, 1] < frame.cols)
            cells = cells[inside]
            unexplained = ~self.grid.occupied[cells[:, 0], cells[:, 1]]
            seen = np.zeros(frame.shape, bool)
            seen[cells[unexplained, 0], cells[unexplained, 1]] = True
            # the scan shows only the obstacle's near side: give what it saw some depth
            grow = int(round(self.config.obstacle_margin_m / frame.resolution_m))
            self._obstacles |= ndimage.binary_dilation(seen, iterations=grow) if grow else seen
        saved = self.grid.occupied
        self.grid.occupied = saved | self._obstacles
        try:
            costs = planning_costs(self.grid, keepout=self.mode == "semantic")
        finally:
            self.grid.occupied = saved
        return PlanningGrid(self.grid, costs)

    def _detour(self, planning: PlanningGrid, start: tuple[int, int]) -> np.ndarray:
        """The rest of the path, with every stretch that the remembered obstacles now block replaced
        by an A* detour from the free point before it to the free point after it: the detour keeps
        the room route, or the survey loop, it was on. A path that ends blocked ends at the goal's
        nearest free cell instead."""
        rest = self.path.cells[self._controller.progress_index:]
        free = np.isfinite(planning.costs[rest[:, 0], rest[:, 1]])
        pieces, here, i = [np.array([start])], start, 0
        while i < len(rest):
            if not free[i:].any():  # the path ends among the obstacles
                pieces.append(astar_on_costs(planning.costs, here, planning.free_cell_near(*self._goal_xy, "the goal"),
                                             min_cost=1.0).cells[1:])
                break
            run = i + int(np.argmax(free[i:]))  # the next free stretch of the path …
            end = run + (int(np.argmin(free[run:])) if not free[run:].all() else len(rest) - run)
            try:  # … joined from where the robot is, or the last stretch ends
                pieces.append(astar_on_costs(planning.costs, here, tuple(rest[run]), min_cost=1.0).cells[1:])
            except NoPathError:  # a stretch the obstacles cut off: on to the next
                i = end
                continue
            pieces.append(rest[run + 1:end])
            here, i = tuple(rest[end - 1]), end
        return np.vstack([piece for piece in pieces if len(piece)])
