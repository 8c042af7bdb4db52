"""The particle filter's compiled kernels against the code they replaced, on the same particles and scan."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from bimnav.localization import _kernels
from bimnav.localization.particle_filter import _bin_keys


@njit(cache=True)
def _likelihood_one_particle_at_a_time(particles, field, res, ox, oy, ranges, angles, max_range, off_map):
    """The likelihood field kernel as it was before beams went outermost (the reference), reading the
    field as it is now: pz³ for a beam come in by the nearest surface, for one gone through, and the
    gradient that tells them."""
    n = particles.shape[0]
    rows, cols = field.shape[0], field.shape[1]
    out = np.empty(n)
    m = ranges.shape[0]
    bx = np.empty(m)
    by = np.empty(m)
    used = 0
    for k in range(m):
        if ranges[k] < max_range:
            bx[used] = ranges[k] * math.cos(angles[k])
            by[used] = ranges[k] * math.sin(angles[k])
            used += 1
    inv = 1.0 / res
    for i in range(n):
        x, y = particles[i, 0], particles[i, 1]
        c, s = math.cos(particles[i, 2]), math.sin(particles[i, 2])
        p = 1.0
        for k in range(used):
            wx, wy = c * bx[k] - s * by[k], s * bx[k] + c * by[k]
            cx = int(math.floor((x + wx - ox) * inv))
            cy = int(math.floor((y + wy - oy) * inv))
            if 0 <= cx < cols and 0 <= cy < rows:
                through = wx * field[cy, cx, 2] + wy * field[cy, cx, 3] > 0.0
                p += field[cy, cx, 1] if through else field[cy, cx, 0]
            else:
                p += off_map
        out[i] = p
    return out


def _case(seed):
    rng = np.random.default_rng(seed)
    field = np.empty((120, 200, 4), np.float32)
    field[..., :2] = rng.random((120, 200, 2)) ** 3
    heading = rng.uniform(-math.pi, math.pi, (120, 200))
    field[..., 2], field[..., 3] = np.cos(heading), np.sin(heading)
    # a tracking cloud, a spread one, and particles off the map on every side
    particles = np.vstack([
        np.column_stack([rng.normal(5.0, 0.3, 700), rng.normal(3.0, 0.3, 700), rng.normal(0.4, 0.2, 700)]),
        np.column_stack([rng.uniform(-2, 12, 700), rng.uniform(-2, 8, 700), rng.uniform(-math.pi, math.pi, 700)]),
    ])
    ranges = rng.uniform(0.1, 12.0, 90)
    ranges[::7] = 30.0  # at maximum range: skipped
    angles = np.linspace(-math.pi, math.pi, 90, endpoint=False)
    return particles, field, ranges, angles


def test_likelihood_weights_are_identical_to_the_one_particle_at_a_time_kernel():
    for seed in range(5):
        particles, field, ranges, angles = _case(seed)
        args = (particles, field, 0.05, -0.3, 0.2, ranges, angles, 30.0, 0.0125 ** 3)
        expected = _likelihood_one_particle_at_a_time(*args)
        got = _kernels.likelihood_weights(*args)
        assert np.array_equal(got, expected)  # bit for bit, not approximately
        assert (expected > 1.0).all() and np.ptp(expected) > 1.0  # the case is not degenerate


def test_occupied_bins_counts_the_distinct_histogram_keys():
    for seed in range(5):
        particles, _, _, _ = _case(seed)
        weights = np.random.default_rng(seed).random(len(particles))
        weights /= weights.sum()
        threshold = 0.1 / len(weights)
        expected = len(set(_bin_keys(particles)[weights > threshold].tolist()))
        assert _kernels.occupied_bins(particles, weights, threshold) == expected
