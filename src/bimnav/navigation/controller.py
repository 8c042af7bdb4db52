"""Path following: a regulated pure pursuit controller (Macenski et al. 2023, as in Nav2's RPP)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.geometry import Pose2D
from bimnav.navigation import _kernels


@dataclass(frozen=True)
class ControllerConfig:
    max_speed_mps: float = 0.8
    max_turn_radps: float = 1.5
    lookahead_m: float = 0.6
    min_turn_radius_m: float = 0.9  # tighter curves slow the robot down (curvature regulation)
    rotate_in_place_rad: float = math.radians(60)
    goal_tolerance_m: float = 0.25
    decel_mps2: float = 0.8  # approaching the goal
    stop_distance_m: float = 0.35  # an obstacle on the path this close ahead: stop
    path_corridor_m: float = 0.22  # a return this close to the path ahead is in the way
    front_m: float = JACKAL.front_m  # from the robot's centre to its front (depth ranges start there)
    width_m: float = JACKAL.width_m  # the footprint is 2·front_m long and this wide, centred on the robot
    slow_distance_m: float = 1.5  # and from here on, slow down
    creep_fraction: float = 0.15
    # how far along the path, from where the robot has come to, it looks for the point nearest it
    # (Nav2 RPP's max_robot_pose_search_dist): a loop or a lap back the same way, passing near, is
    # not taken for progress
    search_m: float = 2.0

    @classmethod
    def for_robot(cls, robot: RobotSpec, **options) -> ControllerConfig:
        """The defaults, with ``robot``'s footprint and speed limits (the controller's own, lower ones kept)."""
        return cls(front_m=robot.front_m, width_m=robot.width_m,
                   max_speed_mps=min(cls.max_speed_mps, robot.max_speed_mps),
                   max_turn_radps=min(cls.max_turn_radps, robot.max_turn_radps), **options)


class PurePursuit:
    """Follows a world path; ``command`` returns (v, w) for one control period."""

    def __init__(self, path_xy: np.ndarray, config: ControllerConfig = ControllerConfig()):
        self.path = np.ascontiguousarray(path_xy, dtype=np.float64)
        self.config = config
        self._index = 0  # progress along the path, never going back
        self._along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.path, axis=0), axis=1))])

    @property
    def progress_index(self) -> int:
        """The path point the robot has come to (it never goes back)."""
        return self._index

    @property
    def remaining_m(self) -> float:
        return float(self._along[-1] - self._along[self._index])

    def goal_reached(self, pose: Pose2D) -> bool:
        """At the end of the path — and having come along it: a loop ends where it starts."""
        end = self.path[-1]
        near_end = self.remaining_m <= self.config.goal_tolerance_m + self.config.lookahead_m
        return near_end and math.hypot(end[0] - pose.x_m, end[1] - pose.y_m) <= self.config.goal_tolerance_m

    def command(self, pose: Pose2D, *, speed_factor: float = 1.0, obstacle_m: float = math.inf) -> tuple[float, float]:
        c = self.config
        self._index, tx, ty = _kernels.pursuit_step(self.path, self._along, self._index, pose.x_m, pose.y_m,
                                                    c.search_m, c.lookahead_m)
        dx, dy = tx - pose.x_m, ty - pose.y_m
        cos, sin = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        x_r, y_r = cos * dx + sin * dy, -sin * dx + cos * dy  # the target in the robot's frame
        heading_error = math.atan2(y_r, x_r)
        if abs(heading_error) > c.rotate_in_place_rad:
            return 0.0, math.copysign(c.max_turn_radps * 0.8, heading_error)
        distance_sq = max(x_r * x_r + y_r * y_r, 1e-9)
        curvature = 2.0 * y_r / distance_sq
        v = c.max_speed_mps * speed_factor
        if abs(curvature) > 1.0 / c.min_turn_radius_m:
            v *= 1.0 / (c.min_turn_radius_m * abs(curvature))
        v = min(v, math.sqrt(2.0 * c.decel_mps2 * max(self.remaining_m, 0.0)) + 0.05)
        if obstacle_m <= c.stop_distance_m:
            v = 0.0
        elif obstacle_m < c.slow_distance_m:
            # slow down towards it, but keep creeping: only at the stop distance does the robot
            # stop, and the runtime then knows the way is blocked
            v *= max((obstacle_m - c.stop_distance_m) / (c.slow_distance_m - c.stop_distance_m), c.creep_fraction)
        w = float(min(max(v * curvature, -c.max_turn_radps), c.max_turn_radps))  # np.clip's arithmetic
        if v == 0.0 and obstacle_m <= c.stop_distance_m:
            w = 0.0
        return v, w

    def blocking_m(self, pose: Pose2D, view) -> float:
        """How far ahead the path is blocked, by what the depth camera sees on it.

        Walls beside the path are not in the way (the path keeps its clearance from what the BIM
        knows); a box or a person standing on it is.
        """
        c = self.config
        return float(_kernels.blocking(self.path, self._index, pose.x_m, pose.y_m, pose.yaw_rad,
                                       np.ascontiguousarray(view.ranges_m, dtype=np.float64),
                                       np.ascontiguousarray(view.angles_rad, dtype=np.float64), c.front_m,
                                       c.slow_distance_m + 1.0, c.path_corridor_m))


def touches(scan, v: float, w: float, config: ControllerConfig = ControllerConfig(), *, horizon_s: float = 0.5,
            margin_m: float = 0.03, steps: int = 5) -> bool:
    """Whether the footprint, driven at ``(v, w)`` for ``horizon_s``, would come within ``margin_m`` of a
    point the lidar sees (Nav2's collision monitor, in the robot's own frame: no map, no pose estimate
    needed). It catches what the forward depth camera cannot: a box corner beside the robot as it
    turns. A robot already that close to something (a wall beside it in a tight spot) may still drive
    along it or away from it; only closing on it further touches."""
    if scan is None:
        return False
    half_l, half_w = config.front_m, config.width_m / 2
    near_m = math.hypot(half_l + margin_m, half_w + margin_m) + abs(v) * horizon_s  # all the footprint can reach
    return bool(_kernels.footprint_touches(np.ascontiguousarray(scan.ranges_m, dtype=np.float64),
                                           np.ascontiguousarray(scan.angles_rad, dtype=np.float64),
                                           float(v), float(w), near_m, half_l, half_w, float(margin_m),
                                           float(horizon_s), int(steps)))
