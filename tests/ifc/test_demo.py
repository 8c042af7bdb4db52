"""The demo building (bimnav.ifc.demo), written as IFC: IfcOpenShell reads in it what its layout says,
bimnav reads it back whole, and its as-built variant (``bimnav demo-building DESIGN.ifc --as-built
ASBUILT.ifc``) differs from the design by exactly what the layout says (a wall not built, an extra
partition, pallets against a door and in a corridor), keeps every other element under its GlobalId, and
one difference is on the design's route from CORRIDOR OUEST to CORRIDOR EST."""

from __future__ import annotations

import math

import ifcopenshell
import ifcopenshell.util.element
import pytest

from bimnav.building import LinkSource, WallKind
from bimnav.building import demo as layout
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Site
from conftest import bimnav_cli


def test_ifcopenshell_reads_in_the_file_the_rooms_doors_and_storeys_of_the_layout(tmp_path):
    model = ifcopenshell.open(str(write_demo_building(tmp_path / "demo.ifc", upper_floor=True)))
    assert model.schema == "IFC4"
    spaces = {(s.Name, s.LongName) for s in model.by_type("IfcSpace")}
    assert spaces == {(r.number, r.name) for r in layout.ROOMS + layout.UPPER_ROOMS}
    assert {d.Name for d in model.by_type("IfcDoor")} == {d.name for d in layout.DOORS + layout.UPPER_DOORS}
    assert {s.Name for s in model.by_type("IfcBuildingStorey")} == {layout.STOREY_NAME, layout.UPPER_STOREY_NAME}
    walls = {w.Name: w for w in model.by_type("IfcWall")}
    assert set(walls) == {w.name for w in layout.WALLS + layout.UPPER_WALLS}
    for wall in layout.WALLS:
        names = [m.Name for m in ifcopenshell.util.element.get_materials(walls[wall.name])]
        assert names == list(layout.MATERIALS[wall.material]), wall.name


def test_every_room_comes_back_with_its_number_name_and_area(demo_building):
    rooms = {s.name: s for s in demo_building.spaces}
    assert set(rooms) == {r.number for r in layout.ROOMS}
    storey = demo_building.storey(layout.STOREY_NAME)
    for spec in layout.ROOMS:
        space = rooms[spec.number]
        assert space.long_name == spec.name
        assert space.storey == storey.id
        inset = 2 * 0.15
        assert space.area_m2 == pytest.approx((spec.x1 - spec.x0 - inset) * (spec.y1 - spec.y0 - inset), rel=1e-6)
    assert demo_building.space("CORRIDOR OUEST").name == "B-100"
    assert demo_building.space("CORRIDOR EST").name == "B-101"


def test_every_door_comes_back_with_its_rooms_swing_operation_and_size(demo_building):
    numbers = {s.id: s.name for s in demo_building.spaces}
    doors = {d.name: d for d in demo_building.doors}
    assert set(doors) == {d.name for d in layout.DOORS}
    for spec in layout.DOORS:
        door = doors[spec.name]
        assert {numbers[s] for s in door.spaces} == set(spec.rooms), spec.name
        assert door.link_source is LinkSource.SPACE_BOUNDARY
        assert door.operation == spec.operation
        assert door.width_m == pytest.approx(spec.width_m)
        assert door.one_way == spec.one_way
        swings = spec.swing_room is not None and "DOUBLE_SWING" not in spec.operation
        assert (numbers.get(door.swing_space) if door.swing_space else None) == (spec.swing_room if swings else None)
        # The centre sits on the host wall's axis, within the door lining's depth.
        assert math.dist(door.centre, spec.centre) < 0.06, spec.name
        assert door.host_wall is not None


def test_geometry_alone_finds_the_same_links_as_the_space_boundaries(demo_ifc, demo_building):
    from_geometry = load_building(demo_ifc, use_space_boundaries=False)
    by_id = {d.id: d for d in from_geometry.doors}
    for door in demo_building.doors:
        other = by_id[door.id]
        assert other.link_source is LinkSource.GEOMETRY
        assert set(other.spaces) == set(door.spaces)
        assert other.swing_space == door.swing_space


def test_wall_materials_and_glass_come_back(demo_building):
    walls = {w.name: w for w in demo_building.walls if w.kind is WallKind.WALL}
    assert set(walls) == {w.name for w in layout.WALLS}
    for spec in layout.WALLS:
        wall = walls[spec.name]
        assert wall.materials == tuple(dict.fromkeys(layout.MATERIALS[spec.material]))
        assert wall.is_glass == (spec.material == "glass")
        assert wall.z_min_m == pytest.approx(0.0) and wall.z_max_m == pytest.approx(layout.WALL_HEIGHT_M)
        length = math.dist(spec.start, spec.end) + layout.EXTERIOR_THICKNESS_M
        assert wall.footprint.area == pytest.approx(length * spec.thickness_m, rel=1e-6)


