"""An AMCL-style particle filter on the BIM grid (Thrun, Burgard & Fox, Probabilistic Robotics;
Fox 2003 for KLD sampling), with Nav2 AMCL's documented defaults."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, stats

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid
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


class ParticleFilter:
    """Particles ``(x, y, yaw)`` with weights; update with odometry and laser scans."""

    def __init__(self, grid: OccupancyGrid, *, config: AmclConfig = AmclConfig(), seed: int = 0):
        self.config = config
        self.grid = grid
        self.rng = np.random.default_rng(seed)
        frame = grid.frame
        distance = ndimage.distance_transform_edt(~grid.occupied) * frame.resolution_m
        self.distance = np.minimum(distance, config.field_clip_m)
        # the likelihood field itself, per cell, as AMCL precomputes it: pz³ for a beam ending there
        self.pz_cubed = self._pz(self.distance) ** 3
        self._off_map = float(self._pz(np.array(config.field_clip_m)) ** 3)
        self.free_cells = np.argwhere(~(grid.occupied | grid.unknown))
        self.particles = np.zeros((config.max_particles, 3))
        self.weights = np.full(config.max_particles, 1.0 / config.max_particles)
        self._last_odom: tuple[float, float, float] | None = None
        self._pending = np.zeros(3)  # odometry since the last filter update
        self.w_slow = self.w_fast = 0.0
        self.updates = 0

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

    def reseed(self, pose: Pose2D, *, share: float, std_xy_m: float, std_yaw_rad: float) -> None:
        """Replace ``share`` of the cloud with particles around ``pose``, keeping the rest: the
        measurements then tell which hypothesis holds."""
        n = len(self.particles)
        k = int(round(share * n))
        keep = self.particles[_kernels.low_variance_indices(self.weights, n - k, float(self.rng.uniform(0, 1.0 / max(n - k, 1))))]
        fresh = np.column_stack([self.rng.normal(pose.x_m, std_xy_m, k), self.rng.normal(pose.y_m, std_xy_m, k),
                                 self.rng.normal(pose.yaw_rad, std_yaw_rad, k)])
        self.particles = np.vstack([keep, fresh])
        self.weights = np.full(n, 1.0 / n)

    def initialize_global(self) -> None:
        """A uniform cloud over the free cells of the map (AMCL's global localization)."""
        n = self.config.max_particles
        self.particles = self._random_particles(n)
        self.weights = np.full(n, 1.0 / n)

    def _random_particles(self, n: int) -> np.ndarray:
        frame = self.grid.frame
        cells = self.free_cells[self.rng.integers(len(self.free_cells), size=n)]
        xy = frame.to_world(cells) + self.rng.uniform(-0.5, 0.5, (n, 2)) * frame.resolution_m
        return np.column_stack([xy, self.rng.uniform(-math.pi, math.pi, n)])

    # -- updates --------------------------------------------------------------------------------------
    def predict(self, odom_x: float, odom_y: float, odom_yaw: float) -> None:
        """Move the particles by the odometry increment since the last call."""
        if self._last_odom is None:
            self._last_odom = (odom_x, odom_y, odom_yaw)
            return
        x0, y0, yaw0 = self._last_odom
        self._last_odom = (odom_x, odom_y, odom_yaw)
        dx, dy = odom_x - x0, odom_y - y0
        d_trans = math.hypot(dx, dy)
        # turning on the spot, the heading of a millimetre of wheel noise means nothing (AMCL: 1 cm)
        d_rot1 = _wrap(math.atan2(dy, dx) - yaw0) if d_trans > 0.01 else 0.0
        d_rot2 = _wrap(odom_yaw - yaw0 - d_rot1)
        c = self.config
        _kernels.sample_odometry(self.particles, d_rot1, d_trans, d_rot2, c.alpha1, c.alpha2, c.alpha3, c.alpha4,
                                 self.rng.standard_normal((len(self.particles), 3)))
        self._pending += (d_trans, abs(_wrap(odom_yaw - yaw0)), 0.0)

    def ready(self) -> bool:
        """AMCL updates only after enough motion (0.25 m or 0.2 rad)."""
        return self._pending[0] >= self.config.update_min_d_m or self._pending[1] >= self.config.update_min_a_rad

    def correct(self, scan: LaserScan, *, force: bool = False) -> bool:
        """Weigh the particles by the scan, then resample (adaptively). Returns whether it updated."""
        if not (force or self.ready()):
            return False
        self._pending[:] = 0.0
        c = self.config
        step = max(1, len(scan.ranges_m) // c.max_beams)
        ranges = np.ascontiguousarray(scan.ranges_m[::step], dtype=float)
        angles = np.ascontiguousarray(scan.angles_rad[::step], dtype=float)
        frame = self.grid.frame
        likelihood = _kernels.likelihood_weights(self.particles, self.pz_cubed, frame.resolution_m, frame.origin_x_m,
                                                 frame.origin_y_m, ranges, angles,
                                                 min(c.laser_max_range_m, scan.range_max_m), self._off_map)
        weights = self.weights * likelihood
        total = weights.sum()
        mean_likelihood = float(np.mean(likelihood))
        if not np.isfinite(total) or total <= 0:
            weights = np.full(len(weights), 1.0 / len(weights))
        else:
            weights = weights / total
        # recovery: a long-term and a short-term average of the measurement likelihood
        self.w_slow = mean_likelihood if self.w_slow == 0 else self.w_slow + c.recovery_alpha_slow * (mean_likelihood - self.w_slow)
        self.w_fast = mean_likelihood if self.w_fast == 0 else self.w_fast + c.recovery_alpha_fast * (mean_likelihood - self.w_fast)
        self.weights = weights
        self._resample()
        self.updates += 1
        return True

    def _resample(self) -> None:
        inject = max(0.0, 1.0 - self.w_fast / self.w_slow) if self.w_slow > 0 else 0.0
        count = self._kld_count()
        indices = _kernels.low_variance_indices(self.weights, count, float(self.rng.uniform(0, 1.0 / count)))
        fresh = self.particles[indices]
        n_random = int(round(inject * count))
        if n_random:
            fresh[:n_random] = self._random_particles(n_random)
        self.particles = fresh
        self.weights = np.full(count, 1.0 / count)

    def _kld_count(self) -> int:
        """KLD sampling (Fox 2003): enough particles that the histogram's KL error stays under kld_err."""
        c = self.config
        bx = np.floor(self.particles[:, 0] / 0.5).astype(np.int64)
        by = np.floor(self.particles[:, 1] / 0.5).astype(np.int64)
        bt = np.floor(self.particles[:, 2] / math.radians(10)).astype(np.int64)
        keys = (bx * 1_000_003 + by) * 64 + (bt % 64)  # one integer per histogram bin
        k = len(np.unique(keys[self.weights > 0.1 / len(self.weights)]))
        if k <= 1:
            return c.min_particles
        z = stats.norm.ppf(c.kld_z)
        a = 2.0 / (9.0 * (k - 1))
        n = (k - 1) / (2.0 * c.kld_err) * (1.0 - a + math.sqrt(a) * z) ** 3
        return int(np.clip(math.ceil(n), c.min_particles, c.max_particles))

    # -- the estimate --------------------------------------------------------------------------------
    def estimate(self) -> tuple[Pose2D, np.ndarray]:
        """The weighted mean pose and its 3×3 covariance."""
        w = self.weights
        x = float(np.sum(w * self.particles[:, 0]))
        y = float(np.sum(w * self.particles[:, 1]))
        yaw = math.atan2(float(np.sum(w * np.sin(self.particles[:, 2]))), float(np.sum(w * np.cos(self.particles[:, 2]))))
        d = self.particles - (x, y, yaw)
        d[:, 2] = np.arctan2(np.sin(d[:, 2]), np.cos(d[:, 2]))
        covariance = (d * w[:, None]).T @ d
        return Pose2D(x, y, yaw), covariance


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))
