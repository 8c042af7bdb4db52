"""The traffic of a fleet on one floor: each robot's runtime reserves the narrow passages ahead of it
(:mod:`bimnav.navigation.traffic`), stands while another robot holds one, and drives on once it is
given; a cycle of robots waiting on each other that lasts is a deadlock, broken by the robot that
gives way."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError
from bimnav.grid import OccupancyGrid
from bimnav.grid.passages import narrow_passages
from bimnav.navigation.cascade import MetricPath
from bimnav.navigation.mission import MissionRuntime
from bimnav.navigation.mission_state import MissionState
from bimnav.navigation.traffic import Claim, Reservations, find_cycle, path_claims


@dataclass(frozen=True)
class TrafficConfig:
    """How the fleet keeps out of each other's way (distances in metres, times in seconds of robot time)."""

    pass_width_m: float | None = None  # narrower floor is a passage for one robot; None: 3.5 robot widths
    buffer_m: float = 0.5  # a passage reaches this far beyond its narrow floor: the robot is wholly out
    reserve_ahead_m: float = 2.0  # a robot reserves a passage this far before it along its path
    join_within_m: float = 3.0  # passages closer than this along a path are reserved together
    blocked_by_robot_m: float = 1.5  # a robot stopped by what is in front waits on a robot this near ahead
    cycle_patience_s: float = 10.0  # a cycle of waits lasting this long is a deadlock
    max_wait_s: float = 300.0  # no robot waits longer for a passage: its mission fails, saying on whom

    def __post_init__(self) -> None:
        if self.join_within_m <= self.reserve_ahead_m:
            raise BimnavError(f"join_within_m ({self.join_within_m} m) must exceed reserve_ahead_m "
                              f"({self.reserve_ahead_m} m): a robot must not wait for a passage while it holds one")

    def passing_width_m(self, robot: RobotSpec) -> float:
        return self.pass_width_m if self.pass_width_m is not None else 3.5 * robot.width_m


def floor_passages(grid: OccupancyGrid, robot: RobotSpec, config: TrafficConfig) -> np.ndarray:
    """The passage labels of ``grid``'s free floor for ``robot`` (see :func:`narrow_passages`)."""
    labels, _ = narrow_passages(~grid.occupied, grid.frame.resolution_m, pass_width_m=config.passing_width_m(robot),
                                robot_radius_m=robot.inscribed_radius_m, buffer_m=config.buffer_m)
    return labels


