"""Compiled inner loops of the particle filter and the EKF (numba)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def likelihood_weights(particles, field, pz_table, res, ox, oy, ranges, angles, max_range):
    """AMCL's likelihood field model (Thrun et al., Probabilistic Robotics §6.4, as Nav2 AMCL
    combines it): for each particle, p = 1 + Σ pz³ over the beams, with
    pz = z_hit · exp(−d² / 2σ²) + z_rand / max_range, d the distance from the beam's end to the
    obstacle surface it came in by. ``field`` (rows × cols, 32 bits a cell) holds two distance codes,
    bits 0–7 for a beam come in by the cell's nearest surface and 8–15 for one gone through it, and in
    bits 16–23 the direction of the signed distance's gradient (256ths of a turn): a beam whose own
    direction lies within a quarter turn of it has gone through. ``pz_table`` holds pz³ per code, its
    last entry for ends beyond the map. Beams at maximum range say nothing and are skipped."""
    n = particles.shape[0]
    rows, cols = field.shape[0], field.shape[1]
    off_map = pz_table[pz_table.shape[0] - 1]
    turn = 256.0 / (2.0 * math.pi)
    out = np.empty(n)
    m = ranges.shape[0]
    # The beams' ends are placed in single precision, in cells from the map's origin (8 lanes a vector
    # instead of 4; a thousandth of a cell at 10,000 cells): each beam's end in the sensor frame, and
    # its direction in whole 256ths of a turn plus three quarter turns: with the particle's heading
    # added, in the same units, and a cell's gradient direction taken away, bit 7 of the sum is set
    # when the beam runs within a quarter turn of the gradient (``through`` below: a subtraction and
    # a mask, for any headings)
    bx = np.empty(m, np.float32)
    by = np.empty(m, np.float32)
    bq = np.empty(m, np.int32)
    used = 0
    for k in range(m):
        if ranges[k] < max_range:
            bx[used] = ranges[k] * math.cos(angles[k]) / res
            by[used] = ranges[k] * math.sin(angles[k]) / res
            bq[used] = np.int32(round(angles[k] * turn)) + 64 + 128
            used += 1
    cols32, rows32, zero = np.float32(cols), np.float32(rows), np.float32(0.0)
    xs = np.empty(n, np.float32)
    ys = np.empty(n, np.float32)
    cos_yaw = np.empty(n, np.float32)
    sin_yaw = np.empty(n, np.float32)
    yq = np.empty(n, np.int32)
    for i in range(n):
        out[i] = 1.0
        xs[i] = (particles[i, 0] - ox) / res
        ys[i] = (particles[i, 1] - oy) / res
        yaw = np.float32(particles[i, 2])
        cos_yaw[i] = math.cos(yaw)
        sin_yaw[i] = math.sin(yaw)
        yq[i] = np.int32(round(particles[i, 2] * turn))
    # Beam by beam over every particle, in two passes: the cells the beam's ends fall in (no branch,
    # so the compiler runs it on vectors), then the lookups. Each particle still adds its beams in
    # beam order, so its weight is the same to the bit as one particle's beams summed at a time. (A
    # cell index from truncation is its floor: only ends at or past the map's origin are looked up.)
    flat = field.ravel()
    cell = np.empty(n, np.int32)
    for k in range(used):
        ex, ey, eq = bx[k], by[k], bq[k]
        for i in range(n):
            fx = xs[i] + cos_yaw[i] * ex - sin_yaw[i] * ey
            fy = ys[i] + sin_yaw[i] * ex + cos_yaw[i] * ey
            inside = (fx >= zero) & (fx < cols32) & (fy >= zero) & (fy < rows32)
            cell[i] = np.int32(fy) * np.int32(cols) + np.int32(fx) if inside else np.int32(-1)
        for i in range(n):
            j = cell[i]
            if j >= 0:
                v = np.int32(flat[j])
                # gone through (bit 7 set): the code in bits 8-15, else the one in bits 0-7
                through = (yq[i] + eq - (v >> 16)) & 128
                out[i] += pz_table[(v >> (through >> 4)) & 255]
            else:
                out[i] += off_map
    return out


@njit(cache=True)
def wrap(angle):
    """``angle`` in [−π, π), by arithmetic (a third of the time of atan2(sin, cos))."""
    return angle - 2.0 * math.pi * math.floor((angle + math.pi) / (2.0 * math.pi))


@njit(cache=True)
def sample_odometry(particles, d_rot1, d_trans, d_rot2, a1, a2, a3, a4, noise):
    """Thrun's sample_motion_model_odometry, applied in place; ``noise`` holds N×3 standard normals.
    As in AMCL, a turn's noise is measured from straight ahead or straight back, whichever is
    nearer: backing up is a turn of π by the formula, not by the wheels. The step's direction is
    taken in single precision (a relative error of 1e-7 on a step of centimetres, against noise of
    centimetres)."""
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
        heading = np.float32(yaw)
        particles[i, 0] += t * math.cos(heading)
        particles[i, 1] += t * math.sin(heading)
        particles[i, 2] = wrap(yaw + r2)


def _ziggurat_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Marsaglia & Tsang's ziggurat for the standard normal (2000), 256 layers, laid out as numpy's
    (layer 0 the base with the tail; 52 bits of the word against ``ki``, scaled by ``wi``; ``fi``
    the density at each layer's edge): a layer's right edge from the one below it, each layer of the
    same area ``v``."""
    r = ZIGGURAT_R
    f = lambda x: math.exp(-0.5 * x * x)  # noqa: E731
    v = r * f(r) + math.sqrt(math.pi / 2) * math.erfc(r / math.sqrt(2))
    x = [0.0] * 256  # x[0] = 0: the top layer's left edge
    x[255] = r
    for i in range(255, 1, -1):
        x[i - 1] = math.sqrt(-2.0 * math.log(v / x[i] + f(x[i])))
    base = v / f(r)  # the base layer's width, the tail's area counted in
    ki = np.array([math.floor(2.0 ** 52 * r / base), 0] + [math.floor(2.0 ** 52 * x[i - 1] / x[i]) for i in range(2, 256)],
                  dtype=np.uint64)
    wi = np.array([base] + x[1:]) / 2.0 ** 52
    fi = np.array([1.0] + [f(xi) for xi in x[1:]])
    return ki, wi, fi


