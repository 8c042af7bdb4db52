"""An extended Kalman filter on (x, y, yaw, v, yaw rate, gyro bias, wheel scale): predicts with the
motion model, fuses wheel odometry's speed and yaw rate (both carry the wheels' scale error), the
IMU's yaw rate (which carries the gyro bias) and, when trusted, the particle filter's pose. Gyro and
wheels together make the bias observable, and pose fixes the wheel scale, so that dead reckoning
through a glass zone runs on calibrated sensors."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D

X, Y, YAW, V, W, BIAS, SCALE = range(7)
SCALE_MIN_SPEED = 0.05  # m/s or rad/s: slower wheels do not inform their scale
_POSE_H = np.hstack([np.eye(3), np.zeros((3, 4))])


class PoseEkf:
    def __init__(self, pose: Pose2D, *, std_xy_m: float = 0.1, std_yaw_rad: float = 0.05,
                 accel_noise: float = 1.0, turn_accel_noise: float = 2.0, std_scale: float = 0.03):
        self.state = np.array([pose.x_m, pose.y_m, pose.yaw_rad, 0.0, 0.0, 0.0, 1.0])
        self.covariance = np.diag([std_xy_m ** 2, std_xy_m ** 2, std_yaw_rad ** 2, 0.1, 0.1, 0.01 ** 2,
                                   std_scale ** 2])
        self.accel_noise, self.turn_accel_noise = accel_noise, turn_accel_noise

    def pose(self) -> Pose2D:
        return Pose2D(float(self.state[X]), float(self.state[Y]), float(self.state[YAW]))

    @property
    def wheel_scale(self) -> float:
        """Wheel odometry's reading per unit of true motion, as estimated so far."""
        return float(self.state[SCALE])

    def predict(self, dt_s: float) -> None:
        if dt_s <= 0:
            return
        x, y, yaw, v, w = self.state[:5]
        self.state[:3] = (x + v * math.cos(yaw) * dt_s, y + v * math.sin(yaw) * dt_s, _wrap(yaw + w * dt_s))
        f = np.eye(7)
        f[X, YAW], f[X, V] = -v * math.sin(yaw) * dt_s, math.cos(yaw) * dt_s
        f[Y, YAW], f[Y, V] = v * math.cos(yaw) * dt_s, math.sin(yaw) * dt_s
        f[YAW, W] = dt_s
        q = np.diag([1e-5, 1e-5, 1e-6, (self.accel_noise * dt_s) ** 2, (self.turn_accel_noise * dt_s) ** 2,
                     (1e-5) ** 2 * dt_s, (1e-5) ** 2 * dt_s])
        self.covariance = f @ self.covariance @ f.T + q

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

    def innovation(self, pose: Pose2D, covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """The pose innovation, its covariance, and its squared Mahalanobis distance."""
        nu = np.array([pose.x_m, pose.y_m, pose.yaw_rad]) - self.state[:3]
        nu[2] = _wrap(nu[2])
        s = _POSE_H @ self.covariance @ _POSE_H.T + covariance
        return nu, s, float(nu @ np.linalg.solve(s, nu))

    def update_pose(self, pose: Pose2D, covariance: np.ndarray) -> float:
        """Fuse a pose measurement; return its squared Mahalanobis distance before the update."""
        nu, s, d2 = self.innovation(pose, covariance)
        gain = self.covariance @ _POSE_H.T @ np.linalg.inv(s)
        self.state = self.state + gain @ nu
        self.state[YAW] = _wrap(self.state[YAW])
        self.covariance = (np.eye(7) - gain @ _POSE_H) @ self.covariance
        return d2

    def reset_pose(self, pose: Pose2D, covariance: np.ndarray) -> None:
        """Put the robot at ``pose`` (a relocalization): the pose and its covariance are replaced;
        speed, yaw rate and the calibrated bias and scale are kept."""
        self.state[:3] = (pose.x_m, pose.y_m, pose.yaw_rad)
        self.covariance[:3, :] = 0.0
        self.covariance[:, :3] = 0.0
        self.covariance[:3, :3] = covariance

    def _update(self, innovation: float, h: np.ndarray, std: float) -> None:
        s = float(h @ self.covariance @ h) + std ** 2
        gain = self.covariance @ h / s
        self.state = self.state + gain * innovation
        self.covariance = self.covariance - np.outer(gain, h @ self.covariance)


def _row(entries: dict[int, float]) -> np.ndarray:
    h = np.zeros(7)
    for index, value in entries.items():
        h[index] = value
    return h


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))
