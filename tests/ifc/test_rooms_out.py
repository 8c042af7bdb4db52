"""Derived rooms written into a copy of the model (bimnav.ifc.rooms_out) and read back: the same rooms,
joined by the doors through the model's own space boundaries, as IfcOpenShell reads the copy."""

from __future__ import annotations

import ifcopenshell
import pytest

from bimnav.errors import BimnavError
from bimnav.ifc import load_building
from bimnav.ifc.rooms_out import DESCRIPTION, write_rooms
from conftest import shared_ifc


def test_derived_rooms_written_into_a_copy_read_back_as_the_model_s_own_spaces(tmp_path):
    """04.ifc (Villa Savoye) has one IfcSpace; bimnav derives 21 rooms on its other storeys. Written
    into a copy as IfcSpace with space boundaries, and the copy read back without deriving: the same
    rooms (IoU >= 0.95), and the doors join them through the model's own space boundaries."""
    source = shared_ifc("04.ifc")
    before = source.read_bytes()
    building = load_building(source)
    derived = {s.name: s for s in building.spaces if s.derived}
    copy = write_rooms(source, tmp_path / "04-rooms.ifc", building)
    assert source.read_bytes() == before  # the user's file is never touched
    back = load_building(copy, derive_rooms=False)
    written = {s.name: s for s in back.spaces if s.name in derived}
    assert set(written) == set(derived) and not any(s.derived for s in back.spaces)
    for name, room in derived.items():
        assert room.footprint.intersection(written[name].footprint).area / \
            room.footprint.union(written[name].footprint).area >= 0.95
    names = {s.id: s.name for s in building.spaces} | {s.id: s.name for s in back.spaces}
    joins = {d.id: {names[s] for s in d.spaces} for d in building.doors if len(d.spaces) == 2}
    assert joins and all({names[s] for s in d.spaces} == joins[d.id] for d in back.doors if d.id in joins)
    model = ifcopenshell.open(str(copy))
    boundaries = [b for b in model.by_type("IfcRelSpaceBoundary") if b.RelatingSpace.Name in derived]
    assert {b.RelatedBuildingElement.is_a() for b in boundaries} >= {"IfcDoor"}


def test_the_copy_is_never_the_model_itself(tmp_path, load_real):
    with pytest.raises(BimnavError, match="copy"):
        write_rooms(shared_ifc("02.ifc"), shared_ifc("02.ifc"), load_real("02.ifc"))


def test_the_demo_s_derived_rooms_go_into_a_copy_bounded_by_the_doors_of_the_layout(demo_ifc, tmp_path):
    """The demo read with derived rooms: each written as an IfcSpace of its storey, bounded (as IfcOpenShell
    reads the copy) by the doors the layout gives the room of the plan it lies in."""
    import ifcopenshell.util.element
    from shapely.geometry import box

    from bimnav.building import demo as layout

    derived = load_building(demo_ifc, derive_rooms=True)
    rooms = [s for s in derived.spaces if s.derived]
    copy = write_rooms(demo_ifc, tmp_path / "rooms.ifc", derived)
    model = ifcopenshell.open(str(copy))
    written = {s.Name: s for s in model.by_type("IfcSpace") if s.Description == DESCRIPTION}
    assert set(written) == {r.name for r in rooms} and len(rooms) == len(layout.ROOMS)
    (storey,) = model.by_type("IfcBuildingStorey")
    for room in rooms:
        inside = room.footprint.representative_point()
        (plan,) = [r for r in layout.ROOMS if box(r.x0, r.y0, r.x1, r.y1).contains(inside)]
        space = written[room.name]
        assert ifcopenshell.util.element.get_aggregate(space) == storey
        doors = {b.RelatedBuildingElement.Name for b in model.by_type("IfcRelSpaceBoundary")
                 if b.RelatingSpace == space and b.RelatedBuildingElement.is_a("IfcDoor")}
        assert doors == {d.name for d in layout.DOORS if plan.number in d.rooms}, plan.name


def test_nothing_to_write_is_said(demo_building, demo_ifc, tmp_path):
    with pytest.raises(BimnavError, match="no derived rooms to write"):
        write_rooms(demo_ifc, tmp_path / "copy.ifc", demo_building)
    assert not (tmp_path / "copy.ifc").exists()
