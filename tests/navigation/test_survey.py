"""The active UWB survey: hear a beacon, loop round its rough position, locate it — on the robot's
own pose estimate, as a real robot would."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose
from bimnav.navigation import BeaconSurvey, MissionRuntime, SiteStore, rough_position
from bimnav.semantic import RoomPlanner, build_semantic_map
from bimnav.sim import Simulator, demo_world


@pytest.mark.parametrize("beacon_id", ["A1", "A2", "A3", "A4"])  # by walls and boxes, in corners
def test_a_beacon_heard_is_surveyed_and_located(demo_building, beacon_id):
    grid = build_occupancy_grid(demo_building)
    world = demo_world(demo_building, grid, walker=False)
    beacon = next(b for b in world.beacons if b.id == beacon_id)
    sim = Simulator(world, Pose2D(15.0, 1.5, 0.0), seed=4)  # in CORRIDOR SUD, heading for the test room
    site = SiteStore()
    poses = LocalizedPose(grid, sim.true_pose(), mode="bridge", seed=4)
    runtime = MissionRuntime(demo_building, grid, sim, poses,
                             planner=RoomPlanner(build_semantic_map(demo_building)), site=site, truth=sim.true_pose)
    poses.path_ahead = lambda: runtime.path.points if runtime.path is not None else None
    survey = BeaconSurvey(runtime, beacon.id, anchor_z=beacon.position_m[2], bias_m=sim.sensors.uwb_bias_m)
    runtime.move("SALLE D'ESSAI")  # on the way the beacon is heard, and the survey takes over
    for _ in range(20 * 400):
        runtime.tick()
        survey.step()
        if survey.phase in ("done", "failed"):
            break
        sim.advance(runtime.dt_s)
    assert survey.phase == "done", survey.reason
    assert math.dist(survey.centre, beacon.position_m[:2]) < 1.5  # the rough position was rough, but near
    error = math.hypot(survey.result.x_m - beacon.position_m[0], survey.result.y_m - beacon.position_m[1])
    # 0.02–0.10 m on the robot's estimate over the seeds tried (0.003–0.03 m on the true poses):
    # the ranges heard on the way in, through walls, are left out, and the pattern is long enough
    # for two or more windows
    assert error < 0.15 and survey.result.detections >= 1
    assert sim.collisions == 0  # past the boxes the BIM does not know, turning included
    (asset,) = site.assets()
    assert asset["id"] == beacon_id and asset["space"] == demo_building.space("SALLE D'ESSAI").id


def test_ranges_heard_along_a_straight_stretch_leave_the_rough_position_open():
    """Along a line, a whole arc of points fits the ranges: the survey must listen on, not guess."""
    beacon = np.array([3.0, 2.0])
    candidates = np.stack(np.meshgrid(np.arange(-6, 6.01, 0.25), np.arange(-6, 6.01, 0.25)), -1).reshape(-1, 2)
    line = np.column_stack([np.linspace(-1, 1, 30), np.zeros(30), np.full(30, 0.78)])
    ranges = np.linalg.norm(line[:, :2] - beacon, axis=1)
    _, spread = rough_position(line, ranges, anchor_z=0.78, candidates=candidates)
    assert spread > 3.0  # the mirror image across the line fits as well
    turned = np.vstack([line, np.column_stack([np.ones(30), np.linspace(0, 2, 30), np.full(30, 0.78)])])
    ranges = np.linalg.norm(turned[:, :2] - beacon, axis=1)
    best, spread = rough_position(turned, ranges, anchor_z=0.78, candidates=candidates)
    assert spread < 2.0 and math.dist(best, beacon) < 0.3  # after a turn it is pinned
