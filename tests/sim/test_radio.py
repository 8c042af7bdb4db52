"""The UWB radio model (bimnav.sim.radio), the one the simulator and the radio sweep both hear with:
its draws in the order each caller has always made them, its ranges against hand-made draws and
against their expected distribution, and its lines of sight against the kernel checked one at a time."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.sim import Simulator, _raycast, demo_world
from bimnav.sim.radio import measured_range, radio_paths, uwb_reading, uwb_readings
from bimnav.sim.simulator import SensorSpec

SPEC = SensorSpec()


@pytest.fixture(scope="module")
def world(demo_building):
    return demo_world(demo_building, build_occupancy_grid(demo_building), walker=False)


def _reading_by_hand(true_range: float, blocked: bool, rng: np.random.Generator) -> float | None:
    """One reading drawn as the simulator always drew it: dropout, noise, NLOS bias, outlier."""
    if rng.random() < SPEC.uwb_dropout_p:
        return None
    measured = true_range + SPEC.uwb_bias_m + rng.normal(0.0, SPEC.uwb_noise_m)
    if blocked:
        measured += rng.uniform(0.1, 0.6)
    if rng.random() < SPEC.uwb_outlier_p:
        measured += rng.uniform(0.5, 3.0)
    return measured


@pytest.mark.parametrize("seed", [0, 1, 7, 42])
def test_one_reading_draws_one_value_at_a_time_in_the_simulator_s_order(seed):
    ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
    shape = np.random.default_rng(seed + 100)
    for _ in range(2000):
        true_range, blocked = float(shape.uniform(0.5, 30.0)), bool(shape.random() < 0.4)
        assert uwb_reading(true_range, blocked, SPEC, ours) == _reading_by_hand(true_range, blocked, theirs)
    assert ours.random() == theirs.random()  # the streams are where each left them


@pytest.mark.parametrize("seed", [0, 3, 11])
def test_many_readings_draw_a_vector_of_each_in_the_sweep_s_order(seed):
    shape = np.random.default_rng(seed + 100)
    n = 500
    true_range, blocked = shape.uniform(0.5, 30.0, n), shape.random(n) < 0.4
    kept, measured = uwb_readings(true_range, blocked, SPEC, np.random.default_rng(seed), nlos_share=0.2)
    rng = np.random.default_rng(seed)  # the sweep's draws as first written: a vector of each, in turn
    expect_kept = rng.random(n) >= SPEC.uwb_dropout_p
    expect = true_range + SPEC.uwb_bias_m + rng.normal(0.0, SPEC.uwb_noise_m, n)
    through = blocked | (rng.random(n) < 0.2)
    expect += np.where(through, rng.uniform(0.1, 0.6, n), 0.0)
    expect += np.where(rng.random(n) < SPEC.uwb_outlier_p, rng.uniform(0.5, 3.0, n), 0.0)
    assert np.array_equal(kept, expect_kept) and np.array_equal(measured, expect)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_both_ways_hear_the_model_s_distribution(seed):
    """Per reading and per vector, the share heard is 1 − dropout, the clear line's median excess the
    device bias, and a blocked line's mean excess the bias plus the NLOS interval's middle plus the
    outliers' share of theirs (0.03 × 1.75 m)."""
    n = 40_000
    for blocked in (False, True):
        rng = np.random.default_rng(seed)
        one = [uwb_reading(10.0, blocked, SPEC, rng) for _ in range(n)]
        heard_one = np.array([r for r in one if r is not None]) - 10.0
        kept, measured = uwb_readings(np.full(n, 10.0), np.full(n, blocked), SPEC, np.random.default_rng(seed + 50))
        heard_many = measured[kept] - 10.0
        nlos = 0.35 if blocked else 0.0
        for heard in (heard_one, heard_many):
            assert len(heard) / n == pytest.approx(1 - SPEC.uwb_dropout_p, abs=0.005)
            assert heard.mean() == pytest.approx(SPEC.uwb_bias_m + nlos + 0.03 * 1.75, abs=0.01)
            if not blocked:
                assert np.median(heard) == pytest.approx(SPEC.uwb_bias_m, abs=0.005)
                assert heard.min() > SPEC.uwb_bias_m - 6 * SPEC.uwb_noise_m  # noise only below: no NLOS, no outlier


