"""The spaces of a reading (bimnav.ifc.spaces): the model's IfcSpaces as IfcOpenShell reads them, rooms
derived where it has none, and what bounds each space, against hand-computed walls."""

from __future__ import annotations

import math

import ifcopenshell
import pytest
from shapely.geometry import Point, box

from bimnav.building import Space, Wall, Window
from bimnav.building.boundaries import GLASS_REACH_M
from bimnav.ifc import load_building
from bimnav.ifc.spaces import bounded_spaces
from conftest import shared_ifc


@pytest.mark.parametrize("name", ["AC20-FZK-Haus.ifc", "ExampleHOM.ifc", "3rooms_Heater_AirTerminal_Table_with_SB.ifc"])
def test_each_ifcspace_comes_with_its_names_and_storey(load_real, name):
    model = ifcopenshell.open(str(shared_ifc(name)))
    spaces = {s.id: s for s in load_real(name).spaces}
    for entity in model.by_type("IfcSpace"):
        space = spaces[entity.GlobalId]
        assert (space.name, space.long_name) == ((entity.Name or "").strip(), (entity.LongName or "").strip())
        storey = entity
        while not storey.is_a("IfcBuildingStorey"):
            storey = storey.Decomposes[0].RelatingObject
        assert space.storey == storey.GlobalId and space.area_m2 > 1.0 and not space.derived


def _space(footprint, storey="L0"):
    return Space("S", "S", "", storey, footprint)


def _wall(footprint, material, glass=False, storey="L0"):
    return Wall(material, material, storey, footprint, 0.0, 3.0, (material,), glass)


def test_a_space_knows_its_walls_and_glazing_from_its_storey_only():
    """A 4 m × 3 m room (14 m of outline): concrete north and south, gypsum east, brick west with a 2 m
    window 5 cm inside it. Glass bounds the outline within GLASS_REACH_M of it: the window's 2 m and,
    at each end, as far as its reach's round cap crosses the outline. A glass wall on another storey
    does not count."""
    room = box(0, 0, 4, 3)
    walls = [_wall(box(-0.1, -0.2, 4.1, 0), "Concrete"), _wall(box(-0.1, 3, 4.1, 3.2), "Concrete"),
             _wall(box(4, -0.1, 4.2, 3.1), "Gypsum"), _wall(box(-0.2, -0.1, 0, 3.1), "Brick"),
             _wall(box(0, 0, 4, 3), "Glass", glass=True, storey="L1")]
    windows = [Window("W", "W", "L0", box(-0.15, 0.5, -0.05, 2.5), 0.9, 2.1)]
    (space,) = bounded_spaces([_space(room)], walls, windows)
    assert space.wall_materials == ("Concrete", "Brick", "Gypsum")  # 8 m, then 3 m each, by name
    cap = math.sqrt(GLASS_REACH_M ** 2 - 0.05 ** 2)
    assert space.glazed_fraction == pytest.approx((2 + 2 * cap) / 14, abs=1e-4)


def test_a_space_on_a_storey_with_nothing_around_it_is_left_as_it_is():
    space = _space(box(0, 0, 2, 2), storey="L9")
    assert bounded_spaces([space], [_wall(box(-0.2, 0, 0, 2), "Concrete")], []) == [space]


def test_a_model_without_ifcspace_gets_rooms_that_inspect_marks_derived(load_real):
    from bimnav.app.exports.inspect_report import building_summary, building_table

    building = load_real("02.ifc")
    assert building.spaces and all(s.derived for s in building.spaces)
    assert [s.name for s in building.spaces] == [f"R-{k:02d}" for k in range(1, len(building.spaces) + 1)]
    summary = building_summary(building)
    assert all(s["derived"] for s in summary["spaces"])
    assert "derived from walls and doors" in building_table(building)
    assert any("rooms derived from the walls and doors" in w for w in building.warnings)


def test_a_model_with_spaces_keeps_them_and_its_foundation_gets_none(load_real):
    building = load_real("duplex.ifc")
    assert not any(s.derived for s in building.spaces)  # T/FDN and Roof have no doors: no rooms there


def test_rooms_are_derived_on_request_in_place_of_the_model_s_or_never(demo_ifc, demo_building):
    derived = load_building(demo_ifc, derive_rooms=True)
    assert all(s.derived for s in derived.spaces) and len(derived.spaces) == len(demo_building.spaces)
    assert any("asked for" in w for w in derived.warnings)
    never = load_building(shared_ifc("02.ifc"), derive_rooms=False)
    assert never.spaces == () and any("no IfcSpace" in w and "room routes are not possible" in w
                                      for w in never.warnings)


def test_derived_rooms_are_joined_by_the_doors_as_spaces_are(tmp_path):
    """The demo building with its spaces replaced by derived rooms: every door that joined two spaces
    joins two derived rooms, and the room planner drives the demo's trip across the floor."""
    from bimnav.ifc.demo import write_demo_building
    from bimnav.navigation import Site

    path = write_demo_building(tmp_path / "demo.ifc")
    real, derived = load_building(path), load_building(path, derive_rooms=True)
    assert sum(len(d.spaces) == 2 for d in derived.doors) == sum(len(d.spaces) == 2 for d in real.doors)
    west, east = (real.space(n).interior_point for n in ("CORRIDOR OUEST", "CORRIDOR EST"))
    start = next(s for s in derived.spaces if s.footprint.contains(Point(*west)))
    goal = next(s for s in derived.spaces if s.footprint.contains(Point(*east)))
    route = Site(derived).planner.route(start.id, goal.id)
    assert route.rooms[0] == start.id and route.rooms[-1] == goal.id and len(route.doors) >= 2
