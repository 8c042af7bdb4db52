"""An AMCL-style particle filter on the BIM grid (Thrun, Burgard & Fox, Probabilistic Robotics;
Fox 2003 for KLD sampling), with Nav2 AMCL's documented defaults."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, special

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid
from bimnav.grid.cache import CACHE, digest
from bimnav.localization import _kernels


@dataclass(frozen=True)
class AmclConfig:
    """Nav2 AMCL's defaults (nav2_params.yaml), where it documents them."""

    alpha1: float = 0.2
    alpha2: float = 0.2
    alpha3: float = 0.2
    alpha4: float = 0.2
    z_hit: float = 0.5
    z_rand: float = 0.5
    sigma_hit: float = 0.2
    max_beams: int = 60
    laser_max_range_m: float = 30.0
    min_particles: int = 500
    max_particles: int = 2000
    kld_err: float = 0.05
    kld_z: float = 0.99
    update_min_d_m: float = 0.25
    update_min_a_rad: float = 0.2
    recovery_alpha_slow: float = 0.001
    recovery_alpha_fast: float = 0.1
    field_clip_m: float = 2.0  # the likelihood field's distances stop growing here


CLUSTER_RADIUS_M = 1.0
CLUSTER_YAW_RAD = 0.6
# a global cloud has gathered when its strongest cluster holds this much weight (at Nav2's alphas a
# tracking cloud is some 0.3 m and 0.2 rad wide: 10 % of it lies outside the cluster's bounds)
GATHERED_SHARE = 0.8
FIELD_STEPS = 250  # the likelihood field's distances, in steps of field_clip_m / FIELD_STEPS
THICK_M = 1.0  # walls up to this thick are told from solid blocks by the likelihood field
MATCH_M = 0.3  # a beam ending this close to a surface of the map is explained by it (some 1.5 sigma_hit)


