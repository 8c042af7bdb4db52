"""Stairs, ramps and lifts (bimnav.ifc.verticals): which elements they are, against the aggregation
walked by hand in the shared models, the kinds of lone flights and transport elements, and the demo's
upper floor reached by its stair, ramp and lift from the ground floor."""

from __future__ import annotations

from pathlib import Path

import ifcopenshell
import ifcopenshell.api.root
import pytest
from shapely.geometry import box

from bimnav.building import Space, Storey, VerticalConnection
from bimnav.building import demo as layout
from bimnav.ifc import load_building
from bimnav.ifc.context import ReadContext
from bimnav.ifc.demo import write_demo_building
from bimnav.ifc.verticals import connection_kind, landed, vertical_elements, vertical_parts
from conftest import IFC_DIR

MODELS = sorted(p.name for p in IFC_DIR.glob("*.ifc"))


def _whole(element):
    for rel in getattr(element, "Decomposes", None) or ():
        return rel.RelatingObject
    return None


@pytest.mark.parametrize("name", MODELS)
def test_the_connections_are_the_stairs_and_ramps_and_the_flights_of_neither(name):
    model = ifcopenshell.open(str(IFC_DIR / name))
    expected = [*model.by_type("IfcStair"), *model.by_type("IfcRamp")]
    expected += [f for cls in ("IfcStairFlight", "IfcRampFlight") for f in model.by_type(cls)
                 if not (_whole(f) is not None and (_whole(f).is_a("IfcStair") or _whole(f).is_a("IfcRamp")))]
    found = vertical_elements(model)
    assert sorted(e.id() for e in found) == sorted(e.id() for e in expected)
    assert len(found) == len({e.id() for e in found})  # each once
    for element in found:
        assert connection_kind(element) == ("ramp" if element.is_a("IfcRamp") or element.is_a("IfcRampFlight")
                                             else "stair")


def test_a_stair_s_plan_is_its_flights_and_landings_not_its_railings():
    model = ifcopenshell.open(str(IFC_DIR / "Office_A_20110811.ifc"))
    for stair in model.by_type("IfcStair"):
        parts = vertical_parts(stair)
        assert parts and all(p.is_a("IfcStairFlight") or p.is_a("IfcSlab") for p in parts)
        every = [p for rel in stair.IsDecomposedBy for p in rel.RelatedObjects]
        assert {p.id() for p in parts} == {p.id() for p in every if p.is_a("IfcStairFlight") or p.is_a("IfcSlab")}
        assert [p.id() for p in parts] == sorted(p.id() for p in parts)


@pytest.mark.parametrize(("kind", "expected"), [("ELEVATOR", "lift"), ("ESCALATOR", "stair"), ("NOTDEFINED", "lift"),
                                                ("CRANEWAY", None), ("MOVINGWALKWAY", None)])
def test_a_transport_element_is_a_lift_or_an_escalator_or_no_way_up(kind, expected):
    model = ifcopenshell.file(schema="IFC4")
    element = ifcopenshell.api.root.create_entity(model, ifc_class="IfcTransportElement", predefined_type=kind)
    assert connection_kind(element) == expected
    assert (element in vertical_elements(model)) == (expected is not None)


def test_a_transport_element_of_no_kind_takes_its_type_s():
    model = ifcopenshell.file(schema="IFC4")
    element = ifcopenshell.api.root.create_entity(model, ifc_class="IfcTransportElement")
    element.PredefinedType = None
    crane = ifcopenshell.api.root.create_entity(model, ifc_class="IfcTransportElementType", predefined_type="CRANEWAY")
    model.createIfcRelDefinesByType(ifcopenshell.guid.new(), None, None, None, [element], crane)
    assert connection_kind(element) is None
    crane.PredefinedType = "ELEVATOR"
    assert connection_kind(element) == "lift"


def test_a_lone_flight_is_a_connection_of_its_own():
    model = ifcopenshell.file(schema="IFC4")
    flight = ifcopenshell.api.root.create_entity(model, ifc_class="IfcRampFlight")
    assert connection_kind(flight) == "ramp" and vertical_elements(model) == [flight]


def test_the_demo_s_upper_floor_is_reached_by_its_stair_ramp_and_lift(tmp_path):
    building = load_building(write_demo_building(tmp_path / "up.ifc", upper_floor=True), cache=False)
    by_kind = {c.kind: c for c in building.vertical_connections}
    assert set(by_kind) == {"stair", "ramp", "lift"} and building.warnings == ()
    plans = {"stair": layout.STAIR_FOOTPRINT, "ramp": layout.RAMP_FOOTPRINT, "lift": layout.LIFT_FOOTPRINT}
    ground, upper = (s.id for s in building.storeys)
    for kind, connection in by_kind.items():
        assert connection.footprint.bounds == pytest.approx(plans[kind], abs=1e-6)
        assert [landing.storey for landing in connection.landings] == [ground, upper]
        assert connection.z_range_m[0] == pytest.approx(0.0)


def test_a_stair_that_reaches_one_storey_of_several_is_said(tmp_path):
    """A low step on the ground floor of a two-storey model leads nowhere, and is said; on a one-storey
    model (the demo's ground floor alone) a stair that reaches one storey is unsaid."""
    context = ReadContext(ifcopenshell.file(schema="IFC4"), Path("x.ifc"), use_space_boundaries=True,
                          derive_rooms=None, progress=False)
    storeys = [Storey("L0", "L0", 0.0), Storey("L1", "L1", 3.0)]
    rooms = [Space(s.id, s.name, "", s.id, box(0, 0, 10, 10)) for s in storeys]
    step = VerticalConnection("step", "STEP", "stair", "L0", box(1, 1, 2, 2), z_range_m=(0.0, 0.4))
    flight = VerticalConnection("flight", "FLIGHT", "stair", "L0", box(4, 4, 5, 8), z_range_m=(0.0, 3.0))
    out = landed(context, [step, flight], storeys, rooms)
    assert [len(c.landings) for c in out] == [1, 2]
    assert context.problems["stairs, ramps and lifts that reach only one storey (no way up or down)"] == \
        ["stair 'STEP'"]
    alone = load_building(write_demo_building(tmp_path / "ground.ifc"), cache=False)
    assert [c.kind for c in alone.vertical_connections] == ["stair"]
    assert not any("reach only one storey" in w for w in alone.warnings)
