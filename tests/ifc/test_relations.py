"""IFC relationship queries against the catalog of ../shared/ifc (measured with IfcOpenShell by others):
the doors its space boundaries bind, the doors with an operation type, those filling an opening, the
walls with a material; and against the demo's layout and hand-walked relations."""

from __future__ import annotations

import json
import re

import ifcopenshell
import pytest

from bimnav.building import demo as layout
from bimnav.ifc import relations
from conftest import catalog_rows, shared_ifc

CATALOG = catalog_rows()
ALL_FILES = sorted(CATALOG)


def _numbers(cell: str) -> list[int]:
    return [int(n.replace(",", "")) for n in re.findall(r"[\d,]*\d", cell)]


@pytest.fixture(scope="module")
def model():
    opened: dict[str, ifcopenshell.file] = {}

    def open_(name: str) -> ifcopenshell.file:
        if name not in opened:
            opened[name] = ifcopenshell.open(str(shared_ifc(name)))
        return opened[name]
    return open_


@pytest.mark.parametrize("name", ALL_FILES)
def test_the_space_boundaries_bind_the_doors_the_catalog_counts(model, name):
    f = model(name)
    links = relations.space_boundary_links(f)
    doors = {d.id() for d in f.by_type("IfcDoor")}
    bound = [k for k in links if k in doors]
    expected = _numbers(CATALOG[name]["SB (doors in SB, ≥2 spaces)"])
    assert [len(bound), sum(len(links[k]) >= 2 for k in bound)] == (expected[1:] or [0, 0])
    spaces = {s.GlobalId for s in f.by_type("IfcSpace")}
    assert all(named <= spaces for named in links.values())


@pytest.mark.parametrize("name", ALL_FILES)
def test_doors_have_the_operation_and_host_the_catalog_counts(model, name):
    doors = model(name).by_type("IfcDoor")
    total, *counts = _numbers(CATALOG[name]["IfcDoor (OpType set / fills an opening)"])
    with_operation, filling = counts or (0, 0)
    assert len(doors) == total
    assert sum(relations.door_operation(d) != "NOTDEFINED" for d in doors) == with_operation
    hosts = [relations.host_element(d) for d in doors]
    assert sum(h is not None for h in hosts) == filling
    assert all(h.is_a("IfcElement") for h in hosts if h is not None)


@pytest.mark.parametrize("name", ALL_FILES)
def test_walls_have_the_materials_the_catalog_counts(model, name):
    walls = model(name).by_type("IfcWall")
    with_material, total = _numbers(CATALOG[name]["Wall mat."])
    assert len(walls) == total
    found = [relations.materials_of(w) for w in walls]
    assert sum(bool(names) for names, _ in found) == with_material
    assert all(len(set(names)) == len(names) and "<Unnamed>" not in names for names, _ in found)


def test_glass_is_found_by_material_name(model):
    """04.ifc's plates: 118 of its 123 are of 玻璃 (glass), the catalog says."""
    plates = model("04.ifc").by_type("IfcPlate")
    found = [relations.materials_of(p) for p in plates]
    assert len(plates) == 123 and sum(glass for _, glass in found) == 118
    assert all(("玻璃" in names) == glass for names, glass in found)


def _aggregated(element):
    out = []
    for rel in element.IsDecomposedBy or ():
        for part in rel.RelatedObjects:
            out += [part, *_aggregated(part)]
    return out


@pytest.mark.parametrize("name", ["02.ifc", "tested_sample_project.ifc"])
def test_parts_are_the_aggregated_ones_in_the_file_s_order_and_have_the_curtain_wall_s_storey(model, name):
    f = model(name)
    for curtain in f.by_type("IfcCurtainWall"):
        parts = relations.parts_of(curtain)
        assert parts == sorted(_aggregated(curtain), key=lambda e: e.id()) == relations.parts_of(curtain)
        storey = relations.storey_of(curtain)
        assert storey is not None and storey.is_a("IfcBuildingStorey")
        assert all(relations.storey_of(p) == storey for p in parts)


@pytest.mark.parametrize("name", ["AC20-FZK-Haus.ifc", "duplex.ifc", "ExampleHOM.ifc"])
def test_every_space_and_door_is_on_a_storey_that_holds_it(model, name):
    f = model(name)
    held = {}
    for rel in f.by_type("IfcRelAggregates") + f.by_type("IfcRelContainedInSpatialStructure"):
        parent = rel.RelatingObject if rel.is_a("IfcRelAggregates") else rel.RelatingStructure
        for child in rel.RelatedObjects if rel.is_a("IfcRelAggregates") else rel.RelatedElements:
            held[child.id()] = parent
    for element in f.by_type("IfcSpace") + f.by_type("IfcDoor"):
        parent = held[element.id()]
        while not parent.is_a("IfcBuildingStorey"):
            parent = held[parent.id()]
        assert relations.storey_of(element) == parent


@pytest.mark.parametrize("name", ["Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc", "duplex.ifc"])
def test_the_storey_index_finds_the_storey_that_storey_of_finds_for_every_product(model, name):
    f = model(name)
    index = relations.StoreyIndex(f)
    products = f.by_type("IfcProduct")
    found = [index.storey_of(p) for p in products]
    assert found == [relations.storey_of(p) for p in products]
    assert sum(s is not None for s in found) > 0.9 * len(products)


def test_only_the_demo_s_one_way_door_is_one_way(demo_ifc):
    f = ifcopenshell.open(str(demo_ifc))
    one_way = {d.Name for d in f.by_type("IfcDoor") if relations.is_one_way(d)}
    assert one_way == {d.name for d in layout.DOORS if d.one_way} == {"D15"}


def test_the_demo_s_door_operations_come_from_the_door_or_its_type(demo_ifc):
    f = ifcopenshell.open(str(demo_ifc))
    operations = {d.Name: relations.door_operation(d) for d in f.by_type("IfcDoor")}
    assert operations == {d.name: d.operation for d in layout.DOORS}


def test_properties_are_plain_values_of_the_element_s_sets(model):
    f = model("AC20-FZK-Haus.ifc")
    for space in f.by_type("IfcSpace"):
        found = relations.properties(space)
        json.dumps(found)  # plain values only
        assert all("id" not in values for values in found.values())
    assert any(relations.properties(s) for s in f.by_type("IfcSpace"))
