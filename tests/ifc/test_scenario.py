"""A scenario kept in the IFC file (bimnav.ifc.scenario): written into the IfcBuilding's property set, read
back as written (IfcOpenShell reading the text), and an unreadable one is a note, never a failure."""

from __future__ import annotations

import json

import ifcopenshell
import ifcopenshell.api.root
import ifcopenshell.util.element

from bimnav.building import demo as layout
from bimnav.ifc import load_building
from bimnav.ifc.scenario import PSET, read_scenario, write_scenario


def _model_with_building():
    model = ifcopenshell.file(schema="IFC4")
    building = ifcopenshell.api.root.create_entity(model, ifc_class="IfcBuilding", name="Pavillon B")
    return model, building


def test_a_scenario_written_reads_back_as_it_was_and_is_json_in_the_property_set():
    model, building = _model_with_building()
    write_scenario(model, building, layout.SCENARIO)
    text = ifcopenshell.util.element.get_psets(building)[PSET]["Scenario"]
    assert json.loads(text)["name"] == layout.SCENARIO.name
    notes: list[str] = []
    assert read_scenario(model, notes) == layout.SCENARIO and notes == []


def test_a_model_with_no_scenario_has_none_and_nothing_to_say():
    model, _ = _model_with_building()
    notes: list[str] = []
    assert read_scenario(model, notes) is None and notes == []


def test_an_unreadable_scenario_is_a_note_naming_the_building_and_no_scenario():
    model, building = _model_with_building()
    write_scenario(model, building, layout.SCENARIO)
    pset = ifcopenshell.util.element.get_psets(building)[PSET]
    model.by_id(pset["id"]).HasProperties[0].NominalValue.wrappedValue = "{not json"
    notes: list[str] = []
    assert read_scenario(model, notes) is None
    (note,) = notes
    assert note.startswith(f"{PSET} of Pavillon B: ") and note.endswith("; ignored")


def test_the_demo_s_scenario_comes_back_with_its_rooms_by_globalid(demo_building):
    scenario = demo_building.scenario
    assert scenario is not None and scenario.name == layout.SCENARIO.name
    assert scenario.start_room == demo_building.space(layout.SCENARIO.start_room).id
    assert scenario.test_room == demo_building.space(layout.TEST_ROOM).id
    assert scenario.study.visit == tuple(demo_building.space(r).id for r in layout.STUDY_TASK.visit)
    assert scenario.beacons == layout.BEACONS and scenario.boxes == layout.BOXES


def test_a_room_of_the_scenario_the_model_lacks_is_dropped_and_said(demo_ifc, tmp_path):
    model = ifcopenshell.open(str(demo_ifc))
    test_room = next(s for s in model.by_type("IfcSpace") if s.LongName == layout.TEST_ROOM)
    model.remove(test_room)  # the scenario keeps the room by its GlobalId, which is gone
    model.write(str(tmp_path / "lacking.ifc"))
    building = load_building(tmp_path / "lacking.ifc", cache=False)
    assert building.scenario is not None and building.scenario.test_room is None
    assert building.scenario.study is None  # the study visits the test room: dropped whole
    said = [w for w in building.warnings if w.startswith("the scenario's")]
    assert any("test room" in w and "dropped" in w for w in said)
