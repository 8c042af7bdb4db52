"""Openings: ways between spaces that are not doors, found where two spaces touch with no wall between."""

from __future__ import annotations

from shapely.geometry import box

from bimnav.building import LinkSource, Space
from bimnav.building.passages import OPENING, openings
from conftest import shared_ifc
from small_buildings import two_rooms


def _pair(gap_m=0.0):
    return (Space("a", "1", "Office", "L0", box(0, 0, 4, 4)), Space("b", "2", "Hall", "L0", box(4 + gap_m, 0, 8, 4)))


def test_spaces_that_touch_with_nothing_between_are_joined_along_the_whole_stretch():
    (found,) = openings(_pair(), [], min_width_m=0.5)
    assert found.spaces == ("a", "b") and found.operation == OPENING and found.link_source is LinkSource.OPEN_PLAN
    assert found.centre == (4.0, 2.0) and found.width_m == 4.0 and abs(found.normal[0]) == 1.0


def test_a_wall_a_gap_or_another_storey_leaves_no_opening():
    a, b = _pair()
    assert openings([a, b], [("L0", box(3.95, 0, 4.05, 4))], min_width_m=0.5) == []  # a wall along it
    assert openings(list(_pair(gap_m=0.2)), [], min_width_m=0.5) == []  # drawn to the faces of a wall
    assert openings([a, Space("b", "2", "Hall", "L1", b.footprint)], [], min_width_m=0.5) == []
    assert openings([a, b], [("L1", box(3.95, 0, 4.05, 4))], min_width_m=0.5)  # a wall upstairs: no matter


def test_a_stretch_narrower_than_the_minimum_is_a_sliver():
    a, b = _pair()
    walls = [("L0", box(3.95, 0, 4.05, 1.8)), ("L0", box(3.95, 2.2, 4.05, 4))]  # a 0.4 m gap, less 2 × 5 cm
    assert openings([a, b], walls, min_width_m=0.5) == []
    assert [round(d.width_m, 2) for d in openings([a, b], walls, min_width_m=0.25)] == [0.3]


def test_the_demo_and_walled_rooms_have_none(demo_building):
    assert demo_building.openings == ()
    assert two_rooms().openings == ()


def test_office_a_s_corridor_opens_into_the_open_office_under_a_header(load_real):
    """Office_A joins many spaces without a door; one wall over such a way starts at 2.6 m (a header):
    a robot drives under it, so the two spaces are joined."""
    building = load_real("Office_A_20110811.ifc")
    corridor, office = building.space("121 · CORRIDOR"), building.space("140 · OPEN OFFICE")
    joined = [o for o in building.openings if set(o.spaces) == {corridor.id, office.id}]
    assert len(joined) == 1 and joined[0].width_m > 1.0
    assert building.door(joined[0].id) is joined[0]  # found like a door, by id or label
    assert any("openings" in w for w in building.warnings)


def test_inspect_lists_the_openings_apart_from_the_doors(load_real):
    from bimnav.app.exports.inspect_report import building_summary, building_table

    building = load_real("AC20-FZK-Haus.ifc")
    summary = building_summary(building)
    assert len(summary["doors"]) == len(building.doors) and len(summary["openings"]) == len(building.openings) > 0
    assert all(o["link_source"] == "virtual_boundary" and len(o["spaces"]) == 2 for o in summary["openings"])
    assert f"Openings ({len(building.openings)})" in building_table(building)


def test_spaces_that_meet_at_a_corner_only_are_not_joined():
    a = Space("a", "1", "Office", "L0", box(0, 0, 4, 4))
    diagonal = Space("c", "3", "Store", "L0", box(4, 4, 6, 6))  # touches a at the point (4, 4)
    assert openings([a, diagonal], [], min_width_m=0.5) == []


def _unfilled_wall_holes(path):
    """Every IfcOpeningElement cut in a wall that no door or window fills, read here with IfcOpenShell."""
    import ifcopenshell

    model = ifcopenshell.open(str(path))
    return {hole.GlobalId for hole in model.by_type("IfcOpeningElement")
            if not hole.HasFillings and hole.VoidsElements
            and hole.VoidsElements[0].RelatingBuildingElement.is_a("IfcWall")}


def test_a_hole_in_a_wall_from_the_floor_up_is_a_doorway_and_the_grid_opens_it(load_real):
    """Office_A has 10 unfilled openings; 9 cut walls. Two run from a floor to over 2 m and are 1.2 m
    wide (into the lift shaft, on each level): doorways. The others are serving hatches (0.06–1.42 m
    above a floor) and ducts of 12 cm: no way through."""
    from bimnav.grid import build_occupancy_grid

    building = load_real("Office_A_20110811.ifc")
    doorways = [o for o in building.openings if o.link_source == LinkSource.WALL_OPENING]
    holes = _unfilled_wall_holes(shared_ifc("Office_A_20110811.ifc"))
    assert len(holes) == 9 and {o.id for o in doorways} <= holes
    assert {o.id for o in doorways} == {"27TOPmxCrDgPimmYCM5z6f", "27TOPmxCrDgPimmYCM5z4z"}
    lift = next(o for o in doorways if o.id == "27TOPmxCrDgPimmYCM5z6f")
    assert {building.space(s).long_name for s in lift.spaces} == {"CORRIDOR", "ELEV"}
    assert 1.1 < lift.width_m < 1.3 and lift.host_wall is not None
    grid = build_occupancy_grid(building, lift.storey)
    row, col = grid.frame.to_cell(*lift.centre)
    assert not grid.occupied[row, col]  # the wall is cut where the doorway is, as at a door
    assert any("doorways without a door" in w for w in building.warnings)


def test_openings_along_the_model_s_room_separation_lines_say_so(load_real):
    """Revit (Office_A, duplex) and ArchiCAD (FZK-Haus) mark the lines between open-plan spaces as
    VIRTUAL space boundaries. The openings found from geometry alone are the same ways; with the
    boundaries read, each says it lies along them, and both its spaces carry such boundaries."""
    import ifcopenshell

    for name, count in (("Office_A_20110811.ifc", 12), ("duplex.ifc", 7), ("AC20-FZK-Haus.ifc", 3)):
        building, plain = load_real(name), load_real(name, use_space_boundaries=False)
        virtual = [o for o in building.openings if o.link_source == LinkSource.VIRTUAL_BOUNDARY]
        assert len(virtual) == count, name
        unwalled = {(o.spaces, o.centre) for o in plain.openings if o.link_source == LinkSource.OPEN_PLAN}
        assert {(o.spaces, o.centre) for o in virtual} <= unwalled
        model = ifcopenshell.open(str(shared_ifc(name)))
        with_virtual = {b.RelatingSpace.GlobalId for b in model.by_type("IfcRelSpaceBoundary")
                        if b.PhysicalOrVirtualBoundary == "VIRTUAL"}
        assert all(set(o.spaces) <= with_virtual for o in virtual), name
