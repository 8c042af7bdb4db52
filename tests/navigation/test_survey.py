"""The active UWB survey: hear a beacon, loop round its rough position, locate it."""

from __future__ import annotations

import math

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.navigation import BeaconSurvey, GroundTruthPose, MissionRuntime, SiteStore
from bimnav.semantic import RoomPlanner, build_semantic_map
from bimnav.sim import Simulator, demo_world


def test_a_beacon_heard_is_surveyed_and_located(demo_building):
    grid = build_occupancy_grid(demo_building)
    world = demo_world(demo_building, grid, walker=False)
    beacon = next(b for b in world.beacons if b.id == "A2")
    sim = Simulator(world, Pose2D(15.0, 1.5, 0.0), seed=3)  # in CORRIDOR SUD, heading for the test room
    site = SiteStore()
    runtime = MissionRuntime(demo_building, grid, sim, GroundTruthPose(sim),
                             planner=RoomPlanner(build_semantic_map(demo_building)), site=site, truth=sim.true_pose)
    survey = BeaconSurvey(runtime, beacon.id, anchor_z=beacon.position_m[2], bias_m=sim.sensors.uwb_bias_m)
    runtime.move("SALLE D'ESSAI")  # on the way the beacon is heard, and the survey takes over
    for _ in range(20 * 400):
        survey.step()
        runtime.tick()
        if survey.phase in ("done", "failed"):
            break
        sim.advance(runtime.dt_s)
    assert survey.phase == "done", survey.reason
    assert math.dist(survey.centre, beacon.position_m[:2]) < 1.5  # the rough position was rough, but near
    error = math.hypot(survey.result.x_m - beacon.position_m[0], survey.result.y_m - beacon.position_m[1])
    assert error < 0.3  # what the survey achieves today (the lapped test room does better: test_experiment_uwb)
    assert sim.collisions == 0
    (asset,) = site.assets()
    assert asset["id"] == "A2" and asset["space"] == demo_building.space("SALLE D'ESSAI").id
