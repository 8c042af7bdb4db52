"""The command line as a user runs it, on real files: through its entry point in this process
(conftest.bimnav_cli), and ``python -m bimnav`` as a process of its own for the entry itself."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from bimnav.ifc import load_building
from conftest import bimnav_cli as bimnav
from conftest import bimnav_process


def test_help_lists_the_commands():
    out = bimnav_process("--help")
    assert out.returncode == 0
    for command in ("demo", "inspect", "demo-building"):
        assert command in out.stdout


def test_demo_building_writes_a_file_that_reads_back(tmp_path):
    out = bimnav("demo-building", tmp_path / "sub" / "demo.ifc")
    assert out.returncode == 0, out.stderr
    building = load_building(tmp_path / "sub" / "demo.ifc")
    assert {"CORRIDOR OUEST", "CORRIDOR EST"} <= {s.long_name for s in building.spaces}


def test_demo_building_refuses_a_name_that_is_not_ifc(tmp_path):
    out = bimnav("demo-building", tmp_path / "demo.txt")
    assert out.returncode == 2 and "must end in .ifc" in out.stderr and "Traceback" not in out.stderr


def test_inspect_json_has_the_documented_fields(demo_ifc):
    out = bimnav("inspect", demo_ifc, "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert {"schema", "storeys", "spaces", "doors", "walls", "warnings"} <= set(report)
    assert set(report["storeys"][0]) >= {"id", "name", "elevation_m"}
    assert set(report["spaces"][0]) >= {"id", "name", "long_name", "storey", "area_m2", "centroid", "materials",
                                        "glazed"}
    assert set(report["doors"][0]) >= {"id", "name", "spaces", "link_source", "width_m", "operation", "one_way"}
    assert set(report["walls"]) >= {"count", "glass_count"}
    space_ids = {s["id"] for s in report["spaces"]}
    assert all(set(d["spaces"]) <= space_ids for d in report["doors"])
    assert report["walls"]["glass_count"] == 21


def test_inspect_table_is_readable(demo_ifc):
    out = bimnav("inspect", demo_ifc)
    assert out.returncode == 0
    assert "CORRIDOR OUEST <-> HALL CENTRAL" in out.stdout
    assert "Spaces (12)" in out.stdout and "Doors (15)" in out.stdout
    assert "(one-way)" in out.stdout


def test_demo_prints_the_demo_building():
    out = bimnav("demo", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert len(report["spaces"]) == 12 and len(report["doors"]) == 15


def test_a_usage_error_exits_2_without_traceback():
    out = bimnav("inspect")
    assert out.returncode == 2 and "Traceback" not in out.stderr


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


def test_study_analyze_refuses_a_file_that_is_not_a_study_log(tmp_path):
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    out = bimnav("study", "analyze", tmp_path / "x.csv")
    assert out.returncode == 2 and "not a bimnav study log" in out.stderr and "Traceback" not in out.stderr
    (tmp_path / "y.csv").write_text("participant,mode,t_s,kind,name,value\nP1,basic,abc,click,map,1\n")
    out = bimnav("study", "analyze", tmp_path / "y.csv")
    assert out.returncode == 2 and "line 2: t_s is not a number: 'abc'" in out.stderr


def test_the_localization_choices_are_the_twins():
    from bimnav.app import cli
    from bimnav.navigation import Localization

    assert cli.LOCALIZATION == tuple(m.value for m in Localization)


def test_the_weight_terms_are_the_planner_s():
    from bimnav.app import cli_parser
    from bimnav.semantic.weights import TERMS

    assert cli_parser.WEIGHT_TERMS == TERMS


def test_parsing_the_command_line_imports_no_numerics():
    """``bimnav --help`` (and a wrong option) answers before numpy, numba or IfcOpenShell load."""
    code = ("import sys, bimnav.app.cli; bimnav.app.cli.build_parser(); "
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'numpy', 'numba', 'scipy', 'ifcopenshell'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_a_robot_profile_changes_which_doors_the_route_may_take(demo_ifc, tmp_path):
    """The demo's office doors are 0.9 m: a Jackal (0.43 m + 2 × 0.1 m) passes them (the other plan
    tests), a robot 0.8 m wide does not, and the refusal says so; a bad profile is one line."""
    (tmp_path / "wide.toml").write_text("width_m = 0.8\n")
    out = bimnav("plan", demo_ifc, "--from", "CORRIDOR NORD", "--to", "BUREAU 201", "--robot-profile",
                 tmp_path / "wide.toml")
    assert out.returncode == 3 and "0.80 m plus 0.10 m on each side" in out.stderr, out.stderr
    (tmp_path / "bad.toml").write_text("width_m = 'wide'\n")
    out = bimnav("map", demo_ifc, "-o", tmp_path / "maps", "--robot-profile", tmp_path / "bad.toml")
    assert out.returncode == 2 and "width_m must be a number" in out.stderr and "Traceback" not in out.stderr


def test_office_a_upstairs_by_its_stairs_for_a_legged_robot_and_a_reason_for_the_default(tmp_path):
    """Issue #23's done-when: Level 1 → Level 2 of Office_A, a real file; the stairs are the IFC's own
    IfcStair, and the refusal names them and the options that would allow the climb."""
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


def test_simulate_drives_a_legged_robot_up_office_a_s_stairs_and_reports_the_storeys_it_drove_on():
    import ifcopenshell

    from conftest import shared_ifc

    ifc = shared_ifc("Office_A_20110811.ifc")
    model = ifcopenshell.open(ifc)
    levels = {s.Name: s.GlobalId for s in model.by_type("IfcBuildingStorey")}
    out = bimnav("simulate", ifc, "--from", "121", "--to", "201", "--robot-profile", "legged",
                 "--localization", "truth", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["outcome"] == "SUCCEEDED" and report["collisions"] == 0
    assert report["storeys"] == [levels["Level 1"], levels["Level 2"]]
    assert report["connectors"] and set(report["connectors"]) <= {s.GlobalId for s in model.by_type("IfcStair")}
    assert report["rooms_visited"] == ["121 · CORRIDOR", "S101 · STAIR", "S201 · STAIR", "201 · CORRIDOR"]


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


@pytest.mark.slow  # missions in the twin
def test_simulate_exits_as_documented_0_succeeded_2_bad_input_3_no_route_4_not_succeeded(demo_ifc):
    succeeded = bimnav("simulate", demo_ifc, "--from", "BUREAU 201", "--to", "CORRIDOR NORD", "--json")
    assert succeeded.returncode == 0 and json.loads(succeeded.stdout)["outcome"] == "SUCCEEDED"
    unknown = bimnav("simulate", demo_ifc, "--from", "BUREAU 201", "--to", "Nowhere")
    assert unknown.returncode == 2 and unknown.stdout == "" and "no room called 'Nowhere'" in unknown.stderr
    # BUREAU 201's one door closed: no way out; the reason on stderr, nothing on stdout
    cut = bimnav("simulate", demo_ifc, "--from", "BUREAU 201", "--to", "CORRIDOR NORD", "--closed-door", "D07", "--json")
    assert cut.returncode == 3 and cut.stdout == "", cut.stdout
    assert cut.stderr.startswith("bimnav: ") and "D07" in cut.stderr
    short = bimnav("simulate", demo_ifc, "--from", "BUREAU 201", "--to", "SALLE D'ESSAI", "--max-time", "1", "--json")
    assert short.returncode == 4 and json.loads(short.stdout)["outcome"] != "SUCCEEDED"
