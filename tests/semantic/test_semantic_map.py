"""The semantic map built on arrays against the map built one door at a time (reference_semantic_map.py): the
same nodes and attributes, the same hyperedges, the same passages to the bit, on the synthetic campus, the
real models (both robot profiles) and a building with a lift."""

from __future__ import annotations

import itertools
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
import reference_semantic_map

from bimnav.building.robot_spec import JACKAL, LEGGED
from bimnav.semantic import build_semantic_map
from bimnav.semantic.passage_table import Passages, arrays_of
from bimnav.semantic.semantic_map import _interior_points
from small_buildings import two_floors, two_rooms

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from bench_semantic import campus  # noqa: E402

MODELS = ["Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc", "duplex.ifc", "FamilyHouse_AC13.ifc",
          "AC90R1-niedriha-V2-2x3.ifc", "AC20-FZK-Haus.ifc", "ExampleHOM.ifc",
          "3rooms_Heater_AirTerminal_Table_with_SB.ifc", "04.ifc"]


def _bits(value):
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, dict):
        return {k: _bits(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return tuple(_bits(v) for v in value)
    if hasattr(value, "__dataclass_fields__") and type(value).__name__ == "Passage":
        return tuple(_bits(getattr(value, f.name)) for f in fields(value))
    return value


def assert_same_map(ours, theirs) -> None:
    assert isinstance(ours.passages, Passages)
    assert len(ours.passages) == len(theirs.passages) and list(ours.passages) == list(theirs.passages)
    for e, passage in theirs.passages.items():
        assert _bits(ours.passages[e]) == _bits(passage), e
    assert all(type(p).__name__ == "Passage" for p in ours.passages.values())
    assert list(ours.graph.nodes) == list(theirs.graph.nodes)
    for node, attrs in theirs.graph.nodes.items():
        assert _bits(ours.graph.nodes[node]) == _bits(attrs), node
    for H, G in ((ours.graph, theirs.graph),):
        assert [H.edge(e) for e, _ in G.edges()] == [edge for _, edge in G.edges()]
        assert H._out == G._out and H._in == G._in and H._weight == G._weight
        assert H.has_multi_tail_edges() == G.has_multi_tail_edges()
    for name in ("door_passages", "impassable", "notes", "connector_passages", "unclimbable", "vertical_connections"):
        assert getattr(ours, name) == getattr(theirs, name), name
    assert ours.typical_travel_m.hex() == theirs.typical_travel_m.hex()
    assert ours.large_room_m2.hex() == theirs.large_room_m2.hex()
    # the arrays the planner reads, made on the build, equal those made from the passages
    made, again = ours.passage_arrays(), arrays_of(theirs)
    for f in fields(made):
        a, b = getattr(made, f.name), getattr(again, f.name)
        assert (np.array_equal(a, b, equal_nan=True) if isinstance(a, np.ndarray) else a == b), f.name


def test_the_campus_map_is_the_reference_map():
    building = campus(8)
    assert_same_map(build_semantic_map(building), reference_semantic_map.build_semantic_map(building))


@pytest.mark.parametrize("name", MODELS)
def test_real_model_maps_are_the_reference_maps(load_real, name):
    building = load_real(name)
    for robot in (JACKAL, LEGGED):
        assert_same_map(build_semantic_map(building, robot=robot),
                        reference_semantic_map.build_semantic_map(building, robot=robot))
    footprints = np.array([s.footprint for s in building.spaces], dtype=object)
    assert _interior_points(building.spaces, footprints) == [s.interior_point for s in building.spaces]


def test_small_buildings_and_the_demo(demo_building):
    for building in (two_floors(), two_floors(lift=False), two_rooms(), two_rooms(door_width_m=0.4), demo_building):
        for robot in (JACKAL, LEGGED):
            assert_same_map(build_semantic_map(building, robot=robot),
                            reference_semantic_map.build_semantic_map(building, robot=robot))


def test_a_door_joining_three_spaces_links_each_pair_and_says_so(load_real):
    building = load_real("duplex.ifc")
    smap = build_semantic_map(building)
    (door,) = [d for d in building.doors if len(d.spaces) == 3]
    pairs = {(smap.passages[e].tail, smap.passages[e].head) for e in smap.door_passages[door.id]}
    assert pairs == set(itertools.permutations(door.spaces, 2))
    assert any("joins 3 spaces" in note for note in smap.notes)


def test_two_rooms_and_their_door_by_hand():
    """West (interior point 2, 2) and East (6, 2) through D1 at x = 4 in a 0.2 m wall, swinging into East."""
    smap = build_semantic_map(two_rooms())
    assert sorted(smap.graph.nodes) == ["E", "W"] and smap.door_passages == {"D1": [0, 1]}
    there, back = smap.passages[0], smap.passages[1]
    assert (there.tail, there.head, there.approach) == ("W", "E", "push")
    assert (back.tail, back.head, back.approach) == ("E", "W", "pull")
    assert there.before == pytest.approx((3.5, 2.0)) and there.after == pytest.approx((4.5, 2.0))
    assert there.travel_m == pytest.approx(1.5 + 1.0 + 1.5) and smap.typical_travel_m == pytest.approx(4.0)
    assert smap.interior("W") == pytest.approx((2.0, 2.0)) and smap.space("E").long_name == "East"
    node = smap.graph.nodes["W"]
    assert node["area_m2"] == pytest.approx(3.8 * 3.8) and node["area_cost"] == pytest.approx(1.0)
    assert not smap.impassable and not smap.notes


def test_a_door_too_narrow_for_the_robot_gives_no_passage_and_says_why():
    narrow = two_rooms(door_width_m=JACKAL.min_door_width_m - 0.05)
    smap = build_semantic_map(narrow)
    assert len(smap.passages) == 0 and smap.graph.number_of_edges() == 0
    assert "narrower than the robot" in smap.impassable["D1"]
    assert len(build_semantic_map(two_rooms(door_width_m=JACKAL.min_door_width_m + 0.01)).passages) == 2
