"""The passages' flat arrays and their lazily made Passage values, against hand geometry (a door between
two rooms, its waypoints a wall's half-thickness plus the approach past its centre) and against the
arrays made from the Passage values one by one."""

from __future__ import annotations

import math
import sys
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest

from bimnav.semantic import build_semantic_map
from bimnav.semantic.passage_table import (
    APPROACHES,
    CONNECTOR,
    DOOR,
    DOOR_APPROACH_M,
    HANDOVER,
    arrays_of,
    door_geometry,
)
from bimnav.semantic.weights import door_term
from small_buildings import two_floors, two_rooms

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from bench_semantic import campus  # noqa: E402


@pytest.mark.parametrize("seed", range(5))
def test_door_geometry_puts_the_waypoints_past_the_wall_on_each_side(seed):
    """Random doors (centre, normal, wall thickness) between random room points: ``before`` lies on the
    tail's side of the door's plane and ``after`` on the head's, each half the wall plus the approach from
    the centre along the normal; the travel is the three legs' lengths."""
    rng = np.random.default_rng(seed)
    building = two_rooms()
    (template,) = building.doors
    doors, m = [], 40
    for _ in range(m):
        angle = rng.uniform(0, 2 * math.pi)
        doors.append(replace(template, centre=tuple(rng.uniform(-5, 5, 2)), normal=(math.cos(angle), math.sin(angle)),
                             wall_thickness_m=float(rng.uniform(0.05, 0.5)), swing_space=None))
    interior = rng.uniform(-10, 10, (2 * m, 2))
    tail, head = np.arange(0, 2 * m, 2), np.arange(1, 2 * m, 2)
    got = door_geometry(doors, np.arange(m), tail, head, interior, {})
    for i, door in enumerate(doors):
        c, n = np.array(door.centre), np.array(door.normal)
        reach = door.wall_thickness_m / 2 + DOOR_APPROACH_M
        a, b = interior[tail[i]], interior[head[i]]
        side = 1.0 if np.dot(b - c, n) - np.dot(a - c, n) >= 0 else -1.0
        assert got["before"][i] == pytest.approx(c - side * reach * n)
        assert got["after"][i] == pytest.approx(c + side * reach * n)
        assert np.dot(got["after"][i] - c, n) * np.dot(b - a, n) >= 0  # after: towards the head
        legs = math.dist(a, got["before"][i]) + 2 * reach + math.dist(got["after"][i], b)
        assert got["travel"][i] == pytest.approx(legs)
        assert got["approach"][i] == 0 and got["cost"][i] == door_term(door.operation, "none")


def test_the_two_rooms_arrays_by_hand():
    smap = build_semantic_map(two_rooms())
    a = smap.passage_arrays()
    assert a.tail.tolist() == [0, 1] and a.head.tolist() == [1, 0]  # W is node 0, E node 1
    assert a.kind.tolist() == [DOOR, DOOR] and a.door_keys == ["D1"] and a.key_kind == [""]
    assert np.allclose(a.before, [[3.5, 2.0], [4.5, 2.0]]) and np.allclose(a.after, [[4.5, 2.0], [3.5, 2.0]])
    assert a.centre.tolist() == [[4.0, 2.0], [4.0, 2.0]]
    assert a.travel_m.tolist() == pytest.approx([4.0, 4.0])
    # into the swing side (East) the panel is pushed, back out of it pulled
    assert a.door_cost.tolist() == [door_term("SINGLE_SWING_LEFT", "push"), door_term("SINGLE_SWING_LEFT", "pull")]
    assert [smap.passages[e].approach for e in (0, 1)] == ["push", "pull"] and APPROACHES[0] == "none"


def test_changes_of_storeys_come_after_the_doors_with_no_door_centre():
    smap = build_semantic_map(two_floors())
    a = smap.passage_arrays()
    lifts = np.flatnonzero(a.kind != DOOR)
    assert len(lifts) and lifts.min() == int((a.kind == DOOR).sum())  # doors first, then the connections
    assert np.isnan(a.centre[lifts]).all() and not np.isnan(a.centre[a.kind == DOOR]).any()
    assert {a.key_kind[d] for d in a.door[lifts]} <= {"lift", "stair", "ramp", "handover"}
    assert set(a.kind[lifts].tolist()) <= {CONNECTOR, HANDOVER}


def test_the_arrays_made_with_the_map_are_those_made_from_its_passages():
    for building in (two_rooms(), two_floors(), campus(4)):
        smap = build_semantic_map(building)
        made, again = smap.passage_arrays(), arrays_of(smap)
        for f in fields(made):
            x, y = getattr(made, f.name), getattr(again, f.name)
            assert (np.array_equal(x, y, equal_nan=True) if isinstance(x, np.ndarray) else x == y), f.name


def test_passages_read_as_a_mapping():
    smap = build_semantic_map(campus(3))
    passages = smap.passages
    assert len(passages) == len(list(passages)) == len(passages.values())
    assert 0 in passages and len(passages) not in passages and -1 not in passages and "0" not in passages
    with pytest.raises(KeyError):
        passages[len(passages)]
    assert passages[5] is passages[5]
