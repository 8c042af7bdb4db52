"""The ways through (bimnav.ifc.doorways): doors joined to the spaces the model's own space boundaries
name (walked by hand with IfcOpenShell), holes in walls that nothing fills, and openings between spaces
that touch with no wall between them, against hand-computed plans."""

from __future__ import annotations

from pathlib import Path

import ifcopenshell
import pytest
from shapely.geometry import box

from bimnav.building import LinkSource, Space, Storey, Wall
from bimnav.building.passages import CLEAR_M
from bimnav.ifc.context import ReadContext
from bimnav.ifc.doorways import HEADROOM_M, MIN_OPENING_M, read_openings, wall_holes
from conftest import IFC_DIR, shared_ifc

WITH_BOUNDARIES = ["3rooms_Heater_AirTerminal_Table_with_SB.ifc", "AC20-FZK-Haus.ifc", "ExampleHOM.ifc",
                   "duplex.ifc", "Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc"]


def _bound_spaces(model: ifcopenshell.file) -> dict[str, set[str]]:
    """Door GlobalId → the GlobalIds of the IfcSpaces whose space boundaries name it."""
    out: dict[str, set[str]] = {}
    for rel in model.by_type("IfcRelSpaceBoundary"):
        element, space = rel.RelatedBuildingElement, rel.RelatingSpace
        if element is not None and element.is_a("IfcDoor") and space is not None and space.is_a("IfcSpace"):
            out.setdefault(element.GlobalId, set()).add(space.GlobalId)
    return out


@pytest.mark.parametrize("name", WITH_BOUNDARIES)
def test_a_door_two_space_boundaries_name_joins_exactly_those_spaces(load_real, name):
    bound = _bound_spaces(ifcopenshell.open(str(shared_ifc(name))))
    doors = {d.id: d for d in load_real(name).doors}
    joined = {door: spaces for door, spaces in bound.items() if len(spaces) >= 2}
    assert joined
    for door, spaces in joined.items():
        assert set(doors[door].spaces) == spaces and doors[door].link_source is LinkSource.SPACE_BOUNDARY, door
    for door in doors.values():  # no boundary names the rest: geometry, or nothing, joins them
        if door.id not in bound:
            assert door.link_source in (LinkSource.GEOMETRY, LinkSource.NONE)


def test_without_space_boundaries_the_same_openings_are_open_plan_not_room_separation_lines(load_real):
    """The duplex parts its open-plan rooms with room separation lines (VIRTUAL space boundaries)."""
    with_lines, without = load_real("duplex.ifc"), load_real("duplex.ifc", use_space_boundaries=False)
    assert {o.spaces for o in with_lines.openings} == {o.spaces for o in without.openings} != set()
    assert {o.link_source for o in with_lines.openings} == {LinkSource.VIRTUAL_BOUNDARY}
    assert {o.link_source for o in without.openings} == {LinkSource.OPEN_PLAN}
    assert not any(d.link_source is LinkSource.SPACE_BOUNDARY for d in without.doors)


@pytest.mark.parametrize("name", sorted(p.name for p in IFC_DIR.glob("*.ifc")))
def test_the_holes_are_the_openings_voiding_a_wall_that_nothing_fills(name):
    model = ifcopenshell.open(str(IFC_DIR / name))
    voids = {rel.RelatedOpeningElement.id(): rel.RelatingBuildingElement for rel in model.by_type("IfcRelVoidsElement")}
    filled = {rel.RelatingOpeningElement.id() for rel in model.by_type("IfcRelFillsElement")}
    expected = {hole for hole, host in voids.items() if hole not in filled and host.is_a("IfcWall")}
    found = wall_holes(model)
    assert {hole.id() for hole, _ in found} == expected
    assert all(voids[hole.id()] == host for hole, host in found)


def _context() -> ReadContext:
    return ReadContext(ifcopenshell.file(schema="IFC4"), Path("plan.ifc"), use_space_boundaries=True,
                       derive_rooms=None, progress=False)


ROOMS = [Space("a", "1", "Office", "L0", box(0, 0, 4, 3)), Space("b", "2", "Hall", "L0", box(4, 0, 8, 3))]
FLOOR = [Storey("L0", "L0", 0.0)]


def _partition(y0: float, y1: float, z_min: float) -> Wall:
    return Wall("w", "w", "L0", box(3.9, y0, 4.1, y1), z_min, 3.0, ("Gypsum",), False)


def test_two_rooms_that_touch_with_no_wall_open_onto_each_other_all_along():
    context = _context()
    (opening,) = read_openings(context, ROOMS, [], FLOOR)
    assert opening.spaces == ("a", "b") and opening.width_m == pytest.approx(3.0)
    assert opening.centre == pytest.approx((4.0, 1.5)) and opening.link_source is LinkSource.OPEN_PLAN
    assert context.notes and context.notes[0].startswith("1 openings: spaces that touch with no wall")


def test_a_wall_over_part_of_the_stretch_leaves_the_rest_less_its_clearance():
    (opening,) = read_openings(_context(), ROOMS, [_partition(0.0, 1.5, 0.0)], FLOOR)
    # to within the few millimetres the spaces are taken to touch over
    assert opening.width_m == pytest.approx(1.5 - CLEAR_M, abs=0.005)
    assert 1.5 + CLEAR_M < opening.centre[1] < 3.0 and opening.centre[0] == pytest.approx(4.0)


def test_a_header_above_head_height_leaves_the_way_open_and_a_wall_below_it_closes_it():
    (under_header,) = read_openings(_context(), ROOMS, [_partition(0.0, 3.0, HEADROOM_M + 0.1)], FLOOR)
    assert under_header.width_m == pytest.approx(3.0)
    assert read_openings(_context(), ROOMS, [_partition(0.0, 3.0, HEADROOM_M - 0.1)], FLOOR) == []


def test_a_sliver_narrower_than_a_way_through_is_no_opening():
    # a wall over all but MIN_OPENING_M - 0.1 m (its clearance included) of the stretch
    gap = MIN_OPENING_M - 0.1
    context = _context()
    assert read_openings(context, ROOMS, [_partition(0.0, 3.0 - gap - CLEAR_M, 0.0)], FLOOR) == []
    assert context.notes == []
