"""The simulated world: its cells made once per kind of world and copied for each twin, walkers moved as
the plain update moved them, glass panes' normals by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import box

from bimnav.building.scenario import Walker
from bimnav.grid import build_occupancy_grid
from bimnav.sim import build_world
from bimnav.sim._raycast import FREE, GLASS, WALL
from bimnav.sim.surfaces import pane_normal_angle


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


@pytest.mark.parametrize("angle_deg", [0, 30, 90, 135, -60])
def test_a_pane_s_normal_is_perpendicular_to_its_long_side(angle_deg):
    from shapely import affinity

    pane = affinity.rotate(box(-1.0, -0.015, 1.0, 0.015), angle_deg, origin=(0, 0))
    normal = pane_normal_angle(pane)
    along = math.radians(angle_deg)
    # perpendicular to the long side, either way round
    assert abs(math.cos(normal - along)) < 1e-9 and abs(abs(math.sin(normal - along)) - 1) < 1e-9


def test_glass_cells_are_where_the_panes_are_and_boxes_are_walls_of_their_height(demo_building, grid):
    from bimnav.building.scenario import Box

    world = build_world(demo_building, grid, boxes=(Box("crate", (4.0, 2.0), (0.6, 1.2), 1.0),))
    glass = world.static == GLASS
    assert glass.any() and (grid.occupied[glass]).all()  # glass only where the grid has a wall
    r, c = grid.frame.to_cell(15.0, 0.0)  # the south curtain wall
    assert (world.static[r - 3:r + 4, c] == GLASS).any()
    assert world.static[grid.frame.to_cell(4.0, 2.0)] == WALL and world.heights[grid.frame.to_cell(4.0, 2.0)] == 1.0
    assert math.isinf(world.heights[grid.frame.to_cell(0.0, 12.0)])  # a wall: no radio over it
    assert world.static[grid.frame.to_cell(8.0, 17.0)] == FREE and world.heights[grid.frame.to_cell(8.0, 17.0)] == 0.0
    assert not world.static[grid.frame.to_cell(8.0, 17.0)] == GLASS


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


def test_a_walker_waits_for_a_robot_in_its_way_and_walks_on_from_where_it_stopped(demo_building, grid):
    from bimnav.sim.world import WALKER_GAP_M

    walker = Walker((20.0, 10.0), (26.0, 10.0), speed_mps=1.0, radius_m=0.25)
    world = build_world(demo_building, grid, walkers=[walker])
    robot, radius = (23.0, 10.1), 0.33
    closest = math.inf
    for t in np.arange(0.0, 20.0, 0.05):
        world.update(float(t), (*robot, radius))
        closest = min(closest, math.dist(world.walker_position(0), robot))
    assert walker.radius_m + radius < closest <= walker.radius_m + radius + WALKER_GAP_M + 0.05
    waited_at = world.walker_position(0)
    assert waited_at[0] < robot[0]  # it never got past
    for t in np.arange(20.0, 21.0, 0.05):  # the robot gone: it walks on from there, at its pace
        world.update(float(t), (23.0, 15.0, radius))
    assert world.walker_position(0)[0] == pytest.approx(waited_at[0] + 0.95, abs=0.06)
    world.update(21.0)  # without the robot: where its clock puts it, less the time it waited
    assert world.walker_position(0)[0] == pytest.approx(waited_at[0] + 1.0, abs=0.06)


@pytest.mark.parametrize(("z_max_m", "expected_m"), [(3.0, 1.0), (0.3, None)])
def test_the_lidar_on_the_faces_meets_a_column_of_another_storey_that_stands_through_its_plane(
        demo_building, grid, z_max_m, expected_m):
    """A column the model files on another storey (a pilotis from the ground to the roof) is met where it
    stands at the lidar's height (0.35 m): 1 m ahead, on its face; one that ends below that height is not."""
    from dataclasses import replace

    from bimnav.building.model import Column
    from bimnav.geometry import Pose2D
    from bimnav.sim import SensorSpec, Simulator

    column = Column("pilotis", "pilotis", "another storey", box(9.0, 16.85, 9.3, 17.15), -3.0, z_max_m)
    building = replace(demo_building, columns=(*demo_building.columns, column))
    exact = SensorSpec(lidar_faces=True, lidar_noise_m=0.0)
    scan = Simulator(build_world(building, grid), Pose2D(8.0, 17.0, 0.0), sensors=exact).scan()
    ahead = int(np.argmin(np.abs(scan.angles_rad)))
    without = Simulator(build_world(demo_building, grid), Pose2D(8.0, 17.0, 0.0), sensors=exact).scan()
    if expected_m is None:
        assert scan.ranges_m[ahead] == without.ranges_m[ahead] and without.ranges_m[ahead] > 1.5
    else:
        assert scan.ranges_m[ahead] == pytest.approx(expected_m / math.cos(scan.angles_rad[ahead]), abs=1e-3)
