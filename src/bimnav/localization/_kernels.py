"""Compiled inner loops of the particle filter (numba)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def likelihood_weights(particles, pz_cubed, res, ox, oy, ranges, angles, max_range, off_map):
    """AMCL's likelihood field model (Thrun et al., Probabilistic Robotics §6.4, as Nav2 AMCL
    combines it): for each particle, p = 1 + Σ pz³ over the beams, with
    pz = z_hit · exp(−d² / 2σ²) + z_rand / max_range, d the distance from the beam's end to the
    nearest obstacle — precomputed per cell as ``pz_cubed`` (``off_map`` beyond the map). Beams at
    maximum range say nothing and are skipped."""
    n = particles.shape[0]
    rows, cols = pz_cubed.shape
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
    for i in range(n):
        x, y = particles[i, 0], particles[i, 1]
        c, s = math.cos(particles[i, 2]), math.sin(particles[i, 2])
        p = 1.0
        for k in range(used):
            cx = int(math.floor((x + c * bx[k] - s * by[k] - ox) * inv))
            cy = int(math.floor((y + s * bx[k] + c * by[k] - oy) * inv))
            if 0 <= cx < cols and 0 <= cy < rows:
                p += pz_cubed[cy, cx]
            else:
                p += off_map
        out[i] = p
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