class ParticleFilter:
    """Particles ``(x, y, yaw)`` with weights; update with odometry and laser scans."""

    def __init__(self, grid: OccupancyGrid, *, config: AmclConfig = AmclConfig(), seed: int = 0,
                 fused: bool = True):
        self.config = config
        # fused: each update in one compiled call; else step by step (numpy and smaller kernels), the
        # reference it is tested against — the same arithmetic and draws, so the same particles
        self.fused = fused
        self.grid = grid
        self.rng = np.random.default_rng(seed)
        frame = grid.frame
        key = ("likelihood field", grid.occupied.shape, frame.resolution_m, config.field_clip_m, digest(grid.occupied))
        self.distance, self.field = CACHE.get(key, lambda: _likelihood_field(grid.occupied, frame.resolution_m,
                                                                            config.field_clip_m))
        unit = config.field_clip_m / FIELD_STEPS
        self.pz_table = self._pz(np.arange(FIELD_STEPS + 1) * unit) ** 3
        self.free_cells = np.argwhere(~(grid.occupied | grid.unknown))
        self.particles = np.zeros((config.max_particles, 3))
        self.weights = np.full(config.max_particles, 1.0 / config.max_particles)
        self._odom: tuple[float, float, float] | None = None  # the latest odometry
        self._odom_at_update: tuple[float, float, float] | None = None  # where the particles were moved to
        self.w_slow = self.w_fast = 0.0
        self.updates = 0
        self._ceiling = config.max_particles
        self._kld_quantile = float(special.ndtri(config.kld_z))  # the normal's quantile (what stats.norm.ppf computes)
        # the cluster's estimate, kept until the particles move or are weighed again (the mission asks
        # for the pose every control tick, the particles change at AMCL's update distance):
        # (particles, weights, moves, pose, covariance), the arrays compared by identity
        self._moves = 0  # in-place changes to the particles
        self._cluster_estimate: tuple | None = None

    def _pz(self, distance: np.ndarray) -> np.ndarray:
        c = self.config
        return c.z_hit * np.exp(-(distance ** 2) / (2 * c.sigma_hit ** 2)) + c.z_rand / c.laser_max_range_m

    # -- initialisation ---------------------------------------------------------------------------
    def initialize(self, pose: Pose2D, *, std_xy_m: float = 0.25, std_yaw_rad: float = 0.15) -> None:
        n = self.config.max_particles
        self.particles = np.column_stack([
            self.rng.normal(pose.x_m, std_xy_m, n), self.rng.normal(pose.y_m, std_xy_m, n),
            self.rng.normal(pose.yaw_rad, std_yaw_rad, n)])
        self.weights = np.full(n, 1.0 / n)
        self._odom_at_update = self._odom  # the pose is where the robot is now

    def reseed(self, pose: Pose2D, *, share: float, std_xy_m: float, std_yaw_rad: float) -> None:
        """Replace ``share`` of the cloud with particles around ``pose``, keeping the rest: the
        measurements then tell which hypothesis holds."""
        self.move()  # the kept particles first catch up with the robot
        n = len(self.particles)
        k = int(round(share * n))
        start = float(self.rng.uniform(0, 1.0 / max(n - k, 1)))
        keep = self.particles[_kernels.low_variance_indices(self.weights, n - k, start)]
        fresh = np.column_stack([self.rng.normal(pose.x_m, std_xy_m, k), self.rng.normal(pose.y_m, std_xy_m, k),
                                 self.rng.normal(pose.yaw_rad, std_yaw_rad, k)])
        self.particles = np.vstack([keep, fresh])
        self.weights = np.full(n, 1.0 / n)
        self.w_fast = self.w_slow  # a fresh start: the short-term fit is measured again from here

    def initialize_global(self, count: int | None = None) -> None:
        """A uniform cloud over the free cells of the map (AMCL's global localization). A whole
        building needs more than ``max_particles`` to cover it: ``count`` of them (50× by default);
        the first resampling brings the cloud back within KLD's bounds."""
        n = count or 50 * self.config.max_particles
        self._ceiling = n  # KLD may keep them all until the cloud has gathered
        self.particles = self._random_particles(n)
        self.weights = np.full(n, 1.0 / n)
        self._odom_at_update = self._odom
        # the uniform cloud is its own recovery: averages from before (a kidnapped robot's good fit)
        # would have random injection scatter the cloud at every resampling, so it never gathers
        self.w_slow = self.w_fast = 0.0

    def _random_particles(self, n: int) -> np.ndarray:
        frame = self.grid.frame
        return _kernels.random_poses(self.rng.bit_generator.random_raw(4 * n), self.free_cells, frame.resolution_m,
                                     frame.origin_x_m, frame.origin_y_m)

    # -- updates --------------------------------------------------------------------------------------
    def predict(self, odom_x: float, odom_y: float, odom_yaw: float) -> None:
        """Take in the odometry. As in AMCL, the particles move only at the next update (or
        :meth:`move`), by the whole increment since the last one, with that increment's noise."""
        self._odom = (odom_x, odom_y, odom_yaw)
        if self._odom_at_update is None:
            self._odom_at_update = self._odom

    def _increment(self) -> tuple[float, float, float]:
        """The odometry since the particles last moved: (rot1, trans, rot2), Thrun's decomposition."""
        if self._odom is None or self._odom_at_update is None:
            return 0.0, 0.0, 0.0
        (x0, y0, yaw0), (x1, y1, yaw1) = self._odom_at_update, self._odom
        dx, dy = x1 - x0, y1 - y0
        d_trans = math.hypot(dx, dy)
        # turning on the spot, the heading of a millimetre of wheel noise means nothing (AMCL: 1 cm)
        d_rot1 = _wrap(math.atan2(dy, dx) - yaw0) if d_trans > 0.01 else 0.0
        return d_rot1, d_trans, _wrap(yaw1 - yaw0 - d_rot1)

    def move(self) -> None:
        """Sample the odometry motion model for the increment since the particles last moved."""
        d_rot1, d_trans, d_rot2 = self._increment()
        self._odom_at_update = self._odom
        self._moves += 1
        if d_trans == 0.0 and d_rot2 == 0.0:
            return
        c = self.config
        _kernels.sample_odometry(self.particles, d_rot1, d_trans, d_rot2, c.alpha1, c.alpha2, c.alpha3, c.alpha4,
                                 self._motion_noise(d_trans, d_rot2))

    def _motion_noise(self, d_trans: float, d_rot2: float) -> np.ndarray:
        """Three standard normals a particle for the motion model; none when the robot has not moved."""
        count = 0 if d_trans == 0.0 and d_rot2 == 0.0 else len(self.particles)
        return _kernels.normal_noise(self.rng, 3 * count).reshape(count, 3)

    def ready(self) -> bool:
        """AMCL updates only after enough motion since the last update (0.25 m or 0.2 rad)."""
        d_rot1, d_trans, d_rot2 = self._increment()
        return d_trans >= self.config.update_min_d_m or abs(_wrap(d_rot1 + d_rot2)) >= self.config.update_min_a_rad

    def correct(self, scan: LaserScan, *, force: bool = False) -> bool:
        """Weigh the particles by the scan, then resample (adaptively). Returns whether it updated."""
        if not (force or self.ready()):
            return False
        c = self.config
        step = max(1, len(scan.ranges_m) // c.max_beams)
        ranges = np.ascontiguousarray(scan.ranges_m[::step], dtype=float)
        angles = np.ascontiguousarray(scan.angles_rad[::step], dtype=float)
        frame = self.grid.frame
        max_range = min(c.laser_max_range_m, scan.range_max_m)
        if self.fused and self._ceiling <= c.max_particles:
            # the whole update in one compiled call (a global cloud still gathering takes the steps below)
            d_rot1, d_trans, d_rot2 = self._increment()
            self._odom_at_update = self._odom
            noise = self._motion_noise(d_trans, d_rot2)
            self.particles, self.weights, self.w_slow, self.w_fast, n_random = _kernels.fused_update(
                self.particles, self.weights, self.field, self.pz_table, frame.resolution_m, frame.origin_x_m,
                frame.origin_y_m, ranges, angles, max_range, d_rot1, d_trans, d_rot2, c.alpha1, c.alpha2, c.alpha3,
                c.alpha4, noise, self.rng.random(), self.w_slow, self.w_fast, c.recovery_alpha_slow,
                c.recovery_alpha_fast, c.kld_err, self._kld_quantile, c.min_particles, self._ceiling)
            if n_random:
                self.particles[:n_random] = self._random_particles(n_random)
            self._moves += 1
            self.updates += 1
            return True
        self.move()
        likelihood = _kernels.likelihood_weights(self.particles, self.field, self.pz_table, frame.resolution_m,
                                                 frame.origin_x_m, frame.origin_y_m, ranges, angles, max_range)
        weights = self.weights * likelihood
        total = weights.sum()
        mean_likelihood = float(np.mean(likelihood))
        if not np.isfinite(total) or total <= 0:
            weights = np.full(len(weights), 1.0 / len(weights))
        else:
            weights = weights / total
        # recovery: a long-term and a short-term average of the measurement likelihood
        self.w_slow = _average(self.w_slow, mean_likelihood, c.recovery_alpha_slow)
        self.w_fast = _average(self.w_fast, mean_likelihood, c.recovery_alpha_fast)
        self.weights = weights
        self._resample()
        self.updates += 1
        return True

    def _resample(self) -> None:
        inject = max(0.0, 1.0 - self.w_fast / self.w_slow) if self.w_slow > 0 else 0.0
        count = self._kld_count()
        indices = _kernels.low_variance_indices(self.weights, count, self.rng.random() / count)
        fresh = self.particles[indices]
        n_random = int(round(inject * count))
        if n_random:
            fresh[:n_random] = self._random_particles(n_random)
        self.particles = fresh
        self.weights = np.full(count, 1.0 / count)

    def _kld_count(self) -> int:
        """KLD sampling (Fox 2003): enough particles that the histogram's KL error stays under kld_err."""
        c = self.config
        k = _kernels.occupied_bins(self.particles, self.weights, 0.1 / len(self.weights))
        if k <= 1:
            return c.min_particles
        z = self._kld_quantile
        a = 2.0 / (9.0 * (k - 1))
        n = (k - 1) / (2.0 * c.kld_err) * (1.0 - a + math.sqrt(a) * z) ** 3
        if self._ceiling > c.max_particles and self.weights[self._strongest_cluster()].sum() > GATHERED_SHARE:
            # gathered: back to AMCL's bounds, and the recovery's averages start again from here
            # (the uniform cloud's low likelihoods would keep w_slow too low to ever trigger it)
            self._ceiling = c.max_particles
            self.w_slow = self.w_fast = 0.0
        return int(np.clip(math.ceil(n), c.min_particles, self._ceiling))

    # -- the estimate --------------------------------------------------------------------------------
    def estimate(self) -> tuple[Pose2D, np.ndarray]:
        """The pose and 3×3 covariance of the strongest cluster of particles (as AMCL publishes the
        best of its clusters): the weighted mean of the particles within ``CLUSTER_RADIUS_M`` and
        ``CLUSTER_YAW_RAD`` of the fullest histogram bin. Randomly injected particles and a rival
        hypothesis elsewhere in the building do not drag it."""
        w, p = self.weights, self.particles
        cached = self._cluster_estimate
        if cached is not None and cached[0] is p and cached[1] is w and cached[2] == self._moves:
            pose, covariance = cached[3], cached[4].copy()
        else:  # the particles moved or were weighed since: the cluster again
            member = self._strongest_cluster()
            cw = w[member] / w[member].sum()
            cp = p[member]
            x, y = float(cw @ cp[:, 0]), float(cw @ cp[:, 1])
            yaw = math.atan2(float(cw @ np.sin(cp[:, 2])), float(cw @ np.cos(cp[:, 2])))
            d = cp - (x, y, yaw)
            d[:, 2] = np.arctan2(np.sin(d[:, 2]), np.cos(d[:, 2]))
            covariance = (d * cw[:, None]).T @ d
            pose = Pose2D(x, y, yaw)
            self._cluster_estimate = (p, w, self._moves, pose, covariance.copy())
        if self._odom is not None and self._odom_at_update is not None:  # carried on since the update
            pose = pose.carried(Pose2D(*self._odom_at_update), Pose2D(*self._odom))
        return pose, covariance

    def _strongest_cluster(self) -> np.ndarray:
        """Which particles lie within the cluster radius of the fullest histogram bin."""
        p = self.particles
        seed = p[_kernels.fullest_bin(p, self.weights)]
        cx, cy = float(np.mean(seed[:, 0])), float(np.mean(seed[:, 1]))
        cyaw = math.atan2(float(np.mean(np.sin(seed[:, 2]))), float(np.mean(np.cos(seed[:, 2]))))
        d_yaw = np.arctan2(np.sin(p[:, 2] - cyaw), np.cos(p[:, 2] - cyaw))
        return (np.hypot(p[:, 0] - cx, p[:, 1] - cy) < CLUSTER_RADIUS_M) & (np.abs(d_yaw) < CLUSTER_YAW_RAD)

    def scan_match(self, pose: Pose2D, scan: LaserScan) -> float:
        """The share of ``scan``'s returns (beams that hit something within range) that end within
        ``MATCH_M`` of a surface of the map, seen from ``pose``: near 1 where the map explains the scan,
        low where the robot is not where ``pose`` says. Unlike :attr:`fit` it does not fall when the
        robot drives from a small room into a hall, where every beam's likelihood falls at once."""
        c = self.config
        step = max(1, len(scan.ranges_m) // c.max_beams)
        ranges, angles = scan.ranges_m[::step], scan.angles_rad[::step]
        hit = np.isfinite(ranges) & (ranges < min(c.laser_max_range_m, scan.range_max_m))
        if not hit.any():
            return 1.0  # nothing to judge by: nothing contradicts the pose
        heading = pose.yaw_rad + angles[hit]
        ends = np.column_stack([pose.x_m + ranges[hit] * np.cos(heading), pose.y_m + ranges[hit] * np.sin(heading)])
        cells = self.grid.frame.to_cells(ends)
        inside = self.grid.frame.inside(cells)  # the field is the grid's shape
        near = np.zeros(len(ends), bool)
        near[inside] = self.distance[cells[inside, 0], cells[inside, 1]] <= MATCH_M
        return float(near.mean())

    @property
    def fit(self) -> float:
        """How well the latest scans fit the map against the long run: AMCL's w_fast / w_slow (1 while
        tracking; well below 1 when the scans stop matching — a kidnapped or lost robot)."""
        return self.w_fast / self.w_slow if self.w_slow > 0 else 1.0

    @property
    def gathered(self) -> bool:
        """False while a global cloud is still spread over the building."""
        return self._ceiling <= self.config.max_particles



def _likelihood_field(occupied: np.ndarray, resolution_m: float, field_clip_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The distance of each cell to the nearest obstacle surface (m, clipped), and the likelihood
    field packed per cell (see :class:`ParticleFilter`): made once per map alike (grid.cache)."""
    # distance from each cell's centre to the nearest obstacle surface, on either side of it: a
    # beam's end inside a wall is as far off as one short of it (AMCL measures to obstacle cell
    # centres and calls every cell of a wall 0, so a pose pushed towards the nearer wall, its beams'
    # ends sinking into it, costs nothing — a bias of up to a wall's thickness)
    half = resolution_m / 2
    out_cells, nearest_wall = ndimage.distance_transform_edt(~occupied, return_indices=True)
    in_cells, nearest_free = ndimage.distance_transform_edt(occupied, return_indices=True)
    outside = out_cells * resolution_m - half
    inside = in_cells * resolution_m - half
    distance = np.clip(np.where(occupied, inside, outside), 0.0, field_clip_m)
    # … but measured from the surface the beam came in by. The nearest surface of a beam's end is
    # not always that one: past the middle of a wall it is the wall's far side, and beyond the wall
    # the far side again — so a pose a wall's thickness short of the truth, every beam on that wall
    # ending just past its far side, would fit as well as the truth (a second mode, a thin wall's
    # ghost: AMCL's field has it too). Which side a beam came in by, the direction of the nearest
    # surface tells: an end whose beam runs away from it (its direction against the signed
    # distance's gradient, which points out of walls and away from them) has gone through. Such
    # an end lies the wall's thickness less its distance inside (or plus its distance beyond) past
    # the surface the beam entered by, measured along the wall's normal.
    rows_idx, cols_idx = np.indices(occupied.shape)
    near_r = np.where(occupied, nearest_free[0], nearest_wall[0])
    near_c = np.where(occupied, nearest_free[1], nearest_wall[1])
    sign = np.where(occupied, 1.0, -1.0)  # out of a wall: towards its nearest free cell; else away from the wall
    gy = sign * (near_r - rows_idx)
    gx = sign * (near_c - cols_idx)
    # a wall's thickness at each of its cells: twice the deepest inside distance near it (walls up
    # to THICK_M are measured; a thicker block is as good as solid)
    reach = int(round(THICK_M / 2 / resolution_m))
    thickness = 2 * ndimage.maximum_filter(in_cells, size=2 * reach + 1) * resolution_m
    thickness_near = np.where(occupied, thickness, thickness[nearest_wall[0], nearest_wall[1]])
    through = np.where(occupied, thickness_near - inside, thickness_near + outside)
    through = np.clip(through, distance, field_clip_m)
    # the likelihood field, per cell, as AMCL precomputes it — packed in 32 bits, as little memory as
    # AMCL's float pz³ for the beams' random lookups to go through: the distance of a beam come in by
    # the nearest surface and of one gone through, in FIELD_STEPS ths of field_clip_m (a table
    # holds pz³ for each), and the direction of the gradient in 256ths of a turn
    unit = field_clip_m / FIELD_STEPS
    near_code = np.rint(distance / unit).astype(np.uint32)
    through_code = np.rint(through / unit).astype(np.uint32)
    direction = (np.rint(np.arctan2(gy, gx) * (256 / (2 * math.pi))).astype(np.int64) & 255).astype(np.uint32)
    return distance, np.ascontiguousarray(near_code | (through_code << 8) | (direction << 16))


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _average(average: float, value: float, alpha: float) -> float:
    """AMCL's running average of the likelihood (the first value starts it)."""
    return value if average == 0 else average + alpha * (value - average)
