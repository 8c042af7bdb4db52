"""the particle filter's whole update in one compiled call (``ParticleFilter(fused=True)``,
the default) against the step-by-step path it replaced (``fused=False``, numpy and smaller
kernels), kept as the reference: the same draws from the filter's generator in the same order and
the same arithmetic, so the same particles to the bit — while tracking, standing still, and lost
(random injection); and the motion noise against the model's own moments."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import build_occupancy_grid
from bimnav.localization import AmclConfig, ParticleFilter
from bimnav.sim import Simulator, demo_world


def _same(a: ParticleFilter, b: ParticleFilter) -> None:
    assert np.array_equal(a.particles, b.particles) and np.array_equal(a.weights, b.weights)
    assert (a.w_slow, a.w_fast, a.updates) == (b.w_slow, b.w_fast, b.updates)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_fused_update_gives_the_reference_paths_particles_to_the_bit(demo_building, seed):
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(2.0, 6.0, math.pi / 2)
    sim = Simulator(demo_world(demo_building, grid, walker=False), start, seed=seed)
    filters = [ParticleFilter(grid, seed=seed, fused=fused) for fused in (True, False)]
    for pf in filters:
        pf.initialize(start)
    injected = still = 0
    last_scan = -1.0
    for tick in range(600):
        # up CORRIDOR OUEST, a stop, a half turn on the spot, and back down; on the way, the scans of a
        # pose 1.2 m across the corridor, every one taken (the filter lost: random injection)
        v, w = (0.5, 0.0) if tick < 200 else (0.0, 0.0) if tick < 260 else (0.0, 0.8) if tick < 340 else (0.4, 0.0)
        sim.send_velocity(v, w)
        sim.advance(0.05)
        odometry, scan = sim.odometry(), sim.scan()
        for pf in filters:
            pf.predict(odometry.x_m, odometry.y_m, odometry.yaw_rad)
        if scan.time_s <= last_scan:
            continue
        last_scan = scan.time_s
        lost = 400 <= tick < 470
        if lost:  # what the lidar would see from 1.2 m across the corridor
            truth = sim.true_pose()
            scan = _scan_from(sim, Pose2D(truth.x_m + 1.2, truth.y_m, truth.yaw_rad))
        force = lost or 200 <= tick < 260  # standing still: updates with no motion at all
        updated = [pf.correct(scan, force=force) for pf in filters]
        assert updated[0] == updated[1]
        if updated[0]:
            injected += (1.0 - filters[0].fit) * len(filters[0].particles) >= 0.5
            still += 200 <= tick < 260
            _same(*filters)
    assert filters[0].updates > 60 and injected > 5 and still > 5  # every branch was taken


def _scan_from(sim: Simulator, pose: Pose2D) -> LaserScan:
    x, y = sim.world.local(pose.x_m, pose.y_m)
    angles = np.linspace(-math.pi, math.pi, sim.robot.lidar_beams, endpoint=False)
    ranges = sim._cast(x, y, pose.yaw_rad + angles, sim.robot.lidar_range_m[1], glass_visible=False)
    return LaserScan(sim.time_s, angles, ranges, *sim.robot.lidar_range_m)


def test_a_global_cloud_takes_the_reference_path_and_the_fused_one_once_gathered(demo_building):
    """While a uniform cloud over the building has not gathered (more particles than max_particles,
    KLD's ceiling raised), the update goes step by step; the two filters agree throughout."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(2.0, 6.0, math.pi / 2)
    sim = Simulator(demo_world(demo_building, grid, walker=False), start, seed=3)
    filters = [ParticleFilter(grid, seed=3, fused=fused) for fused in (True, False)]
    for pf in filters:
        pf.initialize_global()
    sim.send_velocity(0.5, 0.0)
    for _ in range(300):
        sim.advance(0.1)
        odometry = sim.odometry()
        for pf in filters:
            pf.predict(odometry.x_m, odometry.y_m, odometry.yaw_rad)
            pf.correct(sim.scan())
        _same(*filters)
    assert filters[0].gathered and filters[0].updates > 5


def test_the_fused_motion_noise_has_the_models_moments(demo_building):
    """A point cloud moved 0.5 m straight ahead by one update whose scan says nothing (every beam at
    maximum range: weights unchanged, resampling keeps the cloud's distribution): the spread along and
    across the motion, and in heading, is Thrun's odometry model's at Nav2's alphas."""
    grid = build_occupancy_grid(demo_building)
    config = AmclConfig(min_particles=2000, max_particles=2000)
    pf = ParticleFilter(grid, config=config, seed=4)
    pf.initialize(Pose2D(6.0, 22.5, 0.0), std_xy_m=0.0, std_yaw_rad=0.0)
    pf.predict(6.0, 22.5, 0.0)
    pf.predict(6.5, 22.5, 0.0)
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    assert pf.correct(LaserScan(0.0, angles, np.full(360, np.inf), 0.1, 30.0), force=True)
    c, d = config, 0.5
    s_rot = math.sqrt(c.alpha2) * d  # rot1 and rot2: sqrt(alpha1·0 + alpha2·d²)
    s_trans = math.sqrt(c.alpha3) * d
    p = pf.particles
    along, across = p[:, 0] - 6.0, p[:, 1] - 22.5
    assert len(p) == 2000
    assert np.mean(along) == pytest.approx(d * math.exp(-s_rot ** 2 / 2), abs=0.02)  # E[t cos r1]
    # t cos r1 and t sin r1, t ~ N(d, s_trans²) and r1 ~ N(0, s_rot²) independent
    t2 = d ** 2 + s_trans ** 2
    var_along = t2 * (1 + math.exp(-2 * s_rot ** 2)) / 2 - d ** 2 * math.exp(-s_rot ** 2)
    assert np.std(along) == pytest.approx(math.sqrt(var_along), rel=0.1)
    assert np.std(across) == pytest.approx(math.sqrt(t2 * (1 - math.exp(-2 * s_rot ** 2)) / 2), rel=0.1)
    assert np.std(p[:, 2]) == pytest.approx(math.sqrt(2) * s_rot, rel=0.1)  # r1 + r2
