"""``bimnav survey-plan {add,list,remove}``: plans saved in the site state and listed with their next run;
a bad schedule, time zone or room refused in one line naming it (exit 2); and ``survey --plan``'s part,
:func:`bimnav.cli.survey_plan.survey_by_plan`, driving a saved plan's survey and giving the plan its run."""

from __future__ import annotations

import json
import time

import pytest

from bimnav.navigation import SiteStore
from conftest import bimnav_cli


def _refused(out, *words: str) -> str:
    assert out.returncode == 2 and "Traceback" not in out.stderr
    [line] = out.stderr.strip().splitlines()
    for word in words:
        assert word in line
    return line


def test_a_plan_is_added_listed_and_removed(demo_ifc, tmp_path):
    state = tmp_path / "site.db"
    added = bimnav_cli("survey-plan", "add", demo_ifc, "nightly", "--rooms", "BUREAU 201", "BUREAU 202",
                       "--coverage", "0.8", "--schedule", "0 18 * * *", "--timezone", "Europe/Paris", "--state", state)
    assert added.returncode == 0, added.stderr
    assert added.stdout.startswith("saved survey plan nightly: next run 20") and "+0" in added.stdout
    by_hand = bimnav_cli("survey-plan", "add", demo_ifc, "adhoc", "--dock", "HALL CENTRAL", "--timezone", "UTC",
                         "--state", state)
    assert by_hand.returncode == 0 and "run by hand only" in by_hand.stdout
    listed = json.loads(bimnav_cli("survey-plan", "list", "--state", state, "--json").stdout)
    assert [p["name"] for p in listed] == ["adhoc", "nightly"]
    nightly = listed[1]
    assert (nightly["rooms"], nightly["coverage"], nightly["schedule"], nightly["timezone"]) == (
        ["BUREAU 201", "BUREAU 202"], 0.8, "0 18 * * *", "Europe/Paris")
    assert nightly["next_run"].endswith(("T18:00:00+01:00", "T18:00:00+02:00")) and not nightly["due"]
    assert nightly["runs"] == [] and nightly["last_run"] is None and listed[0]["next_run"] is None
    text = bimnav_cli("survey-plan", "list", "--state", state).stdout.splitlines()
    assert text[0] == "adhoc: no schedule (UTC); by hand; never run; runs: none"
    assert text[1].startswith("nightly: 0 18 * * * (Europe/Paris); next 20") and text[1].endswith("never run; runs: none")
    removed = bimnav_cli("survey-plan", "remove", "adhoc", "--state", state)
    assert removed.returncode == 0 and [p["name"] for p in SiteStore(state).survey_plans()] == ["nightly"]


def test_a_plan_of_a_name_saved_is_replaced_only_when_asked(demo_ifc, tmp_path):
    state = tmp_path / "site.db"
    assert bimnav_cli("survey-plan", "add", demo_ifc, "p", "--state", state, "--timezone", "UTC").returncode == 0
    _refused(bimnav_cli("survey-plan", "add", demo_ifc, "p", "--state", state, "--timezone", "UTC"),
             "'p' is already saved")
    again = bimnav_cli("survey-plan", "add", demo_ifc, "p", "--schedule", "@hourly", "--replace", "--state", state,
                       "--timezone", "UTC")
    assert again.returncode == 0 and SiteStore(state).survey_plan("p")["schedule"] == "@hourly"


@pytest.mark.parametrize("schedule", ["0 25 * * *", "daily", "0 18 * *"])
def test_a_bad_schedule_exits_2_with_one_line_naming_it(demo_ifc, tmp_path, schedule):
    out = bimnav_cli("survey-plan", "add", demo_ifc, "p", "--schedule", schedule, "--state", tmp_path / "s.db")
    _refused(out, f"schedule {schedule!r} is not a cron expression", "e.g. '0 18 * * *'")
    assert not (tmp_path / "s.db").exists()  # refused before anything was written


def test_an_unknown_room_dock_or_time_zone_exits_2_naming_it(demo_ifc, tmp_path):
    state = tmp_path / "s.db"
    _refused(bimnav_cli("survey-plan", "add", demo_ifc, "p", "--rooms", "BUREAU 999", "--state", state),
             "no room called 'BUREAU 999'")
    _refused(bimnav_cli("survey-plan", "add", demo_ifc, "p", "--dock", "NOWHERE", "--state", state),
             "no room called 'NOWHERE'")
    _refused(bimnav_cli("survey-plan", "add", demo_ifc, "p", "--timezone", "Mars/Olympus", "--state", state),
             "time zone 'Mars/Olympus'")
    bad_share = bimnav_cli("survey-plan", "add", demo_ifc, "p", "--coverage", "1.5", "--state", state)
    assert bad_share.returncode == 2 and "--coverage: '1.5' is not a share" in bad_share.stderr.splitlines()[-1]


def test_listing_or_removing_needs_a_site_state_and_a_known_plan(tmp_path):
    _refused(bimnav_cli("survey-plan", "list", "--state", tmp_path / "none.db"), "no such site state")
    SiteStore(tmp_path / "site.db").close()
    assert bimnav_cli("survey-plan", "list", "--state", tmp_path / "site.db").stdout == "no survey plans\n"
    _refused(bimnav_cli("survey-plan", "remove", "x", "--state", tmp_path / "site.db"),
             "no survey plan called 'x'")


@pytest.mark.slow
def test_a_saved_plan_is_driven_by_name_and_given_its_run(demo_ifc, tmp_path):
    state = tmp_path / "site.db"
    assert bimnav_cli("survey-plan", "add", demo_ifc, "nightly", "--rooms", "BUREAU 201", "--schedule", "0 18 * * *",
                      "--state", state).returncode == 0
    before = time.time()
    out = bimnav_cli("survey", demo_ifc, "--plan", "nightly", "--state", state, "--seed", "2", "--json")
    result = json.loads(out.stdout)
    assert [r["label"] for r in result["rooms"]] == ["BUREAU 201"] and result["run"] == 1
    assert out.returncode == (0 if result["outcome"] == "SUCCEEDED" else 4)
    plan = SiteStore(state).survey_plan("nightly")
    assert plan["runs"] == [1] and plan["last_started_s"] >= before
    listed = json.loads(bimnav_cli("survey-plan", "list", "--state", state, "--json").stdout)
    assert listed[0]["last_run"]["run"] == 1 and listed[0]["last_run"]["outcome"] == result["outcome"]


def test_a_saved_plan_refuses_the_survey_s_own_selection_beside_it(demo_ifc, tmp_path):
    state = tmp_path / "site.db"
    assert bimnav_cli("survey-plan", "add", demo_ifc, "nightly", "--state", state).returncode == 0
    beside = bimnav_cli("survey", demo_ifc, "--plan", "nightly", "--state", state, "--rooms", "BUREAU 201",
                        "--dock", "HALL CENTRAL")
    _refused(beside, "--plan nightly: the plan says what to survey; leave out --rooms, --dock")
    _refused(bimnav_cli("survey", demo_ifc, "--plan", "other", "--state", state), "no survey plan called 'other'")
    assert SiteStore(state).survey_runs() == []
