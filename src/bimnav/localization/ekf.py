"""An extended Kalman filter on (x, y, yaw, v, yaw rate, gyro bias, wheel scale, and the particle
filter's offset): predicts with the motion model, fuses wheel odometry's speed and yaw rate (both
carry the wheels' scale error), the IMU's yaw rate (which carries the gyro bias) and, when trusted,
the particle filter's pose. Gyro and wheels together make the bias observable, and pose fixes the
wheel scale, so that dead reckoning through a glass zone runs on calibrated sensors.

The particle filter's pose is read as the robot's pose plus an offset in the robot's frame, a slowly
changing state of its own: AMCL's cloud, its headings spread by the motion model's noise, steps
short along the heading (its mean lags the robot by some 8 cm at Nav2's default alphas), and in
turns it sits to one side. As the robot turns, odometry tells the offset from the pose, and the
EKF stops following it."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.localization import _kernels

X, Y, YAW, V, W, BIAS, SCALE, PF_ALONG, PF_ACROSS = range(9)
N = PF_ACROSS + 1
SCALE_MIN_SPEED = 0.05  # m/s or rad/s: slower wheels do not inform their scale
PF_OFFSET_WALK = 1e-4  # m/√s: how fast the particle filter's offset may change


class PoseEkf:
    def __init__(self, pose: Pose2D, *, std_xy_m: float = 0.1, std_yaw_rad: float = 0.05,
                 accel_noise: float = 1.0, turn_accel_noise: float = 2.0, std_scale: float = 0.03,
                 std_pf_offset_m: float = 0.1):
        self.state = np.array([pose.x_m, pose.y_m, pose.yaw_rad, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
        self.covariance = np.diag([std_xy_m ** 2, std_xy_m ** 2, std_yaw_rad ** 2, 0.1, 0.1, 0.01 ** 2,
                                   std_scale ** 2, std_pf_offset_m ** 2, std_pf_offset_m ** 2])
        self.accel_noise, self.turn_accel_noise = accel_noise, turn_accel_noise

    def pose(self) -> Pose2D:
        return Pose2D(float(self.state[X]), float(self.state[Y]), float(self.state[YAW]))

    @property
    def pf_offset(self) -> tuple[float, float]:
        """The particle filter's offset from the robot, along its heading and across it (m)."""
        return float(self.state[PF_ALONG]), float(self.state[PF_ACROSS])

    @property
    def wheel_scale(self) -> float:
        """Wheel odometry's reading per unit of true motion, as estimated so far."""
        return float(self.state[SCALE])

    def predict(self, dt_s: float) -> None:
        if dt_s <= 0:
            return
        q = np.array([1e-6, 1e-6, 1e-6, (self.accel_noise * dt_s) ** 2, (self.turn_accel_noise * dt_s) ** 2,
                      (1e-5) ** 2 * dt_s, (1e-5) ** 2 * dt_s, PF_OFFSET_WALK ** 2 * dt_s, PF_OFFSET_WALK ** 2 * dt_s])
        self.state, self.covariance = _kernels.ekf_predict(self.state, self.covariance, dt_s, q)

    def update_speed(self, v_mps: float, std: float = 0.02) -> None:
        """The wheels' speed: the true speed times the wheel scale. Near standstill the reading
        says nothing of the scale, and linearizing the product there would walk it off."""
        v, k = self.state[V], self.state[SCALE]
        self._update(v_mps - k * v, _row({V: k, SCALE: v} if abs(v_mps) >= SCALE_MIN_SPEED else {V: k}), std)

    def update_wheel_yaw_rate(self, w_radps: float, std: float = 0.015) -> None:
        """The wheels' yaw rate: noisier and scaled, but free of the gyro's bias (so the two tell it)."""
        w, k = self.state[W], self.state[SCALE]
        self._update(w_radps - k * w, _row({W: k, SCALE: w} if abs(w_radps) >= SCALE_MIN_SPEED else {W: k}), std)

    def update_yaw_rate(self, w_radps: float, std: float = 0.01) -> None:
        """The gyro measures the yaw rate plus its bias."""
        self._update(w_radps - self.state[W] - self.state[BIAS], _row({W: 1.0, BIAS: 1.0}), std)

    def _pose_model(self) -> tuple[np.ndarray, np.ndarray]:
        """What a particle-filter pose should read, and its Jacobian: the pose, moved by the
        filter's own offset in the robot's frame (along the heading, and across it)."""
        yaw, bx, by = self.state[YAW], self.state[PF_ALONG], self.state[PF_ACROSS]
        c, s = math.cos(yaw), math.sin(yaw)
        h = np.zeros((3, N))
        h[0, X] = h[1, Y] = h[2, YAW] = 1.0
        h[0, YAW], h[1, YAW] = -s * bx - c * by, c * bx - s * by
        h[0, PF_ALONG], h[0, PF_ACROSS], h[1, PF_ALONG], h[1, PF_ACROSS] = c, -s, s, c
        expected = np.array([self.state[X] + c * bx - s * by, self.state[Y] + s * bx + c * by, yaw])
        return expected, h

    def innovation(self, pose: Pose2D, covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """The pose innovation, its covariance, and its squared Mahalanobis distance."""
        nu, _, s, d2 = self._innovation(pose, covariance)
        return nu, s, d2

    def update_pose(self, pose: Pose2D, covariance: np.ndarray) -> float:
        """Fuse a pose measurement; return its squared Mahalanobis distance before the update."""
        nu, h, s, d2 = self._innovation(pose, covariance)
        gain = self.covariance @ h.T @ np.linalg.inv(s)
        self.state = self.state + gain @ nu
        self.state[YAW] = _wrap(self.state[YAW])
        self.covariance = (np.eye(N) - gain @ h) @ self.covariance
        return d2

    def _innovation(self, pose: Pose2D, covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        expected, h = self._pose_model()
        nu = np.array([pose.x_m, pose.y_m, pose.yaw_rad]) - expected
        nu[2] = _wrap(nu[2])
        s = h @ self.covariance @ h.T + covariance
        return nu, h, s, float(nu @ np.linalg.solve(s, nu))

    def reset_pose(self, pose: Pose2D, covariance: np.ndarray) -> None:
        """Put the robot at ``pose`` (a relocalization): the pose and its covariance are replaced;
        speed, yaw rate, the calibrated bias and scale, and the filter's offset are kept."""
        self.state[:3] = (pose.x_m, pose.y_m, pose.yaw_rad)
        self.covariance[:3, :] = 0.0
        self.covariance[:, :3] = 0.0
        self.covariance[:3, :3] = covariance

    def _update(self, innovation: float, h: np.ndarray, std: float) -> None:
        self.state, self.covariance = _kernels.ekf_scalar_update(self.state, self.covariance, h, innovation, std ** 2)


def _row(entries: dict[int, float]) -> np.ndarray:
    h = np.zeros(N)
    for index, value in entries.items():
        h[index] = value
    return h


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))
