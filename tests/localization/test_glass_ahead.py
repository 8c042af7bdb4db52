"""The bridge's look along the planned path for glass, taken from what ``set_path`` keeps, against the
walk along the path point by point that it replaced (random paths and poses on the demo's grid)."""

from __future__ import annotations

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose


def _walked(grid, points, x, y, lookahead_m):
    """The glass ahead, point by point: from the path's point nearest (x, y), every fourth point within
    ``lookahead_m`` along the path."""
    frame = grid.frame
    gaps = np.linalg.norm(points - [x, y], axis=1)
    start = int(np.argmin(gaps))
    steps = np.linalg.norm(np.diff(points[start:], axis=0), axis=1)
    reach = points[start: start + 1 + int(np.searchsorted(np.cumsum(steps), lookahead_m))]
    cells = [frame.to_cell(px, py) for px, py in reach[::4]]
    return any(frame.contains(c) and grid.glass_zone[c] for c in cells)


def test_the_glass_ahead_is_the_point_by_point_walk_s(demo_building):
    grid = build_occupancy_grid(demo_building)
    assert grid.glass_zone.any()
    rng = np.random.default_rng(7)
    x0, y0, x1, y1 = grid.frame.bounds
    pose = LocalizedPose(grid, Pose2D(5.0, 12.0, 0.0), mode="bridge", seed=0)
    answers = []
    for _ in range(300):
        # a wandering path of 0.05 m steps, some of it outside the grid
        start = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1])
        turns = np.cumsum(rng.normal(0, 0.2, int(rng.integers(1, 400))))
        points = start + np.cumsum(0.05 * np.column_stack([np.cos(turns), np.sin(turns)]), axis=0)
        pose.set_path(points)
        x, y = points[int(rng.integers(len(points)))] + rng.normal(0, 0.5, 2)
        lookahead = float(rng.uniform(0.2, 5.0))
        pose.lookahead_m = lookahead
        pose.ekf.state[:2] = (x, y)  # the robot's estimate, off the path
        cell = grid.frame.to_cell(x, y)
        in_glass = grid.frame.contains(cell) and bool(grid.glass_zone[cell])
        walked = _walked(grid, points, x, y, lookahead)
        assert pose._lidar_distrusted() == (in_glass or walked)
        answers.append(walked)
    assert 20 < sum(answers) < 280  # both answers, many times
    pose.set_path(np.zeros((0, 2)))
    assert pose._path_ahead is None
