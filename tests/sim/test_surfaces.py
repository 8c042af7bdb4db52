"""The lidar on the walls' exact outlines: a beam stops at a wall's face where the slab method puts it (not
where it enters the wall's first grid cell), passes through doorways and over what is lower than the lidar,
and meets a pane of glass at the pane's face with the glass model's outcomes."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import shapely
from shapely.geometry import box
from test_raycast import _slab

from bimnav.building import Wall
from bimnav.grid import build_occupancy_grid
from bimnav.sim import build_world
from small_buildings import STOREY, two_rooms

OPAQUE = (1.0, 0.0, math.radians(12.0), 0.0, 0.0)  # glass as a wall
HEAD_ON = dict(normal_return=(0.9, 0.0, math.radians(12.0), 0.0, 0.0), through=(0.0, 0.0, math.radians(12.0), 0.0, 0.0))


def _cast(world, x, y, angles, model=OPAQUE, draws=0.5):
    angles = np.atleast_1d(np.asarray(angles, float))
    return world.cast(*world.local(x, y), angles, 30.0, np.full((len(angles), 4), draws), model, faces=True)


def _boxes(building):
    return [w.footprint.bounds for w in building.walls]


@pytest.fixture(scope="module")
def rooms():
    building = two_rooms()
    return building, build_world(building, build_occupancy_grid(building))


@pytest.mark.parametrize("seed", range(3))
def test_a_beam_stops_at_the_nearest_wall_face_the_slab_method_gives(rooms, seed):
    building, world = rooms
    rng = np.random.default_rng(seed)
    off_by = []
    for _ in range(100):
        x, y = rng.uniform(0.3, 3.7), rng.uniform(0.3, 3.7)
        angle = float(rng.uniform(-math.pi, math.pi))
        expected = min(_slab(x, y, angle, *bounds) for bounds in _boxes(building))
        got = _cast(world, x, y, angle)[0]
        assert got == pytest.approx(expected, abs=1e-9), (x, y, angle)
        cells = world.cast(*world.local(x, y), np.array([angle]), 30.0, np.full((1, 4), 0.5), OPAQUE, faces=False)
        off_by.append(expected - cells[0])
    # where the beam enters the first wall cell, as the lidar had it on the cells alone: short by centimetres
    assert float(np.mean(off_by)) > 0.02


def test_a_doorway_lets_the_beam_through_and_its_jamb_is_a_face(rooms):
    _, world = rooms
    assert _cast(world, 2.0, 2.0, 0.0)[0] == pytest.approx(7.9 - 2.0)  # through D1 to the east wall
    # towards the door's southern jamb (the wall middle-s ends at y = 1.55): on its west face
    assert _cast(world, 2.0, 1.5, 0.0)[0] == pytest.approx(3.9 - 2.0)
    closed = build_occupancy_grid(two_rooms())
    closed.set_door_closed("D1")
    assert _cast(build_world(two_rooms(), closed), 2.0, 2.0, 0.0)[0] < 3.9 - 2.0 + 0.05  # a closed door stops it


def test_what_stands_below_the_lidar_is_on_the_grid_but_not_in_its_beams():
    building = two_rooms()
    curb = Wall("curb", "curb", STOREY.id, box(2.8, 0.5, 2.9, 3.5), 0.0, 0.2, ("Concrete",), False)
    building = replace(building, walls=(*building.walls, curb))
    grid = build_occupancy_grid(building)
    assert grid.occupied[grid.frame.to_cell(2.85, 2.0)]  # in the robot's band: the robot keeps off it
    world = build_world(building, grid, lidar_height_m=0.35)
    assert _cast(world, 2.0, 2.0, 0.0)[0] == pytest.approx(5.9)  # the beams pass over it
    assert _cast(build_world(building, grid, lidar_height_m=0.1), 2.0, 2.0, 0.0)[0] == pytest.approx(0.8)


def test_a_pane_meets_the_beam_at_its_face_and_returns_it_or_lets_it_through():
    building = two_rooms()
    pane = Wall("pane", "pane", STOREY.id, box(2.8, 0.5, 2.82, 3.5), 0.0, 3.0, ("Glass",), True)
    building = replace(building, walls=(*building.walls, pane))
    world = build_world(building, build_occupancy_grid(building))
    # draws 0.5: head on, it returns with p 0.9 and passes with p 0
    assert _cast(world, 2.0, 2.0, 0.0, HEAD_ON["normal_return"])[0] == pytest.approx(0.8)
    assert _cast(world, 2.0, 2.0, 0.0, HEAD_ON["through"])[0] == pytest.approx(5.9)  # on through D1
    assert _cast(world, 2.0, 2.0, 0.0, OPAQUE)[0] == pytest.approx(0.8)
    # from behind the pane, the same: its east face
    assert _cast(world, 3.5, 2.0, math.pi, HEAD_ON["normal_return"])[0] == pytest.approx(3.5 - 2.82)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_cell_index_lists_each_segment_once_in_every_cell_it_crosses_and_no_far_one(seed):
    from bimnav.sim.surfaces import _index

    rng = np.random.default_rng(seed)
    rows, cols = 40, 60
    segments = np.column_stack([rng.uniform(-3, cols + 3, (80, 1)), rng.uniform(-3, rows + 3, (80, 1)),
                                rng.uniform(-3, cols + 3, (80, 1)), rng.uniform(-3, rows + 3, (80, 1))])
    start, listed = _index(segments, rows, cols)
    assert start.shape == (rows * cols + 1,) and start[-1] == len(listed)
    held = {cell: listed[start[cell]:start[cell + 1]] for cell in range(rows * cols)}
    assert all(np.all(np.diff(ids) > 0) for ids in held.values())  # each once, in order
    # the oracle: the cells each segment passes through, sampled a thousand times finer
    for number, (x0, y0, x1, y1) in enumerate(segments):
        t = np.linspace(0.0, 1.0, 4000)
        x, y = x0 + (x1 - x0) * t, y0 + (y1 - y0) * t
        inside = (x >= 0) & (y >= 0) & (x < cols) & (y < rows)
        for cell in set((np.floor(y[inside]).astype(int) * cols + np.floor(x[inside]).astype(int)).tolist()):
            assert number in held[cell], (number, cell)
    for cell, ids in held.items():  # and none listed where it passes farther than a quarter cell
        row, col = divmod(cell, cols)
        for number in ids:
            x0, y0, x1, y1 = segments[number]
            near = shapely.distance(shapely.box(col, row, col + 1, row + 1),
                                    shapely.LineString([(x0, y0), (x1, y1)]))
            assert near <= 0.25, (number, cell, near)
