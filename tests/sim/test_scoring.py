"""Scoring against the truth: rooms entered, construction zones crossed, the true trail."""

from __future__ import annotations

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.navigation import Site
from bimnav.sim import Simulator, TrialScore, build_world
from small_buildings import two_rooms


def test_driving_through_the_door_into_a_flagged_room_counts_one_crossing():
    site = Site(two_rooms())
    grid = site.grid()
    sim = Simulator(build_world(site.building, grid), Pose2D(2.0, 2.0, 0.0), seed=0)
    score = TrialScore(sim, RoomIndex(grid.frame, site.building.spaces), lambda: site.conditions.hazards)
    site.set_hazard("East")
    sim.send_velocity(0.5, 0.0)
    while sim.true_pose().x_m < 6.0:
        sim.advance(0.05)
    sim.send_velocity(-0.5, 0.0)  # and back into West: a second entry into West, none into East
    while sim.true_pose().x_m > 3.0:
        sim.advance(0.05)
    assert score.rooms_visited == ["West", "East", "West"] and score.hazard_crossings == 1
    trail = score.trail()
    steps = np.linalg.norm(np.diff(trail, axis=0), axis=1)
    assert trail[0].tolist() == [2.0, 2.0] and steps.min() > 0.05 and steps.max() < 0.1
    assert abs(score.distance_m - steps.sum()) < 0.1 and score.distance_m > 7.0 and score.collisions == 0
