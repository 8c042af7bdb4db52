"""Every command against the exit-status contract of docs/outputs.md: 0 on success; 2 for bad input (a
missing or broken file, an unknown room, a bad option, a path that cannot be written) with one line on
stderr naming the problem and nothing on stdout; 3 when no route exists, the reason on stderr; 4 when a
simulated mission or a survey does not succeed, its report on stdout. The servers (demo, serve, twin)
run until stopped: for them, bad input only."""

from __future__ import annotations

import json

import pytest

from bimnav.cli import COMMANDS, main
from bimnav.navigation.site_store import SiteStore
from conftest import SHARED

RCV = SHARED / "uwb" / "rcv_uwb"
UNWRITABLE = "/proc/bimnav-nowhere"  # no process may make a folder under /proc


def _run(capsys, *args) -> tuple[int, str, str]:
    """``bimnav ARGS`` in this process: its status, stdout and stderr (argparse's refusals exit 2)."""
    capsys.readouterr()
    try:
        status = main([str(a) for a in args])
    except SystemExit as exc:
        status = int(exc.code or 0)
    out, err = capsys.readouterr()
    return status, out, err


def _bad_input(demo_ifc, tmp_path) -> dict[str, list]:
    """A case of bad input per command, and the words its one line must have."""
    missing = tmp_path / "missing.ifc"
    return {
        "demo": [("--port", "70000"), "not a port"],
        "serve": [(missing,), "no such file"],
        "twin": [("--ros2", missing), "no such file"],
        "inspect": [(missing,), "no such file"],
        "plan": [(demo_ifc, "--from", "BUREAU 201", "--to", "Nowhere"), "no room called 'Nowhere'"],
        "map": [(demo_ifc, "-o", f"{UNWRITABLE}/map"), UNWRITABLE],
        "simulate": [(demo_ifc, "--from", "Nowhere", "--to", "BUREAU 201"), "no room called 'Nowhere'"],
        "locate-assets": [(tmp_path / "none.csv", "--anchor-height", "1"), "no such file"],
        "uwb-calibrate": [(tmp_path / "none.csv", "--anchors", tmp_path / "a.csv", "--use", "a"), "no such file"],
        "survey": [(demo_ifc, "--state", tmp_path, "--json"), "not a bimnav site state file"],
        "changes": [(demo_ifc, "--state", tmp_path / "none.db", "-o", tmp_path / "c"), "no such site state file"],
        "experiment": [("hazard", "--out", f"{UNWRITABLE}/x"), UNWRITABLE],
        "study": [("analyze", tmp_path / "none.csv"), "none.csv"],
        "bcf": [(demo_ifc, "--state", tmp_path / "none.db", "-o", tmp_path / "f.bcf"), "no such site state file"],
        "report": [(demo_ifc, "--state", tmp_path / "none.db", "-o", tmp_path / "r"), "no such site state file"],
        "demo-building": [(f"{UNWRITABLE}/x.ifc",), UNWRITABLE],
        "survey-plan": [("list", "--state", tmp_path / "none.db"), "no such site state file"],
        "progress": [(demo_ifc, "--state", tmp_path / "none.db"), "no such site state file"],
        "export-3d": [(missing, "-o", tmp_path / "b.glb"), "no such file"],
        "export-gazebo": [(missing, "-o", tmp_path / "world"), "no such file"],
    }


def test_every_command_has_a_case_of_bad_input(demo_ifc, tmp_path):
    assert set(_bad_input(demo_ifc, tmp_path)) == {c.replace("_cmd", "").replace("_", "-") for c in COMMANDS}


@pytest.mark.parametrize("command", [c.replace("_cmd", "").replace("_", "-") for c in COMMANDS])
def test_bad_input_is_status_2_with_one_line_on_stderr_naming_it(capsys, demo_ifc, tmp_path, command):
    args, words = _bad_input(demo_ifc, tmp_path)[command]
    status, out, err = _run(capsys, command, *args)
    lines = [line for line in err.splitlines() if line.startswith("bimnav")]
    assert status == 2 and out == "" and "Traceback" not in err, err
    assert len(lines) == 1 and words in lines[0], err


def test_success_is_status_0(capsys, demo_ifc, tmp_path):
    state = tmp_path / "site.db"
    SiteStore(state).close()
    cases = [
        ("inspect", demo_ifc, "--json"),
        ("plan", demo_ifc, "--from", "BUREAU 201", "--to", "CORRIDOR NORD", "--json"),
        ("map", demo_ifc, "-o", tmp_path / "map", "--json"),
        ("demo-building", tmp_path / "copy.ifc"),
        ("uwb-calibrate", RCV / "ranges.csv", "--anchors", RCV / "anchors.csv", "--use", "s1_a1", "--json"),
        ("locate-assets", RCV / "ranges.csv", "--anchors-z", RCV / "anchors.csv", "--json"),
        ("report", demo_ifc, "--state", state, "-o", tmp_path / "report", "--json"),
        ("bcf", demo_ifc, "--state", state, "-o", tmp_path / "findings.bcf", "--json"),
    ]
    for args in cases:
        status, out, err = _run(capsys, *args)
        assert status == 0, (args[0], err)
        if "--json" in args:
            json.loads(out)


def test_no_route_is_status_3_with_the_reason_on_stderr(capsys, demo_ifc):
    # BUREAU 201's one door (D07) closed: no way out of it
    for command in ("plan", "simulate"):
        status, out, err = _run(capsys, command, demo_ifc, "--from", "BUREAU 201", "--to", "CORRIDOR NORD",
                                "--closed-door", "D07", "--json")
        assert status == 3 and out == "", (command, out)
        assert err.startswith("bimnav: ") and "D07" in err and "Traceback" not in err, (command, err)


@pytest.mark.slow  # a mission and a survey in the twin
def test_a_mission_or_survey_that_does_not_succeed_is_status_4_with_its_report_on_stdout(capsys, demo_ifc, tmp_path):
    status, out, err = _run(capsys, "simulate", demo_ifc, "--from", "BUREAU 201", "--to", "SALLE D'ESSAI",
                            "--max-time", "1", "--json")
    assert status == 4 and json.loads(out)["outcome"] == "FAILED", err
    # every bit of a room's free floor: the floor under the twin's boxes (not in the BIM) is never seen
    status, out, err = _run(capsys, "survey", demo_ifc, "--state", tmp_path / "site.db", "--rooms", "SALLE D'ESSAI",
                            "--dock", "SALLE D'ESSAI", "--coverage", "1.0", "--json")
    assert status == 4 and json.loads(out)["outcome"] == "INCOMPLETE", err
