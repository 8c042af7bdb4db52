"""Coverage in the twin: the floor a scan marks seen is what its beams cross within the survey range, and
no farther (the plane distance from the pose is the oracle); without a range, the lidar's own."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.navigation import Site
from bimnav.navigation.coverage import Coverage
from bimnav.sim import Simulator
from bimnav.sim.scenario import demo_world
from bimnav.survey.viewpoints import SURVEY_RANGE_M
from conftest import scans_standing_at


def test_a_scan_marks_the_floor_its_beams_cross_within_the_range_only(demo_building):
    site = Site(demo_building)
    grid = site.grid()
    rooms = RoomIndex(grid.frame, [s for s in demo_building.spaces if s.storey == grid.storey])
    sim = Simulator(demo_world(demo_building, grid), Pose2D(20.0, 2.2, 0.0), seed=0)  # CORRIDOR SUD, 40 m long
    pose, scan = next(scans_standing_at(sim, [(20.0, 2.2, 0.0)], dwell_s=0.2))
    near, far = (Coverage(grid, rooms, site, scanned_share=0.3, range_m=r) for r in (SURVEY_RANGE_M, math.inf))
    for coverage in (near, far):
        coverage.observe(pose, scan, scan.time_s)
    distance = {}
    for name, coverage in (("near", near), ("far", far)):
        rows, cols = np.nonzero(coverage.seen)
        xs = grid.frame.origin_x_m + (cols + 0.5) * grid.frame.resolution_m
        ys = grid.frame.origin_y_m + (rows + 0.5) * grid.frame.resolution_m
        distance[name] = np.hypot(xs - pose.x_m, ys - pose.y_m)
    assert distance["near"].max() <= SURVEY_RANGE_M + grid.frame.resolution_m
    assert not (near.seen & ~far.seen).any()  # the same beams, cut short
    assert distance["far"].max() > 2 * SURVEY_RANGE_M  # along the corridor, the lidar sees much farther
    # the corridor's floor within 5 m of the pose, along its axis: all of it seen
    assert np.count_nonzero(distance["near"] <= 5.0) >= 0.9 * np.count_nonzero(distance["far"] <= 5.0)
