"""Poses against homogeneous transforms (numpy) and quaternions against rotation matrices (scipy)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bimnav.geometry.pose import Pose2D, quaternion_yaw, yaw_quaternion


def _matrix(pose: Pose2D) -> np.ndarray:
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    return np.array([[c, -s, pose.x_m], [s, c, pose.y_m], [0.0, 0.0, 1.0]])


def _random_pose(rng) -> Pose2D:
    return Pose2D(float(rng.uniform(-20, 20)), float(rng.uniform(-20, 20)), float(rng.uniform(-math.pi, math.pi)))


@pytest.mark.parametrize("seed", range(5))
def test_a_fix_is_carried_by_the_odometry_motion_in_the_robot_s_frame(seed):
    rng = np.random.default_rng(seed)
    for _ in range(20):
        fix, odom_from, odom_to = (_random_pose(rng) for _ in range(3))
        # the motion in the robot's frame: inverse(from) · to; applied to the fix: fix · motion
        expected = _matrix(fix) @ np.linalg.inv(_matrix(odom_from)) @ _matrix(odom_to)
        moved = fix.carried(odom_from, odom_to)
        assert moved.xy == pytest.approx((expected[0, 2], expected[1, 2]), abs=1e-9)
        assert math.cos(moved.yaw_rad) == pytest.approx(expected[0, 0], abs=1e-9)
        assert math.sin(moved.yaw_rad) == pytest.approx(expected[1, 0], abs=1e-9)
        assert -math.pi <= moved.yaw_rad <= math.pi


def test_no_motion_leaves_the_fix_where_it_is():
    fix = Pose2D(3.0, -1.0, 2.5)
    assert fix.carried(Pose2D(7.0, 7.0, 1.0), Pose2D(7.0, 7.0, 1.0)) == pytest.approx(fix)


def test_the_heading_is_the_unit_vector_of_the_yaw():
    assert Pose2D(0, 0, math.pi / 2).heading() == pytest.approx((0.0, 1.0))
    assert Pose2D(0, 0, math.pi).heading() == pytest.approx((-1.0, 0.0))
    assert Pose2D(1.5, -2.0).xy == (1.5, -2.0)


@pytest.mark.parametrize("seed", range(4))
def test_the_yaw_quaternion_is_scipy_s_rotation_about_z_and_reads_back(seed):
    rng = np.random.default_rng(seed)
    for yaw in rng.uniform(-math.pi, math.pi, size=25):
        quaternion = yaw_quaternion(float(yaw))
        assert quaternion == pytest.approx(tuple(Rotation.from_euler("z", yaw).as_quat()), abs=1e-12) or \
            quaternion == pytest.approx(tuple(-Rotation.from_euler("z", yaw).as_quat()), abs=1e-12)
        assert quaternion_yaw(*quaternion) == pytest.approx(yaw, abs=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_the_yaw_of_any_rotation_is_its_first_euler_angle_scaled_or_not(seed):
    rng = np.random.default_rng(seed)
    for rotation in Rotation.random(25, random_state=seed):
        x, y, z, w = rotation.as_quat() * float(rng.uniform(0.2, 5.0))  # need not be normalised
        yaw, _, _ = rotation.as_euler("ZYX")
        assert quaternion_yaw(x, y, z, w) == pytest.approx(yaw, abs=1e-9)
