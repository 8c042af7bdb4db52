"""The simulator's compiled fast paths give what the plain versions they replaced give, bit for bit, on
random cases (the plain versions are kept here, as they were written)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.building.scenario import Walker
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.sim import Simulator, _raycast, build_world, demo_world
from bimnav.sim._raycast import FREE, GLASS, WALL


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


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


class _ReferenceWorld:
    """``SimWorld.update`` as first written (numpy, each disc recomputed every step), on its own cells."""

    def __init__(self, world):
        self.world, self.cells, self._walker_cells = world, world.static.copy(), []

    def update(self, time_s: float) -> None:
        for rows, cols in self._walker_cells:
            self.cells[rows, cols] = self.world.static[rows, cols]
        self._walker_cells = []
        frame = self.world.grid.frame
        for walker in self.world.walkers:
            r, c = frame.to_cell(*walker.position(time_s))
            n = int(np.ceil(walker.radius_m / frame.resolution_m))
            dr, dc = np.mgrid[-n:n + 1, -n:n + 1]
            disc = (dr * dr + dc * dc) * frame.resolution_m ** 2 <= walker.radius_m ** 2
            rows, cols = r + dr[disc], c + dc[disc]
            keep = (rows >= 0) & (rows < frame.rows) & (cols >= 0) & (cols < frame.cols)
            cells = (rows[keep], cols[keep])
            self.cells[cells] = WALL
            self._walker_cells.append(cells)


def test_walkers_move_on_the_grid_as_the_plain_update_moved_them(demo_building, grid):
    x0, y0, x1, y1 = grid.frame.bounds
    walkers = [Walker((20.0, 10.0), (25.0, 10.0)),  # in the hall, crossing walls and glass on its way
               Walker((x0 - 0.3, 5.0), (x0 + 2.0, 20.0), speed_mps=1.7, radius_m=0.4),  # off the grid and back
               Walker((x1 - 0.1, y1 - 0.1), (x1 + 3.0, y1 + 3.0), speed_mps=0.3, radius_m=0.13),
               Walker((12.0, 14.0), (12.0, 14.01), speed_mps=0.01, radius_m=0.6)]  # standing nearly still
    world = build_world(demo_building, grid, walkers=walkers)
    assert (world.static == GLASS).any()
    reference = _ReferenceWorld(world)
    rng = np.random.default_rng(3)
    times = np.concatenate([np.arange(0.0, 40.0, 0.05), rng.uniform(0.0, 200.0, 300), [1e6, 0.0, 0.0]])
    for t in times:
        world.update(float(t))
        reference.update(float(t))
        assert np.array_equal(world.cells, reference.cells), t
    assert (world.cells != world.static).any() and (world.cells == FREE).any()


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


def test_worlds_alike_are_made_once_and_each_twin_has_its_own_cells(demo_building, grid):
    from bimnav.building.scenario import Box
    from bimnav.sim.world import _world_cells

    glass = [w for w in demo_building.walls if w.is_glass and w.storey == grid.storey] + [
        w for w in demo_building.windows if w.storey == grid.storey]
    boxes = (Box("crate", (4.0, 2.0), (0.6, 1.2), 1.0),)
    for kind in ((), boxes, ()):
        world = build_world(demo_building, grid, boxes=kind)
        fresh = _world_cells(grid, glass, kind)
        for made, expected in zip((world.static, world.glass_normal, world.heights), fresh):
            assert np.array_equal(made, expected)
    one, two = build_world(demo_building, grid), build_world(demo_building, grid)
    assert one.static is not two.static and one.heights is not two.heights
    one.static[:] = WALL  # one twin's cells are its own
    assert not np.array_equal(two.static, one.static)
    assert np.array_equal(build_world(demo_building, grid).static, _world_cells(grid, glass, ())[0])
    closed = build_occupancy_grid(demo_building)  # another grid, a door closed: its own cells
    closed.set_door_closed(next(iter(closed.door_cells)))
    assert np.array_equal(build_world(demo_building, closed).static, _world_cells(closed, glass, ())[0])
