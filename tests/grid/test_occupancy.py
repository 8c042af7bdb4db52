"""The occupancy grid and its layers, on the demo building (whose layout is known exactly); grids made
once and copied: what a later call gets is what a fresh rasterizing makes, and no grid handed out
changes another."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

from bimnav.building import Building, Storey, Wall
from bimnav.errors import NoPathError
from bimnav.grid import astar, build_occupancy_grid, occupancy, planning_costs


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


def _at(grid, layer, x, y):
    return layer[grid.frame.to_cell(x, y)]


def test_walls_are_occupied_doors_open_and_outside_unknown(grid, demo_building):
    assert _at(grid, grid.occupied, 0.0, 12.0)  # west facade
    assert _at(grid, grid.occupied, 10.0, 0.0)  # the curtain wall's 3 cm panels do not slip through
    assert not _at(grid, grid.occupied, *demo_building.door("D02").centre)
    assert not _at(grid, grid.occupied | grid.unknown, 2.0, 12.0)
    assert _at(grid, grid.unknown, -0.8, 12.0) and not _at(grid, grid.unknown, 20.0, 10.5)
    assert _at(grid, grid.occupied, 34.0, 8.0)  # a column


def test_layers_glass_keepout_and_speed(demo_building):
    hall = demo_building.space("HALL CENTRAL")
    grid = build_occupancy_grid(demo_building, hazards=[hall.id])
    assert _at(grid, grid.glass_zone, 15.0, 1.0) and not _at(grid, grid.glass_zone, 8.0, 17.0)
    assert _at(grid, grid.keepout, *hall.interior_point) and not _at(grid, grid.keepout, 2.0, 12.0)
    assert _at(grid, grid.speed, 15.0, 1.0) < 1.0 and _at(grid, grid.speed, 8.0, 17.0) == 1.0
    assert _at(grid, grid.speed, *demo_building.door("D07").centre) < 1.0


def test_closing_doors_cuts_the_grid(demo_building):
    grid = build_occupancy_grid(demo_building)
    essai = demo_building.space("SALLE D'ESSAI")
    start, goal = grid.frame.to_cell(2.0, 12.0), grid.frame.to_cell(*essai.interior_point)
    costs = planning_costs(grid)
    astar(~np.isfinite(costs), start, goal, cost=costs)
    grid.set_door_closed(demo_building.door("D11").id)  # SALLE D'ESSAI's only door
    costs = planning_costs(grid)
    with pytest.raises(NoPathError):
        astar(~np.isfinite(costs), start, goal, cost=costs)
    grid.set_door_closed(demo_building.door("D11").id, False)
    costs = planning_costs(grid)
    assert astar(~np.isfinite(costs), start, goal, cost=costs).cost > 0


def test_only_elements_in_the_robot_band_are_obstacles():
    storey = Storey("S", "L0", 10.0)
    low = Wall("low", "parapet", "S", box(0, 0, 4, 0.2), 10.0, 10.6, (), False)
    high = Wall("high", "bulkhead", "S", box(0, 2, 4, 2.2), 12.4, 13.0, (), False)
    building = Building("b", "-", "-", (storey,), (), (), (low, high))
    grid = build_occupancy_grid(building, "L0")
    assert _at(grid, grid.occupied, 2.0, 0.1) and not _at(grid, grid.occupied, 2.0, 2.1)
    raised = build_occupancy_grid(building, "L0", band_m=(2.0, 3.0))
    assert _at(raised, raised.occupied, 2.0, 2.1) and not _at(raised, raised.occupied, 2.0, 0.1)


LAYERS = ("occupied", "unknown", "keepout", "glass_zone", "speed")


def _fresh(building, **options):
    occupancy._RASTERS.clear()
    return build_occupancy_grid(building, **options)


def assert_same_grid(a, b):
    assert a.frame == b.frame and a.storey == b.storey and a.closed_doors == b.closed_doors
    for layer in LAYERS:
        assert np.array_equal(getattr(a, layer), getattr(b, layer)), layer
    assert a.door_cells.keys() == b.door_cells.keys()


def test_a_grid_made_again_is_a_fresh_one_and_changing_one_changes_no_other(demo_building):
    door = demo_building.doors[0].id
    hazard = demo_building.space("HALL CENTRAL").id
    first = build_occupancy_grid(demo_building, hazards=[hazard])
    again = build_occupancy_grid(demo_building, hazards=[hazard])
    assert all(getattr(first, layer) is not getattr(again, layer) for layer in LAYERS)
    assert_same_grid(again, _fresh(demo_building, hazards=[hazard]))
    first.set_door_closed(door)  # in place, as the site closes a door
    first.occupied[:5] = True
    later = build_occupancy_grid(demo_building, hazards=[hazard])
    assert door not in later.closed_doors and not later.occupied[:5].all()
    assert_same_grid(later, again)
    # the options are part of what is kept: closed doors, hazards and the resolution each give their grid
    closed = build_occupancy_grid(demo_building, closed_doors=[door])
    assert_same_grid(closed, _fresh(demo_building, closed_doors=[door]))
    assert not np.array_equal(closed.keepout, later.keepout)
    coarse = build_occupancy_grid(demo_building, resolution_m=0.1)
    assert coarse.frame.resolution_m == 0.1 and coarse.occupied.shape != first.occupied.shape


def test_a_walls_holes_are_cut_where_they_span_the_band_when_asked():
    """A wall 6 m long with an opening that follows a ramp (x from z + 1 to z + 2 between 0.5 and 2.5 m):
    at 1 m the lidar's outline lacks x 2 to 3 (oracle: 5 of its 6 m stand); the grid's keeps the wall whole."""
    from bimnav.geometry.polygons import WallHole
    from bimnav.grid import obstacle_footprints

    profile = [(1.5, 0.5), (2.5, 0.5), (4.5, 2.5), (3.5, 2.5)]  # x, z
    verts = np.array([(x, y, z) for y in (-0.05, 0.25) for x, z in profile])
    faces = [(0, 1, 2), (0, 2, 3), (4, 6, 5), (4, 7, 6)]
    faces += [(i, (i + 1) % 4, (i + 1) % 4 + 4) for i in range(4)] + [(i, (i + 1) % 4 + 4, i + 4) for i in range(4)]
    hole = WallHole(box(1.5, -0.05, 4.5, 0.25), 0.5, 2.5, tuple(verts[np.array(faces)].ravel().tolist()))
    wall = Wall("w", "ramp wall", "S", box(0, 0, 6, 0.2), 0.0, 3.0, (), False, holes=(hole,))
    building = Building("b", "-", "-", (Storey("S", "L0", 0.0),), (), (), (wall,))
    [cut] = obstacle_footprints(building, "S", 1.0, 1.0, sections=True)
    assert cut.area == pytest.approx(1.0) and cut.symmetric_difference(
        box(0, 0, 6, 0.2).difference(box(2, 0, 3, 0.2))).area < 1e-9
    assert [f.area for f in obstacle_footprints(building, "S", 2.8, 2.8, sections=True)] == pytest.approx([1.2])
    assert [f.area for f in obstacle_footprints(building, "S", 1.0, 1.0)] == pytest.approx([1.2])


def _hexahedron(corners) -> tuple[float, ...]:
    """The 12 triangles of a hexahedron: four bottom corners, then the four above them."""
    v = np.asarray(corners, dtype=float)
    faces = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7)]
    faces += [(i, (i + 1) % 4, (i + 1) % 4 + 4) for i in range(4)] + [(i, (i + 1) % 4 + 4, i + 4) for i in range(4)]
    return tuple(v[np.array(faces)].ravel().tolist())


def test_a_wall_clipped_by_a_slope_is_its_section_at_the_lidars_plane():
    """A wall 6 m long whose top rises from 1 m to 4 m along it (a ramp's wall): at 2.5 m it stands from
    x = 3 on (oracle: where its top is above 2.5 m); the grid's band keeps its whole plan."""
    from bimnav.grid import obstacle_footprints

    bottom = [(0, 0, 0), (6, 0, 0), (6, 0.2, 0), (0, 0.2, 0)]
    top = [(0, 0, 1), (6, 0, 4), (6, 0.2, 4), (0, 0.2, 1)]
    wall = Wall("w", "ramp wall", "S", box(0, 0, 6, 0.2), 0.0, 4.0, (), False, triangles=_hexahedron(bottom + top))
    building = Building("b", "-", "-", (Storey("S", "L0", 0.0),), (), (), (wall,))
    [cut] = obstacle_footprints(building, "S", 2.5, 2.5, sections=True)
    assert cut.symmetric_difference(box(3, 0, 6, 0.2)).area < 1e-9
    assert [f.area for f in obstacle_footprints(building, "S", 2.5, 2.5)] == pytest.approx([1.2])


def test_the_lidars_plane_meets_what_begins_on_it_not_what_ends_there():
    """Heights a float's width off the plane (3.3 + 0.35 against a transom read at 3.6500000000000004)."""
    from bimnav.grid import obstacle_footprints

    z = 3.3 + 0.35
    transom = Wall("t", "transom", "S", box(0, 0, 1, 0.05), 3.6500000000000004, 3.7, (), False)
    panel = Wall("p", "panel", "S", box(0, 1, 1, 1.02), 3.475, 3.6500000000000004, (), True)
    building = Building("b", "-", "-", (Storey("S", "L0", 3.3),), (), (), (transom, panel))
    [met] = obstacle_footprints(building, "S", z, z, sections=True)
    assert met.equals(transom.footprint)
    assert [f.equals(panel.footprint) for f in obstacle_footprints(building, "S", z, z)] == [True]
