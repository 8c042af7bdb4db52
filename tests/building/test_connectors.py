"""Stairs, ramps and lifts: the storeys each reaches and the spaces it opens onto, checked against the IFC's own
relations (the storey a stair is filed on, its risers, the stair spaces of each storey), and the site file."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.util.element
import pytest
from shapely.geometry import Point

from bimnav.building.connectors import stairwells, with_connectors
from bimnav.errors import BimnavError
from conftest import shared_ifc
from small_buildings import two_floors


def _risers_m(stair) -> float:
    """A stair's height as its flights record it: risers × riser height (IFC2X3 attributes)."""
    return sum((f.NumberOfRiser or 0) * (f.RiserHeight or 0.0) for f in ifcopenshell.util.element.get_decomposition(stair)
               if f.is_a("IfcStairFlight"))


def test_office_a_stairs_join_the_stair_spaces_of_level_1_and_level_2(load_real):
    building = load_real("Office_A_20110811.ifc")
    model = ifcopenshell.open(shared_ifc("Office_A_20110811.ifc"))
    stairs = {s.GlobalId: s for s in model.by_type("IfcStair")}
    elevations = {s.id: s.elevation_m for s in building.storeys}
    spaces = {s.id: s for s in building.spaces}
    assert {c.id for c in building.vertical_connections} == set(stairs)
    for connection in building.vertical_connections:
        element = stairs[connection.id]
        foot = ifcopenshell.util.element.get_container(element).GlobalId
        assert connection.kind == "stair" and connection.source == "ifc"
        assert connection.storeys[0] == foot  # the storey the model files it on
        # the top landing is the storey its risers climb to (Revit 2011 wrote RiserHeight in feet: 24 × 7 in)
        rise_m = _risers_m(element) * 0.3048
        assert elevations[connection.storeys[-1]] - elevations[foot] == pytest.approx(rise_m, abs=0.05)
        assert len(connection.landings) == 2
        for landing in connection.landings:
            space = spaces[landing.space]
            assert space.long_name == "STAIR" and space.storey == landing.storey
            assert space.footprint.contains(Point(landing.point))
            assert not connection.footprint.contains(Point(landing.point))  # standing off the flights


def test_ac11_stairs_chain_its_five_storeys_from_the_cellar_to_the_attic(load_real):
    building = load_real("AC11-Institute-Var-2-IFC.ifc")
    model = ifcopenshell.open(shared_ifc("AC11-Institute-Var-2-IFC.ifc"))
    order = [s.id for s in building.storeys]  # by elevation
    for connection in building.vertical_connections:
        foot = ifcopenshell.util.element.get_container(model.by_guid(connection.id)).GlobalId
        assert connection.storeys == (foot, order[order.index(foot) + 1])
    assert {c.storeys for c in building.vertical_connections} == set(zip(order, order[1:]))


def test_a_stair_reaches_the_floor_above_its_top_tread_and_a_lift_each_floor_its_shaft_is_drawn_on():
    building = two_floors()
    stair, lift = building.vertical_connections
    assert [(x.storey, x.space) for x in stair.landings] == [("L0", "S0"), ("L1", "S1")]
    assert [(x.storey, x.space) for x in lift.landings] == [("L0", "H0"), ("L1", "H1")]
    assert building.connection("Lift 1") is lift
    with pytest.raises(BimnavError, match="no stair, ramp or lift called 'Hoist'"):
        building.connection("Hoist")


def test_stair_spaces_one_over_the_other_are_a_stair_unless_a_stair_lands_in_both():
    building = two_floors(lift=False)
    assert stairwells(building.spaces, building.storeys, building.vertical_connections) == []
    (found,) = stairwells(building.spaces, building.storeys, ())
    assert found.kind == "stair" and found.source == "stairwell"
    assert [(x.storey, x.space) for x in found.landings] == [("L0", "S0"), ("L1", "S1")]


