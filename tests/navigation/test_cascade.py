"""The cascade: room routes become grid paths that stay in free space and cross only their doors."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from bimnav.geometry.polygons import union_footprints
from bimnav.grid import build_occupancy_grid, door_opening
from bimnav.navigation import Site
from bimnav.navigation.cascade import PlanningGrid, plan_basic, plan_cascade


def _walls_without_openings(building, storey):
    """Walls the robot could hit (those in its 0.05–1.0 m band; a bulkhead above a corridor is
    not one), less the door openings and the doorways without a door."""
    floor = building.storey(storey).elevation_m
    walls = union_footprints(w.footprint for w in building.walls
                             if w.storey == storey and w.z_max_m > floor + 0.05 and w.z_min_m < floor + 1.0)
    openings = union_footprints(door_opening(d) for d in building.passages if d.storey == storey and d.cuts_wall)
    return walls.difference(openings)


def _assert_clear(path, planning, solid):
    assert not planning.grid.occupied[path.cells[:, 0], path.cells[:, 1]].any()
    assert not shapely.contains_xy(solid, path.points[:, 0], path.points[:, 1]).any()
    assert np.abs(np.diff(path.cells, axis=0)).max() <= 1  # connected, cell to neighbouring cell


def test_demo_cascade_follows_the_route_and_basic_mode_crosses_the_hazard(demo_building):
    site = Site(demo_building)
    hall = site.set_hazard("HALL CENTRAL")
    route = site.planner.route("CORRIDOR OUEST", "CORRIDOR EST")
    planning = PlanningGrid.from_grid(build_occupancy_grid(demo_building))
    solid = _walls_without_openings(demo_building, hall.storey)
    semantic = plan_cascade(route, demo_building, planning)
    _assert_clear(semantic, planning, solid)
    assert semantic.widened == 0
    assert not shapely.contains_xy(hall.footprint, semantic.points[:, 0], semantic.points[:, 1]).any()
    start, goal = route.waypoints[0], route.waypoints[-1]
    basic = plan_basic(planning, (start.x, start.y), (goal.x, goal.y))
    _assert_clear(basic, planning, solid)
    assert shapely.contains_xy(hall.footprint, basic.points[:, 0], basic.points[:, 1]).any()  # paper Fig. 11
    assert basic.length_m < semantic.length_m
    assert semantic.searched_cells < basic.searched_cells


@pytest.mark.parametrize("name", ["Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc", "AC20-FZK-Haus.ifc"])
def test_a_grid_path_joins_every_two_rooms_a_door_links(load_real, name):
    building = load_real(name)
    planner = Site(building).planner
    pairs = {}
    for passage in planner.map.passages.values():
        if not passage.connector:  # a stair is no grid path on one storey
            pairs.setdefault(frozenset((passage.tail, passage.head)), passage)
    by_storey = {}
    for passage in pairs.values():
        by_storey.setdefault(building.space(passage.tail).storey, []).append(passage)
    checked = 0
    for storey, passages in by_storey.items():
        planning = PlanningGrid.from_grid(build_occupancy_grid(building, storey))
        solid = _walls_without_openings(building, storey)
        for passage in passages:
            route = planner.route(passage.tail, passage.head)
            path = plan_cascade(route, building, planning)
            _assert_clear(path, planning, solid)
            a, b = building.space(passage.tail).footprint, building.space(passage.head).footprint
            assert a.buffer(1.6).contains(shapely.Point(path.points[0]))
            assert b.buffer(1.6).contains(shapely.Point(path.points[-1]))
            checked += 1
    assert checked == len(pairs) and checked >= 3
