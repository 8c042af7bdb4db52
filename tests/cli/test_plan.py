"""``bimnav plan`` as a user runs it, on the demo building and real files."""

from __future__ import annotations

import json

import pytest

from conftest import bimnav_cli as bimnav


def test_plan_json_has_the_documented_fields(demo_ifc):
    out = bimnav("plan", demo_ifc, "--from", "corridor ouest", "--to", "CORRIDOR EST", "--json")
    assert out.returncode == 0, out.stderr
    route = json.loads(out.stdout)
    assert {"rooms", "doors", "waypoints", "total_weight", "weights", "hazards_touched"} <= set(route)
    assert route["rooms"][0]["label"] == "CORRIDOR OUEST" and route["rooms"][-1]["label"] == "CORRIDOR EST"
    assert all(len(p) == 2 for p in route["waypoints"])
    assert route["total_weight"] == pytest.approx(sum(route["weights"].values()), abs=1e-3)


def test_plan_avoids_a_hazard_and_comes_back_another_way(demo_ifc):
    plain = json.loads(bimnav("plan", demo_ifc, "--from", "B-100", "--to", "B-101", "--json").stdout)
    middle = plain["rooms"][1]["label"]
    detour = json.loads(bimnav("plan", demo_ifc, "--from", "B-100", "--to", "B-101", "--hazard", middle,
                               "--json").stdout)
    assert middle not in [r["label"] for r in detour["rooms"]] and detour["hazards_touched"] == []
    trip = json.loads(bimnav("plan", demo_ifc, "--from", "B-100", "--to", "B-101", "--return", "--json").stdout)
    assert trip["new_rooms_on_return"]


def test_plan_errors_are_one_line(demo_ifc):
    cases = [
        (["--from", "corridor oust", "--to", "B-101"], 2, "did you mean 'CORRIDOR OUEST'"),
        (["--from", "B-100", "--to", "B-101", "--weight", "speed=2"], 2, "unknown weight 'speed'"),
        (["--from", "B-100", "--to", "B-101", "--weight", "door"], 2, "expected TERM=VALUE"),
        (["--from", "B-100", "--to", "B-101", "--closed-door", "D99"], 2, "no door called 'D99'"),
        (["--from", "B-100", "--to", "B-101", "--closed-door", "D01", "--closed-door", "D02", "--closed-door",
          "D03"], 3, "closed doors cut the way"),
    ]
    for args, code, message in cases:
        out = bimnav("plan", demo_ifc, *args)
        assert out.returncode == code, (args, out.stderr)
        assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
        assert "Traceback" not in out.stderr


def test_the_weight_terms_are_the_planner_s():
    from bimnav.cli import plan
    from bimnav.semantic.weights import TERMS

    assert plan.WEIGHT_TERMS == TERMS


def test_a_robot_profile_changes_which_doors_the_route_may_take(demo_ifc, tmp_path):
    """The demo's office doors are 0.9 m: a Jackal (0.43 m + 2 × 0.1 m) passes them (the other plan
    tests), a robot 0.8 m wide does not, and the refusal says so."""
    (tmp_path / "wide.toml").write_text("width_m = 0.8\n")
    out = bimnav("plan", demo_ifc, "--from", "CORRIDOR NORD", "--to", "BUREAU 201", "--robot-profile",
                 tmp_path / "wide.toml")
    assert out.returncode == 3 and "0.80 m plus 0.10 m on each side" in out.stderr, out.stderr


def test_office_a_upstairs_by_its_stairs_for_a_legged_robot_and_a_reason_for_the_default(tmp_path):
    """Level 1 → Level 2 of Office_A, a real file: the stairs are the IFC's own IfcStair, and the
    refusal names them and the options that would allow the climb."""
    import ifcopenshell

    from conftest import shared_ifc

    office = shared_ifc("Office_A_20110811.ifc")
    stairs = {s.GlobalId: s.Name for s in ifcopenshell.open(office).by_type("IfcStair")}
    out = bimnav("plan", office, "--from", "140", "--to", "203", "--robot-profile", "legged", "--json")
    assert out.returncode == 0, out.stderr
    (change,) = json.loads(out.stdout)["storey_changes"]
    assert change["kind"] == "stair" and change["connector"] in stairs
    assert (change["from_storey_name"], change["to_storey_name"]) == ("Level 1", "Level 2")
    out = bimnav("plan", office, "--from", "140", "--to", "203")
    assert out.returncode == 3 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert "203 · OPEN OFFICE is on Level 2" in out.stderr and "the only ways there are stairs" in out.stderr
    assert all(name in out.stderr for name in stairs.values())
    assert "--robot-profile legged" in out.stderr and "--allow-handover" in out.stderr
    # a hoist declared in a site file takes the wheeled robot up; a broken file is one line, exit 2
    (tmp_path / "site.toml").write_text('[[connector]]\nname = "Hoist A"\nkind = "lift"\n'
                                        'storeys = ["Level 1", "Level 2"]\nat = [25.0, -20.0]\n'
                                        'rooms = ["142", "202"]\n', encoding="utf-8")
    out = bimnav("plan", office, "--from", "140", "--to", "203", "--connectors", tmp_path / "site.toml", "--json")
    assert out.returncode == 0, out.stderr
    assert [c["label"] for c in json.loads(out.stdout)["storey_changes"]] == ["Hoist A"]
    out = bimnav("inspect", office, "--connectors", tmp_path / "site.toml", "--json")
    listed = {v["name"]: v for v in json.loads(out.stdout)["vertical_connections"]}
    assert {v["source"] for v in listed.values()} == {"ifc", "site file"} and len(listed) == 3
    assert all(len(v["landings"]) == 2 for v in listed.values())
    (tmp_path / "bad.toml").write_text('[[connector]]\nname = "Hoist A"\nkind = "crane"\n', encoding="utf-8")
    out = bimnav("plan", office, "--from", "140", "--to", "203", "--connectors", tmp_path / "bad.toml")
    assert out.returncode == 2 and "kind must be one of lift, ramp, stair" in out.stderr
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


def test_an_ambiguous_room_name_lists_every_candidate_with_its_id(load_real):
    from conftest import shared_ifc

    office = load_real("Office_A_20110811.ifc")
    corridors = [s for s in office.spaces if s.long_name.upper() == "CORRIDOR"]
    assert len(corridors) >= 6  # Office_A has six rooms called CORRIDOR
    out = bimnav("plan", shared_ifc("Office_A_20110811.ifc"), "--from", "CORRIDOR", "--to", "GEOINT")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert lines[0].startswith(f"bimnav: error: {len(corridors)} rooms are called 'CORRIDOR'")
    assert len(lines) == 1 + len(corridors)
    for space in corridors:  # each with its label, storey and id, whole
        assert sum(space.id in line and repr(space.label) in line for line in lines[1:]) == 1, space.id


