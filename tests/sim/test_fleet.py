"""Robots in each other's world: one's lidar sees the other's body where it stands, and one driven
into the other stops at it, a robot-robot collision counted once, not a collision with the building."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.navigation import Site
from bimnav.sim import Simulator
from bimnav.sim.fleet import RobotBodies
from bimnav.sim.world import build_world
from small_buildings import two_rooms


def _pair(a: Pose2D, b: Pose2D):
    site = Site(two_rooms())
    grid = site.grid("L0")
    first, second = (Simulator(build_world(site.building, grid), pose, seed=i) for i, pose in enumerate((a, b)))
    return first, second, RobotBodies([first, second])


def _range_ahead(sim: Simulator) -> float:
    scan = sim.scan()
    assert scan is not None
    return float(scan.ranges_m[np.argmin(np.abs(np.remainder(scan.angles_rad + math.pi, math.tau) - math.pi))])


def test_a_robots_lidar_sees_the_other_robots_near_side_and_what_is_behind_once_it_is_gone():
    first, second, bodies = _pair(Pose2D(1.0, 2.0, 0.0), Pose2D(2.5, 2.0, math.pi / 2))
    first.advance(0.2)
    # the other stands side on: its near side is half its width (0.215 m) short of its centre, 1.5 m off
    assert abs(_range_ahead(first) - (1.5 - second.robot.width_m / 2)) < 0.06
    assert (first.world.cells == first.world.static).all()  # painted only while the beams are cast
    bodies.simulators.pop()  # the other gone: the beam goes on through the door (y = 2 ± 0.45 m) to
    first.advance(0.2)       # the east room's far wall, its face at x = 7.9 m
    assert abs(_range_ahead(first) - 6.9) < 0.06


def test_a_robot_driven_into_another_stops_at_it_and_the_contact_counts_once():
    first, second, bodies = _pair(Pose2D(1.0, 2.0, 0.0), Pose2D(2.0, 2.0, 0.0))
    for _ in range(60):  # 3 s at 0.5 m/s: it would drive 1.5 m, through the other
        first.send_velocity(0.5, 0.0)
        first.advance(0.05)
    gap = second.true_pose().x_m - first.true_pose().x_m
    assert first.robot.length_m - 0.05 < gap < first.robot.length_m + 0.06  # nose to tail, not through
    assert bodies.collisions == 1 and first.collisions == 0 and second.collisions == 0
    first.send_velocity(-0.5, 0.0)  # backs off 0.5 m and comes again: a second contact
    for _ in range(20):
        first.advance(0.05)
    first.send_velocity(0.5, 0.0)
    for _ in range(40):
        first.advance(0.05)
    assert bodies.collisions == 2