def test_the_curtain_wall_is_glass_panels_between_metal_mullions(demo_building):
    parts = [w for w in demo_building.walls if w.parent is not None]
    panels = [w for w in parts if w.kind is WallKind.CURTAIN_PANEL]
    mullions = [w for w in parts if w.kind is WallKind.CURTAIN_MULLION]
    assert len(panels) == 20 and len(mullions) == 21
    assert all(p.is_glass and p.materials == ("Glass",) for p in panels)
    assert not any(m.is_glass for m in mullions)
    span = sum(p.footprint.bounds[2] - p.footprint.bounds[0] for p in panels)
    assert span == pytest.approx(26.0 - 20 * layout.CURTAIN_MULLION_SIZE_M[0], abs=1e-6)  # half mullions at the ends


def test_rooms_know_what_bounds_them(demo_building):
    sud = demo_building.space("CORRIDOR SUD")
    # 26 m of curtain wall (less the room's wall-face inset) over a 2 × (25.7 + 2.7) m outline.
    assert sud.glazed_fraction == pytest.approx(25.7 / (2 * (25.7 + 2.7)), abs=0.02)
    assert "Glass" in sud.wall_materials
    assert demo_building.space("BUREAU 202").glazed_fraction == 0.0
    assert "Verre trempé" in demo_building.space("SALLE DE REUNION").wall_materials
    assert demo_building.space("CORRIDOR OUEST").wall_materials == ("Concrete",)


def test_the_rest_of_the_model_comes_back(demo_building):
    assert len(demo_building.columns) == len(layout.COLUMNS)
    assert all(c.materials == ("Concrete",) for c in demo_building.columns)
    assert len(demo_building.windows) == len(layout.WINDOWS)
    (stair,) = demo_building.vertical_connections
    assert stair.kind == "stair"
    assert stair.footprint.bounds == pytest.approx(layout.STAIR_FOOTPRINT)
    assert demo_building.warnings == ()


def test_the_demo_file_is_the_same_every_time(tmp_path):
    a = write_demo_building(tmp_path / "a.ifc").read_text().split("DATA;", 1)[1]
    b = write_demo_building(tmp_path / "b.ifc").read_text().split("DATA;", 1)[1]
    assert a == b


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    where = tmp_path_factory.mktemp("as-built")
    out = bimnav_cli("demo-building", where / "design.ifc", "--as-built", where / "asbuilt.ifc")
    assert out.returncode == 0, out.stderr
    return load_building(where / "design.ifc"), load_building(where / "asbuilt.ifc")


def test_the_as_built_walls_differ_by_the_wall_not_built_and_the_extra_partition(both):
    design, as_built = both
    walls = {w.id: w.name for w in design.walls}
    built = {w.id: w.name for w in as_built.walls}
    assert sorted(walls[i] for i in set(walls) - set(built)) == [layout.AS_BUILT_NOT_BUILT]
    assert sorted(built[i] for i in set(built) - set(walls)) == [w.name for w in layout.AS_BUILT_EXTRA_WALLS]
    assert {s.id for s in design.spaces} == {s.id for s in as_built.spaces}
    assert {d.id for d in design.doors} == {d.id for d in as_built.doors}


def test_the_as_built_site_has_the_pallets_and_the_design_does_not(both):
    design, as_built = both
    pallets = {b.name for b in layout.AS_BUILT_BOXES}
    assert pallets <= {b.name for b in as_built.scenario.boxes}
    assert not pallets & {b.name for b in design.scenario.boxes}
    door = as_built.door(layout.AS_BUILT_BLOCKED_DOOR)
    against = next(b for b in as_built.scenario.boxes if b.name == "PALLETS-D04")
    assert abs(against.centre[0] - door.centre[0]) < 1.5 and abs(against.centre[1] - door.centre[1]) < 0.5


def test_the_design_route_from_corridor_ouest_to_corridor_est_meets_a_difference(both):
    design, as_built = both
    site = Site(design)
    route = site.planner.route(design.space("CORRIDOR OUEST").id, design.space("CORRIDOR EST").id)
    assert "HALL CENTRAL" in {design.space(r).long_name for r in route.rooms}
    planned, built = site.grid(), Site(as_built).grid()
    assert planned.frame == built.frame  # the twin of the as-built floor lines up with the design's map
    partition = planned.frame.to_cell(22.0, 10.5)  # the extra partition, in the hall's middle
    assert not planned.occupied[partition] and built.occupied[partition]
    gone = planned.frame.to_cell(18.0, 17.0)  # the partition not built
    assert planned.occupied[gone] and not built.occupied[gone]
