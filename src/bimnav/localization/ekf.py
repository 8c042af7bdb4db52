"""An extended Kalman filter on (x, y, yaw, v, yaw rate, gyro bias): predicts with the motion model,
fuses wheel odometry's speed and yaw rate, the IMU's yaw rate (which carries the bias) and, when
trusted, the particle filter's pose. Gyro and wheels together make the bias observable, so that
dead reckoning through a glass zone runs on a calibrated gyro."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D


class PoseEkf:
    def __init__(self, pose: Pose2D, *, std_xy_m: float = 0.1, std_yaw_rad: float = 0.05,
                 accel_noise: float = 1.0, turn_accel_noise: float = 2.0):
        self.state = np.array([pose.x_m, pose.y_m, pose.yaw_rad, 0.0, 0.0, 0.0])
        self.covariance = np.diag([std_xy_m ** 2, std_xy_m ** 2, std_yaw_rad ** 2, 0.1, 0.1, 0.01 ** 2])
        self.accel_noise, self.turn_accel_noise = accel_noise, turn_accel_noise

    def pose(self) -> Pose2D:
        return Pose2D(float(self.state[0]), float(self.state[1]), float(self.state[2]))

    def predict(self, dt_s: float) -> None:
        if dt_s <= 0:
            return
        x, y, yaw, v, w, bias = self.state
        self.state = np.array([x + v * math.cos(yaw) * dt_s, y + v * math.sin(yaw) * dt_s,
                               _wrap(yaw + w * dt_s), v, w, bias])
        f = np.eye(6)
        f[0, 2], f[0, 3] = -v * math.sin(yaw) * dt_s, math.cos(yaw) * dt_s
        f[1, 2], f[1, 3] = v * math.cos(yaw) * dt_s, math.sin(yaw) * dt_s
        f[2, 4] = dt_s
        q = np.diag([1e-5, 1e-5, 1e-6, (self.accel_noise * dt_s) ** 2, (self.turn_accel_noise * dt_s) ** 2,
                     (1e-5) ** 2 * dt_s])
        self.covariance = f @ self.covariance @ f.T + q

    def update_speed(self, v_mps: float, std: float = 0.02) -> None:
        self._update(np.array([v_mps]), np.array([[0, 0, 0, 1.0, 0, 0]]), np.array([[std ** 2]]))

    def update_wheel_yaw_rate(self, w_radps: float, std: float = 0.03) -> None:
        """The wheels' yaw rate: noisier and scaled, but free of the gyro's bias (so the two tell it)."""
        self._update(np.array([w_radps]), np.array([[0, 0, 0, 0, 1.0, 0]]), np.array([[std ** 2]]))

    def update_yaw_rate(self, w_radps: float, std: float = 0.01) -> None:
        """The gyro measures the yaw rate plus its bias."""
        self._update(np.array([w_radps]), np.array([[0, 0, 0, 0, 1.0, 1.0]]), np.array([[std ** 2]]))

    def innovation(self, pose: Pose2D, covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """The pose innovation, its covariance, and its squared Mahalanobis distance."""
        h = np.hstack([np.eye(3), np.zeros((3, 3))])
        nu = np.array([pose.x_m, pose.y_m, pose.yaw_rad]) - self.state[:3]
        nu[2] = _wrap(nu[2])
        s = h @ self.covariance @ h.T + covariance
        return nu, s, float(nu @ np.linalg.solve(s, nu))

    def update_pose(self, pose: Pose2D, covariance: np.ndarray) -> float:
        """Fuse a pose measurement; return its squared Mahalanobis distance before the update."""
        nu, s, d2 = self.innovation(pose, covariance)
        h = np.hstack([np.eye(3), np.zeros((3, 3))])
        gain = self.covariance @ h.T @ np.linalg.inv(s)
        self.state = self.state + gain @ nu
        self.state[2] = _wrap(self.state[2])
        self.covariance = (np.eye(6) - gain @ h) @ self.covariance
        return d2

    def _update(self, z: np.ndarray, h: np.ndarray, r: np.ndarray) -> None:
        s = h @ self.covariance @ h.T + r
        gain = self.covariance @ h.T @ np.linalg.inv(s)
        self.state = self.state + gain @ (z - h @ self.state)
        self.covariance = (np.eye(6) - gain @ h) @ self.covariance


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))
