"""The survey plans' API against a real server on 127.0.0.1: saved, listed with their next run, removed;
a bad schedule or an unknown room refused (400) in one line naming it, a name saved already 409, an
unknown plan 404; control needs the token."""

from __future__ import annotations

import httpx
import pytest

from conftest import running_server

HEADERS = {"X-Bimnav-Token": "test-token"}
NIGHTLY = {"name": "nightly", "rooms": ["BUREAU 201"], "schedule": "0 18 * * *", "timezone": "Europe/Paris"}


@pytest.fixture
def planned(demo_building, tmp_path):
    from bimnav.navigation import Site, SiteStore

    with running_server(demo_building, site=Site(demo_building, store=SiteStore(tmp_path / "site.db"))) as running:
        yield running


def test_a_plan_is_saved_listed_and_removed(planned):
    base, _, session = planned
    assert httpx.get(f"{base}/api/survey/plans").json() == {"plans": [], "running": None, "waiting": [],
                                                            "reason": None}
    saved = httpx.post(f"{base}/api/survey/plans", json=NIGHTLY, headers=HEADERS)
    assert saved.status_code == 200, saved.text
    [plan] = saved.json()["plans"]
    assert (plan["name"], plan["rooms"], plan["schedule"], plan["timezone"], plan["coverage"]) == (
        "nightly", ["BUREAU 201"], "0 18 * * *", "Europe/Paris", 0.9)
    assert plan["next_run"].endswith(("T18:00:00+01:00", "T18:00:00+02:00")) and plan["state"] == "idle"
    assert plan["runs"] == [] and plan["last_run"] is None and not plan["due"]
    assert httpx.get(f"{base}/api/survey/plans").json()["plans"] == [plan]
    assert session.site.store.survey_plan("nightly")["selection"]["rooms"] == ["BUREAU 201"]  # in the site state
    removed = httpx.delete(f"{base}/api/survey/plans/nightly", headers=HEADERS)
    assert removed.status_code == 200 and removed.json() == {"removed": "nightly"}
    assert httpx.get(f"{base}/api/survey/plans").json()["plans"] == []


def test_a_name_saved_already_is_409_unless_replaced(planned):
    base, _, _ = planned
    assert httpx.post(f"{base}/api/survey/plans", json=NIGHTLY, headers=HEADERS).status_code == 200
    again = httpx.post(f"{base}/api/survey/plans", json=NIGHTLY | {"schedule": "@hourly"}, headers=HEADERS)
    assert again.status_code == 409 and again.json() == {
        "detail": "a survey plan called 'nightly' is already saved: remove it first, or replace it"}
    replaced = httpx.post(f"{base}/api/survey/plans", json=NIGHTLY | {"schedule": "@hourly", "replace": True},
                          headers=HEADERS)
    assert replaced.status_code == 200 and replaced.json()["plans"][0]["schedule"] == "@hourly"


def test_a_bad_schedule_zone_or_room_is_400_naming_it(planned):
    base, _, _ = planned
    for body, words in ((NIGHTLY | {"schedule": "0 25 * * *"}, "schedule '0 25 * * *' is not a cron expression"),
                        (NIGHTLY | {"timezone": "Mars/Olympus"}, "time zone 'Mars/Olympus'"),
                        (NIGHTLY | {"rooms": ["BUREAU 999"]}, "no room called 'BUREAU 999'"),
                        (NIGHTLY | {"dock": "NOWHERE"}, "no room called 'NOWHERE'"),
                        (NIGHTLY | {"closed_doors": ["NOWHERE"]}, "'NOWHERE'")):
        refused = httpx.post(f"{base}/api/survey/plans", json=body, headers=HEADERS)
        assert refused.status_code == 400 and words in refused.json()["detail"], (body, refused.text)
    assert httpx.post(f"{base}/api/survey/plans", json=NIGHTLY | {"coverage": 2}, headers=HEADERS).status_code == 422
    assert httpx.get(f"{base}/api/survey/plans").json()["plans"] == []


def test_an_unknown_plan_is_404_and_control_needs_the_token(planned):
    base, _, _ = planned
    gone = httpx.delete(f"{base}/api/survey/plans/nothing", headers=HEADERS)
    assert gone.status_code == 404 and gone.json() == {"detail": "no survey plan called 'nothing'"}
    run = httpx.post(f"{base}/api/survey/plans/nothing/run", headers=HEADERS)
    assert run.status_code == 404 and "no survey plan called 'nothing'" in run.json()["detail"]
    assert httpx.post(f"{base}/api/survey/plans", json=NIGHTLY).status_code == 401
    assert httpx.delete(f"{base}/api/survey/plans/nightly").status_code == 401
    assert httpx.post(f"{base}/api/survey/plans/nightly/run").status_code == 401
