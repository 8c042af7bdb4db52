"""The simulated sensors behave as their models say, measured over many draws."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.sim import Simulator, build_world, demo_world


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


def _scans(sim, n):
    out = []
    while len(out) < n:
        sim.advance(0.1)
        scan = sim.scan()
        if scan is not None and (not out or scan.time_s > out[-1].time_s):
            out.append(scan)
    return out


def test_glass_returns_head_on_and_is_often_seen_through_at_an_angle(demo_building, grid):
    # CORRIDOR SUD, 1.5 m north of the curtain wall (y = 0); concrete north wall at y = 2.93
    sim = Simulator(build_world(demo_building, grid), Pose2D(15.0, 1.5, 0.0), seed=3)
    scans = _scans(sim, 40)
    angles = scans[0].angles_rad
    ranges = np.array([s.ranges_m for s in scans])
    head_on = np.abs(angles + math.pi / 2) < math.radians(5)
    oblique = (np.abs(angles + math.pi / 2) > math.radians(35)) & (np.abs(angles + math.pi / 2) < math.radians(55))
    north = np.abs(angles - math.pi / 2) < math.radians(30)
    glass_hit = lambda r, a: np.isfinite(r) & (np.abs(r * np.sin(a) + 1.5) < 0.1)  # noqa: E731
    head_on_hits = glass_hit(ranges[:, head_on], angles[head_on]).mean()
    oblique_hits = glass_hit(ranges[:, oblique], angles[oblique]).mean()
    assert head_on_hits > 0.8  # specular return
    assert oblique_hits < 0.4  # mostly transmitted, sometimes spurious
    assert np.isfinite(ranges[:, north]).all()  # the concrete wall always returns
    assert np.abs(ranges[:, north] * np.sin(angles[north]) - 1.35).max() < 0.1


def test_uwb_ranges_carry_the_device_bias_and_extra_bias_through_walls(demo_building, grid):
    world = demo_world(demo_building, grid, walker=False)
    sim = Simulator(world, Pose2D(9.0, 6.5, 0.0), seed=5)  # in SALLE D'ESSAI with the beacons
    ranges = []
    for _ in range(600):
        sim.advance(0.1)
        ranges += sim.uwb_ranges()
    spec = sim.sensors
    beacons = {b.id: b.position_m for b in world.beacons}
    tag = (9.0, 6.5, sim.robot.uwb_tag_height_m)
    errors = {}
    for r in ranges:
        errors.setdefault(r.beacon_id, []).append(r.range_m - math.dist(tag, beacons[r.beacon_id]))
    expected_count = 600 * len(beacons)
    assert abs(len(ranges) / expected_count - (1 - spec.uwb_dropout_p)) < 0.02
    los = [e for bid, es in errors.items() for e in es if bid in ("A2", "A3", "A4")]
    assert np.median(los) == pytest.approx(spec.uwb_bias_m, abs=0.02)
    # A1 (5, 4, 0.5 m) is behind the 1.65 m box from here: NLOS, its ranges run longer
    assert np.median(errors["A1"]) > spec.uwb_bias_m + 0.1


def test_odometry_drifts_from_the_truth(demo_building, grid):
    sim = Simulator(build_world(demo_building, grid), Pose2D(6.0, 22.5, 0.0), seed=9)
    sim.send_velocity(0.8, 0.0)
    for _ in range(400):
        sim.advance(0.05)
    truth, odom = sim.true_pose(), sim.odometry()
    gap = math.dist(truth.xy, (odom.x_m, odom.y_m))
    assert 0.005 < gap < 0.05 * sim.distance_m
    rates = [sim.imu().yaw_rate_radps for _ in range(500)]
    assert np.mean(rates) == pytest.approx(sim.sensors.imu_bias_radps, abs=0.001)  # driving straight: the bias
