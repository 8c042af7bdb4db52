"""``bimnav simulate``: a whole mission in the twin, its report and its exit codes."""

from __future__ import annotations

import json

import pytest

from conftest import bimnav_cli as bimnav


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


def test_simulate_refuses_bad_options_before_it_drives(demo_ifc):
    for args, message in ((["--max-time", "0"], "'0' is not a positive number"),
                          (["--mode", "fast"], "invalid choice: 'fast'"),
                          (["--localization", "gps"], "invalid choice: 'gps'")):
        out = bimnav("simulate", demo_ifc, "--from", "BUREAU 201", "--to", "CORRIDOR NORD", *args)
        assert out.returncode == 2 and message in out.stderr and out.stdout == "", args


def test_simulate_needs_one_missions_rooms_or_a_fleet_and_not_both(demo_ifc, capsys):
    from bimnav.cli import main

    assert main(["simulate", str(demo_ifc)]) == 2
    assert "simulate needs --from and --to (one mission), or --robots N (a fleet)" in capsys.readouterr().err
    assert main(["simulate", str(demo_ifc), "--robots", "2", "--from", "BUREAU 201"]) == 2
    assert "--robots draws the fleet's missions itself" in capsys.readouterr().err
    assert main(["simulate", str(demo_ifc), "--robots", "2", "--robot-profile", "r1=legged,r3=jackal"]) == 2
    assert "there is no robot 'r3'; the robots are r1, r2" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", str(demo_ifc), "--robots", "0"])
    assert exit_.value.code == 2 and "'0' is not a positive number" in capsys.readouterr().err
