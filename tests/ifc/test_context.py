"""What a reading shares (bimnav.ifc.context): the unit, the warnings' lines, how an element is named."""

from __future__ import annotations

from pathlib import Path

import ifcopenshell
import ifcopenshell.api.root
import pytest

from bimnav.ifc.context import SHOWN, ReadContext, label, problem_line, unique
from conftest import IFC_DIR, shared_ifc


def _context(name: str) -> ReadContext:
    path = shared_ifc(name)
    return ReadContext(ifcopenshell.open(str(path)), path, use_space_boundaries=True, derive_rooms=None,
                       progress=False)


PREFIXES = {None: 1.0, "DECI": 0.1, "CENTI": 0.01, "MILLI": 0.001}


@pytest.mark.parametrize("name", sorted(p.name for p in IFC_DIR.glob("*.ifc")))
def test_the_unit_is_the_length_unit_the_project_assigns_in_metres(name):
    context = _context(name)
    (project,) = context.file.by_type("IfcProject")
    (length,) = [u for u in project.UnitsInContext.Units if getattr(u, "UnitType", None) == "LENGTHUNIT"]
    assert length.is_a("IfcSIUnit") and length.Name == "METRE"
    assert context.scale == pytest.approx(PREFIXES[length.Prefix]) and context.notes == []


def test_family_house_is_drawn_in_millimetres():
    assert _context("FamilyHouse_AC13.ifc").scale == pytest.approx(0.001)


def test_a_model_whose_unit_cannot_be_read_is_read_in_metres_and_says_so():
    model = ifcopenshell.file(schema="IFC4")
    project = ifcopenshell.api.root.create_entity(model, ifc_class="IfcProject", name="a foot of nothing")
    # a foot with no conversion factor: how long it is cannot be known
    project.UnitsInContext = model.createIfcUnitAssignment(
        [model.createIfcConversionBasedUnit(None, "LENGTHUNIT", "foot", None)])
    context = ReadContext(model, Path("x.ifc"), use_space_boundaries=True, derive_rooms=None, progress=None)
    assert context.scale == 1.0 and context.notes == ["the model's length unit cannot be read; assuming metres"]


@pytest.mark.parametrize("count", [1, SHOWN, SHOWN + 1, 12])
def test_a_warning_names_the_first_elements_and_counts_the_rest(count):
    names = [f"IfcDoor d{i}" for i in range(count)]
    line = problem_line("doors without geometry", names)
    assert line.startswith(f"{count} doors without geometry: IfcDoor d0")
    assert sum(f"d{i}" in line for i in range(count)) == min(count, SHOWN)
    assert line.endswith(f"(+{count - SHOWN} more)") == (count > SHOWN)


def test_what_the_readers_find_comes_after_the_notes_one_line_per_kind_in_order():
    context = _context("ExampleHOM.ifc")
    doors = context.file.by_type("IfcDoor")
    context.notes.append("a note")
    context.problem("doors in no wall opening (no host wall)", doors[0])
    context.problem("spaces without geometry (skipped)", doors[1])
    context.problem("doors in no wall opening (no host wall)", doors[2])
    assert [w.split(":")[0] for w in context.warnings()] == [
        "a note", "2 doors in no wall opening (no host wall)", "1 spaces without geometry (skipped)"]


def test_an_element_is_named_by_class_name_and_globalid():
    model = ifcopenshell.open(str(shared_ifc("ExampleHOM.ifc")))
    space = model.by_type("IfcSpace")[0]
    assert label(space) == f"IfcSpace {space.Name!r} ({space.GlobalId})"
    space.Name = None
    assert label(space) == f"IfcSpace {space.GlobalId}"


def test_an_element_on_no_storey_is_said_and_on_one_is_not():
    context = _context("ExampleHOM.ifc")
    space = context.file.by_type("IfcSpace")[0]
    assert context.storey_id(space) == space.Decomposes[0].RelatingObject.GlobalId and not context.problems
    orphan = ifcopenshell.api.root.create_entity(context.file, ifc_class="IfcWall", name="orphan")
    assert context.storey_id(orphan) is None
    assert context.problems["not on any storey"] == [label(orphan)]


def test_unique_keeps_the_first_of_each_in_order():
    assert unique(["b", "a", "b", "c", "a"]) == ["b", "a", "c"] and unique([]) == []
