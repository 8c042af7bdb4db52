"""The traffic of a fleet: each robot's runtime reserves the narrow passages ahead of it
(:mod:`bimnav.navigation.traffic`), and the lift it is about to ride (one robot per car:
:mod:`bimnav.navigation.lift_traffic`), stands while another robot holds one, and drives on once it
is given; a cycle of robots waiting on each other that lasts is a deadlock, broken by the robot that
gives way. Robots on different storeys do not meet."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np

from bimnav.building import Door
from bimnav.building.robot_spec import RobotSpec
from bimnav.grid import OccupancyGrid
from bimnav.grid.passages import narrow_passages
from bimnav.navigation.cascade import MetricPath
from bimnav.navigation.lift_or_stairs import stairs_instead
from bimnav.navigation.lift_traffic import Floors
from bimnav.navigation.make_way import aside
from bimnav.navigation.mission import MissionRuntime
from bimnav.navigation.mission_state import MissionState
from bimnav.navigation.site import Site
from bimnav.navigation.traffic import Claim, Reservations, TrafficConfig, find_cycle, path_claims

ASIDE_AGAIN_S = 5.0  # a robot that found no room to step aside looks again after this long (the search is costly)
CYCLE_GONE_S = 2.0  # a cycle of waits that comes and goes (robots that hold and let go in turn) goes on


def floor_passages(grid: OccupancyGrid, robot: RobotSpec, config: TrafficConfig,
                   doors: Iterable[Door] = ()) -> np.ndarray:
    """The passage labels of ``grid``'s free floor for ``robot`` (see :func:`narrow_passages`), the
    openings of ``doors`` narrower than the passing width among them."""
    width = config.passing_width_m(robot)
    openings = np.zeros(grid.frame.shape, bool)
    for door in doors:
        if door.id in grid.door_cells and door.width_m < width:
            rows, cols = grid.door_cells[door.id]
            openings[rows, cols] = True
    labels, _ = narrow_passages(~grid.occupied, grid.frame.resolution_m, pass_width_m=width,
                                robot_radius_m=robot.inscribed_radius_m, buffer_m=config.buffer_m, narrow=openings)
    return labels


def fleet_floors(site: Site, storeys: Iterable[str], config: TrafficConfig, robot: RobotSpec | None = None) -> Floors:
    """The passages of each of ``storeys`` for ``robot`` (by default the site's; :func:`floor_passages`) and
    the lifts' landings and cars between them (:meth:`Floors.of`)."""
    robot = robot or site.robot
    grids = {storey: site.grid(storey) for storey in storeys}
    labels = {storey: floor_passages(grid, robot, config, site.building.doors) for storey, grid in grids.items()}
    return Floors.of(site.building, grids, labels, config.landing_m)


class TrafficControl:
    """Called once per control period before the runtimes tick: reserves, holds and lets go. ``labels``
    are the passages of ``grid``'s storey; ``floors``, where the fleet drives on several storeys, those of
    each (``labels`` among them) with the lifts between them."""

    def __init__(self, labels: np.ndarray, grid: OccupancyGrid, runtimes: Mapping[str, MissionRuntime],
                 config: TrafficConfig = TrafficConfig(), *, floors: Floors | None = None):
        self.labels, self.frame, self.runtimes, self.config = labels, grid.frame, dict(runtimes), config
        self.floors = floors or Floors({grid.storey or "": labels}, {grid.storey or "": grid.frame})
        self.storey = grid.storey or ""
        self.reservations = Reservations(first_come=self.floors.cars.values())  # a car: first come, first served
        self.deadlocks = 0
        self.waits: dict[str, set[str]] = {}
        self._claims: dict[str, tuple[MetricPath, list[Claim], np.ndarray]] = {}
        self._waiting_since: dict[str, float] = {}
        self._following: dict[str, tuple[str, bool]] = {}  # held behind, or giving way (True) to, whom
        self.making_way: dict[str, str] = {}  # robots stepping aside → the goal of the mission they left
        self.made_way = 0  # how often a waiting robot stepped aside
        self.passage_waits = 0  # how often a robot was held before a passage another held
        self.lift_waits = 0  # of those, how often before a lift's car another held (or was in line for)
        self.lift_rides = 0  # how often a robot took a lift
        self.by_stairs = 0  # how often a robot that found a lift's car taken went by the stairs instead
        self._in_car: set[str] = set()
        self._car_aside: dict[str, frozenset[int]] = {}  # a robot waiting for a car out of the way → its claim
        self._car_held_since: dict[str, float] = {}  # since when a robot at a lift waits for the landing it rides to
        self._cycle_since: float | None = None
        self._cycle_seen_s = -math.inf
        self._no_room_at: dict[str, float] = {}  # when a robot last found no room to step aside
        self._now_s = 0.0

    def forget(self, name: str) -> None:
        """The operator gave ``name`` a command of their own (a new goal, Stop): the traffic lets go of
        what it held the robot for (a step aside is not taken up again; it no longer follows, gives way
        or waits); the reservations follow at the next :meth:`step`."""
        self.making_way.pop(name, None)
        self._following.pop(name, None)
        self._waiting_since.pop(name, None)
        self._car_aside.pop(name, None)

    def passage_at(self, x_m: float, y_m: float, storey: str | None = None) -> int:
        """The passage at ``(x_m, y_m)`` on ``storey`` (by default :attr:`labels`' storey); 0: none."""
        return self.floors.passage_at(self.storey if storey is None else storey, x_m, y_m)

    def storey_of(self, name: str) -> str:
        return self.runtimes[name].grid.storey or ""

    def others(self, name: str, within_m: float = math.inf) -> list[tuple[float, float]]:
        """Where the other robots on ``name``'s storey (no further than ``within_m`` from it) believe they are."""
        return [(p.x_m, p.y_m) for other, rt in self.runtimes.items()
                if other != name and math.isfinite(d := self._distance(name, other)) and d <= within_m
                for p in [rt.poses.pose()]]

    def step(self, now_s: float) -> None:
        self._now_s = now_s
        self.waits = {name: self._drive(name, runtime, now_s) for name, runtime in self.runtimes.items()}
        self.reservations.end_round()
        for name, runtime in self.runtimes.items():
            blocker = self._follow(name, runtime)
            if blocker is not None:
                self.waits[name].add(blocker)
        for name in sorted(self._waiting_since):
            self._make_way(name)
        cycle = find_cycle(self.waits)
        if cycle is None:
            if now_s - self._cycle_seen_s > CYCLE_GONE_S:
                self._cycle_since = None
            return
        self._cycle_seen_s = now_s
        if self._cycle_since is None:
            self._cycle_since = now_s
        if now_s - self._cycle_since >= self.config.cycle_patience_s:
            self._break(cycle)

    def _drive(self, name: str, runtime: MissionRuntime, now_s: float) -> set[str]:
        """Reserve what ``name`` stands in and what is ahead of it; hold it or let it go. Its waits."""
        pose = runtime.poses.pose()
        riding = self._riding(name, runtime)
        here = ({self.passage_at(pose.x_m, pose.y_m, self.storey_of(name))} | riding) - {0}
        driving = runtime.state in (MissionState.MOVING, MissionState.PAUSED) and runtime._follower is not None
        if name in self._following:
            return set()  # standing behind another: its passages wait
        if name in self.making_way:  # stepping aside, out of the passages it is in: it holds where it is only
            car = self._car_aside.get(name, frozenset())  # and keeps its place in the car's line
            got = bool(car) and self.reservations.request(name, here | car)
            if not got:
                self.reservations.request(name, here)
            self.reservations.keep_only(name, here | car if got else here)
            return self.reservations.blockers(name, car) if car and not got else set()
        if not driving:
            self._waiting_since.pop(name, None)
            given = self.reservations.request(name, here)
            self.reservations.keep_only(name, here)
            if riding:  # at the lift: the car waits until the landing it rides to is clear
                return self._hold_the_car(name, runtime, riding, given, now_s)
            self._car_held_since.pop(name, None)
            return set()
        follower = runtime.follower
        claims, along = self._path_claims(name, follower.path)
        index = follower.progress_index
        keep = set(here)
        for claim in claims:
            if claim.start <= index <= claim.end:
                keep |= claim.passages
        ahead = next((c for c in claims if c.start > index), None)
        aside = self._car_aside.get(name)  # waiting out of the way for the car: it asks from there
        if aside is not None and (ahead is None or not aside & ahead.passages):
            aside = self._car_aside.pop(name, None) and None  # in its claim now, or going another way
        want: set[int] = set(ahead.passages) if ahead is not None and (
            aside is not None or along[ahead.start] - along[index] <= self.config.reserve_ahead_m) else set()
        if not self.reservations.request(name, keep):  # in a claim another holds part of: hold where it stands
            self.reservations.request(name, here)
            keep, want = here, keep | want
        if not want or self.reservations.request(name, keep | want):
            self.reservations.keep_only(name, keep | want)
            if name in self._waiting_since:
                del self._waiting_since[name]
                _drive_on(runtime)
            return set()
        self.reservations.keep_only(name, keep)
        blockers = self.reservations.blockers(name, want)
        if name not in self._waiting_since and aside is None and (
                self._another_way(name, runtime, want, here) or self._aside_for_car(name, runtime, want, blockers)):
            return set() if name not in self.making_way else blockers
        since = self._waiting_since.setdefault(name, now_s)
        if runtime.state == MissionState.MOVING:
            runtime.pause(self.floors.waiting_for(want, blockers))
        if now_s - since > self.config.max_wait_s:
            del self._waiting_since[name]
            self.deadlocks += 1
            runtime.fail(f"waited {self.config.max_wait_s:.0f} s for {', '.join(sorted(blockers))} to clear "
                         "the passage ahead")
        return blockers

    def _hold_the_car(self, name: str, runtime: MissionRuntime, riding: set[int], given: bool, now_s: float) -> set[str]:
        """``name`` is at the lift: its car waits while another robot stands on the landing it rides to
        (the robots it waits on), for ``max_wait_s`` at most: then its mission ends FAILED, saying on whom
        it waited (a robot standing there for good does not hold the car for good), and counts as a deadlock."""
        runtime.storey_change.held = not given
        if given:
            self._car_held_since.pop(name, None)
            return set()
        blockers = self.reservations.blockers(name, riding)
        if now_s - self._car_held_since.setdefault(name, now_s) > self.config.max_wait_s:
            del self._car_held_since[name]
            self.deadlocks += 1
            runtime.storey_change.held = False
            runtime.fail(f"waited {self.config.max_wait_s:.0f} s at the lift for {', '.join(sorted(blockers))} to "
                         "clear the landing it rides to")
        return blockers

    def _aside_for_car(self, name: str, runtime: MissionRuntime, want: set[int], blockers: set[str]) -> bool:
        """``name`` is refused a claim with a lift's car in it: it waits for the car out of the way, at
        a spot clear of its own way to the landing (the way out of the lift for the robot it sets down)
        and of the robots ahead, off every passage, keeping its place in the car's line
        (:meth:`_step_aside`); whether it could."""
        if not want & set(self.floors.cars.values()):
            return False
        follower = runtime.follower
        if not self._step_aside(name, sorted(blockers), keep_clear=follower.path.points[follower.progress_index:]):
            return False
        self._car_aside[name] = frozenset(want)
        runtime.explain(f"{self.floors.waiting_for(want, blockers)}; waiting out of the way")
        return True

    def _riding(self, name: str, runtime: MissionRuntime) -> set[int]:
        """What ``name`` holds for the ride it is taking in a lift (:meth:`Floors.riding`), the rides counted."""
        riding = self.floors.riding(runtime)
        if riding and name not in self._in_car:
            self.lift_rides += 1
        (self._in_car.add if riding else self._in_car.discard)(name)
        return riding

    def _another_way(self, name: str, runtime: MissionRuntime, want: set[int], here: set[int]) -> bool:
        """``name`` is about to wait for ``want``: where that is a lift's car, whether it goes by the stairs
        instead (:func:`stairs_instead`; what it holds of this way given back); the waits counted."""
        cars = want & set(self.floors.cars.values())
        before = len(self.reservations.blockers(name, cars))  # the car's holder and those in line before it
        if cars and stairs_instead(runtime, before, self.config.landing_m):
            self.reservations.keep_only(name, here)
            self.by_stairs += 1
            return True
        self.passage_waits += 1
        self.lift_waits += bool(cars)
        return False

    def _path_claims(self, name: str, path: MetricPath) -> tuple[list[Claim], np.ndarray]:
        cached = self._claims.get(name)
        if cached is None or cached[0] is not path:
            cells = path.cells
            labels = self.floors.labels[self.storey_of(name)][cells[:, 0], cells[:, 1]]
            step_m = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
            claims = path_claims(labels, step_m, join_within_m=self.config.join_within_m)
            claims = self.floors.lift_claims(self.runtimes[name], path, claims)
            cached = (path, claims, np.concatenate([[0.0], np.cumsum(step_m)]))
            self._claims[name] = cached
        return cached[1], cached[2]

    def _follow(self, name: str, runtime: MissionRuntime) -> str | None:
        """Hold a robot stopped behind another that drives its way until that one is ``follow_gap_m``
        ahead (going round it would only meet it again); and of two robots that meet head-on, the one
        named later gives way: it pulls over, clear of the other's path, or where there is no room for
        that stands while the other goes round it (the runtime's detour: both turning aside at once
        would meet again). The robot it waits on, or None. A robot stopped by one that stands goes round it."""
        held = self._following.get(name)
        if held is not None:
            ahead, head_on = held
            if runtime.state != MissionState.PAUSED:  # ended meanwhile
                del self._following[name]
                return None
            state = self.runtimes[ahead].state
            if state == MissionState.PAUSED and not head_on and self._ahead(name, ahead, self.config.follow_gap_m):
                return ahead  # queued behind one that waits
            if state == MissionState.MOVING and (
                    self._distance(name, ahead) < self.config.follow_gap_m if head_on
                    else self._ahead(name, ahead, self.config.follow_gap_m) and self._driving_along(name, ahead)):
                return ahead
            del self._following[name]
            _drive_on(runtime)
            return None
        if runtime.state != MissionState.MOVING or runtime.memory.blocked.since_s is None:
            return None
        nearest = next((other for other in sorted(self.runtimes, key=lambda o: self._distance(name, o))
                        if other != name and self._ahead(name, other, self.config.blocked_by_robot_m)), None)
        if nearest is None or self.runtimes[nearest].state not in (MissionState.MOVING, MissionState.PAUSED):
            return None
        ahead = nearest
        if self._following.get(ahead, ("",))[0] == name:
            return None  # it stands for this one (giving way, queued behind it): go round it
        if self.runtimes[ahead].state == MissionState.PAUSED:  # it waits (for a passage, behind another): queue
            self._following[name] = (ahead, False)
            runtime.pause(f"waiting behind {ahead}")
        elif self._driving_along(name, ahead):
            self._following[name] = (ahead, False)
            runtime.pause(f"following {ahead}")
        elif self._ahead(ahead, name, self.config.blocked_by_robot_m) and name > ahead:
            if self._step_aside(name, [ahead]):  # pulls over, clear of the other's way
                return None
            self._following[name] = (ahead, True)  # no room to: stands while the other goes round
            runtime.pause(f"giving way to {ahead}")
        else:
            return None
        return ahead

    def _make_way(self, name: str) -> None:
        """A robot waiting for a passage that stands in the way of one coming at it (the holder, on
        its way out, say) steps aside (:meth:`_step_aside`)."""
        coming = [other for other, rt in self.runtimes.items() if other != name and other not in self.making_way
                  and rt.state == MissionState.MOVING and rt._follower is not None
                  and self._ahead(other, name, self.config.blocked_by_robot_m + 0.5) and self._on_path_of(name, other)]
        if coming:
            self._step_aside(name, coming)

    def _on_path_of(self, name: str, other: str) -> bool:
        """Whether ``name`` stands within ``make_way_m`` of the next few metres of ``other``'s path."""
        follower = self.runtimes[other].follower
        ahead = follower.path.points[follower.progress_index:follower.progress_index + 80]
        pose = self.runtimes[name].poses.pose()
        return len(ahead) > 0 and bool(np.min(np.hypot(ahead[:, 0] - pose.x_m, ahead[:, 1] - pose.y_m))
                                       < self.config.make_way_m)

    def _step_aside(self, name: str, others: list[str], keep_clear: np.ndarray | None = None) -> bool:
        """``name`` leaves its mission for a short one to the nearest spot clear of the paths ahead of
        ``others`` (and of every robot), and takes it up again from there (:attr:`making_way`); whether
        it could."""
        runtime = self.runtimes[name]
        if runtime.asked is None or not isinstance(runtime.asked[0], str):
            return False
        if self._now_s - self._no_room_at.get(name, -math.inf) < ASIDE_AGAIN_S:
            return False
        pose = runtime.poses.pose()
        clear = [np.array(self.others(name)).reshape(-1, 2)] + ([] if keep_clear is None else [keep_clear])
        for other in others:
            rt = self.runtimes[other]
            if rt._follower is not None and self.storey_of(other) == self.storey_of(name):
                clear.append(rt.follower.path.points[rt.follower.progress_index:])
        passages = self.floors.labels[self.storey_of(name)]
        path = aside(runtime.planning_around_obstacles(pose), (pose.x_m, pose.y_m), np.vstack(clear),
                     clear_m=self.config.make_way_m, within_m=self.config.make_way_within_m, off=passages > 0,
                     margin_m=runtime.controller_config.goal_tolerance_m + 0.1)
        if path is None:
            self._no_room_at[name] = self._now_s
            return False
        self._waiting_since.pop(name, None)
        self._following.pop(name, None)
        self.making_way[name] = runtime.asked[0]
        self.made_way += 1
        runtime.follow(path)
        runtime.explain(f"making way for {', '.join(others)}")
        return True

    def _distance(self, a: str, b: str) -> float:
        """How far apart ``a`` and ``b`` are (on different storeys: infinitely)."""
        if self.storey_of(a) != self.storey_of(b):
            return math.inf
        p, q = self.runtimes[a].poses.pose(), self.runtimes[b].poses.pose()
        return math.hypot(q.x_m - p.x_m, q.y_m - p.y_m)

    def _ahead(self, a: str, b: str, within_m: float) -> bool:
        """Whether ``b`` is in front of ``a``, nearer than ``within_m``."""
        if self._distance(a, b) >= within_m:
            return False
        p, q = self.runtimes[a].poses.pose(), self.runtimes[b].poses.pose()
        bearing = math.atan2(q.y_m - p.y_m, q.x_m - p.x_m) - p.yaw_rad
        return a != b and self._distance(a, b) < within_m and math.cos(bearing) > 0.5

    def _driving_along(self, a: str, b: str) -> bool:
        """Whether ``b`` heads within 60° of ``a``'s heading."""
        yaw_a, yaw_b = self.runtimes[a].poses.pose().yaw_rad, self.runtimes[b].poses.pose().yaw_rad
        return math.cos(yaw_b - yaw_a) > 0.5

    def _break(self, cycle: list[str]) -> None:
        """A deadlock: the robot of the cycle that waits on a reservation (else the last) gives way: it
        steps aside, clear of the others' paths; where there is no room for that its mission ends FAILED
        with the cycle named, and it takes its next mission from where it is."""
        self.deadlocks += 1
        self._cycle_since = None
        movable = [n for n in cycle if self.runtimes[n].state != MissionState.CHANGING_STOREY] or cycle
        victim = max((name for name in movable if name in self._waiting_since), default=max(movable))
        if self._step_aside(victim, [n for n in cycle if n != victim]):
            return
        self._waiting_since.pop(victim, None)
        self._following.pop(victim, None)
        self.runtimes[victim].fail(f"deadlock: {' → '.join(cycle + cycle[:1])} waited on each other; "
                                   f"{victim} gave way")


def _drive_on(runtime: MissionRuntime) -> None:
    """Resume a robot the traffic held: not blocked and not stuck for the time it stood."""
    runtime.resume("")
    runtime.memory.reset_motion()
