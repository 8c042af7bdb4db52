"""Path following and the collision monitor, on geometry worked out by hand."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.navigation import ControllerConfig, PurePursuit
from bimnav.navigation.controller import touches


def _scan_of(points: list[tuple[float, float]]) -> LaserScan:
    """A 360-beam scan in the robot's frame that sees exactly ``points`` (and nothing else)."""
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    ranges = np.full(360, np.inf)
    for x, y in points:
        k = int(np.argmin(np.abs(np.angle(np.exp(1j * (angles - math.atan2(y, x)))))))
        ranges[k] = math.hypot(x, y)
    return LaserScan(0.0, angles, ranges, 0.1, 30.0)


def test_the_collision_monitor_sees_a_corner_beside_the_robot_that_a_turn_would_hit():
    # a box corner 5 cm off the robot's left side (footprint 0.51 × 0.43 m), level with its front
    # corner: driving straight passes it, turning left into it does not
    corner = _scan_of([(0.2, 0.215 + 0.05)])
    assert not touches(corner, 0.3, 0.0)
    assert touches(corner, 0.3, 1.0)
    assert touches(corner, 0.0, 1.0)  # the corner sweeps round on the spot too
    # straight ahead, 0.4 m off the front: 0.5 s at 0.3 m/s reaches it, at 0.1 m/s it does not
    ahead = _scan_of([(0.255 + 0.10, 0.0)])
    assert touches(ahead, 0.3, 0.0) and not touches(ahead, 0.1, 0.0)
    assert not touches(_scan_of([]), 1.0, 1.0)


def test_pure_pursuit_does_not_take_a_later_lap_for_progress():
    """Two laps round a 2 m square, the second 4 cm inside the first (as a survey's next lap
    passes near): just after the start the robot is nearer lap two, but it has come along lap one
    only."""
    side = np.linspace(0, 2, 41)[:-1]

    def square(inset):
        s = inset + side * (2 - 2 * inset) / 2
        far = 2 - inset
        return np.vstack([np.column_stack([s, np.full(40, inset)]), np.column_stack([np.full(40, far), s]),
                          np.column_stack([2 - s, np.full(40, far)]), np.column_stack([np.full(40, inset), 2 - s])])

    path = np.vstack([square(0.0), square(0.04), [[0.04, 0.04]]])
    controller = PurePursuit(path, ControllerConfig())
    controller.command(Pose2D(0.5, 0.03, 0.0))  # 1 cm from lap two, 3 cm from lap one
    assert controller.progress_index == 10
    assert 15.0 < controller.remaining_m < 15.7  # lap one less 0.5 m, and lap two (7.7 m)
    # round lap one: at its end the robot has come to lap two's start, and goes on along it
    for x, y in ((2.0, 0.5), (2.0, 1.5), (1.5, 2.0), (0.5, 2.0), (0.0, 1.5), (0.0, 0.5), (0.5, 0.04)):
        controller.command(Pose2D(x, y, 0.0))
    assert 168 <= controller.progress_index <= 172


def _points(points: list[tuple[float, float]]) -> LaserScan:
    """A scan whose beams point exactly at ``points`` (robot frame)."""
    xy = np.array(points, dtype=float)
    return LaserScan(0.0, np.arctan2(xy[:, 1], xy[:, 0]), np.hypot(xy[:, 0], xy[:, 1]), 0.1, 30.0)


def test_a_robot_within_the_margin_of_a_wall_may_drive_along_it_or_away_but_not_closer():
    # a wall 2 cm off the right side (the margin is 3 cm), from 1 m behind to 1 m ahead
    wall = _points([(x, -(0.215 + 0.02)) for x in np.linspace(-1.0, 1.0, 201)])
    assert not touches(wall, 0.3, 0.0) and not touches(wall, -0.1, 0.0)  # along it
    assert touches(wall, 0.3, 1.0)  # an arc away swings the rear into it
    assert touches(wall, 0.0, 1.0) and touches(wall, 0.0, -1.0)  # a corner swings into it either way
    assert touches(wall, 0.3, -0.5)  # turning into it
    assert not touches(wall, 0.0, 0.0)  # standing still closes on nothing
    # a block 2 cm behind the rear: straight on is free; backing or turning on the spot closes on it
    block = _points([(-(0.255 + 0.02), y) for y in np.linspace(-0.4, 0.4, 81)])
    assert not touches(block, 0.1, 0.0) and not touches(block, 0.5, 0.0)
    assert touches(block, -0.1, 0.0) and touches(block, 0.0, 1.0) and touches(block, 0.0, -1.0)
    # something 2 cm in front: backing away is free, on is not
    ahead = _points([(0.255 + 0.02, y) for y in np.linspace(-0.4, 0.4, 81)])
    assert not touches(ahead, -0.1, 0.0) and touches(ahead, 0.1, 0.0)
