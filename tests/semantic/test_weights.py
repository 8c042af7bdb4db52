"""The room planner's cost terms against their closed forms, and the profile of weights."""

from __future__ import annotations

import math

import pytest

from bimnav.semantic.weights import (
    CONNECTOR_COSTS,
    DEFAULT_PROFILE,
    DOOR_COSTS,
    TERMS,
    WeightProfile,
    area_term,
    connector_term,
    distance_term,
    door_term,
    hazard_term,
    material_term,
    scan_age_term,
)


@pytest.mark.parametrize("age_s, expected", [(0.0, 1.0), (1800.0, 0.5), (3600.0, 0.25), (900.0, 2 ** -0.5),
                                             (-5.0, 1.0), (None, 0.0)])
def test_scan_age_halves_every_half_life(age_s, expected):
    assert scan_age_term(age_s) == pytest.approx(expected)


def test_scan_age_with_another_half_life_and_its_monotone_decay():
    assert scan_age_term(60.0, half_life_s=60.0) == pytest.approx(0.5)
    ages = [0.0, 10.0, 100.0, 1000.0, 10_000.0]
    values = [scan_age_term(a, 300.0) for a in ages]
    assert values == sorted(values, reverse=True)
    assert all(v == pytest.approx(math.exp(-math.log(2) * a / 300.0)) for a, v in zip(ages, values))


@pytest.mark.parametrize("operation, approach, expected", [
    ("SINGLE_SWING_LEFT", "push", DOOR_COSTS["push"]),
    ("SINGLE_SWING_RIGHT", "pull", DOOR_COSTS["pull"]),
    ("SINGLE_SWING_LEFT", "none", DOOR_COSTS["unknown"]),
    ("DOUBLE_SWING_LEFT", "pull", DOOR_COSTS["double_acting"]),  # a double-acting panel swings both ways
    ("DOUBLE_DOOR_DOUBLE_SWING", "push", DOOR_COSTS["double_acting"]),
    ("FOLDING_TO_LEFT", "pull", DOOR_COSTS["folding"]),
    ("SLIDING_TO_LEFT", "pull", DOOR_COSTS["none"]),
    ("ROLLINGUP", "push", DOOR_COSTS["none"]),
    ("OPENING", "pull", DOOR_COSTS["opening"]),
    ("NOTDEFINED", "push", DOOR_COSTS["push"]),
])
def test_door_term_by_operation_and_approach(operation, approach, expected):
    assert door_term(operation, approach) == expected


def test_pulling_costs_more_than_pushing_and_an_opening_nothing():
    assert door_term("SINGLE_SWING_LEFT", "pull") > door_term("SINGLE_SWING_LEFT", "push") > door_term("OPENING", "push") == 0


def test_the_plain_terms():
    assert distance_term(6.0, 4.0) == 1.5
    assert material_term(0.3) == 0.3 and material_term(-0.2) == 0.0 and material_term(1.7) == 1.0
    assert area_term(50.0, 200.0) == 0.25 and area_term(500.0, 200.0) == 1.0 and area_term(50.0, 0.0) == 0.0
    assert hazard_term(True) == 1.0 and hazard_term(False) == 0.0
    assert {k: connector_term(k) for k in CONNECTOR_COSTS} == CONNECTOR_COSTS
    assert connector_term("handover") > max(connector_term(k) for k in ("lift", "stair", "ramp"))
    with pytest.raises(KeyError):
        connector_term("escalator")


def test_a_profile_has_a_weight_per_term_in_term_order():
    weights = DEFAULT_PROFILE.as_dict()
    assert tuple(weights) == TERMS
    changed = DEFAULT_PROFILE.with_weight("door", 7.5)
    assert changed.as_dict() == {**weights, "door": 7.5}
    assert DEFAULT_PROFILE.as_dict() == weights  # profiles are values: the default is untouched
    assert isinstance(changed, WeightProfile)


def test_the_default_profile_is_named_and_every_weight_adjustable():
    assert DEFAULT_PROFILE.name == "balanced"
    for term, value in DEFAULT_PROFILE.as_dict().items():
        assert DEFAULT_PROFILE.with_weight(term, value + 1).as_dict()[term] == value + 1
    with pytest.raises(ValueError, match="non-negative"):
        DEFAULT_PROFILE.with_weight("door", -1)
