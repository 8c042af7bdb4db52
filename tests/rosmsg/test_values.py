"""ROS message values: stamps against exact rational arithmetic, quaternions by the rotation they make of
a vector (Hamilton's product, written out here), path headings by a loop of atan2, cells by hand."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import GridFrame
from bimnav.rosmsg import values

SEEDS = [0, 1, 2, 3, 4]


def rotate(q: values.Quaternion, v: tuple[float, float, float]) -> tuple[float, float, float]:
    """``q v q*`` by Hamilton's product."""
    def product(a, b):
        (aw, ax, ay, az), (bw, bx, by, bz) = a, b
        return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)
    w, x, y, z = product(product((q.w, q.x, q.y, q.z), (0.0, *v)), (q.w, -q.x, -q.y, -q.z))
    return x, y, z


@pytest.mark.parametrize("seed", SEEDS)
def test_stamps_are_the_nearest_nanosecond_with_nanosec_in_0_1e9(seed):
    rng = np.random.default_rng(seed)
    whole = rng.integers(-1000, 10**6, 40).astype(float)
    times = np.concatenate([rng.uniform(-1e3, 1e6, 200), whole - 1e-10, whole + 4e-10, whole - 4e-13])
    for t in times.tolist():
        stamp = values.stamp(t)
        assert 0 <= stamp.nanosec < values.NS_PER_S
        error = stamp.sec * values.NS_PER_S + stamp.nanosec - Fraction(t) * values.NS_PER_S
        assert abs(error) <= Fraction(1, 2) + Fraction(math.ulp(t * 1e9)), t


def test_a_time_just_below_a_whole_second_is_stamped_at_that_second():
    assert values.stamp(2.9999999999999996) == values.Stamp(3, 0)
    assert values.stamp(-1e-10) == values.Stamp(0, 0)
    assert values.stamp(-0.25) == values.Stamp(-1, 750_000_000)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 2.0**31, -(2.0**31) - 1])
def test_a_time_no_stamp_holds_is_refused(bad):
    with pytest.raises(ValueError):
        values.stamp(bad)


@pytest.mark.parametrize("seed", SEEDS)
def test_a_pose_turns_x_onto_its_heading_and_keeps_its_place(seed):
    rng = np.random.default_rng(seed)
    for x, y, yaw, z in rng.uniform(-7.0, 7.0, (50, 4)).tolist():
        pose = values.pose(Pose2D(x, y, yaw), z)
        assert (pose.position.x, pose.position.y, pose.position.z) == (x, y, z)
        q = pose.orientation
        assert math.isclose(q.x**2 + q.y**2 + q.z**2 + q.w**2, 1.0, rel_tol=1e-12)
        assert np.allclose(rotate(q, (1.0, 0.0, 0.0)), (math.cos(yaw), math.sin(yaw), 0.0), atol=1e-12)
        assert np.allclose(rotate(q, (0.0, 0.0, 1.0)), (0.0, 0.0, 1.0), atol=1e-12)  # about z only


@pytest.mark.parametrize("seed", SEEDS)
def test_path_poses_face_the_next_point_and_the_last_keeps_the_last_leg(seed):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-10, 10, (int(rng.integers(2, 12)), 2))
    poses = values.path_poses(points)
    headings = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(points, points[1:])]
    headings.append(headings[-1])
    assert len(poses) == len(points)
    for pose, (x, y), heading in zip(poses, points, headings):
        assert (pose.position.x, pose.position.y) == (x, y)
        assert np.allclose(rotate(pose.orientation, (1.0, 0.0, 0.0))[:2], (math.cos(heading), math.sin(heading)))


def test_a_lone_point_faces_x_and_no_points_make_no_poses():
    (lone,) = values.path_poses(np.array([[1.0, 2.0]]))
    assert lone.orientation == values.Quaternion(0.0, 0.0, 0.0, 1.0)
    assert values.path_poses(np.zeros((0, 2))) == []


def test_scan_angles_of_evenly_spaced_beams():
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    scan = values.scan_angles(angles)
    assert (scan.angle_min, scan.angle_max) == (-math.pi, float(angles[-1]))
    assert math.isclose(scan.angle_increment, 2 * math.pi / 360, rel_tol=1e-12)
    assert values.scan_angles([0.5]) == values.ScanAngles(0.5, 0.5, 0.0)
    assert values.scan_angles([]) == values.ScanAngles(0.0, 0.0, 0.0)


def test_scan_angles_of_uneven_beams_are_refused():
    with pytest.raises(ValueError, match="evenly spaced"):
        values.scan_angles([0.0, 0.1, 0.3])


def test_map_cells_and_info_of_a_small_grid_written_by_hand():
    frame = GridFrame(origin_x_m=-1.5, origin_y_m=2.0, resolution_m=0.25, rows=2, cols=3)
    occupied = np.array([[True, False, False], [False, False, True]])
    unknown = np.array([[True, True, False], [False, False, False]])
    cells = values.map_cells(frame, occupied, unknown)
    assert cells.dtype == np.int8 and cells.tolist() == [[100, -1, 0], [0, 0, 100]]
    assert values.map_cells(frame, occupied).tolist() == [[100, 0, 0], [0, 0, 100]]
    info = values.map_info(frame)
    assert (info.resolution, info.width, info.height) == (0.25, 3, 2)
    assert info.origin == values.Pose(values.Point(-1.5, 2.0, 0.0), values.Quaternion(0.0, 0.0, 0.0, 1.0))


def test_map_cells_of_the_wrong_shape_are_refused():
    frame = GridFrame(0.0, 0.0, 1.0, 2, 3)
    with pytest.raises(ValueError, match="the unknown cells are"):
        values.map_cells(frame, np.zeros((2, 3), bool), np.zeros((3, 2), bool))
