"""A building's scenario travels with its IFC file, and a broken one is a warning, not a crash."""

from __future__ import annotations

import ifcopenshell
import pytest

from bimnav.building import demo
from bimnav.building.scenario import Scenario
from bimnav.errors import BimnavError
from bimnav.ifc import load_building


def test_the_demo_file_brings_its_scenario_along(demo_building):
    assert demo_building.scenario == demo.SCENARIO
    assert demo_building.scenario.study.avoid == "HALL CENTRAL"
    assert demo_building.scenario.beacon_heights_m == {"A1": 0.5, "A2": 1.0, "A3": 1.5, "A4": 0.5}


def test_a_model_without_a_scenario_has_none(load_real):
    assert load_real("AC20-FZK-Haus.ifc").scenario is None


def test_a_renamed_copy_of_the_demo_keeps_its_scenario_and_a_broken_one_is_a_warning(demo_ifc, tmp_path):
    model = ifcopenshell.open(str(demo_ifc))
    model.by_type("IfcBuilding")[0].Name = "Somewhere else"
    model.write(str(tmp_path / "renamed.ifc"))
    renamed = load_building(tmp_path / "renamed.ifc")
    assert renamed.name == "Somewhere else" and renamed.scenario == demo.SCENARIO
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