def test_the_parameters_are_the_sensor_spec_s():
    quiet = dataclasses.replace(SPEC, uwb_noise_m=0.0, uwb_outlier_p=1.0, uwb_outlier_m=(2.0, 2.0),
                                uwb_nlos_bias_m=(0.5, 0.5), uwb_dropout_p=0.0, uwb_bias_m=0.1)
    rng = np.random.default_rng(0)
    assert uwb_reading(3.0, True, quiet, rng) == pytest.approx(3.0 + 0.1 + 0.5 + 2.0)
    assert uwb_reading(3.0, False, quiet, rng) == pytest.approx(3.0 + 0.1 + 2.0)
    kept, measured = uwb_readings(np.array([3.0, 4.0]), np.array([True, False]), quiet, rng)
    assert kept.all() and measured == pytest.approx([5.6, 6.1])
    deaf = dataclasses.replace(SPEC, uwb_dropout_p=1.0)
    assert uwb_reading(3.0, False, deaf, rng) is None
    assert not uwb_readings(np.ones(10), np.zeros(10, bool), deaf, rng)[0].any()
    assert measured_range(1.0, 0.25, 0.5, 0.0, quiet) == measured_range(np.array([1.0]), 0.25, 0.5, 0.0, quiet)[0]


def test_radio_paths_are_the_distances_and_the_kernel_s_lines_of_sight(world):
    rng = np.random.default_rng(9)
    blocked_seen = clear_seen = 0
    for _ in range(200):
        tag = (float(rng.uniform(1.0, 20.0)), float(rng.uniform(1.0, 12.0)), 0.3)
        ranges, blocked = radio_paths(world, tag)
        tx, ty = world.local(tag[0], tag[1])
        for beacon, r, through in zip(world.beacons, ranges, blocked, strict=True):
            assert r == math.dist(tag, beacon.position_m)
            bx, by = world.local(beacon.position_m[0], beacon.position_m[1])
            one = _raycast.line_blocked(world.heights, tx, ty, tag[2], bx, by, beacon.position_m[2], world.resolution_m)
            assert bool(through) == bool(one)
            blocked_seen += bool(through)
            clear_seen += not through
    assert blocked_seen > 50 and clear_seen > 50  # both kinds of line were tried


def test_the_high_box_blocks_a3_from_the_test_room_s_corner(world):
    """Known geometry: at the test room's south-west lap corner A3's line of sight runs through the
    high box, the others' are clear (as the radio sweep's report finds)."""
    _, blocked = radio_paths(world, (5.8, 4.6, 0.3))
    assert dict(zip((b.id for b in world.beacons), map(bool, blocked))) == {
        "A1": False, "A2": False, "A3": True, "A4": False}


def test_the_simulator_hears_with_the_model(world):
    """A standing simulator's sweep: each range is the model's reading of that beacon from the tag."""
    simulator = Simulator(world, Pose2D(9.0, 6.5, 0.0), seed=4)
    tag = (9.0, 6.5, simulator.robot.uwb_tag_height_m)
    ranges, blocked = radio_paths(world, tag)
    twin = np.random.default_rng(4)  # the simulator's generator, replayed from its own state
    twin.bit_generator.state = simulator.rng.bit_generator.state
    expected = [(b.id, uwb_reading(r, bool(t), simulator.sensors, twin)) for b, r, t in zip(world.beacons, ranges, blocked)]
    got = simulator._uwb_sweep()
    assert [(u.beacon_id, u.range_m) for u in got] == [(i, m) for i, m in expected if m is not None]
    assert all((u.tag_x_m, u.tag_y_m, u.tag_z_m) == tag for u in got)
