"""The BIM-aware localization bridge (paper §3.1.4, Fig. 4/10), and the two baselines it beats.

``mode`` (a :class:`LocalizationMode`, or its value):

- ``pf`` — the particle filter alone (AMCL), its pose carried forward by odometry between updates;
- ``naive`` — an EKF on odometry and IMU that fuses every particle-filter pose;
- ``bridge`` — the same EKF, but where the BIM says the lidar cannot be trusted (the robot is in a
  glass zone, or its planned path enters one within ``lookahead_m``: the trigger at the corner
  before the glass wall), it runs on dead reckoning: it fuses the filter's poses there only with
  their covariance divided by ``glass_trust`` and only through the jump gate (``glass_trust=0``
  stops fusing altogether, the paper's switch; over a long glass corridor calibrated wheels and gyro
  still drift more than a filter that the glass fools only now and then); on leaving, it re-seeds half
  the particle filter's cloud around the EKF pose (the other half keeps what the filter tracked),
  lets it take every scan until it settles, and fuses again only after consistent updates. At all times
  a pose whose Mahalanobis distance to the EKF prediction is too large is rejected and counted as
  a jump. When the scans stop fitting the map outside any glass zone (the filter's short-term
  likelihood falls far below its long-term one, as when the robot is picked up and put down
  elsewhere), the bridge declares a kidnapping, restarts the filter from a uniform cloud over the
  building, and once that cloud has gathered puts the EKF where the filter says.
"""

from __future__ import annotations

import enum
import math

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.grid import OccupancyGrid
from bimnav.localization.ekf import PoseEkf
from bimnav.localization.particle_filter import AmclConfig, ParticleFilter

JUMP_CHI2 = 11.34  # chi-square, 3 degrees of freedom, 99 %
PF_FLOOR = np.diag([0.05 ** 2, 0.05 ** 2, 0.03 ** 2])
# Successive particle-filter poses are not independent fixes: its error, less its steady offset,
# stays correlated over about 11 updates (measured in the test room). Fusing each as if it were one
# would trust the filter that many times too much; each counts as 10 % of one.
PF_CORRELATED_UPDATES = 10.0
DEAD_RECKONING_DRIFT = 0.005  # metres of position error per metre driven on calibrated wheels and gyro
SETTLING_SCANS = 10
KIDNAP_FIT = 0.6  # the particle filter's w_fast / w_slow below this, outside glass zones …
KIDNAP_MATCH = 0.5  # … and fewer of the scan's returns than this ending on a surface of the map …
FAR_M = 0.5  # a filter pose this far from the EKF's must explain the scan better to be fused …
BETTER_MATCH = 0.1  # … by this much more of its returns ending on a wall
RESEED_AFTER_REFUSED = 5  # the jump gate refusing this many filter poses running, while the scan fits the EKF's
KIDNAP_UPDATES = 3  # … this many updates running: the robot is not where the filter thinks
RELOCALIZED_STD_M = 0.5  # a global cloud gathered this tight (a tracking one is some 0.3 m) …
RELOCALIZED_UPDATES = 3  # … this many updates running: the robot is found again


class LocalizationMode(enum.StrEnum):
    """How :class:`LocalizedPose` estimates the pose (the module's docstring says each in full)."""

    PF = "pf"  # the particle filter alone
    NAIVE = "naive"  # an EKF fusing every filter pose
    BRIDGE = "bridge"  # the EKF, on dead reckoning where the BIM distrusts the lidar

    @classmethod
    def parse(cls, value: str) -> LocalizationMode:
        """The mode named ``value``; a ValueError naming the modes for any other."""
        try:
            return cls(value)
        except ValueError:
            names = [f"{m.value!r}" for m in cls]
            raise ValueError(f"mode must be {', '.join(names[:-1])} or {names[-1]}, got {value!r}") from None


