"""Following one path: regulated pure pursuit, the grid's speed zones, the collision monitor, and
the progress checker."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan, ObstacleView
from bimnav.grid import OccupancyGrid
from bimnav.navigation.cascade import MetricPath
from bimnav.navigation.controller import ControllerConfig, PurePursuit, touches


@dataclass(frozen=True)
class Steering:
    """One control period's command, and whether the robot is held from going on."""

    v_mps: float
    w_radps: float
    blocked: bool  # an obstacle on the path within the stop distance, or the monitor holds the robot


class PathFollower:
    """Follows ``path`` on ``grid``: pure pursuit slowed in the grid's speed zones and before what
    the depth camera sees on the path, every command checked against the lidar by the collision
    monitor."""

    def __init__(self, path: MetricPath, grid: OccupancyGrid, config: ControllerConfig):
        self.path = path
        self.grid = grid
        self.config = config
        self._controller = PurePursuit(path.points, config)

    @property
    def progress_index(self) -> int:
        return self._controller.progress_index

    @property
    def remaining_m(self) -> float:
        return self._controller.remaining_m

    def arrived(self, pose: Pose2D) -> bool:
        return self._controller.goal_reached(pose)

    def steer(self, pose: Pose2D, view: ObstacleView, scan: LaserScan | None) -> Steering:
        frame = self.grid.frame
        row = _index((pose.y_m - frame.origin_y_m) / frame.resolution_m, frame.rows)  # frame.to_cell, in floats
        col = _index((pose.x_m - frame.origin_x_m) / frame.resolution_m, frame.cols)
        speed = float(self.grid.speed[row, col]) if 0 <= row < frame.rows and 0 <= col < frame.cols else 1.0
        ahead = self._controller.blocking_m(pose, view)
        v, w = self._controller.command(pose, speed_factor=speed, obstacle_m=ahead)
        v, w, held = monitored(scan, v, w, self.config)
        return Steering(v, w, ahead <= self.config.stop_distance_m or held)


def monitored(scan: LaserScan | None, v: float, w: float, config: ControllerConfig) -> tuple[float, float, bool]:
    """The command, or the nearest one whose footprint touches nothing the lidar sees: slower,
    turning on the spot, pulling out of a tight spot (slowly straight on or back, away from what is
    near: a block behind, a wall ahead), the other way, or standing still (Nav2's collision monitor).
    Whether it is held from going on (slower, or pulling out, is still going on; turning on the spot
    and backing the other way are not)."""
    for candidate_v, candidate_w, held in ((v, w, False), (v / 2, w, False), (0.0, w, True)):
        if not touches(scan, candidate_v, candidate_w, config):
            return candidate_v, candidate_w, held
    away = _away_from_what_is_near(scan, config)
    for candidate_v, held in ((away * CREEP_MPS, False), (-away * CREEP_MPS, True)):
        if not touches(scan, candidate_v, 0.0, config):
            return candidate_v, 0.0, held
    return 0.0, 0.0, True


CREEP_MPS = 0.1  # pulling out of a tight spot, or backing off: slowly
NEAR_M = 0.15  # what lies this close to the footprint is what a robot pulls away from


def _away_from_what_is_near(scan: LaserScan | None, config: ControllerConfig) -> float:
    """+1 (straight on) or -1 (back): away from the returns within ``NEAR_M`` of the footprint, by where
    they lie on the average along the robot (behind it: on; ahead: back)."""
    if scan is None:
        return 1.0
    ok = np.isfinite(scan.ranges_m)
    x = scan.ranges_m[ok] * np.cos(scan.angles_rad[ok])
    y = scan.ranges_m[ok] * np.sin(scan.angles_rad[ok])
    near = np.maximum(np.abs(x) - config.front_m, np.abs(y) - config.width_m / 2) <= NEAR_M
    return 1.0 if not near.any() or float(x[near].mean()) <= 0.0 else -1.0


def _index(value: float, size: int) -> int:
    """``bimnav.grid.frame._index`` in plain floats: a coordinate in cell units to its index (-1 for one
    not finite, clamped to just outside the grid)."""
    if not math.isfinite(value):
        return -1
    return math.floor(min(max(value, -1.0), float(size)))


class ProgressChecker:
    """Nav2's SimpleProgressChecker: how long the robot has stayed within ``radius_m`` of where it
    was when this began (None when it has just moved on)."""

    def __init__(self, radius_m: float):
        self.radius_m = radius_m
        self._anchor: tuple[float, float, float] | None = None

    def stalled_s(self, pose: Pose2D, now_s: float) -> float | None:
        if self._anchor is None or math.dist(self._anchor[:2], pose.xy) > self.radius_m:
            self._anchor = (pose.x_m, pose.y_m, now_s)
            return None
        return now_s - self._anchor[2]

    def reset(self) -> None:
        self._anchor = None