ZIGGURAT_R = 3.6541528853610088  # the base layer's right edge
ZIGGURAT_KI, ZIGGURAT_WI, ZIGGURAT_FI = _ziggurat_tables()


@njit(cache=True)
def _unit(word):
    """A uniform double in [0, 1) from a 64-bit word (numpy's next_double)."""
    return (word >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def standard_normals(words, out, done):
    """Fill ``out[done:]`` with standard normals by the ziggurat, from ``words`` (uniform 64-bit
    words, taken in order; a draw outside the layers' boxes takes more): numpy's algorithm on words
    drawn in bulk, a few nanoseconds a number instead of a call into the generator for each.
    Returns how far ``out`` is filled when the words ran out (``out.shape[0]`` once done)."""
    ki, wi, fi = ZIGGURAT_KI, ZIGGURAT_WI, ZIGGURAT_FI
    w, m = 0, words.shape[0]
    i = done
    while i < out.shape[0]:
        if w >= m:
            return i
        r = words[w]
        w += 1
        idx = np.intp(r & np.uint64(0xFF))
        r >>= np.uint64(8)
        rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
        x = rabs * wi[idx] * (1.0 - 2.0 * np.float64(r & np.uint64(1)))  # the sign without a branch
        if rabs < ki[idx]:  # inside the layer's box: 99 % of draws
            out[i] = x
            i += 1
            continue
        if idx == 0:  # the tail, beyond ZIGGURAT_R: Marsaglia's exponential rejection
            while True:
                if w + 1 >= m:
                    return i
                xx = -math.log1p(-_unit(words[w])) / ZIGGURAT_R
                yy = -math.log1p(-_unit(words[w + 1]))
                w += 2
                if yy + yy > xx * xx:
                    out[i] = -(ZIGGURAT_R + xx) if (rabs >> np.uint64(8)) & np.uint64(1) else ZIGGURAT_R + xx
                    i += 1
                    break
        else:  # the wedge at the layer's edge
            if w >= m:
                return i
            u = _unit(words[w])
            w += 1
            if (fi[idx - 1] - fi[idx]) * u + fi[idx] < math.exp(-0.5 * x * x):
                out[i] = x
                i += 1
    return i


def normal_noise(rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` standard normals from ``rng``'s bit generator (the particle filter's motion noise)."""
    out = np.empty(count)
    done = 0
    while done < count:
        left = count - done
        done = standard_normals(rng.bit_generator.random_raw(left + left // 16 + 64), out, done)
    return out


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
def _bin_table_size(count):
    """The open-addressing table for ``count`` keys: its size (a power of two, at least twice as many
    slots) and the Fibonacci hash's shift."""
    size, shift = 1, 64
    while size < 2 * count:
        size *= 2
        shift -= 1
    return size, shift


@njit(cache=True)
def _bin_key(x, y, yaw):
    """A particle's KLD histogram bin (0.5 m × 0.5 m × 10°) as one integer (the tests' numpy
    ``_bin_keys`` is the reference)."""
    bx = np.int64(math.floor(x / 0.5))
    by = np.int64(math.floor(y / 0.5))
    bt = np.int64(math.floor(yaw / math.radians(10)))
    return (bx * 1_000_003 + by) * 64 + bt % 64


@njit(cache=True)
def _slot(table, used, key, size, shift):
    """The slot of ``key`` in the table, or of the free slot where it would go (linear probing)."""
    slot = ((key * np.int64(-7046029254386353131)) >> shift) & (size - 1)  # Fibonacci hashing
    while used[slot] and table[slot] != key:
        slot = (slot + 1) & (size - 1)
    return slot


@njit(cache=True)
def occupied_bins(particles, weights, threshold):
    """How many KLD histogram bins hold a particle weighing more than ``threshold``: distinct keys,
    by open addressing."""
    size, shift = _bin_table_size(particles.shape[0])
    table = np.empty(size, np.int64)
    used = np.zeros(size, np.bool_)
    count = 0
    for i in range(particles.shape[0]):
        if weights[i] > threshold:
            key = _bin_key(particles[i, 0], particles[i, 1], particles[i, 2])
            slot = _slot(table, used, key, size, shift)
            if not used[slot]:
                used[slot] = True
                table[slot] = key
                count += 1
    return count


@njit(cache=True)
def fullest_bin(particles, weights):
    """Which particles lie in the histogram bin of the greatest total weight (ties: the smallest key),
    the weights summed per bin in the particles' order: what ``np.unique`` and ``np.bincount`` of the
    keys give, by hashing instead of sorting."""
    n = particles.shape[0]
    size, shift = _bin_table_size(n)
    table = np.empty(size, np.int64)
    used = np.zeros(size, np.bool_)
    total = np.zeros(size)
    keys = np.empty(n, np.int64)
    for i in range(n):
        key = _bin_key(particles[i, 0], particles[i, 1], particles[i, 2])
        keys[i] = key
        slot = _slot(table, used, key, size, shift)
        used[slot] = True
        table[slot] = key
        total[slot] += weights[i]
    best = -1
    for slot in range(size):
        if used[slot] and (best < 0 or total[slot] > total[best]
                           or (total[slot] == total[best] and table[slot] < table[best])):
            best = slot
    return keys == table[best]


@njit(cache=True)
def _block_sum(a, lo, n):
    """numpy's pairwise sum of a block of at most 128: eight running sums, then the rest."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def pairwise_sum(a):
    """``np.sum(a)`` to the bit: NumPy's pairwise summation (halves, split at multiples of 8, down to
    blocks of 128), on a stack of its own (a recursive kernel does not survive numba's cache)."""
    los = np.empty(64, np.int64)
    ns = np.empty(64, np.int64)
    phase = np.empty(64, np.int64)  # 0: to split, 1: left half pushed, 2: right half pushed
    values = np.empty(64)
    top, count = 0, 0
    los[0], ns[0], phase[0] = 0, a.shape[0], 0
    while top >= 0:
        lo, n = los[top], ns[top]
        if n <= 128:
            values[count] = _block_sum(a, lo, n)
            count += 1
            top -= 1
            continue
        half = n // 2
        half -= half % 8
        if phase[top] == 0:
            phase[top] = 1
            top += 1
            los[top], ns[top], phase[top] = lo, half, 0
        elif phase[top] == 1:
            phase[top] = 2
            top += 1
            los[top], ns[top], phase[top] = lo + half, n - half, 0
        else:  # both halves summed: the left one plus the right one
            values[count - 2] = values[count - 2] + values[count - 1]
            count -= 1
            top -= 1
    return values[0]


@njit(cache=True)
def _running_average(average, value, alpha):
    return value if average == 0 else average + alpha * (value - average)


@njit(cache=True)
def random_poses(words, free_cells, res, ox, oy):
    """A pose in a random free cell for every four of ``words`` (uniform 64-bit words): the cell, a
    jitter within it across and along, and a heading — AMCL's random particles."""
    n = words.shape[0] // 4
    out = np.empty((n, 3))
    cells = free_cells.shape[0]
    for m in range(n):
        pick = min(np.int64(_unit(words[4 * m]) * cells), cells - 1)
        row, col = free_cells[pick, 0], free_cells[pick, 1]
        out[m, 0] = ox + (col + _unit(words[4 * m + 1])) * res
        out[m, 1] = oy + (row + _unit(words[4 * m + 2])) * res
        out[m, 2] = (2.0 * _unit(words[4 * m + 3]) - 1.0) * math.pi
    return out


@njit(cache=True)
def fused_update(particles, weights, field, pz_table, res, ox, oy, ranges, angles, max_range,
                 d_rot1, d_trans, d_rot2, a1, a2, a3, a4, noise, comb, w_slow, w_fast, alpha_slow, alpha_fast,
                 kld_err, kld_quantile, min_particles, max_particles):
    """One whole update of the particle filter in one call, but for the random particles injected
    after it: the odometry motion model (in place, with ``noise``'s N×3 normals; none when the robot
    has not moved), the likelihood field, the weights and the recovery's averages, KLD's particle
    count, and low-variance resampling, its comb placed by ``comb`` (uniform in [0, 1)).

    The same arithmetic as the step-by-step path of
    :class:`~bimnav.localization.particle_filter.ParticleFilter`, numpy's pairwise sums included: the
    same particles to the bit. (No generator is passed in: numba takes some 15 µs to unbox one, a
    thirtieth of an update; the caller draws the numbers.) Returns (particles, weights, w_slow,
    w_fast, how many of the particles' first to replace with random ones)."""
    n = particles.shape[0]
    if noise.shape[0]:
        sample_odometry(particles, d_rot1, d_trans, d_rot2, a1, a2, a3, a4, noise)
    likelihood = likelihood_weights(particles, field, pz_table, res, ox, oy, ranges, angles, max_range)
    weighed = weights * likelihood
    total = pairwise_sum(weighed)
    mean_likelihood = pairwise_sum(likelihood) / n
    if not np.isfinite(total) or total <= 0:
        weighed = np.full(n, 1.0 / n)
    else:
        weighed = weighed / total
    w_slow = _running_average(w_slow, mean_likelihood, alpha_slow)
    w_fast = _running_average(w_fast, mean_likelihood, alpha_fast)
    inject = max(0.0, 1.0 - w_fast / w_slow) if w_slow > 0 else 0.0
    k = occupied_bins(particles, weighed, 0.1 / n)
    if k <= 1:
        count = min_particles
    else:  # Python's float ** 3 is pow(x, 3.0)
        a = 2.0 / (9.0 * (k - 1))
        wanted = (k - 1) / (2.0 * kld_err) * math.pow(1.0 - a + math.sqrt(a) * kld_quantile, 3.0)
        count = int(min(max(math.ceil(wanted), min_particles), max_particles))
    indices = low_variance_indices(weighed, count, comb / count)
    fresh = np.empty((count, 3))
    for m in range(count):
        fresh[m, 0] = particles[indices[m], 0]
        fresh[m, 1] = particles[indices[m], 1]
        fresh[m, 2] = particles[indices[m], 2]
    n_random = int(np.rint(inject * count))  # Python's round: half to even
    return fresh, np.full(count, 1.0 / count), w_slow, w_fast, n_random


# -- the EKF (ekf.PoseEkf): its 9 states' small products, without numpy's per-call cost ------------


@njit(cache=True)
def ekf_predict(state, covariance, dt, q):
    """The motion model's step: the new state and ``F P Fᵀ + diag(q)``, F the identity but for the
    pose's dependence on heading and speed and the heading's on the yaw rate (the sparse product:
    the dense one's terms, less those by 0 and 1; the same to rounding, BLAS summing in its own order)."""
    x, y, yaw, v, w = state[0], state[1], state[2], state[3], state[4]
    out = state.copy()
    out[0] = x + v * math.cos(yaw) * dt
    out[1] = y + v * math.sin(yaw) * dt
    out[2] = math.atan2(math.sin(yaw + w * dt), math.cos(yaw + w * dt))  # as ekf._wrap
    a, b = -v * math.sin(yaw) * dt, math.cos(yaw) * dt  # F[0, 2], F[0, 3]
    c, d = v * math.cos(yaw) * dt, math.sin(yaw) * dt  # F[1, 2], F[1, 3]
    m = covariance.copy()  # F P: rows 0-2 take on rows 2-4
    n = m.shape[0]
    for j in range(n):
        m[0, j] = covariance[0, j] + a * covariance[2, j] + b * covariance[3, j]
        m[1, j] = covariance[1, j] + c * covariance[2, j] + d * covariance[3, j]
        m[2, j] = covariance[2, j] + dt * covariance[4, j]
    p = m.copy()  # (F P) Fᵀ: columns 0-2 likewise
    for i in range(n):
        p[i, 0] = m[i, 0] + a * m[i, 2] + b * m[i, 3]
        p[i, 1] = m[i, 1] + c * m[i, 2] + d * m[i, 3]
        p[i, 2] = m[i, 2] + dt * m[i, 4]
    for i in range(n):
        p[i, i] += q[i]
    return out, p


@njit(cache=True)
def ekf_scalar_update(state, covariance, h, innovation, variance):
    """A scalar measurement's update: with ``s = h P hᵀ + variance`` and ``K = P hᵀ / s``, the new
    state ``x + K · innovation`` and covariance ``P − K (h P)``."""
    n = state.shape[0]
    ph = np.zeros(n)  # P hᵀ
    hp = np.zeros(n)  # h P
    for i in range(n):
        for j in range(n):
            ph[i] += covariance[i, j] * h[j]
            hp[j] += h[i] * covariance[i, j]
    s = 0.0
    for j in range(n):
        s += hp[j] * h[j]
    s += variance
    out = state.copy()
    p = covariance.copy()
    for i in range(n):
        gain = ph[i] / s
        out[i] += gain * innovation
        for j in range(n):
            p[i, j] -= gain * hp[j]
    return out, p
