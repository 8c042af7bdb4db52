"""The path follower's compiled inner loops give what the numpy code they replaced gives, bit for bit,
on random paths, poses and sensor readings (the numpy versions are kept here, as they were written)."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan, ObstacleView
from bimnav.grid import RoomIndex, build_occupancy_grid, mark_seen
from bimnav.navigation import ControllerConfig, PurePursuit
from bimnav.navigation.controller import touches
from bimnav.navigation.coverage import Coverage


def _command_reference(pursuit: PurePursuit, index: int, pose: Pose2D, *, speed_factor: float = 1.0,
                       obstacle_m: float = math.inf) -> tuple[int, float, float]:
    """``PurePursuit.command`` as first written, from progress ``index``: the new index and (v, w)."""
    c = pursuit.config
    here = np.array([pose.x_m, pose.y_m])
    end = int(np.searchsorted(pursuit._along, pursuit._along[index] + c.search_m, side="right"))
    window = pursuit.path[index: max(end, index + 1)]
    index += int(np.argmin(np.linalg.norm(window - here, axis=1)))
    rest = pursuit.path[index:]
    distance = np.linalg.norm(rest - here, axis=1)
    beyond = np.nonzero(distance >= c.lookahead_m)[0]
    target = rest[beyond[0]] if len(beyond) else rest[-1]
    remaining = float(pursuit._along[-1] - pursuit._along[index])
    dx, dy = target - here
    cos, sin = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    x_r, y_r = cos * dx + sin * dy, -sin * dx + cos * dy
    heading_error = math.atan2(y_r, x_r)
    if abs(heading_error) > c.rotate_in_place_rad:
        return index, 0.0, math.copysign(c.max_turn_radps * 0.8, heading_error)
    distance_sq = max(x_r * x_r + y_r * y_r, 1e-9)
    curvature = 2.0 * y_r / distance_sq
    v = c.max_speed_mps * speed_factor
    if abs(curvature) > 1.0 / c.min_turn_radius_m:
        v *= 1.0 / (c.min_turn_radius_m * abs(curvature))
    v = min(v, math.sqrt(2.0 * c.decel_mps2 * max(remaining, 0.0)) + 0.05)
    if obstacle_m <= c.stop_distance_m:
        v = 0.0
    elif obstacle_m < c.slow_distance_m:
        v *= max((obstacle_m - c.stop_distance_m) / (c.slow_distance_m - c.stop_distance_m), c.creep_fraction)
    w = float(np.clip(v * curvature, -c.max_turn_radps, c.max_turn_radps))
    if v == 0.0 and obstacle_m <= c.stop_distance_m:
        w = 0.0
    return index, v, w


def _blocking_reference(pursuit: PurePursuit, pose: Pose2D, view) -> float:
    c = pursuit.config
    ok = np.isfinite(view.ranges_m)
    if not ok.any():
        return math.inf
    reach = view.ranges_m[ok] + c.front_m
    angles = view.angles_rad[ok] + pose.yaw_rad
    points = np.column_stack([pose.x_m + reach * np.cos(angles), pose.y_m + reach * np.sin(angles)])
    ahead = pursuit.path[pursuit._index:]
    steps = np.linalg.norm(np.diff(ahead, axis=0), axis=1)
    ahead = ahead[: int(np.searchsorted(np.cumsum(steps), c.slow_distance_m + 1.0)) + 2]
    gaps = np.linalg.norm(points[:, None, :] - ahead[None, :, :], axis=2).min(axis=1)
    in_way = gaps <= c.path_corridor_m
    return float(view.ranges_m[ok][in_way].min()) if in_way.any() else math.inf


def _touches_reference(scan, v, w, config, *, horizon_s=0.5, margin_m=0.03, steps=5) -> bool:
    """Within the margin (a box round the footprint) at a step of the motion, and nearer than the nearest
    point is now."""
    if scan is None:
        return False
    half_l, half_w = config.front_m, config.width_m / 2
    near = scan.ranges_m < math.hypot(half_l + margin_m, half_w + margin_m) + abs(v) * horizon_s
    if not near.any():
        return False
    px = scan.ranges_m[near] * np.cos(scan.angles_rad[near])
    py = scan.ranges_m[near] * np.sin(scan.angles_rad[near])
    limit = min(margin_m, float(np.max([np.abs(px) - half_l, np.abs(py) - half_w], axis=0).min()))
    for k in range(1, steps + 1):
        t = horizon_s * k / steps
        yaw = w * t
        if abs(w) > 1e-6:
            x, y = v / w * math.sin(yaw), v / w * (1.0 - math.cos(yaw))
        else:
            x, y = v * t, 0.0
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = px - x, py - y
        off = np.maximum(np.abs(c * dx + s * dy) - half_l, np.abs(-s * dx + c * dy) - half_w)
        if np.any((off <= margin_m) & (off < limit)):
            return True
    return False


def _random_path(rng) -> np.ndarray:
    n = int(rng.integers(1, 60))
    kind = rng.integers(3)
    if kind == 0:  # a grid path: cell centres, 5 cm steps, straight and diagonal
        steps = rng.integers(-1, 2, (n, 2)) * 0.05
        return np.cumsum(np.vstack([rng.uniform(0, 5, (1, 2)).round(2) + 0.025, steps]), axis=0)
    if kind == 1:  # a loop back on itself
        t = np.linspace(0, 2 * np.pi, n)
        return np.column_stack([np.cos(t), np.sin(t)]) * rng.uniform(0.2, 3.0)
    return np.cumsum(rng.normal(0, 0.3, (n, 2)), axis=0)


def test_the_pursuits_progress_target_and_command_agree_with_numpy():
    rng = np.random.default_rng(11)
    moved = 0
    for _ in range(400):
        path = _random_path(rng)
        config = ControllerConfig(lookahead_m=float(rng.uniform(0.1, 1.0)), search_m=float(rng.uniform(0.0, 3.0)))
        pursuit = PurePursuit(path, config)
        for _ in range(8):
            x, y = path[rng.integers(len(path))] + rng.normal(0, 0.4, 2)
            pose = Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
            obstacle = float(rng.choice([math.inf, 0.2, 0.9]))
            speed = float(rng.choice([1.0, 0.5]))
            index, v, w = _command_reference(pursuit, pursuit.progress_index, pose, speed_factor=speed,
                                             obstacle_m=obstacle)
            assert pursuit.command(pose, speed_factor=speed, obstacle_m=obstacle) == (v, w)
            assert pursuit.progress_index == index
            moved += index > 0
    assert moved > 500


def test_what_blocks_the_path_ahead_agrees_with_numpy():
    rng = np.random.default_rng(12)
    angles = np.linspace(-0.76, 0.76, 29)
    found = 0
    for _ in range(600):
        path = _random_path(rng)
        pursuit = PurePursuit(path, ControllerConfig())
        pursuit._index = int(rng.integers(len(path)))
        x, y = path[pursuit._index] + rng.normal(0, 0.3, 2)
        pose = Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        ranges = rng.uniform(0.0, 4.0, 29)
        ranges[rng.random(29) < 0.4] = np.inf
        if rng.random() < 0.05:
            ranges[:] = np.inf
        view = ObstacleView(0.0, angles, ranges)
        expected = _blocking_reference(pursuit, pose, view)
        assert pursuit.blocking_m(pose, view) == expected
        found += math.isfinite(expected)
    assert 100 < found < 500


def test_the_collision_monitor_agrees_with_numpy():
    rng = np.random.default_rng(13)
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    config = ControllerConfig()
    touched = 0
    for _ in range(1500):
        ranges = rng.uniform(0.2, 3.0, 360)
        ranges[rng.random(360) < rng.uniform(0.8, 1.0)] = np.inf
        scan = LaserScan(0.0, angles, ranges, 0.1, 30.0)
        v = float(rng.choice([0.0, -0.1, rng.uniform(-0.8, 0.8)]))
        w = float(rng.choice([0.0, 1e-7, rng.uniform(-1.5, 1.5)]))
        expected = _touches_reference(scan, v, w, config)
        assert touches(scan, v, w, config) == expected
        touched += expected
    assert 100 < touched < 1400
    assert touches(None, 0.5, 0.0, config) is False


class _Site:
    def __init__(self):
        self.marked = []

    def mark_scanned(self, room, now_s):
        self.marked.append((room, now_s))


class _CoverageReference:
    """``Coverage`` as first written: ``mark_seen`` on the whole grid, the rooms counted from it every 10 scans."""

    def __init__(self, grid, rooms, site, *, scanned_share):
        self.grid, self.rooms, self.site, self.scanned_share = grid, rooms, site, scanned_share
        self.seen = np.zeros(grid.frame.shape, bool)
        self._free = ~(grid.occupied | grid.unknown)
        self._scanned, self._scans = set(), 0

    def observe(self, pose, scan, now_s):
        mark_seen(self.seen, self._free, self.grid.frame, pose.x_m, pose.y_m, scan.angles_rad + pose.yaw_rad,
                  scan.ranges_m, scan.range_max_m)
        self._scans += 1
        if self._scans < 10:
            return
        self._scans = 0
        of = self.rooms.of
        seen = np.bincount(of[self.seen & (of >= 0)], minlength=len(self.rooms.spaces))
        for i in np.nonzero(seen >= self.scanned_share * np.maximum(self.rooms.cells, 1))[0]:
            if int(i) not in self._scanned:
                self._scanned.add(int(i))
                self.site.mark_scanned(self.rooms.spaces[int(i)].id, now_s)


def test_coverage_marks_and_counts_rooms_as_the_whole_grid_version_did(demo_building):
    grid = build_occupancy_grid(demo_building)
    rooms = RoomIndex(grid.frame, [s for s in demo_building.spaces if s.storey == grid.storey])
    ours, theirs = Coverage(grid, rooms, _Site(), scanned_share=0.3), \
        _CoverageReference(grid, rooms, _Site(), scanned_share=0.3)
    rng = np.random.default_rng(14)
    free = np.argwhere(~(grid.occupied | grid.unknown))
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    for k in range(240):
        x, y = grid.frame.to_world(free[rng.integers(len(free))][None])[0] + rng.uniform(-0.025, 0.025, 2)
        ranges = rng.uniform(0.1, 12.0, 360) if rng.random() < 0.8 else rng.uniform(0.1, 30.0, 360)
        ranges[rng.random(360) < 0.1] = np.inf
        scan = LaserScan(k * 0.1, angles, ranges, 0.1, 30.0)
        pose = Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        ours.observe(pose, scan, k * 0.1)
        theirs.observe(pose, scan, k * 0.1)
        if k == 100:  # forgetting the coverage so far (as a study's start does)
            ours.seen[:] = False
            theirs.seen[:] = False
        if k == 170:  # or changing it any other way
            ours.seen[100:200, 100:300] = True
            theirs.seen[100:200, 100:300] = True
        if k % 7 == 0:
            assert np.array_equal(ours._seen, theirs.seen)
        assert ours.site.marked == theirs.site.marked
    assert ours.explored_m2 == float(theirs.seen.sum()) * grid.frame.resolution_m ** 2 > 0
    assert len(theirs.site.marked) >= 5


def test_planning_grids_alike_share_their_costs_and_follow_the_grid_when_it_changes(demo_building):
    from scipy import ndimage

    from bimnav.grid import planning_costs
    from bimnav.navigation import PlanningGrid

    grid = build_occupancy_grid(demo_building)
    for radius, keepout in ((0.25, False), (0.3, True), (0.25, False)):
        planning = PlanningGrid.from_grid(grid, radius_m=radius, keepout=keepout)
        assert np.array_equal(planning.costs, planning_costs(grid, radius_m=radius, keepout=keepout))
        nearest = ndimage.distance_transform_edt(~np.isfinite(planning.costs), return_indices=True)[1]
        assert np.array_equal(planning._nearest, nearest)
        assert not planning.costs.flags.writeable  # shared: nobody may change them in place
    again = build_occupancy_grid(demo_building)  # another grid alike: the same arrays
    assert PlanningGrid.from_grid(again, radius_m=0.25).costs is PlanningGrid.from_grid(grid, radius_m=0.25).costs
    door = next(iter(again.door_cells))
    before = PlanningGrid.from_grid(again, radius_m=0.25).costs
    again.set_door_closed(door)
    closed = PlanningGrid.from_grid(again, radius_m=0.25)
    assert np.array_equal(closed.costs, planning_costs(again, radius_m=0.25))
    assert not np.array_equal(closed.costs, before)
