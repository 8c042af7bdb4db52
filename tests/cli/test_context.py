"""What a command's handler makes of its arguments: the building with its model options, the site
with its conditions, the robot, and JSON on stdout."""

from __future__ import annotations

import argparse
import json

from bimnav.building.robot_spec import JACKAL, PROFILES
from bimnav.cli._context import load, print_json, robot, site


def test_the_robot_is_the_jackal_unless_a_profile_is_named(tmp_path):
    assert robot(argparse.Namespace()) is JACKAL and robot(argparse.Namespace(robot_profile=None)) is JACKAL
    assert robot(argparse.Namespace(robot_profile="Legged")) is PROFILES["legged"]
    (tmp_path / "wide.toml").write_text("width_m = 0.8\n")
    assert robot(argparse.Namespace(robot_profile=str(tmp_path / "wide.toml"))).width_m == 0.8


def test_the_site_carries_the_hazards_closed_doors_and_hand_over_of_the_arguments(demo_building):
    hall, door = demo_building.space("HALL CENTRAL"), demo_building.doors[0]
    made = site(demo_building, argparse.Namespace(hazard=["HALL CENTRAL"], closed_door=[door.name],
                                                  allow_handover=True))
    conditions = made.conditions
    assert conditions.hazards == {hall.id} and conditions.closed_doors == {door.id} and conditions.allow_handover
    plain = site(demo_building, argparse.Namespace()).conditions  # a command without those options
    assert plain.hazards == set() and plain.closed_doors == set() and not plain.allow_handover


def test_load_reads_the_file_with_its_model_options(demo_ifc, demo_building):
    loaded = load(argparse.Namespace(file=demo_ifc))
    assert sorted(s.id for s in loaded.spaces) == sorted(s.id for s in demo_building.spaces)
    assert all(not s.derived for s in loaded.spaces)


def test_print_json_writes_utf_8_text_that_reads_back(capsys):
    document = {"room": "SALLE D'ESSAI — 2ᵉ", "area_m2": 12.5, "doors": ["D01"]}
    print_json(document)
    out = capsys.readouterr().out
    assert "—" in out and "\\u" not in out and out.endswith("}\n")
    assert json.loads(out) == document


def test_each_robot_has_the_profile_named_for_it_and_one_not_named_is_a_jackal(tmp_path):
    from bimnav.cli._context import robot_profiles

    def profiles(text):
        return robot_profiles(argparse.Namespace(robot_profile=text), ["r1", "r2", "r3"])

    assert profiles(None) == dict.fromkeys(["r1", "r2", "r3"], JACKAL)
    assert profiles("legged") == dict.fromkeys(["r1", "r2", "r3"], PROFILES["legged"])  # one name: every robot's
    (tmp_path / "wide.toml").write_text("width_m = 0.8\n")
    mixed = profiles(f"r1=legged, r3={tmp_path / 'wide.toml'}")
    assert list(mixed) == ["r1", "r2", "r3"]
    assert (mixed["r1"], mixed["r2"], mixed["r3"].width_m) == (PROFILES["legged"], JACKAL, 0.8)


def test_a_profile_for_a_robot_that_is_not_there_or_not_a_profile_or_not_a_pair_is_refused_by_name():
    import pytest

    from bimnav.cli._context import robot_profiles
    from bimnav.errors import BimnavError

    ids = ["r1", "r2"]
    for text, message in (("r1=jackal,r9=legged", "there is no robot 'r9'; the robots are r1, r2"),
                          ("r1=hover", "robot profile 'hover': neither a built-in profile"),
                          ("r1=jackal,legged", "'legged' is not ID=NAME|FILE"),
                          ("r1=", "'r1=' is not ID=NAME|FILE"),
                          ("r1=jackal,r1=legged", "robot r1 is given two profiles")):
        with pytest.raises(BimnavError, match=message):
            robot_profiles(argparse.Namespace(robot_profile=text), ids)
    with pytest.raises(BimnavError, match="goes with --robots N"):
        robot(argparse.Namespace(robot_profile="r1=legged"))