def test_a_site_file_declares_a_hoist_onto_the_rooms_it_names(tmp_path):
    path = tmp_path / "site.toml"
    path.write_text('[[connector]]\nname = "Hoist A"\nkind = "lift"\nstoreys = ["Upper", "Ground"]\n'
                    'at = [3.0, 2.0]\nrooms = ["Office", "Hall"]\n', encoding="utf-8")
    building = with_connectors(two_floors(lift=False), path)
    hoist = building.connection("Hoist A")
    assert hoist.source == "site file" and hoist.kind == "lift"
    assert [(x.storey, x.space) for x in hoist.landings] == [("L0", "H0"), ("L1", "H1")]  # lowest first


def test_a_lift_that_fills_its_small_room_has_its_landing_in_the_corridor_beside_it_where_a_robot_stands():
    from shapely.geometry import box

    from bimnav.building import Space, Storey, VerticalConnection
    from bimnav.building.connectors import CLEAR_M, STAND_M, land

    storeys = (Storey("L0", "Ground", 0.0), Storey("L1", "Upper", 3.0))
    # on each floor a shaft room 2.1 × 2.5 m (the car 1.6 × 1.6 m in it leaves strips 0.25 m wide), and east of
    # it, across a 0.1 m wall, a corridor 2.4 m wide; south, across a 0.12 m wall, an office
    spaces = tuple(Space(f"{key}{n}", f"{key}{n}", f"{name} {n}", storey.id, footprint)
                   for n, storey in enumerate(storeys)
                   for key, name, footprint in (("S", "Shaft", box(0.0, 0.0, 2.1, 2.5)),
                                                ("C", "Corridor", box(2.2, -6.0, 4.6, 8.0)),
                                                ("O", "Office", box(-4.0, -4.0, 2.1, -0.12))))
    car = box(0.25, 0.45, 1.85, 2.05)
    lift = land(VerticalConnection("LF", "Hoist", "lift", "L0", car, z_range_m=(0.0, 2.4)), storeys, spaces)
    for landing in lift.landings:
        corridor = next(s for s in spaces if s.id == landing.space)
        assert corridor.long_name.startswith("Corridor")  # not the shaft room, whose strips no robot fits in
        spot = Point(landing.point)
        assert spot.buffer(STAND_M).within(corridor.footprint)  # room to stand there
        assert spot.distance(car) >= CLEAR_M and spot.distance(car) <= 2.5  # beside the car, off it
    # a lift with room round it in its own room keeps its landing there (the middle of the free part)
    wide = land(VerticalConnection("LF", "Lift", "lift", "L0", box(0.1, 0.1, 1.0, 1.0), z_range_m=(0.0, 2.4)),
                storeys, spaces)
    assert [x.space for x in wide.landings] == ["S0", "S1"]


@pytest.mark.parametrize("text, problem", [
    ("", "expected one or more \\[\\[connector\\]\\] tables"),
    ("[[connector]]\nname = 'X'\nkind = 'ladder'\n", "kind must be one of lift, ramp, stair"),
    ("[[connector]]\nname = 'X'\nkind = 'lift'\nstoreys = ['Ground']\nat = [1, 1]\n", "two or more storey"),
    ("[[connector]]\nname = 'X'\nkind = 'lift'\nstoreys = ['Ground', 'Roof']\nat = [1, 1]\n",
     "no storey called 'Roof'.*its storeys: 'Ground', 'Upper'"),
    ("[[connector]]\nname = 'X'\nkind = 'lift'\nstoreys = ['Ground', 'Upper']\nat = [1]\n", "at must be two numbers"),
    ("[[connector]]\nname = 'X'\nkind = 'lift'\nstoreys = ['Ground', 'Upper']\nat = [1, 1]\nrooms = ['Hall']\n",
     "rooms must name one room for each"),
    ("[[connector]]\nname = 'X'\nkind = 'lift'\nstoreys = ['Ground', 'Upper']\nat = [1, 1]\nrooms = ['Office', 'Hall']\n",
     "room 'Office' is not on Ground"),
    ("[[connector]]\nname = 'X'\nkind = 'lift'\nspeed = 2\n", "unknown field\\(s\\) speed"),
    ("[[connector]\n", "not a TOML connectors file"),
])
def test_a_bad_site_file_is_refused_naming_the_entry_and_field(tmp_path, text, problem):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(BimnavError, match=problem):
        with_connectors(two_floors(lift=False), path)
