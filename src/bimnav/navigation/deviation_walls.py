"""The first check of the deviation finder: a wall not built.

Every beam of a scan is cast on the BIM's grid (as planned, doors open): where the model says it must
end on a wall, the real return tells whether the wall is there (a return at its face), missing (the
beam goes on past its far face) or hidden (something nearer). Grazing beams and glass (which the
lidar sees through) are not judged. Each wall is cut into bins along its length; a bin is *absent*
when beams went through it from several robot poses and far outnumber those it returned, *present*
when it returned enough. A wall is not built when enough of its judged bins are absent
(:attr:`DeviationConfig.min_absent_share`), the bins the robot had a clear view of; its confidence
is the share of its judged bins found absent times the share of its length judged.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from shapely.geometry import Point

from bimnav.building import Column, Wall
from bimnav.building.model import WallKind
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, rasterize
from bimnav.navigation import _kernels
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_record import WALL_NOT_BUILT, Deviation
from bimnav.navigation.deviation_shapes import axis, width
from bimnav.navigation.site import Site


class WallCheck:
    """Judges the beams of scans against the storey's walls (on ``bim``: the model's occupied cells as
    designed) and says which walls were not built."""

    def __init__(self, site: Site, grid: OccupancyGrid, bim: np.ndarray, config: DeviationConfig,
                 elements: Sequence[Wall | Column] | None = None):
        self.site, self.grid, self.config = site, grid, config
        frame = grid.frame
        self._blocked = bim | grid.unknown
        building = site.building
        windows = rasterize(frame, [w.footprint for w in building.windows if w.storey == grid.storey], touching=True)
        # the elements judged (default: the storey's walls that are not glass nor curtain-wall parts)
        self.walls: list = list(elements) if elements is not None else [
            w for w in building.walls if w.storey == grid.storey and w.kind == WallKind.WALL and not w.is_glass]
        self._wall_of = np.full(frame.shape, -1, np.int32)
        self.axis_rad = np.zeros(len(self.walls))
        self._origin = np.zeros((len(self.walls), 2))
        self._offset = np.zeros(len(self.walls) + 1, np.int64)
        for i, wall in enumerate(self.walls):
            cells = rasterize(frame, [wall.footprint], touching=True) & bim & ~windows
            self._wall_of[cells & (self._wall_of < 0)] = i
            (x0, y0), u, length = axis(wall.footprint)
            self.axis_rad[i], self._origin[i] = math.atan2(u[1], u[0]), (x0, y0)
            self._offset[i + 1] = self._offset[i] + max(1, math.ceil(length / config.bin_m))
        bins = int(self._offset[-1])
        self.through = np.zeros(bins, np.int32)
        self.returned = np.zeros(bins, np.int32)
        self.through_views = np.zeros(bins, np.int32)
        self._last_view = np.full(bins, -1, np.int64)
        self._points: dict[int, list[tuple[float, float]]] = {}
        self._poses: dict[int, list[tuple[float, float, float]]] = {}
        self._scans_through: dict[int, int] = {}
        self._first_s: dict[int, float] = {}
        self._view: int = -1
        self._view_pose: Pose2D | None = None
        self._steps = np.arange(1, int(config.within_m / (0.7 * frame.resolution_m)) + 1) * 0.7 * frame.resolution_m

    def view_from(self, pose: Pose2D) -> None:
        """A scan taken at ``pose``: a new view of the walls once the robot has moved far enough."""
        if self._view_pose is None or math.hypot(pose.x_m - self._view_pose.x_m,
                                                 pose.y_m - self._view_pose.y_m) >= self.config.pose_spacing_m:
            self._view, self._view_pose = self._view + 1, pose

    def judge(self, pose: Pose2D, scan: LaserScan, now_s: float) -> None:
        """Count the beams of ``scan`` that returned from a wall's bin and those that went through it."""
        config, frame = self.config, self.grid.frame
        angles = np.asarray(scan.angles_rad, float) + pose.yaw_rad
        ranges = np.asarray(scan.ranges_m, float)
        ranges = np.where(np.isfinite(ranges) & (ranges < scan.range_max_m), ranges, np.inf)
        steps, cos, sin = self._steps, np.cos(angles), np.sin(angles)
        first, exit_i, label, crossed = _kernels.wall_crossings(self._blocked, self._wall_of, pose.x_m, pose.y_m, cos,
                                                                sin, steps, frame.origin_x_m, frame.origin_y_m,
                                                                frame.resolution_m)
        expected = steps[first]
        judged = crossed & (expected >= config.near_m)
        judged &= steps[exit_i] + config.tolerance_m < min(config.within_m, scan.range_max_m)
        wall_axis = self.axis_rad[np.maximum(label, 0)]
        judged &= np.abs(np.sin(angles - wall_axis)) >= config.min_incidence_cos
        returned = judged & (np.abs(ranges - expected) <= config.tolerance_m)
        through = judged & (ranges > steps[exit_i] + config.tolerance_m)
        hit_x, hit_y = pose.x_m + cos * expected, pose.y_m + sin * expected  # where each beam met its wall
        for votes, mask in ((self.returned, returned), (self.through, through)):
            if mask.any():
                np.add.at(votes, self._bin(label[mask], hit_x[mask], hit_y[mask]), 1)
        if through.any():
            self._keep_evidence(pose, now_s, label, through, hit_x, hit_y)

    def _keep_evidence(self, pose: Pose2D, now_s: float, label: np.ndarray, through: np.ndarray,
                       hit_x: np.ndarray, hit_y: np.ndarray) -> None:
        """The views, points and poses of the beams that went through walls (``through``), for the verdicts."""
        config = self.config
        where = self._bin(label[through], hit_x[through], hit_y[through])
        fresh = np.unique(where[self._last_view[where] < self._view])
        self.through_views[fresh] += 1
        self._last_view[fresh] = self._view
        for wall in np.unique(label[through]):
            mine = through & (label == wall)
            i = int(wall)
            self._scans_through[i] = self._scans_through.get(i, 0) + 1
            self._first_s.setdefault(i, now_s)
            points = self._points.setdefault(i, [])
            if len(points) < config.max_points:
                crossing = np.column_stack([hit_x[mine], hit_y[mine]])[:: 3]
                points.extend((round(float(x), 3), round(float(y), 3)) for x, y in crossing)
            poses = self._poses.setdefault(i, [])
            at = (round(pose.x_m, 3), round(pose.y_m, 3), round(pose.yaw_rad, 3))
            if len(poses) < config.max_poses and (not poses or math.dist(poses[-1][:2], at[:2]) >= config.pose_spacing_m):
                poses.append(at)

    def _bin(self, walls: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The flat bin index of points ``(x, y)`` on the walls ``walls``."""
        along = ((x - self._origin[walls, 0]) * np.cos(self.axis_rad[walls])
                 + (y - self._origin[walls, 1]) * np.sin(self.axis_rad[walls]))
        count = self._offset[walls + 1] - self._offset[walls]
        return self._offset[walls] + np.clip(np.floor(along / self.config.bin_m).astype(np.int64), 0, count - 1)

    # -- verdicts -----------------------------------------------------------------------------------
    def walls_not_built(self) -> list[tuple[int, float, int, int]]:
        """``(wall index, confidence, absent bins, judged bins)`` of each wall the evidence says was not
        built; and (as negative confidence) the walls it says stand, so that an earlier verdict clears."""
        c = self.config
        absent = ((self.through >= c.min_bin_beams) & (self.through_views >= c.min_bin_poses)
                  & (self.through >= c.absent_ratio * self.returned))
        present = (self.returned >= c.min_bin_beams) & ~absent
        verdicts = []
        for i in range(len(self.walls)):
            part = slice(self._offset[i], self._offset[i + 1])
            n_absent, n_judged = int(absent[part].sum()), int((absent[part] | present[part]).sum())
            bins = int(self._offset[i + 1] - self._offset[i])
            if n_absent >= c.min_absent_bins and n_absent >= c.min_absent_share * n_judged:
                verdicts.append((i, n_absent / n_judged * min(1.0, n_judged / bins), n_absent, n_judged))
            elif n_judged >= c.min_absent_bins:
                verdicts.append((i, -1.0, n_absent, n_judged))
        return verdicts

    def deviations(self, now_s: float) -> tuple[dict[str, Deviation], set[str]]:
        """The walls not built, by deviation id, and the ids of those the evidence shows standing."""
        found: dict[str, Deviation] = {}
        standing: set[str] = set()
        for i, confidence, n_absent, n_judged in self.walls_not_built():
            wall = self.walls[i]
            key = f"{WALL_NOT_BUILT}:{wall.id}"
            if confidence < 0:
                standing.add(key)
                continue
            found[key] = self._deviation(key, i, wall, confidence, n_absent, n_judged, now_s)
        return found, standing

    def _deviation(self, key: str, i: int, wall: Wall, confidence: float, n_absent: int, n_judged: int,
                   now_s: float) -> Deviation:
        part = slice(self._offset[i], self._offset[i + 1])
        centre = wall.footprint.centroid
        spaces = self._spaces_beside(wall)
        poses = [list(p) for p in self._poses.get(i, [])]
        evidence = {"points": [list(p) for p in self._points.get(i, [])], "poses": poses,
                    "scans": self._scans_through.get(i, 0), "beams_through": int(self.through[part].sum()),
                    "beams_returned": int(self.returned[part].sum()), "bins_absent": n_absent, "bins_judged": n_judged,
                    "bins": int(self._offset[i + 1] - self._offset[i]), "bin_m": self.config.bin_m}
        summary = (f"{wall.name}: the lidar saw through it in {evidence['scans']} scans from "
                   f"{len(poses)} poses ({evidence['beams_through']} beams went through it, "
                   f"{evidence['beams_returned']} returned from it); {n_absent} of the {n_judged} "
                   f"{self.config.bin_m:g} m stretches seen are missing")
        return Deviation(key, WALL_NOT_BUILT, self.grid.storey, wall.id, (wall.id, *spaces), wall.footprint.wkt,
                         centre.x, centre.y, round(confidence, 3), evidence, self._first_s.get(i, now_s), now_s, summary)

    def _spaces_beside(self, wall: Wall) -> tuple[str, ...]:
        (x0, y0), u, length = axis(wall.footprint)
        mx, my = x0 + u[0] * length / 2, y0 + u[1] * length / 2
        off = width(wall.footprint, u) / 2 + 0.3
        ids = []
        for sign in (1, -1):
            at = Point(mx - sign * u[1] * off, my + sign * u[0] * off)
            ids += [s.id for s in self.site.building.spaces_on(self.grid.storey) if not s.derived and s.footprint.contains(at)]
        return tuple(dict.fromkeys(ids))
