"""Compiled inner loops of the particle filter (numba)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def likelihood_weights(particles, field, res, ox, oy, ranges, angles, max_range, off_map):
    """AMCL's likelihood field model (Thrun et al., Probabilistic Robotics §6.4, as Nav2 AMCL
    combines it): for each particle, p = 1 + Σ pz³ over the beams, with
    pz = z_hit · exp(−d² / 2σ²) + z_rand / max_range, d the distance from the beam's end to the
    obstacle surface it came in by — precomputed per cell in ``field`` (rows × cols × 4: pz³ for a
    beam come in by the nearest surface, pz³ for one gone through it, and the unit gradient of the
    signed distance; a beam whose direction runs along the gradient has gone through), ``off_map``
    beyond the map. Beams at maximum range say nothing and are skipped."""
    n = particles.shape[0]
    rows, cols = field.shape[0], field.shape[1]
    out = np.empty(n)
    m = ranges.shape[0]
    bx = np.empty(m)
    by = np.empty(m)
    used = 0
    for k in range(m):  # each beam's end in the sensor frame, once
        if ranges[k] < max_range:
            bx[used] = ranges[k] * math.cos(angles[k])
            by[used] = ranges[k] * math.sin(angles[k])
            used += 1
    inv = 1.0 / res
    xs = np.empty(n)
    ys = np.empty(n)
    cos_yaw = np.empty(n)
    sin_yaw = np.empty(n)
    for i in range(n):
        out[i] = 1.0
        xs[i], ys[i] = particles[i, 0], particles[i, 1]
        cos_yaw[i] = math.cos(particles[i, 2])
        sin_yaw[i] = math.sin(particles[i, 2])
    # Beam by beam over every particle, in two passes: the cells the beam's ends fall in (no branch,
    # so the compiler runs it on vectors), then the lookups. Each particle still adds its beams in
    # beam order, so its weight is the same to the bit as one particle's beams summed at a time.
    # (A cell index from truncation is its floor: only ends at or past the map's origin are looked up.)
    flat = field.reshape((rows * cols, 4))
    cell = np.empty(n, np.int64)
    wx = np.empty(n)
    wy = np.empty(n)
    for k in range(used):
        ex, ey = bx[k], by[k]
        for i in range(n):
            wx[i] = cos_yaw[i] * ex - sin_yaw[i] * ey  # the beam in the map's frame
            wy[i] = sin_yaw[i] * ex + cos_yaw[i] * ey
            fx = (xs[i] + wx[i] - ox) * inv
            fy = (ys[i] + wy[i] - oy) * inv
            inside = (fx >= 0.0) & (fx < cols) & (fy >= 0.0) & (fy < rows)
            cell[i] = np.int64(fy) * cols + np.int64(fx) if inside else -1
        for i in range(n):
            j = cell[i]
            if j >= 0:
                through = wx[i] * flat[j, 2] + wy[i] * flat[j, 3] > 0.0
                out[i] += flat[j, 1] if through else flat[j, 0]
            else:
                out[i] += off_map
    return out


@njit(cache=True)
def sample_odometry(particles, d_rot1, d_trans, d_rot2, a1, a2, a3, a4, noise):
    """Thrun's sample_motion_model_odometry, applied in place; ``noise`` holds N×3 standard normals.
    As in AMCL, a turn's noise is measured from straight ahead or straight back, whichever is
    nearer: backing up is a turn of π by the formula, not by the wheels."""
    n1 = min(abs(d_rot1), math.pi - abs(d_rot1))
    n2 = min(abs(d_rot2), math.pi - abs(d_rot2))
    s1 = math.sqrt(a1 * n1 * n1 + a2 * d_trans * d_trans)
    st = math.sqrt(a3 * d_trans * d_trans + a4 * (n1 * n1 + n2 * n2))
    s2 = math.sqrt(a1 * n2 * n2 + a2 * d_trans * d_trans)
    for i in range(particles.shape[0]):
        r1 = d_rot1 - s1 * noise[i, 0]
        t = d_trans - st * noise[i, 1]
        r2 = d_rot2 - s2 * noise[i, 2]
        yaw = particles[i, 2] + r1
        particles[i, 0] += t * math.cos(yaw)
        particles[i, 1] += t * math.sin(yaw)
        particles[i, 2] = math.atan2(math.sin(yaw + r2), math.cos(yaw + r2))


@njit(cache=True)
def low_variance_indices(weights, count, start):
    """Low-variance (systematic) resampling: ``count`` indices, one comb of step 1/count from ``start``."""
    out = np.empty(count, np.int64)
    c = weights[0]
    i = 0
    for m in range(count):
        u = start + m / count
        while u > c and i < weights.shape[0] - 1:
            i += 1
            c += weights[i]
        out[m] = i
    return out


@njit(cache=True)
def occupied_bins(particles, weights, threshold):
    """How many KLD histogram bins (0.5 m × 0.5 m × 10°, keyed as ``particle_filter._bin_keys``)
    hold a particle weighing more than ``threshold``: distinct keys, by open addressing."""
    size, shift = 1, 64
    while size < 2 * particles.shape[0]:
        size *= 2
        shift -= 1
    table = np.empty(size, np.int64)
    used = np.zeros(size, np.bool_)
    step_yaw = math.radians(10)
    count = 0
    for i in range(particles.shape[0]):
        if weights[i] > threshold:
            bx = np.int64(math.floor(particles[i, 0] / 0.5))
            by = np.int64(math.floor(particles[i, 1] / 0.5))
            bt = np.int64(math.floor(particles[i, 2] / step_yaw))
            key = (bx * 1_000_003 + by) * 64 + bt % 64
            slot = ((key * np.int64(-7046029254386353131)) >> shift) & (size - 1)  # Fibonacci hashing
            while used[slot] and table[slot] != key:
                slot = (slot + 1) & (size - 1)
            if not used[slot]:
                used[slot] = True
                table[slot] = key
                count += 1
    return count

