"""What the obstacle memory takes for an obstacle the BIM lacks: the simulated lidar's returns in two
small rooms, from the true pose and from an estimate off by what it is uncertain of, with and without a
box on the floor."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Point, box

from bimnav.building.scenario import Box
from bimnav.geometry import Pose2D
from bimnav.navigation import Site
from bimnav.navigation.obstacles import ObstacleMemory
from bimnav.sim import Simulator
from bimnav.sim.world import build_world
from small_buildings import two_rooms

POSES = [Pose2D(0.7, 0.7, 0.3), Pose2D(2.0, 2.0, 1.0), Pose2D(3.5, 3.0, -2.5), Pose2D(6.0, 1.0, 3.0)]


def test_the_bims_walls_seen_from_the_truth_or_through_the_estimates_error_are_no_obstacle():
    site = Site(two_rooms())
    grid = site.grid("L0")
    memory = ObstacleMemory(grid, margin_m=0.15, radius_m=0.215)
    for seed, pose in enumerate(POSES):
        scan = Simulator(build_world(site.building, grid), pose, seed=seed).scan()
        assert scan is not None
        assert len(memory.unexplained(pose, scan, within_m=3.0)) == 0
        # the estimate 8 cm and 2° off, and saying it is uncertain by 4 cm and 1° (standard deviations)
        off = Pose2D(pose.x_m + 0.08 * math.cos(seed), pose.y_m + 0.08 * math.sin(seed), pose.yaw_rad + math.radians(2))
        assert len(memory.unexplained(off, scan, within_m=3.0, position_std_m=0.04,
                                      yaw_std_rad=math.radians(1))) == 0
        # the same estimate taken as certain puts walls where the BIM has none
        assert len(memory.unexplained(off, scan, within_m=3.0)) > 0
        memory.remember(pose, scan, within_m=3.0)
    assert not memory.cells.any()


def test_a_box_the_bim_lacks_is_an_obstacle_on_every_side_the_lidar_sees():
    site = Site(two_rooms())
    grid = site.grid("L0")
    crate = Box("crate", (2.0, 3.0), (0.6, 0.6), 1.0)  # 0.6 m square, 0.6 m from the north wall's face
    footprint = box(1.7, 2.7, 2.3, 3.3)
    memory = ObstacleMemory(grid, margin_m=0.15, radius_m=0.215)
    for seed, pose in enumerate([Pose2D(2.0, 1.2, 0.0), Pose2D(0.8, 3.0, 0.0), Pose2D(3.2, 2.2, 2.0)]):
        scan = Simulator(build_world(site.building, grid, boxes=(crate,)), pose, seed=seed).scan()
        cells = memory.unexplained(pose, scan, within_m=3.0, position_std_m=0.015, yaw_std_rad=math.radians(0.5))
        points = grid.frame.to_world(cells)
        near_box = [footprint.distance(Point(x, y)) <= 0.11 for x, y in points]
        assert len(points) >= 5 and all(near_box)  # the box's near side (a cell's width), and nothing else
        memory.remember(pose, scan, within_m=3.0)
    assert memory.cells[grid.frame.to_cell(2.0, 2.65)] and memory.cells[grid.frame.to_cell(1.65, 3.0)]
    assert not memory.cells[grid.frame.to_cell(2.0, 1.2)]


def test_a_box_against_a_wall_is_still_an_obstacle_at_the_most_uncertainty_allowed_for():
    from bimnav.navigation.config import MissionConfig

    site = Site(two_rooms())
    grid = site.grid("L0")
    crate = Box("crate", (0.35, 2.0), (0.5, 0.6), 1.0)  # 0.5 m deep, flush against the west wall's face
    position_std_m, yaw_std_rad = MissionConfig().pose_std
    memory = ObstacleMemory(grid, margin_m=0.15, radius_m=0.215)
    for seed, pose in enumerate([Pose2D(2.5, 2.0, 3.1), Pose2D(2.0, 0.8, 2.5), Pose2D(3.0, 3.2, -2.8)]):
        scan = Simulator(build_world(site.building, grid, boxes=(crate,)), pose, seed=seed).scan()
        points = grid.frame.to_world(memory.unexplained(pose, scan, within_m=3.0, position_std_m=position_std_m,
                                                        yaw_std_rad=yaw_std_rad))
        assert len(points) >= 5 and all(box(0.1, 1.7, 0.6, 2.3).distance(Point(x, y)) <= 0.11 for x, y in points)


def test_another_robot_of_the_fleet_is_not_remembered_but_a_plan_made_now_keeps_clear_of_it():
    from bimnav.sim.fleet import RobotBodies

    site = Site(two_rooms())
    grid = site.grid("L0")
    me, other = Pose2D(1.0, 2.0, 0.0), Pose2D(2.2, 2.0, 0.0)
    sims = [Simulator(build_world(site.building, grid), pose, seed=i) for i, pose in enumerate((me, other))]
    RobotBodies(sims)
    sims[0].advance(0.2)
    scan = sims[0].scan()
    memory = ObstacleMemory(grid, margin_m=0.15, radius_m=0.215)
    assert len(memory.unexplained(me, scan, within_m=3.0)) > 0  # the lidar sees the other robot
    memory.agents, memory.agent_radius_m = (lambda: [(other.x_m, other.y_m)]), 0.4
    memory.remember(me, scan, within_m=3.0)
    assert not memory.cells.any()  # ... which will move: not remembered
    planning = memory.planning(keepout=False)
    assert not np.isfinite(planning.costs[grid.frame.to_cell(other.x_m, other.y_m)])  # but kept clear of now
    memory.agents = tuple
    assert np.isfinite(memory.planning(keepout=False).costs[grid.frame.to_cell(other.x_m, other.y_m)])
