"""The particle filter's compiled kernels against the code they replaced, on the same particles and scan."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from bimnav.localization import _kernels


def _bin_keys(particles: np.ndarray) -> np.ndarray:
    """One integer per KLD histogram bin (0.5 m × 0.5 m × 10°), in numpy (the reference)."""
    bx = np.floor(particles[:, 0] / 0.5).astype(np.int64)
    by = np.floor(particles[:, 1] / 0.5).astype(np.int64)
    bt = np.floor(particles[:, 2] / math.radians(10)).astype(np.int64)
    return (bx * 1_000_003 + by) * 64 + (bt % 64)


@njit(cache=True)
def _likelihood_one_particle_at_a_time(particles, field, pz_table, res, ox, oy, ranges, angles, max_range):
    """The likelihood field kernel as it was before beams went outermost (the reference), reading the
    field as it is now (two distance codes and the gradient's direction, packed) and placing the
    beams' ends in single precision, in cells, as it does; the beam's direction against the gradient's
    in whole 256ths of a turn, taken modulo a turn (the kernel does it with a bit mask)."""
    n = particles.shape[0]
    rows, cols = field.shape
    turn = 256.0 / (2.0 * math.pi)
    out = np.empty(n)
    for i in range(n):
        x, y = np.float32((particles[i, 0] - ox) / res), np.float32((particles[i, 1] - oy) / res)
        c, s = math.cos(np.float32(particles[i, 2])), math.sin(np.float32(particles[i, 2]))
        q = round(particles[i, 2] * turn)
        p = 1.0
        for k in range(ranges.shape[0]):
            if ranges[k] >= max_range:
                continue
            bx = np.float32(ranges[k] * math.cos(angles[k]) / res)
            by = np.float32(ranges[k] * math.sin(angles[k]) / res)
            fx = x + c * bx - s * by
            fy = y + s * bx + c * by
            if fx >= 0 and fy >= 0 and fx < cols and fy < rows:
                v = np.int64(field[int(math.floor(fy)), int(math.floor(fx))])
                heading = q + round(angles[k] * turn)
                through = (heading - (v >> 16) + 64) % 256 < 128  # within a quarter turn of the gradient
                p += pz_table[(v >> 8) % 256] if through else pz_table[v % 256]
            else:
                p += pz_table[-1]
        out[i] = p
    return out


def _case(seed):
    rng = np.random.default_rng(seed)
    codes = rng.integers(0, 251, (2, 120, 200)).astype(np.uint32)
    direction = rng.integers(0, 256, (120, 200)).astype(np.uint32)
    field = codes[0] | (codes[1] << 8) | (direction << 16)
    pz_table = rng.random(251) ** 3
    # a tracking cloud, a spread one, and particles off the map on every side
    particles = np.vstack([
        np.column_stack([rng.normal(5.0, 0.3, 700), rng.normal(3.0, 0.3, 700), rng.normal(0.4, 0.2, 700)]),
        np.column_stack([rng.uniform(-2, 12, 700), rng.uniform(-2, 8, 700), rng.uniform(-math.pi, math.pi, 700)]),
    ])
    ranges = rng.uniform(0.1, 12.0, 90)
    ranges[::7] = 30.0  # at maximum range: skipped
    angles = np.linspace(-math.pi, math.pi, 90, endpoint=False)
    return particles, field, pz_table, ranges, angles


def test_likelihood_weights_are_identical_to_the_one_particle_at_a_time_kernel():
    for seed in range(5):
        particles, field, pz_table, ranges, angles = _case(seed)
        args = (particles, field, pz_table, 0.05, -0.3, 0.2, ranges, angles, 30.0)
        expected = _likelihood_one_particle_at_a_time(*args)
        got = _kernels.likelihood_weights(*args)
        assert np.array_equal(got, expected)  # bit for bit, not approximately
        assert (expected > 1.0).all() and np.ptp(expected) > 1.0  # the case is not degenerate


def test_occupied_bins_counts_the_distinct_histogram_keys():
    for seed in range(5):
        particles, _, _, _, _ = _case(seed)
        weights = np.random.default_rng(seed).random(len(particles))
        weights /= weights.sum()
        threshold = 0.1 / len(weights)
        expected = len(set(_bin_keys(particles)[weights > threshold].tolist()))
        assert _kernels.occupied_bins(particles, weights, threshold) == expected


def test_the_fullest_bin_is_the_one_sorting_the_keys_finds():
    """The filter's estimate starts from the bin of the greatest weight: the kernel's hashing against
    numpy's unique and weighted bincount (as the filter found it before), ties included."""
    for seed in range(20):
        rng = np.random.default_rng(seed)
        particles, _, _, _, _ = _case(seed)
        weights = rng.random(len(particles))
        if seed % 4 == 0:  # equal weights: bins of equal totals tie, the smallest key wins
            weights[:] = 1.0 / len(weights)
        if seed % 4 == 1:  # a few particles, every one in a bin of its own
            particles, weights = particles[700:705], weights[700:705]
        _, inverse = np.unique(_bin_keys(particles), return_inverse=True)
        expected = inverse == int(np.argmax(np.bincount(inverse, weights=weights)))
        assert np.array_equal(_kernels.fullest_bin(particles, weights), expected), seed


def test_the_ziggurat_tables_are_numpys():
    """Our ziggurat's tables, computed from the layers' construction, against numpy's own (as numba
    ships them for its generator methods)."""
    from numba.np.random import _constants as numpys

    assert np.allclose(_kernels.ZIGGURAT_WI, numpys.wi_double, rtol=1e-12, atol=0)
    assert np.allclose(_kernels.ZIGGURAT_FI, numpys.fi_double, rtol=1e-12, atol=0)
    assert np.allclose(_kernels.ZIGGURAT_KI.astype(float), numpys.ki_double.astype(float), rtol=1e-12, atol=0)


def test_the_motion_noise_is_standard_normal():
    """The bulk ziggurat's numbers against the normal distribution: Kolmogorov-Smirnov over 400,000
    draws, the moments, and the tail beyond the base layer (3.65, drawn by the slow path) as often as
    the distribution has it; with too few words it stops and says how far it got."""
    from scipy import stats

    for seed in range(3):
        x = _kernels.normal_noise(np.random.default_rng(seed), 400_000)
        assert stats.kstest(x, "norm").pvalue > 1e-3
        assert abs(x.mean()) < 0.01 and abs(x.std() - 1) < 0.01 and abs(stats.skew(x)) < 0.02
        tail = np.mean(np.abs(x) > _kernels.ZIGGURAT_R)
        expected = 2 * stats.norm.sf(_kernels.ZIGGURAT_R)  # 2.6e-4: about 100 draws
        assert expected / 2 < tail < expected * 2
    words = np.random.default_rng(0).bit_generator.random_raw(400)
    out = np.full(200, np.nan)
    done = _kernels.standard_normals(words[:100], out, 0)  # a word makes one number at most
    assert 90 <= done <= 100 and np.isfinite(out[:done]).all() and np.isnan(out[done:]).all()
    assert _kernels.standard_normals(words[100:], out, done) == 200 and np.isfinite(out).all()


def test_random_poses_fall_uniformly_in_the_free_cells():
    """AMCL's random particles: each in one of the free cells (its jitter within the cell), each free
    cell as likely (chi-square over 40,000 poses in 40 cells), headings uniform over the turn."""
    from scipy import stats

    free_cells = np.array([(r, c) for r in range(3, 8) for c in range(10, 18)], dtype=np.int64)  # 40 cells
    words = np.random.default_rng(7).bit_generator.random_raw(4 * 40_000)
    poses = _kernels.random_poses(words, free_cells, 0.05, -1.0, 2.0)
    cols = np.floor((poses[:, 0] + 1.0) / 0.05).astype(int)
    rows = np.floor((poses[:, 1] - 2.0) / 0.05).astype(int)
    index = {(r, c): i for i, (r, c) in enumerate(free_cells.tolist())}
    picked = np.array([index[(r, c)] for r, c in zip(rows.tolist(), cols.tolist())])  # KeyError: not a free cell
    assert stats.chisquare(np.bincount(picked, minlength=40)).pvalue > 1e-3
    assert (poses[:, 2] >= -math.pi).all() and (poses[:, 2] < math.pi).all()
    assert stats.kstest(poses[:, 2], stats.uniform(-math.pi, 2 * math.pi).cdf).pvalue > 1e-3


def test_the_ekf_kernels_are_the_dense_products_they_replaced():
    """The EKF's predict and scalar update against numpy's dense F P Fᵀ + Q and P − K (h P), as
    ekf.PoseEkf wrote them before: random states, covariances, steps and measurement rows."""
    from bimnav.localization.ekf import N

    rng = np.random.default_rng(7)
    for _ in range(200):
        state, a = rng.normal(size=N), rng.normal(size=(N, N))
        covariance, dt, q = a @ a.T, rng.uniform(0.01, 0.2), rng.random(N) * 1e-3
        x, y, yaw, v, w = state[:5]
        f = np.eye(N)
        f[0, 2], f[0, 3] = -v * math.sin(yaw) * dt, math.cos(yaw) * dt
        f[1, 2], f[1, 3] = v * math.cos(yaw) * dt, math.sin(yaw) * dt
        f[2, 4] = dt
        moved, spread = _kernels.ekf_predict(state, covariance, dt, q)
        assert np.allclose(spread, f @ covariance @ f.T + np.diag(q), rtol=1e-12, atol=1e-14)
        assert np.allclose(moved[:3], [x + v * math.cos(yaw) * dt, y + v * math.sin(yaw) * dt,
                                       math.atan2(math.sin(yaw + w * dt), math.cos(yaw + w * dt))], rtol=1e-14)
        assert np.array_equal(moved[3:], state[3:])
        h = np.zeros(N)
        h[rng.choice(N, 2, replace=False)] = rng.normal(size=2)
        innovation, variance = rng.normal(), rng.uniform(1e-4, 1e-1)
        gain = covariance @ h / (float(h @ covariance @ h) + variance)
        updated, shrunk = _kernels.ekf_scalar_update(state, covariance, h, innovation, variance)
        assert np.allclose(updated, state + gain * innovation, rtol=1e-12, atol=1e-14)
        assert np.allclose(shrunk, covariance - np.outer(gain, h @ covariance), rtol=1e-12, atol=1e-12)