class LocalizedPose:
    """A :class:`bimnav.navigation.PoseSource` that localizes from the robot's own sensors."""

    def __init__(self, grid: OccupancyGrid, start: Pose2D, *, mode: LocalizationMode | str = LocalizationMode.BRIDGE,
                 seed: int = 0,
                 lookahead_m: float = 1.0, consistent_updates: int = 1, glass_trust: float = 0.1,
                 config: AmclConfig = AmclConfig()):
        mode = LocalizationMode.parse(mode)
        if not 0.0 <= glass_trust <= 1.0:
            raise ValueError(f"glass_trust must lie in [0, 1], got {glass_trust}")
        self.mode, self.grid, self.lookahead_m, self.glass_trust = mode, grid, lookahead_m, glass_trust
        self.pf = ParticleFilter(grid, config=config, seed=seed)
        self.pf.initialize(start)
        self.ekf = PoseEkf(start)
        self._path_ahead: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # points, along, in glass
        self.dead_reckoning = False
        self.jumps = 0
        self.rejected = 0
        self.kidnaps = 0
        self.reseeds = 0  # times the filter was seeded again around the EKF after jumping away
        self._refused = 0
        self.lost = False
        self._poor_fit = 0
        self._found = 0
        self._consistent = consistent_updates
        self._needed = consistent_updates
        self._last_time: float | None = None
        self._last_scan_time = -1.0
        self._pf_pose = start
        self._odom_at_fix: tuple[float, float, float] | None = None
        self._odom = (0.0, 0.0, 0.0)
        self._dr_distance = 0.0
        self._settling = 0

    # -- PoseSource -----------------------------------------------------------------------------------
    def update(self, robot) -> None:
        odometry, imu = robot.odometry(), robot.imu()
        self._odom = (odometry.x_m, odometry.y_m, odometry.yaw_rad)
        dt = 0.0 if self._last_time is None else odometry.time_s - self._last_time
        self._last_time = odometry.time_s
        # the readings are the speeds of the period just gone: take them in first, then move the
        # pose through that period with them (predicting first would integrate the period before's,
        # a period's lag in yaw all through every turn, and the path swung outwards)
        self.ekf.update_speed(odometry.v_mps)
        self.ekf.update_wheel_yaw_rate(odometry.w_radps)
        self.ekf.update_yaw_rate(imu.yaw_rate_radps)
        self.ekf.predict(dt)
        self.pf.predict(*self._odom)
        if self.dead_reckoning:
            self._dr_distance += abs(odometry.v_mps) * dt
        scan = robot.scan()
        if scan is None or scan.time_s <= self._last_scan_time:
            return
        self._last_scan_time = scan.time_s
        if self.lost:
            self._search(scan)
            return
        self._switch(self.mode is LocalizationMode.BRIDGE and self._lidar_distrusted())
        # a freshly seeded filter takes every scan until it has settled, not only every 0.25 m
        if not self.pf.correct(scan, force=self._settling > 0):
            return
        self._settling = max(0, self._settling - 1)
        pose, covariance = self.pf.estimate()
        self._pf_pose, self._odom_at_fix = pose, self._odom
        if self.mode is LocalizationMode.PF:
            return
        if self.dead_reckoning and self.glass_trust == 0.0:
            return
        if self.mode is LocalizationMode.BRIDGE and not self.dead_reckoning and self._kidnapped(pose, scan):
            return
        self._fuse(pose, covariance, scan)

    def _switch(self, distrusted: bool) -> None:
        """Into dead reckoning where the lidar is distrusted; out of it, the drift said and the filter
        seeded again."""
        if distrusted and not self.dead_reckoning:
            self.dead_reckoning = True
            self._dr_distance = 0.0
        elif not distrusted and self.dead_reckoning:
            # leaving the zone: dead reckoning drifts with distance (wheel scale, gyro) — say so in
            # the EKF's covariance, and start the particle filter again around its pose
            self.dead_reckoning = False
            drift = DEAD_RECKONING_DRIFT * self._dr_distance + 0.05
            self.ekf.covariance[:2, :2] += np.eye(2) * drift ** 2
            self.pf.reseed(self.ekf.pose(), share=0.5, std_xy_m=max(0.15, drift), std_yaw_rad=0.05)
            self._consistent = 0
            self._dr_distance = 0.0
            self._settling = SETTLING_SCANS

    def _fuse(self, pose: Pose2D, covariance: np.ndarray, scan) -> None:
        """The filter's pose into the EKF, at 10 % of an independent fix (weaker in glass), through
        the bridge's jump gate. A filter whose poses the gate keeps refusing while the scan still fits
        the map from the EKF's pose has jumped to a look-alike place (along a long corridor, into the
        twin of a room): it is seeded again around the EKF, as after a glass zone."""
        measured = (covariance + PF_FLOOR) * PF_CORRELATED_UPDATES
        if self.dead_reckoning:
            measured = measured / self.glass_trust
        _, _, d2 = self.ekf.innovation(pose, measured)
        if self.mode is LocalizationMode.BRIDGE:
            if d2 > JUMP_CHI2 or self._no_better_far_away(pose, scan):
                self.jumps += 1
                self.rejected += 1
                self._consistent = 0
                self._refused += 1
                if self._refused >= RESEED_AFTER_REFUSED and self.pf.scan_match(self.ekf.pose(), scan) >= KIDNAP_MATCH:
                    self._reseed_on_ekf()
                return
            self._refused = 0
            if self._consistent < self._needed:
                self._consistent += 1
                return
        self.ekf.update_pose(pose, measured)

    def _no_better_far_away(self, pose: Pose2D, scan) -> bool:
        """A filter pose far from the EKF's that explains the scan no better than the EKF's: a cloud
        slipped along a corridor (spread along it, so the jump gate lets it through) or split onto a
        look-alike place. The EKF, carried on by odometry, keeps the robot; the pose is refused."""
        ekf = self.ekf.pose()
        if math.hypot(pose.x_m - ekf.x_m, pose.y_m - ekf.y_m) < FAR_M:
            return False
        return self.pf.scan_match(pose, scan) < self.pf.scan_match(ekf, scan) + BETTER_MATCH

    def _kidnapped(self, pose: Pose2D, scan) -> bool:
        # the fit falls when the scans stop matching, but also wherever every beam's likelihood falls
        # at once (out of a small room into an open office): only returns that the map does not explain
        # seen from the filter's pose say the robot is elsewhere — and then only if the EKF's pose does
        # not explain them either: a filter whose cloud jumped to a random cluster is seeded again there
        poor = self._settling == 0 and self.pf.fit < KIDNAP_FIT and self.pf.scan_match(pose, scan) < KIDNAP_MATCH
        self._poor_fit = self._poor_fit + 1 if poor else 0
        if self._poor_fit < KIDNAP_UPDATES:
            return False
        self._poor_fit = 0
        if self.pf.scan_match(self.ekf.pose(), scan) >= KIDNAP_MATCH:
            self._reseed_on_ekf()
            return True
        self.kidnaps += 1
        self.relocalize()
        return True

    def _reseed_on_ekf(self) -> None:
        """The filter has jumped away while the EKF, carried on by odometry, still fits the scan: start
        the filter again around the EKF's pose."""
        self.pf.reseed(self.ekf.pose(), share=0.5, std_xy_m=0.15, std_yaw_rad=0.05)
        self.reseeds += 1
        self._refused = 0
        self._settling = SETTLING_SCANS

    def _search(self, scan) -> None:
        if not self.pf.correct(scan):
            return
        pose, covariance = self.pf.estimate()
        tight = self.pf.gathered and float(np.linalg.eigvalsh(covariance[:2, :2])[-1]) < RELOCALIZED_STD_M ** 2
        self._found = self._found + 1 if tight else 0
        if self._found >= RELOCALIZED_UPDATES:
            self.lost = False
            self.ekf.reset_pose(pose, covariance + PF_FLOOR)
            self._pf_pose, self._odom_at_fix = pose, self._odom

    # -- the operator's say (Nav2's "2D Pose Estimate", AMCL's global localization service) --------------
    def set_pose(self, pose: Pose2D, *, std_xy_m: float = 0.25, std_yaw_rad: float = 0.15) -> None:
        """The robot is at ``pose`` (give or take the spreads): the filter starts again around it,
        and the EKF is put there."""
        self.pf.initialize(pose, std_xy_m=std_xy_m, std_yaw_rad=std_yaw_rad)
        self.pf.w_slow = self.pf.w_fast = 0.0
        self.ekf.reset_pose(pose, np.diag([std_xy_m ** 2, std_xy_m ** 2, std_yaw_rad ** 2]))
        self._pf_pose, self._odom_at_fix = pose, self._odom
        self.lost = self.dead_reckoning = False
        self._poor_fit = self._found = 0
        self._settling = SETTLING_SCANS

    def relocalize(self) -> None:
        """Where the robot is is not known: search the whole storey, as after a kidnapping."""
        self.lost = True
        self._poor_fit = self._found = 0
        self.pf.initialize_global()

    def set_path(self, points: np.ndarray) -> None:
        """The path the robot is about to follow: the bridge looks ``lookahead_m`` along it for glass.
        Its points' distance along it and whether each is in a glass zone are taken once, here."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(points) == 0:
            self._path_ahead = None
            return
        frame = self.grid.frame
        cells = frame.to_cells(points)
        inside = frame.inside(cells)
        glass = np.zeros(len(points), bool)
        glass[inside] = self.grid.glass_zone[cells[inside, 0], cells[inside, 1]]
        along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
        self._path_ahead = (points, along, glass)

    def pose(self) -> Pose2D:
        if self.mode is not LocalizationMode.PF:
            return self.ekf.pose()
        if self._odom_at_fix is None:
            return self._pf_pose
        # AMCL publishes map→odom at its updates; between them the pose follows odometry
        return self._pf_pose.carried(Pose2D(*self._odom_at_fix), Pose2D(*self._odom))

    def uncertainty(self) -> tuple[float, float]:
        """The estimate's standard deviations, position (m, along its widest axis) and heading (rad):
        the EKF's covariance, or the particle filter's cluster's when it steers alone."""
        covariance = self.pf.estimate()[1] if self.mode is LocalizationMode.PF else self.ekf.covariance
        position = float(np.sqrt(max(np.linalg.eigvalsh(covariance[:2, :2])[-1], 0.0)))
        return position, float(np.sqrt(max(covariance[2, 2], 0.0)))

    # -- the BIM's say ---------------------------------------------------------------------------------
    def _lidar_distrusted(self) -> bool:
        pose = self.ekf.pose()
        if self._in_glass(pose.x_m, pose.y_m):
            return True
        if self._path_ahead is None:
            return False
        points, along, glass = self._path_ahead
        start = int(np.argmin((points[:, 0] - pose.x_m) ** 2 + (points[:, 1] - pose.y_m) ** 2))  # the nearest
        # the points within lookahead_m along the path from there, every fourth
        end = start + 1 + int(np.searchsorted(along[start + 1:] - along[start], self.lookahead_m))
        return bool(glass[start:end:4].any())

    def _in_glass(self, x: float, y: float) -> bool:
        cell = self.grid.frame.to_cell(x, y)
        return bool(self.grid.frame.contains(cell) and self.grid.glass_zone[cell])
