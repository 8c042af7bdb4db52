"""Compiled inner loops of the particle filter (numba)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def likelihood_weights(particles, distance, res, ox, oy, ranges, angles, max_range, z_hit, z_rand, sigma_hit):
    """AMCL's likelihood field model (Thrun et al., Probabilistic Robotics §6.4, as Nav2 AMCL
    combines it): for each particle, p = 1 + Σ pz³ over the beams, with
    pz = z_hit · exp(−d² / 2σ²) + z_rand / max_range, d the distance from the beam's end to the
    nearest obstacle. Beams at maximum range say nothing and are skipped."""
    n = particles.shape[0]
    rows, cols = distance.shape
    out = np.empty(n)
    denom = 2.0 * sigma_hit * sigma_hit
    rand = z_rand / max_range
    for i in range(n):
        x, y, yaw = particles[i, 0], particles[i, 1], particles[i, 2]
        p = 1.0
        for k in range(ranges.shape[0]):
            r = ranges[k]
            if not r < max_range:
                continue
            a = yaw + angles[k]
            cx = int(math.floor((x + r * math.cos(a) - ox) / res))
            cy = int(math.floor((y + r * math.sin(a) - oy) / res))
            if 0 <= cx < cols and 0 <= cy < rows:
                d = distance[cy, cx]
            else:
                d = 2.0  # off the map: as far from any wall as the field is clipped
            pz = z_hit * math.exp(-(d * d) / denom) + rand
            p += pz * pz * pz
        out[i] = p
    return out


@njit(cache=True)
def sample_odometry(particles, d_rot1, d_trans, d_rot2, a1, a2, a3, a4, noise):
    """Thrun's sample_motion_model_odometry, applied in place; ``noise`` holds N×3 standard normals."""
    for i in range(particles.shape[0]):
        s1 = math.sqrt(a1 * d_rot1 * d_rot1 + a2 * d_trans * d_trans)
        st = math.sqrt(a3 * d_trans * d_trans + a4 * (d_rot1 * d_rot1 + d_rot2 * d_rot2))
        s2 = math.sqrt(a1 * d_rot2 * d_rot2 + a2 * d_trans * d_trans)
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
