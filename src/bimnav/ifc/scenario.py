"""A building's scenario (:class:`bimnav.building.scenario.Scenario`) kept in its IFC file: the
``BIMNAV_Scenario`` property set of the IfcBuilding, one ``Scenario`` text property holding JSON."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.api.pset
import ifcopenshell.util.element

from bimnav.building.scenario import Scenario
from bimnav.errors import BimnavError

PSET = "BIMNAV_Scenario"


def read_scenario(model: ifcopenshell.file, notes: list[str]) -> Scenario | None:
    """The scenario stored in ``model``, if any; an unreadable one is a note, and no scenario."""
    for building in model.by_type("IfcBuilding"):
        text = ifcopenshell.util.element.get_psets(building).get(PSET, {}).get("Scenario")
        if text:
            try:
                return Scenario.from_json(str(text))
            except BimnavError as exc:
                notes.append(f"{PSET} of {building.Name or building.GlobalId}: {exc}; ignored")
    return None


def write_scenario(model: ifcopenshell.file, building: ifcopenshell.entity_instance, scenario: Scenario) -> None:
    pset = ifcopenshell.api.pset.add_pset(model, product=building, name=PSET)
    ifcopenshell.api.pset.edit_pset(model, pset=pset, properties={"Scenario": scenario.to_json()})