class TrafficControl:
    """Called once per control period before the runtimes tick: reserves, holds and lets go."""

    def __init__(self, labels: np.ndarray, grid: OccupancyGrid, runtimes: Mapping[str, MissionRuntime],
                 config: TrafficConfig = TrafficConfig()):
        self.labels, self.frame, self.runtimes, self.config = labels, grid.frame, dict(runtimes), config
        self.reservations = Reservations()
        self.deadlocks = 0
        self.waits: dict[str, set[str]] = {}
        self._claims: dict[str, tuple[MetricPath, list[Claim], np.ndarray]] = {}
        self._waiting_since: dict[str, float] = {}
        self._cycle_since: float | None = None

    def passage_at(self, x_m: float, y_m: float) -> int:
        r, c = self.frame.to_cell(x_m, y_m)
        inside = 0 <= r < self.frame.rows and 0 <= c < self.frame.cols
        return int(self.labels[r, c]) if inside else 0

    def others(self, name: str) -> list[tuple[float, float]]:
        """Where the other robots believe they are."""
        return [(p.x_m, p.y_m) for other, rt in self.runtimes.items() if other != name for p in [rt.poses.pose()]]

    def step(self, now_s: float) -> None:
        self.waits = {name: self._drive(name, runtime, now_s) for name, runtime in self.runtimes.items()}
        for name, runtime in self.runtimes.items():
            blocker = self._in_the_way(name, runtime)
            if blocker is not None:
                self.waits[name].add(blocker)
        cycle = find_cycle(self.waits)
        if cycle is None:
            self._cycle_since = None
            return
        if self._cycle_since is None:
            self._cycle_since = now_s
        if now_s - self._cycle_since >= self.config.cycle_patience_s:
            self._break(cycle)

    def _drive(self, name: str, runtime: MissionRuntime, now_s: float) -> set[str]:
        """Reserve what ``name`` stands in and what is ahead of it; hold it or let it go. Its waits."""
        pose = runtime.poses.pose()
        here = {self.passage_at(pose.x_m, pose.y_m)} - {0}
        driving = runtime.state in (MissionState.MOVING, MissionState.PAUSED) and runtime._follower is not None
        if not driving:
            self._waiting_since.pop(name, None)
            self.reservations.request(name, here)
            self.reservations.keep_only(name, here)
            return set()
        follower = runtime.follower
        claims, along = self._path_claims(name, follower.path)
        index = follower.progress_index
        keep = set(here)
        for claim in claims:
            if claim.start <= index <= claim.end:
                keep |= claim.passages
        self.reservations.request(name, keep)
        ahead = next((c for c in claims if c.start > index), None)
        want = ahead.passages if ahead is not None and along[ahead.start] - along[index] <= self.config.reserve_ahead_m \
            else frozenset()
        if not want or self.reservations.request(name, keep | want):
            self.reservations.keep_only(name, keep | want)
            if name in self._waiting_since:
                del self._waiting_since[name]
                runtime.resume("")
            return set()
        self.reservations.keep_only(name, keep)
        blockers = self.reservations.blockers(name, want)
        since = self._waiting_since.setdefault(name, now_s)
        if runtime.state == MissionState.MOVING:
            runtime.pause(f"waiting for {', '.join(sorted(blockers))} to clear the passage ahead")
        if now_s - since > self.config.max_wait_s:
            del self._waiting_since[name]
            self.deadlocks += 1
            runtime.fail(f"waited {self.config.max_wait_s:.0f} s for {', '.join(sorted(blockers))} to clear "
                         "the passage ahead")
        return blockers

    def _path_claims(self, name: str, path: MetricPath) -> tuple[list[Claim], np.ndarray]:
        cached = self._claims.get(name)
        if cached is None or cached[0] is not path:
            cells = path.cells
            labels = self.labels[cells[:, 0], cells[:, 1]]
            step_m = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
            claims = path_claims(labels, step_m, join_within_m=self.config.join_within_m)
            cached = (path, claims, np.concatenate([[0.0], np.cumsum(step_m)]))
            self._claims[name] = cached
        return cached[1], cached[2]

    def _in_the_way(self, name: str, runtime: MissionRuntime) -> str | None:
        """The robot nearest ahead of ``name`` when something in front stops it, within reach."""
        if runtime.state != MissionState.MOVING or runtime.memory.blocked.since_s is None:
            return None
        pose = runtime.poses.pose()
        best, best_m = None, self.config.blocked_by_robot_m
        for other, rt in self.runtimes.items():
            p = rt.poses.pose()
            d = math.hypot(p.x_m - pose.x_m, p.y_m - pose.y_m)
            bearing = math.atan2(p.y_m - pose.y_m, p.x_m - pose.x_m) - pose.yaw_rad
            if other != name and d < best_m and math.cos(bearing) > 0:
                best, best_m = other, d
        return best

    def _break(self, cycle: list[str]) -> None:
        """A deadlock: the robot of the cycle that waits on a reservation (else the last) gives way,
        its mission ending FAILED with the cycle named; it takes its next mission from where it is."""
        self.deadlocks += 1
        self._cycle_since = None
        victim = max((name for name in cycle if name in self._waiting_since), default=max(cycle))
        self._waiting_since.pop(victim, None)
        self.runtimes[victim].fail(f"deadlock: {' → '.join(cycle + cycle[:1])} waited on each other; "
                                   f"{victim} gave way")
