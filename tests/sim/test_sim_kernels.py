"""The simulator's compiled UWB sweep gives what the plain version it replaced gives, bit for bit, on
random cases (the plain version is kept here, as it was written)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.sim import Simulator, _raycast, demo_world


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


def _uwb_sweep_reference(sim: Simulator):
    """``Simulator._uwb_sweep`` as first written: one radio path checked per beacon, among its draws."""
    s, st = sim.sensors, sim.state
    tag = (st.x, st.y, sim.robot.uwb_tag_height_m)
    out = []
    tx, ty = sim.world.local(st.x, st.y)
    for beacon in sim.world.beacons:
        if sim.rng.random() < s.uwb_dropout_p:
            continue
        bx, by, bz = beacon.position_m
        true_range = math.dist(tag, beacon.position_m)
        measured = true_range + s.uwb_bias_m + sim.rng.normal(0.0, s.uwb_noise_m)
        lx, ly = sim.world.local(bx, by)
        if _raycast.line_blocked(sim.world.heights, tx, ty, tag[2], lx, ly, bz, sim.world.resolution_m):
            measured += sim.rng.uniform(*s.uwb_nlos_bias_m)
        if sim.rng.random() < s.uwb_outlier_p:
            measured += sim.rng.uniform(0.5, 3.0)
        out.append((sim.time_s, beacon.id, measured, *tag))
    return out


def test_uwb_sweeps_draw_and_range_as_the_plain_sweep_did(demo_building, grid):
    ours = Simulator(demo_world(demo_building, grid, walker=False), Pose2D(9.0, 6.5, 0.0), seed=5)
    theirs = Simulator(demo_world(demo_building, grid, walker=False), Pose2D(9.0, 6.5, 0.0), seed=5)
    rng = np.random.default_rng(9)
    blocked = 0
    for _ in range(400):
        x, y = rng.uniform(1.0, 20.0), rng.uniform(1.0, 12.0)  # the beacons' side of the floor, walls between
        for sim in (ours, theirs):
            sim.state.x, sim.state.y = x, y
        got = [(r.time_s, r.beacon_id, r.range_m, r.tag_x_m, r.tag_y_m, r.tag_z_m) for r in ours._uwb_sweep()]
        assert got == _uwb_sweep_reference(theirs)
        lx, ly = ours.world.local(x, y)
        blocked += sum(_raycast.line_blocked(ours.world.heights, lx, ly, 0.3, *ours.world.local(*b.position_m[:2]),
                                             b.position_m[2], ours.world.resolution_m) for b in ours.world.beacons)
    assert 100 < blocked < 1500  # paths in the clear and through walls, both
