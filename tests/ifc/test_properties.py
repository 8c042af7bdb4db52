"""One element's identity and property sets (what the 3-D view shows of a picked element), against the
model walked by hand: IfcRelDefinesByProperties of the element and of its type."""

from __future__ import annotations

import ifcopenshell
import pytest

from bimnav.errors import UnknownElementError
from bimnav.ifc.properties import element_properties
from conftest import shared_ifc

OFFICE_A = "Office_A_20110811.ifc"


@pytest.fixture(scope="module")
def office():
    return ifcopenshell.open(str(shared_ifc(OFFICE_A)))


def _sets_by_hand(definitions) -> dict[str, dict]:
    found = {}
    for definition in definitions:
        if definition.is_a("IfcPropertySet"):
            found[definition.Name] = {p.Name: p.NominalValue.wrappedValue if p.NominalValue is not None else None
                                      for p in definition.HasProperties if p.is_a("IfcPropertySingleValue")}
    return found


def test_a_wall_s_own_and_its_type_s_property_sets_are_the_file_s(office):
    wall = next(w for w in office.by_type("IfcWall") if w.IsDefinedBy)
    shown = element_properties(office, wall.GlobalId)
    assert (shown.global_id, shown.ifc_class, shown.name) == (wall.GlobalId, wall.is_a(), wall.Name or "")
    storey = wall.ContainedInStructure[0].RelatingStructure
    assert (shown.storey, shown.storey_name) == (storey.GlobalId, storey.Name)
    own = _sets_by_hand(r.RelatingPropertyDefinition for r in wall.IsDefinedBy if r.is_a("IfcRelDefinesByProperties"))
    types = [r.RelatingType for r in wall.IsTypedBy] if hasattr(wall, "IsTypedBy") else \
        [r.RelatingType for r in wall.IsDefinedBy if r.is_a("IfcRelDefinesByType")]
    inherited = _sets_by_hand(d for t in types for d in (t.HasPropertySets or ()))
    assert own, "the test wall has property sets of its own"
    for name, values in {**inherited, **own}.items():
        for key, value in values.items():
            expected = own[name][key] if key in own.get(name, {}) else value  # its own over its type's
            if isinstance(expected, float):
                expected = pytest.approx(expected)
            assert shown.property_sets[name][key] == expected, (name, key)


def test_a_global_id_of_no_element_is_refused_naming_it(office):
    space = office.by_type("IfcSpace")[0]
    with pytest.raises(UnknownElementError, match=rf"GlobalId '{space.GlobalId}' in {OFFICE_A}: an IfcSpace, not an element"):
        element_properties(office, space.GlobalId, source=shared_ifc(OFFICE_A))
    with pytest.raises(UnknownElementError, match="no element has it"):
        element_properties(office, "0000000000000000000000")
