"""The survey plans in the site state: saved by name (replaced with their history kept), listed, read,
deleted, marked started and given their runs; a site state written before plans existed gains the table."""

from __future__ import annotations

import sqlite3

from bimnav.navigation import SiteStore

SELECTION = {"rooms": ["BUREAU 201"], "coverage": 0.8, "dock": "HALL CENTRAL"}


def test_a_plan_is_saved_listed_read_and_deleted_by_name(tmp_path):
    store = SiteStore(tmp_path / "site.db")
    store.save_survey_plan("nightly", SELECTION, schedule="0 18 * * *", timezone="Europe/Paris", created_s=100.0)
    store.save_survey_plan("adhoc", {"rooms": []}, schedule=None, timezone="UTC", created_s=200.0)
    store.close()
    store = SiteStore(tmp_path / "site.db")  # read back by another connection: it was committed
    assert [plan["name"] for plan in store.survey_plans()] == ["adhoc", "nightly"]
    assert store.survey_plan("nightly") == {
        "name": "nightly", "selection": SELECTION, "schedule": "0 18 * * *", "timezone": "Europe/Paris",
        "created_s": 100.0, "last_started_s": None, "runs": []}
    assert store.survey_plan("nothing") is None
    assert store.delete_survey_plan("adhoc") and not store.delete_survey_plan("adhoc")
    assert [plan["name"] for plan in store.survey_plans()] == ["nightly"]


def test_replacing_a_plan_keeps_its_history_and_first_save(tmp_path):
    store = SiteStore(tmp_path / "site.db")
    store.save_survey_plan("nightly", SELECTION, schedule="0 18 * * *", timezone="Europe/Paris", created_s=100.0)
    store.mark_survey_plan_started("nightly", 500.0)
    store.add_survey_plan_run("nightly", 3)
    store.add_survey_plan_run("nightly", 7)
    store.save_survey_plan("nightly", {"rooms": []}, schedule="0 6 * * 1-5", timezone="UTC", created_s=900.0)
    assert store.survey_plan("nightly") == {
        "name": "nightly", "selection": {"rooms": []}, "schedule": "0 6 * * 1-5", "timezone": "UTC",
        "created_s": 100.0, "last_started_s": 500.0, "runs": [3, 7]}
    store.add_survey_plan_run("gone", 8)  # a plan deleted meanwhile: nothing to record, nothing made
    assert store.survey_plan("gone") is None


def test_a_site_state_from_before_plans_opens_and_gains_the_table(tmp_path):
    path = tmp_path / "old.db"
    old = sqlite3.connect(path)  # the schema as bimnav wrote it before survey plans, with a run in it
    old.executescript("""
        CREATE TABLE scans (space_id TEXT PRIMARY KEY, last_scanned_s REAL NOT NULL);
        CREATE TABLE survey_runs (run INTEGER PRIMARY KEY AUTOINCREMENT, started_s REAL NOT NULL,
                                  finished_s REAL NOT NULL, record TEXT NOT NULL);
        INSERT INTO scans VALUES ('R1', 42.0);
        INSERT INTO survey_runs (started_s, finished_s, record) VALUES (1.0, 2.0, '{"outcome": "SUCCEEDED"}');
    """)
    old.commit()
    old.close()
    store = SiteStore(path)
    assert store.survey_plans() == [] and store.conditions().last_scanned_s == {"R1": 42.0}
    store.save_survey_plan("nightly", SELECTION, schedule="@daily", timezone="UTC", created_s=1.0)
    store.add_survey_plan_run("nightly", store.survey_runs()[0]["run"])
    assert store.survey_plan("nightly")["runs"] == [1]
    store.close()
    tables = {row[0] for row in sqlite3.connect(path).execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    assert {"survey_plans", "scans", "survey_runs", "mission"} <= tables
