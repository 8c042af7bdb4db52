"""The particle filter, the EKF and the bridge in the digital twin (the issue's full acceptance is
not met yet: see the localization issue's note)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose, ParticleFilter, PoseEkf
from bimnav.navigation import MissionRuntime
from bimnav.semantic import RoomPlanner, build_semantic_map
from bimnav.sim import Simulator, build_world, demo_world


def test_the_particle_filter_tracks_a_drive_along_a_concrete_corridor(demo_building):
    grid = build_occupancy_grid(demo_building)
    sim = Simulator(build_world(demo_building, grid), Pose2D(6.0, 22.5, 0.0), seed=2)
    pf = ParticleFilter(grid, seed=2)
    pf.initialize(Pose2D(6.3, 22.3, 0.05))  # a start 35 cm and 3° off
    sim.send_velocity(0.6, 0.0)
    last = -1.0
    for _ in range(500):
        sim.advance(0.05)
        odom = sim.odometry()
        pf.predict(odom.x_m, odom.y_m, odom.yaw_rad)
        scan = sim.scan()
        if scan.time_s > last:
            last = scan.time_s
            pf.correct(scan)
    estimate, covariance = pf.estimate()
    truth = sim.true_pose()
    assert sim.distance_m > 10 and pf.updates > 20
    assert math.hypot(estimate.x_m - truth.x_m, estimate.y_m - truth.y_m) < 0.2
    assert abs(estimate.yaw_rad - truth.yaw_rad) < 0.05
    assert 500 <= len(pf.particles) <= 2000  # KLD sampling stays within AMCL's bounds
    assert np.all(np.linalg.eigvalsh(covariance[:2, :2]) > 0)


def test_the_ekf_fuses_a_pose_and_reports_its_mahalanobis_distance():
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0), std_xy_m=0.5)
    d2 = ekf.update_pose(Pose2D(0.3, 0.0, 0.0), np.diag([0.01, 0.01, 0.001]))
    assert d2 == pytest.approx(0.3 ** 2 / (0.25 + 0.01), rel=1e-6)
    assert 0.25 < ekf.pose().x_m < 0.3  # pulled most of the way to the precise measurement
    far = ekf.innovation(Pose2D(5.0, 0.0, 0.0), np.diag([0.01, 0.01, 0.001]))[2]
    assert far > 11.34  # what the bridge rejects as a pose jump


@pytest.mark.parametrize("mode", ["naive", "bridge"])
def test_a_mission_on_the_estimated_pose(demo_building, mode):
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(2.0, 12.0, 0.0)
    sim = Simulator(demo_world(demo_building, grid), start, seed=1)
    pose = LocalizedPose(grid, start, mode=mode, seed=1)
    runtime = MissionRuntime(demo_building, grid, sim, pose, planner=RoomPlanner(build_semantic_map(demo_building)),
                             truth=sim.true_pose)
    pose.path_ahead = lambda: runtime.path.points if runtime.path is not None else None
    runtime.move("CORRIDOR EST")
    errors = []
    report = runtime.run(max_time_s=300, on_tick=lambda rt: errors.append(
        math.dist(sim.true_pose().xy, pose.pose().xy)))
    assert report.outcome == "SUCCEEDED" and report.collisions == 0
    assert max(errors) < 0.5


def test_the_bridge_goes_to_dead_reckoning_in_the_glass_corridor(demo_building):
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(6.0, 1.5, 0.0)  # CORRIDOR SUD, along the curtain wall
    sim = Simulator(build_world(demo_building, grid), start, seed=0)
    pose = LocalizedPose(grid, start, mode="bridge")
    sim.send_velocity(0.5, 0.0)
    for _ in range(40):
        sim.advance(0.05)
        pose.update(sim)
    assert pose.dead_reckoning


def test_the_glass_experiment_scores_every_mode(demo_building):
    """Two seeds of the Fig. 10 experiment: it runs every mode and scores it against the truth.

    (What it measures today, over 10 seeds, is in the localization issue's note: the bridge
    roughly halves the filter's error along the glass, but not in every seed.)"""
    from bimnav.app.experiments.glass import MODES, run_glass_experiment

    summary = run_glass_experiment(demo_building, seeds=2)["summary"]
    assert set(summary) == set(MODES)
    for mode in MODES:
        s = summary[mode]
        assert s["missions_succeeded"] == 2 and s["jumps_over_0_5m"] == 0
        assert 0 < s["rmse_elsewhere_m"] < 0.3 and s["rmse_glass_m"] > 0
    assert summary["bridge"]["rmse_glass_m"] < summary["pf"]["rmse_glass_m"]


def test_twenty_missions_steered_by_the_bridge_all_succeed(demo_building):
    from bimnav.app.simulate import SimulationRequest, simulate

    reports = [simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR EST", seed=seed,
                                                         localization="bridge"))[0] for seed in range(20)]
    assert [r.outcome for r in reports] == ["SUCCEEDED"] * 20
    assert sum(r.collisions for r in reports) == 0
