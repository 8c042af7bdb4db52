"""The particle filter (AMCL) on the demo building's grid: it converges from a start that is off, tracks a
drive, finds the robot from a uniform cloud, scores scans by how they fit the map, and keeps what it
need not make again (its likelihood field, its estimate) equal to what making it afresh gives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from drives import START, drive_on_truth

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose, ParticleFilter
from bimnav.sim import Simulator, build_world, demo_world


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


@pytest.mark.parametrize("seed", range(5))
def test_a_cloud_started_off_converges_on_the_robot(grid, demo_building, seed):
    """Started 0.4 m and 6° off in SALLE D'ESSAI, driving a small circle: within 30 s the estimate is on
    the truth (within 5 cm and 2°; odometry alone stays some 0.4 m off), its cloud drawn in."""
    rng = np.random.default_rng(seed)
    truth = Pose2D(9.0, 4.5, 0.0)
    sim = Simulator(demo_world(demo_building, grid, walker=False), truth, seed=seed)
    pf = ParticleFilter(grid, seed=seed)
    angle = rng.uniform(0, 2 * math.pi)
    pf.initialize(Pose2D(truth.x_m + 0.4 * math.cos(angle), truth.y_m + 0.4 * math.sin(angle), 0.1), std_xy_m=0.3)
    first = math.dist(pf.estimate()[0].xy, truth.xy)
    for _ in range(300):
        sim.send_velocity(0.2, 0.4)
        sim.advance(0.1)
        odom = sim.odometry()
        pf.predict(odom.x_m, odom.y_m, odom.yaw_rad)
        if sim.scan() is not None:
            pf.correct(sim.scan())
    estimate, covariance = pf.estimate()
    now = sim.true_pose()
    error = math.dist(estimate.xy, now.xy)
    assert first > 0.25 and error < 0.05, (first, error)
    assert abs(math.remainder(estimate.yaw_rad - now.yaw_rad, math.tau)) < math.radians(2)
    assert math.sqrt(np.linalg.eigvalsh(covariance[:2, :2])[-1]) < 0.25  # from 0.35 at the start
    assert sim.collisions == 0 and pf.updates > 10


def test_the_particle_filter_tracks_a_drive_along_a_concrete_corridor(demo_building):
    """AMCL holds the robot across the corridor and in heading. Along it, where the walls say
    little, its cloud (headings spread by Nav2's default alphas) steps short and falls behind;
    the EKF, which reads that lag as the filter's offset, does not."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(6.0, 22.5, 0.0)
    sim = Simulator(build_world(demo_building, grid), start, seed=2)
    pose = LocalizedPose(grid, start, mode="bridge", seed=2)
    pf = pose.pf
    pf.initialize(Pose2D(6.3, 22.3, 0.05))  # a start 35 cm and 3° off
    sim.send_velocity(0.6, 0.0)
    for _ in range(500):
        sim.advance(0.05)
        pose.update(sim)
    estimate, covariance = pf.estimate()
    truth = sim.true_pose()
    assert sim.distance_m > 10 and pf.updates > 20
    assert abs(estimate.y_m - truth.y_m) < 0.1 and abs(estimate.yaw_rad - truth.yaw_rad) < 0.05
    assert -0.4 < estimate.x_m - truth.x_m < 0.0  # behind, not lost
    # (the bridge ends 0.03-0.24 m off over seeds 0-13, here 0.11: a lag of the filter's that the EKF
    # has not yet learnt as its offset, as on half the seeds before the field was packed — 0.07 then)
    assert math.dist(pose.pose().xy, truth.xy) < 0.15
    assert 500 <= len(pf.particles) <= 2000  # KLD sampling stays within AMCL's bounds
    assert np.all(np.linalg.eigvalsh(covariance[:2, :2]) > 0)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_global_initialization_from_a_uniform_cloud_finds_the_robot(demo_building, seed):
    grid = build_occupancy_grid(demo_building)
    pose = LocalizedPose(grid, START, mode="pf", seed=seed)
    pose.pf.initialize_global()
    assert len(pose.pf.particles) > 10 * pose.pf.config.max_particles
    assert np.std(pose.pf.particles[:, 0]) > 5 and not pose.pf.gathered  # spread over the building
    errors = []
    sim = drive_on_truth(demo_building, seed, pose, lambda sim, rt: errors.append(
        math.dist(sim.true_pose().xy, pose.pf.estimate()[0].xy)) if pose.pf.gathered else None)
    assert errors and max(errors[-100:]) < 0.3  # found, and kept, by the end of the mission
    assert len(pose.pf.particles) <= pose.pf.config.max_particles  # back within AMCL's bounds
    assert sim.distance_m > 20


def test_backing_up_is_not_a_half_turn_to_the_motion_model(demo_building):
    # rot1 of a straight reverse is π by the formula; AMCL measures a turn's noise from straight
    # back as well as from straight ahead, so 0.2 m backwards spreads the headings as little as 0.2 m
    # forwards does (not by sqrt(alpha1)·π ≈ 1.4 rad)
    grid = build_occupancy_grid(demo_building)
    spreads = {}
    for direction in (1.0, -1.0):
        pf = ParticleFilter(grid, seed=0)
        pf.initialize(Pose2D(6.0, 22.5, 0.0), std_xy_m=0.0, std_yaw_rad=0.0)
        pf.predict(6.0, 22.5, 0.0)
        pf.predict(6.0 + 0.2 * direction, 22.5, 0.0)
        pf.move()
        spreads[direction] = (float(np.std(pf.particles[:, 2])), float(np.mean(pf.particles[:, 0])))
    assert spreads[-1.0][0] == pytest.approx(spreads[1.0][0], rel=0.1) and spreads[-1.0][0] < 0.15
    assert spreads[1.0][1] == pytest.approx(6.2, abs=0.01) and spreads[-1.0][1] == pytest.approx(5.8, abs=0.01)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_scan_fits_the_map_from_where_the_robot_is_and_not_from_a_metre_away(demo_building, seed):
    """scan_match: the share of a real (simulated) scan's returns that end on a surface of the map.
    From the true pose nearly all do; from a pose a metre off, or turned by 60°, far fewer."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(6.0, 22.5, 0.3)
    sim = Simulator(build_world(demo_building, grid), start, seed=seed)
    sim.advance(0.2)
    scan = sim.scan()
    pf = ParticleFilter(grid, seed=seed)
    assert pf.scan_match(start, scan) > 0.9
    assert pf.scan_match(Pose2D(7.0, 23.2, 0.3), scan) < 0.5
    assert pf.scan_match(Pose2D(6.0, 22.5, 0.3 + math.radians(60)), scan) < 0.5


def test_the_filter_s_field_is_the_same_made_once_or_afresh(demo_building):
    from bimnav.grid.cache import CACHE

    grid = build_occupancy_grid(demo_building)
    shared = ParticleFilter(grid)
    CACHE.clear()
    fresh = ParticleFilter(grid)
    assert np.array_equal(shared.field, fresh.field) and np.array_equal(shared.distance, fresh.distance)
    other = grid.copy()
    other.occupied[grid.frame.to_cell(20.0, 10.0)] = True  # another map: another field
    assert not np.array_equal(ParticleFilter(other).distance, shared.distance)


def test_the_estimate_kept_between_updates_is_the_one_made_afresh(demo_building):
    """The cluster's estimate is kept until the particles move or are weighed: over a drive, asked for
    at every step, it is the one computed from the particles as they are (and it moves with them)."""
    grid = build_occupancy_grid(demo_building)
    sim = Simulator(demo_world(demo_building, grid, walker=False), Pose2D(9.0, 4.0, 0.0), seed=4)
    pf = ParticleFilter(grid, seed=4)
    pf.initialize(Pose2D(9.0, 4.0, 0.0))
    seen = set()
    for step in range(300):
        sim.send_velocity(0.1, 0.5)  # a small circle in SALLE D'ESSAI
        sim.advance(0.1)
        odom = sim.odometry()
        pf.predict(odom.x_m, odom.y_m, odom.yaw_rad)
        if sim.scan() is not None:
            pf.correct(sim.scan())  # at AMCL's update distance
        kept = pf.estimate()
        pf._cluster_estimate = None
        afresh = pf.estimate()
        assert kept[0] == afresh[0] and np.array_equal(kept[1], afresh[1]), step
        seen.add(round(kept[0].x_m, 6))
    assert sim.collisions == 0 and pf.updates > 20 and len(seen) > 20
