"""A building's scenario travels with its IFC file, and a broken one is a warning, not a crash."""

from __future__ import annotations

from dataclasses import replace

import ifcopenshell
import pytest

from bimnav.building import demo
from bimnav.building.scenario import Scenario
from bimnav.errors import BimnavError
from bimnav.ifc import load_building


def _by_long_name(building, scenario: Scenario) -> Scenario:
    """``scenario`` with its rooms (GlobalIds, as a file keeps them) by the LongNames the demo's layout uses."""
    def name(room):
        return building.space(room).long_name

    study = scenario.study
    return replace(scenario, start_room=name(scenario.start_room), test_room=name(scenario.test_room),
                   study=replace(study, visit=tuple(map(name, study.visit)), avoid=name(study.avoid),
                                 start=name(study.start)))


def test_the_demo_file_brings_its_scenario_along_its_rooms_by_global_id(demo_building):
    scenario = demo_building.scenario
    ids = {s.id for s in demo_building.spaces}
    assert {scenario.start_room, scenario.test_room, *scenario.study.visit, scenario.study.avoid} <= ids
    assert _by_long_name(demo_building, scenario) == demo.SCENARIO
    assert demo_building.scenario.beacon_heights_m == {"A1": 0.5, "A2": 1.0, "A3": 1.5, "A4": 0.5}


def test_a_copy_whose_rooms_are_renamed_keeps_its_scenario(demo_ifc, tmp_path):
    model = ifcopenshell.open(str(demo_ifc))
    for space in model.by_type("IfcSpace"):
        space.LongName = f"Room {space.Name}"
    model.write(str(tmp_path / "renamed.ifc"))
    renamed = load_building(tmp_path / "renamed.ifc")
    start = renamed.space(renamed.scenario.start_room)
    assert start.long_name == f"Room {start.name}" and start.id == load_building(demo_ifc).space("CORRIDOR OUEST").id
    assert not [w for w in renamed.warnings if "scenario" in w]


def test_a_scenario_naming_a_room_the_model_lacks_drops_it_with_a_warning(demo_ifc, tmp_path):
    model = ifcopenshell.open(str(demo_ifc))
    kept = load_building(demo_ifc)
    hall = kept.space("HALL CENTRAL")
    model.remove(model.by_guid(hall.id))  # the study task's room to keep out of
    model.write(str(tmp_path / "without-hall.ifc"))
    building = load_building(tmp_path / "without-hall.ifc")
    assert building.scenario.study is None
    assert building.scenario.start_room == kept.scenario.start_room
    assert [w for w in building.warnings if "scenario" in w] == \
        [f"the scenario's study task: no room called {hall.id!r} in {building.name}; dropped"]


def test_a_model_without_a_scenario_has_none(load_real):
    assert load_real("AC20-FZK-Haus.ifc").scenario is None


def test_a_renamed_copy_of_the_demo_keeps_its_scenario_and_a_broken_one_is_a_warning(demo_ifc, tmp_path):
    model = ifcopenshell.open(str(demo_ifc))
    model.by_type("IfcBuilding")[0].Name = "Somewhere else"
    model.write(str(tmp_path / "renamed.ifc"))
    renamed = load_building(tmp_path / "renamed.ifc")
    assert renamed.name == "Somewhere else" and _by_long_name(renamed, renamed.scenario) == demo.SCENARIO
    for value in model.by_type("IfcPropertySingleValue"):
        if value.Name == "Scenario":
            value.NominalValue.wrappedValue = '{"name": "x", "boxes": [{"name": "b"}]}'
    model.write(str(tmp_path / "broken.ifc"))
    broken = load_building(tmp_path / "broken.ifc")
    assert broken.scenario is None
    assert any("BIMNAV_Scenario" in w and "not readable" in w for w in broken.warnings)


@pytest.mark.parametrize("text", ["[]", "{}", '{"name": "x", "beacons": [{"id": "A", "position_m": [1, 2]}]}',
                                  '{"name": "x", "walkers": [{"a": [0, 0], "b": [1, NaN]}]}', "not json"])
def test_a_malformed_scenario_is_refused_with_a_reason(text):
    with pytest.raises(BimnavError, match="scenario is not readable"):
        Scenario.from_json(text)
