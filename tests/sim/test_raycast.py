"""The lidar's ray marching against hand geometry (a beam against a wall at a known distance, from any
origin and heading, by the slab method), the glass model's four outcomes worked out by hand, radio paths
over boxes, and the compiled footprint check against the plain one it replaced."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.sim import Simulator, _raycast, demo_world
from bimnav.sim._raycast import FREE, GLASS, WALL, cast, line_blocked
from bimnav.sim.surfaces import no_surfaces

RES = 0.1
GLASS_MODEL = dict(p_normal_return=0.5, p_oblique_pass=0.5, normal_incidence_rad=math.radians(10),
                   spurious_spread=0.5, p_mirror=0.5)


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


def _cast(world, normals, x, y, angles, draws=None, max_range=30.0):
    angles = np.asarray(angles, float)
    draws = np.full((len(angles), 4), 0.99) if draws is None else np.asarray(draws, float)
    cells = no_surfaces(world.shape)  # no outlines: the beam meets the cells
    return cast(world, world, cells.exact, normals, cells.segments, cells.glass, cells.normal, cells.cell_start,
                cells.cell_segments, x, y, RES, angles, max_range, draws, GLASS_MODEL["p_normal_return"],
                GLASS_MODEL["p_oblique_pass"], GLASS_MODEL["normal_incidence_rad"], GLASS_MODEL["spurious_spread"],
                GLASS_MODEL["p_mirror"])


def _slab(x, y, angle, x0, y0, x1, y1):
    """Where a ray from (x, y) enters the box [x0, x1] × [y0, y1] (inf: it misses), by the slab method."""
    dx, dy = math.cos(angle), math.sin(angle)
    lo, hi = 0.0, math.inf
    for p, d, a, b in ((x, dx, x0, x1), (y, dy, y0, y1)):
        if abs(d) < 1e-15:
            if not a <= p <= b:
                return math.inf
            continue
        t0, t1 = sorted(((a - p) / d, (b - p) / d))
        lo, hi = max(lo, t0), min(hi, t1)
    return lo if lo <= hi else math.inf


@pytest.mark.parametrize("seed", range(5))
def test_a_beam_stops_at_the_face_of_a_wall_at_the_distance_the_slab_method_gives(seed):
    rng = np.random.default_rng(seed)
    world = np.zeros((100, 100), np.uint8)
    r0, r1, c0, c1 = sorted(rng.integers(30, 70, 2)) + sorted(rng.integers(30, 70, 2))
    r1, c1 = r1 + 1, c1 + 1
    world[r0:r1, c0:c1] = WALL
    normals = np.zeros(world.shape)
    hits = 0
    for _ in range(200):
        x, y = rng.uniform(0.05, 9.95, 2)
        if world[int(y / RES), int(x / RES)] == WALL:
            continue
        if rng.random() < 0.5:  # at a point of the block: a hit
            tx, ty = rng.uniform(c0 * RES, c1 * RES), rng.uniform(r0 * RES, r1 * RES)
            angle = math.atan2(ty - y, tx - x)
        else:
            angle = float(rng.uniform(-math.pi, math.pi))
        expected = _slab(x, y, angle, c0 * RES, r0 * RES, c1 * RES, r1 * RES)
        got = _cast(world, normals, x, y, [angle])[0]
        if math.isinf(expected):
            assert math.isinf(got)
        else:
            assert got == pytest.approx(expected, abs=1e-9), (x, y, angle)
            hits += 1
    assert hits > 90


def test_a_beam_beyond_its_range_or_out_of_the_grid_returns_nothing():
    world = np.zeros((50, 50), np.uint8)
    world[:, 40] = WALL  # a wall at x = 4.0 m
    normals = np.zeros(world.shape)
    assert _cast(world, normals, 1.0, 2.5, [0.0])[0] == pytest.approx(3.0)
    assert math.isinf(_cast(world, normals, 1.0, 2.5, [0.0], max_range=2.5)[0])
    assert math.isinf(_cast(world, normals, 1.0, 2.5, [math.pi])[0])  # out of the grid westwards: open air


def _pane():
    """A wall at x = 6 m, a vertical glass pane (normal along x) at x = 3 m in front of it."""
    world = np.zeros((100, 80), np.uint8)
    world[:, 60] = WALL
    world[:, 30] = GLASS
    return world, np.zeros(world.shape)  # the pane's normal: angle 0


def test_glass_head_on_returns_from_the_pane_or_lets_the_beam_through_to_the_wall():
    world, normals = _pane()
    # draws: [return at normal incidence, pass at an oblique one, spurious spread, mirror]
    back = _cast(world, normals, 1.0, 3.0, [0.0], draws=[[0.2, 0.9, 0.0, 0.9]])[0]
    through = _cast(world, normals, 1.0, 3.0, [0.0], draws=[[0.8, 0.9, 0.0, 0.9]])[0]
    assert back == pytest.approx(2.0) and through == pytest.approx(5.0)


def test_glass_at_an_angle_passes_returns_spuriously_or_mirrors_a_phantom_behind_it():
    world, normals = _pane()
    angle = math.radians(40)  # 40° off the pane's normal: oblique
    to_pane = 2.0 / math.cos(angle)  # from (1, 3) to x = 3
    through = _cast(world, normals, 1.0, 3.0, [angle], draws=[[0.9, 0.2, 0.0, 0.9]])[0]
    assert through == pytest.approx(5.0 / math.cos(angle))  # to the wall at x = 6, the pane ignored
    spurious = _cast(world, normals, 1.0, 3.0, [angle], draws=[[0.9, 0.8, 0.6, 0.9]])[0]
    assert spurious == pytest.approx(to_pane * (1 + GLASS_MODEL["spurious_spread"] * 0.6), rel=1e-6)
    # mirrored: back along 180° − 40°, out of the grid to the west (x = 0) before meeting anything
    mirrored = _cast(world, normals, 1.0, 3.0, [angle], draws=[[0.9, 0.8, 0.0, 0.2]])[0]
    assert math.isinf(mirrored)
    world[:, 5] = WALL  # a wall at x = 0.5 m behind the sensor: the mirror image shows it behind the pane
    mirrored = _cast(world, normals, 1.0, 3.0, [angle], draws=[[0.9, 0.8, 0.0, 0.2]])[0]
    assert mirrored == pytest.approx(to_pane + (3.0 - 0.6) / math.cos(angle), rel=1e-6)
    assert mirrored > to_pane + 2.0  # a phantom point beyond the pane


def test_radio_paths_pass_over_a_box_lower_than_the_line_and_not_through_walls():
    heights = np.zeros((40, 40))
    heights[:, 20] = 1.0  # a 1 m box along x = 2 m
    assert line_blocked(heights, 0.5, 2.0, 0.5, 3.5, 2.0, 0.5, RES)
    assert not line_blocked(heights, 0.5, 2.0, 1.5, 3.5, 2.0, 1.5, RES)
    assert not line_blocked(heights, 0.5, 2.0, 0.5, 1.5, 2.0, 0.5, RES)  # stops short of the box
    heights[:, 30] = math.inf
    ends = np.array([[3.5, 2.0, 1.5], [2.5, 2.0, 1.5], [3.5, 2.0, 0.2]])
    assert _raycast.lines_blocked(heights, 0.5, 2.0, 1.5, ends, RES).tolist() == [True, False, True]
    assert FREE == 0


def _collides_reference(sim: Simulator, x: float, y: float, yaw: float) -> bool:
    """``Simulator._collides`` as first written: the footprint in numpy, the grid's ``cells != 0``."""
    c, s = math.cos(yaw), math.sin(yaw)
    px = x + sim._footprint[:, 0] * c - sim._footprint[:, 1] * s
    py = y + sim._footprint[:, 0] * s + sim._footprint[:, 1] * c
    lx, ly = sim.world.local(0.0, 0.0)
    return _raycast.footprint_hits(sim.world.cells != 0, px + lx, py + ly, sim.world.resolution_m)


def test_the_compiled_footprint_check_agrees_with_the_plain_one(demo_building, grid):
    sim = Simulator(demo_world(demo_building, grid), Pose2D(2.0, 12.0, 0.0), seed=0)
    rng = np.random.default_rng(7)
    x0, y0, x1, y1 = grid.frame.bounds
    hits = 0
    for _ in range(3000):
        x, y = rng.uniform(x0 - 1.0, x1 + 1.0), rng.uniform(y0 - 1.0, y1 + 1.0)
        yaw = rng.uniform(-math.pi, math.pi)
        expected = _collides_reference(sim, x, y, yaw)
        assert sim._collides(x, y, yaw) == expected, (x, y, yaw)
        hits += expected
    assert 300 < hits < 2700  # both kinds of case were tried
    # right at the walls: poses a hair either side of where the footprint first touches
    for _ in range(500):
        x, y, yaw = rng.uniform(1.0, 41.0), rng.uniform(1.0, 23.0), rng.uniform(-math.pi, math.pi)
        for dx in (0.0, 1e-12, -1e-12, 0.025, 0.05):
            assert sim._collides(x + dx, y, yaw) == _collides_reference(sim, x + dx, y, yaw)
