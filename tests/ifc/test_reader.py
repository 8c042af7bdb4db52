"""bimnav reads the public models in ../shared/ifc, checked against an IfcOpenShell query of the same
file, their catalog and their plans; what a model lacks is said, and a broken file is one clear error."""

from __future__ import annotations

import json

import ifcopenshell
import ifcopenshell.api.aggregate
import ifcopenshell.api.context
import ifcopenshell.api.project
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.api.unit
import pytest

from bimnav.building import LinkSource
from bimnav.errors import IfcFileError
from bimnav.ifc import load_building
from conftest import IFC_DIR, bimnav_cli, bimnav_process, catalog_rows, leading_int, shared_ifc

CATALOG = catalog_rows()
ALL_FILES = sorted(CATALOG)


@pytest.mark.parametrize("name", ALL_FILES)
def test_inspect_json_runs_and_counts_the_catalogs_spaces(name):
    out = bimnav_cli("inspect", shared_ifc(name), "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    row = CATALOG[name]
    assert report["schema"] == row["Schema"]
    modelled = [s for s in report["spaces"] if not s["derived"]]  # the rest bimnav found from walls and doors
    assert len(modelled) == leading_int(row["IfcSpace (Name / LongName set)"])
    assert len(report["storeys"]) == leading_int(row["Storeys"])
    assert len(report["doors"]) == leading_int(row["IfcDoor (OpType set / fills an opening)"])
    walls = leading_int(row["IfcWall total (StandardCase)"])
    assert report["walls"]["count"] >= walls
    if not modelled:
        assert report["walls"]["count"] > 0
        assert report["spaces"] and any("rooms derived from the walls and doors" in w for w in report["warnings"])
    for door in report["doors"]:
        assert door["link_source"] in {"space_boundary", "geometry", "none"}


def test_office_a_links_the_doors_its_space_boundaries_join(load_real):
    building = load_real("Office_A_20110811.ifc")
    linked = [d for d in building.doors if len(d.spaces) >= 2]
    assert len(linked) >= 85  # the catalog counts 87 doors bound to two or more spaces
    assert sum(d.link_source is LinkSource.SPACE_BOUNDARY for d in linked) >= 85


@pytest.mark.parametrize("name", ["Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc"])
def test_geometry_finds_the_links_the_space_boundaries_record(load_real, name):
    recorded = {d.id: set(d.spaces) for d in load_real(name).doors
                if d.link_source is LinkSource.SPACE_BOUNDARY and len(d.spaces) == 2}
    found = {d.id: set(d.spaces) for d in load_real(name, use_space_boundaries=False).doors}
    agree = sum(found[k] == v for k, v in recorded.items())
    assert len(recorded) >= 70
    assert agree >= 0.95 * len(recorded)


# FamilyHouse_AC13 has no space boundaries. Read off its plan (rendered per storey, doors
# labelled): 15 doors join two rooms; the other 6 are in the envelope and open to the outside.
# Spaces by Name: 003 Entry, 004 WC, 005 Utility Room, 006 Fireplace Room, 007 Bathroom,
# 008 Sauna, 009 Walk-in Closet, 010 Boiler Room, 011 Garage, 024 Hall (1. Floor);
# 012/013/014 Bedroom, 015 Walk-in Closet, 017 WC, 019 Hall (2. Floor).
FAMILY_HOUSE_PLAN = {
    "DOO - 039": {"006", "024"}, "DOO - 027": {"009", "005"}, "DOO - 038": {"006", "025"},
    "DOO - 028": {"007", "006"}, "DOO - 026": {"005", "007"}, "DOO - 030": {"008", "007"},
    "DOO - 023": {"004", "024"}, "DOO - 022": {"024", "003"}, "DOO - 025": {"024", "005"},
    "DOO - 037": {"019", "012"}, "DOO - 033": {"014", "019"}, "DOO - 034": {"015", "014"},
    "DOO - 035": {"015", "014"}, "DOO - 032": {"019", "013"}, "DOO - 031": {"017", "019"},
    # exterior doors: the room inside only
    "DOO - 013": {"003"}, "DOO - 012": {"005"}, "DOO - 015": {"010"}, "DOO - 020": {"011"},
    "DOO - 017": {"011"}, "DOO - 018": {"006"},
}


def test_family_house_doors_are_linked_from_geometry_as_its_plan_shows(load_real):
    building = load_real("FamilyHouse_AC13.ifc")
    names = {s.id: s.name for s in building.spaces}
    found = {d.name: {names[s] for s in d.spaces} for d in building.doors}
    assert all(d.link_source in (LinkSource.GEOMETRY,) for d in building.doors)
    assert found == FAMILY_HOUSE_PLAN
    assert sum(len(v) == 2 for v in found.values()) == 15


@pytest.mark.parametrize(("name", "minimum"), [("02.ifc", 324), ("04.ifc", 100), ("tested_sample_project.ifc", 12)])
def test_curtain_wall_glass_shows_up_as_glass_walls(load_real, name, minimum):
    building = load_real(name)
    glass_panels = [w for w in building.walls if w.is_glass and w.parent is not None]
    assert len(glass_panels) >= minimum
    assert all(not w.footprint.is_empty for w in glass_panels)


def test_units_are_converted_to_metres(load_real):
    # FamilyHouse is authored in millimetres: its rooms are house-sized in metres.
    areas = [s.area_m2 for s in load_real("FamilyHouse_AC13.ifc").spaces]
    assert 2.0 < min(areas) and max(areas) < 80.0
    doors = load_real("FamilyHouse_AC13.ifc").doors
    assert all(0.6 < d.width_m < 3.5 for d in doors)


def test_door_operation_comes_from_the_type_when_the_door_has_none(load_real):
    # IFC2X3 doors carry no OperationType; Office_A has it on every IfcDoorStyle.
    operations = {d.operation for d in load_real("Office_A_20110811.ifc").doors}
    assert "NOTDEFINED" not in operations and operations
    assert IFC_DIR.exists()


def _parts(element):
    """Every part aggregated under ``element``, walking IfcRelAggregates by hand."""
    out = []
    for rel in element.IsDecomposedBy or ():
        for part in rel.RelatedObjects:
            out += [part, *_parts(part)]
    return out


@pytest.mark.parametrize("name", ALL_FILES)
def test_the_building_holds_each_storey_space_door_and_wall_the_model_has(load_real, name):
    """The oracle: IfcOpenShell's own query of the file; a wall is an IfcWall or a panel or mullion of a
    curtain wall, a space an IfcSpace, each with a representation."""
    model = ifcopenshell.open(str(shared_ifc(name)))
    building = load_real(name)
    drawn = [e for e in model.by_type("IfcSpace") if e.Representation is not None]
    parts = [p for c in model.by_type("IfcCurtainWall") for p in _parts(c) if p.is_a("IfcPlate") or p.is_a("IfcMember")]
    walls = [e for e in [*model.by_type("IfcWall"), *parts] if e.Representation is not None]
    assert {s.id for s in building.storeys} == {e.GlobalId for e in model.by_type("IfcBuildingStorey")}
    assert {s.id for s in building.spaces if not s.derived} == {e.GlobalId for e in drawn}
    assert {d.id for d in building.doors} == {e.GlobalId for e in model.by_type("IfcDoor")}
    assert sorted(w.id for w in building.walls) == sorted(e.GlobalId for e in walls)
    assert len(building.storeys) == leading_int(CATALOG[name]["Storeys"])
    elevations = [s.elevation_m for s in building.storeys]
    assert elevations == sorted(elevations)


def _incomplete_model(path):
    """A model with a storey, a space with no geometry and a door in no wall."""
    f = ifcopenshell.api.project.create_file(version="IFC4")
    project = ifcopenshell.api.root.create_entity(f, ifc_class="IfcProject", name="incomplete")
    ifcopenshell.api.unit.assign_unit(f, units=[ifcopenshell.api.unit.add_si_unit(f, unit_type="LENGTHUNIT")])
    ifcopenshell.api.context.add_context(f, context_type="Model")
    storey = ifcopenshell.api.root.create_entity(f, ifc_class="IfcBuildingStorey", name="L0")
    ifcopenshell.api.aggregate.assign_object(f, products=[storey], relating_object=project)
    space = ifcopenshell.api.root.create_entity(f, ifc_class="IfcSpace", name="Ghost room")
    ifcopenshell.api.aggregate.assign_object(f, products=[space], relating_object=storey)
    door = ifcopenshell.api.root.create_entity(f, ifc_class="IfcDoor", name="Lonely door")
    ifcopenshell.api.spatial.assign_container(f, products=[door], relating_structure=storey)
    f.write(str(path))
    return path


def test_what_a_model_lacks_is_a_warning_naming_the_elements(tmp_path):
    building = load_building(_incomplete_model(tmp_path / "incomplete.ifc"))
    text = "\n".join(building.warnings)
    assert "spaces without geometry" in text and "Ghost room" in text
    assert "no host wall" in text and "Lonely door" in text
    assert len(building.doors) == 1 and building.spaces == ()
    out = bimnav_process("inspect", tmp_path / "incomplete.ifc", "--json", timeout=120)
    assert out.returncode == 0 and "Ghost room" in out.stdout


def test_a_broken_file_is_one_error_naming_it_and_nothing_is_kept(tmp_path, monkeypatch):
    monkeypatch.setenv("BIMNAV_CACHE_DIR", str(tmp_path / "cache"))
    data = shared_ifc("3rooms_Heater_AirTerminal_Table_with_SB.ifc").read_bytes()
    path = tmp_path / "broken.ifc"
    middle = data.index(b"\n", len(data) // 2) + 1
    path.write_bytes(data[:middle] + b"#77=IFCWALL('x',$,#@@@,(((;\n" + data[middle:])
    with pytest.raises(IfcFileError) as caught:
        load_building(path)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{path}: ") and "corrupted" in message
    assert not list((tmp_path / "cache").rglob("*.building"))
