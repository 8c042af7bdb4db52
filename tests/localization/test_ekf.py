"""The pose EKF: one step of each kind against the Kalman filter's closed forms, worked by hand on a
diagonal covariance; and its behaviour over long drives (the filter's offset learnt, the wheel scale
kept at standstill)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.localization import PoseEkf
from bimnav.localization.ekf import BIAS, PF_ACROSS, PF_ALONG, SCALE, YAW, N, V, W, X, Y


def test_predict_moves_along_the_heading_and_spreads_by_the_speed_and_heading_variances():
    ekf = PoseEkf(Pose2D(1.0, 2.0, 0.0), std_xy_m=0.1, std_yaw_rad=0.05)
    ekf.state[V], ekf.state[W] = 0.5, 0.2
    p = np.diag(ekf.covariance).copy()
    dt = 0.1
    ekf.predict(dt)
    assert ekf.state[X] == pytest.approx(1.0 + 0.5 * dt) and ekf.state[Y] == pytest.approx(2.0)
    assert ekf.state[YAW] == pytest.approx(0.2 * dt)
    # at yaw 0: x takes dt² of the speed's variance, y (v dt)² of the heading's, yaw dt² of the yaw rate's
    assert ekf.covariance[X, X] == pytest.approx(p[X] + dt ** 2 * p[V] + 1e-6)
    assert ekf.covariance[Y, Y] == pytest.approx(p[Y] + (0.5 * dt) ** 2 * p[YAW] + 1e-6)
    assert ekf.covariance[YAW, YAW] == pytest.approx(p[YAW] + dt ** 2 * p[W] + 1e-6)
    assert ekf.covariance[X, V] == pytest.approx(dt * p[V]) and ekf.covariance[Y, YAW] == pytest.approx(0.5 * dt * p[YAW])
    assert ekf.covariance[V, V] == pytest.approx(p[V] + (1.0 * dt) ** 2)  # the acceleration noise
    before = ekf.state.copy()
    ekf.predict(0.0)  # no time, no change
    assert np.array_equal(ekf.state, before)


@pytest.mark.parametrize("seed", range(5))
def test_a_gyro_reading_is_the_scalar_kalman_update_on_yaw_rate_and_bias(seed):
    rng = np.random.default_rng(seed)
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    ekf.state[W], ekf.state[BIAS] = rng.normal(0, 0.2), rng.normal(0, 0.01)
    p = ekf.covariance.copy()
    z, std = float(rng.normal(0, 0.3)), 0.01
    nu = z - ekf.state[W] - ekf.state[BIAS]
    s = p[W, W] + p[BIAS, BIAS] + std ** 2  # h = [.. 1 (W) .. 1 (BIAS) ..] on a diagonal P
    w, bias = ekf.state[W] + p[W, W] / s * nu, ekf.state[BIAS] + p[BIAS, BIAS] / s * nu
    ekf.update_yaw_rate(z, std)
    assert ekf.state[W] == pytest.approx(w, rel=1e-12) and ekf.state[BIAS] == pytest.approx(bias, rel=1e-12, abs=1e-15)
    assert ekf.covariance[W, W] == pytest.approx(p[W, W] - p[W, W] ** 2 / s, rel=1e-12)
    assert ekf.covariance[BIAS, BIAS] == pytest.approx(p[BIAS, BIAS] - p[BIAS, BIAS] ** 2 / s, rel=1e-12)
    assert ekf.covariance[W, BIAS] == pytest.approx(-p[W, W] * p[BIAS, BIAS] / s, rel=1e-12)
    assert ekf.covariance[X, X] == p[X, X]  # what the reading does not touch stays


def test_a_wheel_speed_reading_informs_the_scale_only_when_moving():
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    ekf.state[V] = 0.8
    p = ekf.covariance.copy()
    nu = 0.84 - 1.0 * 0.8  # reading − scale · speed
    s = 1.0 ** 2 * p[V, V] + 0.8 ** 2 * p[SCALE, SCALE] + 0.02 ** 2  # h = [k (V), v (SCALE)]
    ekf.update_speed(0.84)
    assert ekf.state[V] == pytest.approx(0.8 + p[V, V] * 1.0 / s * nu, rel=1e-12)
    assert ekf.state[SCALE] == pytest.approx(1.0 + p[SCALE, SCALE] * 0.8 / s * nu, rel=1e-12)
    still = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    still.update_speed(0.01)  # below SCALE_MIN_SPEED: h = [k (V)] alone
    assert still.state[SCALE] == 1.0 and still.covariance[SCALE, SCALE] == p[SCALE, SCALE]


def test_a_pose_fix_is_the_per_axis_kalman_update_with_the_filters_offset_beside_the_pose():
    # at yaw 0 and no offset yet, the measured x reads x + along, y reads y + across, yaw reads yaw:
    # three independent scalar updates on a diagonal covariance
    ekf = PoseEkf(Pose2D(1.0, -2.0, 0.0), std_xy_m=0.5, std_yaw_rad=0.1, std_pf_offset_m=0.1)
    p = ekf.covariance.copy()
    r = np.diag([0.01, 0.04, 0.001])
    fix = Pose2D(1.3, -2.2, 0.05)
    d2 = ekf.update_pose(fix, r)
    sx, sy, syaw = p[X, X] + p[PF_ALONG, PF_ALONG] + r[0, 0], p[Y, Y] + p[PF_ACROSS, PF_ACROSS] + r[1, 1], p[YAW, YAW] + r[2, 2]
    assert d2 == pytest.approx(0.3 ** 2 / sx + 0.2 ** 2 / sy + 0.05 ** 2 / syaw, rel=1e-9)
    assert ekf.state[X] == pytest.approx(1.0 + p[X, X] / sx * 0.3, rel=1e-9)
    assert ekf.state[Y] == pytest.approx(-2.0 - p[Y, Y] / sy * 0.2, rel=1e-9)
    assert ekf.state[YAW] == pytest.approx(p[YAW, YAW] / syaw * 0.05, rel=1e-9)
    assert ekf.state[PF_ALONG] == pytest.approx(p[PF_ALONG, PF_ALONG] / sx * 0.3, rel=1e-9)
    assert ekf.covariance[X, X] == pytest.approx(p[X, X] - p[X, X] ** 2 / sx, rel=1e-9)
    assert ekf.covariance[X, PF_ALONG] == pytest.approx(-p[X, X] * p[PF_ALONG, PF_ALONG] / sx, rel=1e-9)


def test_the_yaw_innovation_is_taken_the_short_way_round():
    ekf = PoseEkf(Pose2D(0.0, 0.0, math.pi - 0.05))
    nu, s, d2 = ekf.innovation(Pose2D(0.0, 0.0, -math.pi + 0.05), np.diag([0.01, 0.01, 0.01]))
    assert nu[2] == pytest.approx(0.1) and d2 == pytest.approx(0.1 ** 2 / s[2, 2])
    ekf.update_pose(Pose2D(0.0, 0.0, -math.pi + 0.05), np.diag([1e-6, 1e-6, 1e-6]))
    assert -math.pi <= ekf.state[YAW] <= math.pi and abs(abs(ekf.state[YAW]) - math.pi) < 0.06


def test_reset_pose_replaces_the_pose_and_its_covariance_and_keeps_the_calibration():
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    ekf.state[BIAS], ekf.state[SCALE] = 0.004, 1.02
    ekf.covariance[X, V] = ekf.covariance[V, X] = 0.01
    kept = ekf.covariance[3:, 3:].copy()
    ekf.reset_pose(Pose2D(5.0, 6.0, 1.0), np.diag([0.04, 0.04, 0.01]))
    assert ekf.pose() == Pose2D(5.0, 6.0, 1.0)
    assert np.array_equal(ekf.covariance[:3, :3], np.diag([0.04, 0.04, 0.01]))
    assert not ekf.covariance[:3, 3:].any() and not ekf.covariance[3:, :3].any()
    assert np.array_equal(ekf.covariance[3:, 3:], kept) and ekf.state[BIAS] == 0.004 and ekf.wheel_scale == 1.02
    assert ekf.covariance.shape == (N, N)


def test_the_ekf_fuses_a_pose_and_reports_its_mahalanobis_distance():
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0), std_xy_m=0.5)
    d2 = ekf.update_pose(Pose2D(0.3, 0.0, 0.0), np.diag([0.01, 0.01, 0.001]))
    # the innovation's variance: the pose's, the particle filter's offset's (0.1 m), the measurement's
    assert d2 == pytest.approx(0.3 ** 2 / (0.25 + 0.1 ** 2 + 0.01), rel=1e-6)
    assert 0.25 < ekf.pose().x_m < 0.3  # pulled most of the way to the precise measurement
    far = ekf.innovation(Pose2D(5.0, 0.0, 0.0), np.diag([0.01, 0.01, 0.001]))[2]
    assert far > 11.34  # what the bridge rejects as a pose jump


def test_the_ekf_learns_the_particle_filters_offset_and_does_not_follow_it():
    """Driving circles, fed poses that sit 8 cm behind and 5 cm to the right of the robot (in its
    own frame, as AMCL's cloud does), the EKF finds that offset and keeps the robot where it is."""
    rng = np.random.default_rng(1)
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    x = y = yaw = 0.0
    v, w, dt = 0.5, 0.4, 0.05
    for k in range(20 * 120):  # two minutes, some eight circles
        ekf.update_speed(v + rng.normal(0.0, 0.01))
        ekf.update_wheel_yaw_rate(w + rng.normal(0.0, 0.01))
        ekf.update_yaw_rate(w + rng.normal(0.0, 0.005))
        ekf.predict(dt)
        x, y, yaw = x + v * math.cos(yaw) * dt, y + v * math.sin(yaw) * dt, yaw + w * dt
        if k % 10 == 0:  # a particle-filter pose every 0.25 m, noisy, and offset
            c, s = math.cos(yaw), math.sin(yaw)
            fx, fy = x - 0.08 * c + 0.05 * s, y - 0.08 * s - 0.05 * c
            ekf.update_pose(Pose2D(fx + rng.normal(0.0, 0.03), fy + rng.normal(0.0, 0.03), yaw),
                            np.diag([0.1 ** 2, 0.1 ** 2, 0.2 ** 2]) * 10)
    along, across = ekf.pf_offset
    assert along == pytest.approx(-0.08, abs=0.02) and across == pytest.approx(-0.05, abs=0.02)
    assert math.hypot(ekf.state[0] - x, ekf.state[1] - y) < 0.03  # the filter is 9.4 cm off


def test_the_ekf_does_not_walk_the_wheel_scale_off_at_standstill():
    """Jittering wheel readings around zero say nothing of the wheels' scale."""
    rng = np.random.default_rng(0)
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    for _ in range(4000):  # 200 s at 20 Hz
        ekf.update_speed(rng.normal(0.0, 0.01))
        ekf.update_wheel_yaw_rate(rng.normal(0.0, 0.01))
        ekf.update_yaw_rate(0.003 + rng.normal(0.0, 0.005))
        ekf.predict(0.05)
    assert ekf.wheel_scale == pytest.approx(1.0, abs=0.005)
    assert math.hypot(ekf.state[0], ekf.state[1]) < 0.1
    assert ekf.state[5] == pytest.approx(0.003, abs=0.001)  # the gyro bias, learnt standing still
