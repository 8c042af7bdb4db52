"""The wall check's compiled march of a scan's beams (``_kernels.wall_crossings``) gives what the numpy
code it replaced gives (kept here as it was written), on random grids of walls, poses and beams."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.navigation import _kernels


def _reference(blocked, wall_of, x, y, angles, steps, origin_x, origin_y, resolution):
    xs = x + np.cos(angles)[:, None] * steps[None, :]
    ys = y + np.sin(angles)[:, None] * steps[None, :]
    rows = np.clip(np.floor((ys - origin_y) / resolution).astype(np.int64), 0, blocked.shape[0] - 1)
    cols = np.clip(np.floor((xs - origin_x) / resolution).astype(np.int64), 0, blocked.shape[1] - 1)
    hit = blocked[rows, cols]
    first = np.argmax(hit, axis=1)
    beams = np.arange(len(angles))
    label = wall_of[rows[beams, first], cols[beams, first]]
    leaving = (np.arange(len(steps))[None, :] >= first[:, None]) & (wall_of[rows, cols] != label[:, None])
    exit_i = np.argmax(leaving, axis=1)
    crossed = hit[beams, first] & (label >= 0) & leaving[beams, exit_i]
    return first, exit_i, label, crossed


@pytest.mark.parametrize("seed", range(6))
def test_the_march_meets_and_leaves_the_walls_the_numpy_version_does(seed):
    rng = np.random.default_rng(seed)
    shape, resolution = (60, 80), 0.05
    wall_of = np.full(shape, -1, np.int32)
    for i in range(12):  # walls: thin bars, some touching each other
        r, c = rng.integers(0, shape[0] - 4), rng.integers(0, shape[1] - 4)
        if rng.random() < 0.5:
            wall_of[r:r + rng.integers(1, 4), c:c + rng.integers(5, 30)] = i
        else:
            wall_of[r:r + rng.integers(5, 30), c:c + rng.integers(1, 4)] = i
    blocked = (wall_of >= 0) | (rng.random(shape) < 0.01)  # and clutter that is no wall
    steps = np.arange(1, int(2.0 / (0.7 * resolution)) + 1) * 0.7 * resolution
    kinds = set()
    for _ in range(10):
        x, y = rng.uniform(0, shape[1] * resolution), rng.uniform(0, shape[0] * resolution)
        angles = np.sort(rng.uniform(-np.pi, np.pi, 90))
        ours = _kernels.wall_crossings(blocked, wall_of, x, y, np.cos(angles), np.sin(angles), steps, 0.0, 0.0,
                                       resolution)
        first, exit_i, label, crossed = _reference(blocked, wall_of, x, y, angles, steps, 0.0, 0.0, resolution)
        assert np.array_equal(ours[3], crossed)
        kinds.update(crossed.tolist())
        for got, want in zip(ours[:3], (first, exit_i, label)):
            assert np.array_equal(got[crossed], want[crossed])
    assert kinds == {True, False}  # beams that crossed a wall and beams that did not
