"""The survey plans' scheduler on a real operator session (the twin, its control loop running): with the
scheduler's clock set by the test, a due plan starts a survey; a second plan due meanwhile waits, says
why, and starts once the first has ended, never two at once; a plan due during a mission waits for it;
each plan is given the run it made. The robot's clock runs as fast as the loop can; the tests wait for
states, not for the clock."""

from __future__ import annotations

import time
from datetime import UTC, datetime

import httpx
import pytest

from bimnav.app.server.scheduler import SurveyScheduler
from bimnav.app.services.survey_plans import SurveyPlan, describe_plans, save_plan
from bimnav.errors import BusyError
from bimnav.navigation import Site, SiteStore
from conftest import running_server

NOON = datetime(2025, 6, 2, 12, tzinfo=UTC).timestamp()  # 14:00 in Paris
EVENING = datetime(2025, 6, 2, 16, tzinfo=UTC).timestamp()  # 18:00 in Paris (summer time)
CONTROL = {"X-Bimnav-Token": "test-token"}


class Clock:
    """The scheduler's time now, epoch seconds, as the test sets it."""

    def __init__(self, now_s: float):
        self.now_s = now_s

    def __call__(self) -> float:
        return self.now_s


@pytest.fixture
def session(demo_building, tmp_path):
    from bimnav.app.server.session import OperatorSession

    running = OperatorSession(Site(demo_building, store=SiteStore(tmp_path / "site.db")), speedup=100.0)
    running.start()
    yield running
    running.close()


def _until(predicate, timeout_s: float = 300.0, *, meanwhile=lambda: None) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, "the state never came"
        meanwhile()
        time.sleep(0.1)


def _plan(store, name: str, room: str, schedule: str) -> None:
    save_plan(store, SurveyPlan(name, rooms=(room,), schedule=schedule, timezone="Europe/Paris", created_s=NOON))


@pytest.mark.slow  # surveys driven in the twin
def test_a_due_plan_starts_a_survey_and_a_second_one_waits_until_it_ends(session):
    store = session.site.store
    _plan(store, "evening", "BUREAU 201", "0 18 * * *")
    _plan(store, "later", "BUREAU 202", "30 18 * * *")
    clock = Clock(NOON)
    scheduler = SurveyScheduler(session, clock=clock)
    assert scheduler.check() is None and not session.busy  # nothing due at 14:00
    clock.now_s = EVENING
    assert scheduler.check() == "evening" and session.busy
    assert [r["label"] for r in session.surveys.status()["survey"]["rooms"]] == ["BUREAU 201"]
    clock.now_s = EVENING + 3600  # 19:00: "later" is due too, the robot busy with "evening"

    def never_two():
        with session.lock:  # the survey ends on a control tick, under the lock: busy and the check see one state
            if not session.busy:
                return  # it has just ended: the check after the wait starts "later"
            assert scheduler.check() is None  # nothing else starts while the survey runs
            status = scheduler.status()
            assert status["running"] == "evening" and status["waiting"] == ["later"]
            assert status["reason"].startswith("the robot is busy (survey plan 'evening' runs)")

    _until(lambda: not session.busy, meanwhile=never_two)
    assert scheduler.check() == "later"  # the first's end seen, the second started
    first = store.survey_plan("evening")
    assert first["runs"] == [1] and first["last_started_s"] == EVENING
    assert [r["label"] for r in session.surveys.status()["survey"]["rooms"]] == ["BUREAU 202"]
    _until(lambda: not session.busy, meanwhile=lambda: scheduler.check())
    assert scheduler.check() is None and scheduler.status() == {"running": None, "waiting": [], "reason": None,
                                                                  "problems": {}}
    runs = {run["run"]: run["record"] for run in store.survey_runs()}
    assert store.survey_plan("later")["runs"] == [2] and set(runs) == {1, 2}
    assert [r["label"] for r in runs[1]["rooms"]] == ["BUREAU 201"]
    assert [r["label"] for r in runs[2]["rooms"]] == ["BUREAU 202"]
    listed = {plan["name"]: plan["last_run"] for plan in describe_plans(store, EVENING + 3600)}
    assert (listed["evening"]["run"], listed["evening"]["outcome"]) == (1, runs[1]["outcome"])
    assert (listed["later"]["run"], listed["later"]["outcome"]) == (2, runs[2]["outcome"])
    clock.now_s = EVENING + 7200  # both ran since their last time: neither is due until tomorrow
    assert scheduler.check() is None and not session.busy


@pytest.mark.slow
def test_a_plan_due_during_a_mission_waits_for_it_and_starts_after(session):
    _plan(session.site.store, "evening", "BUREAU 201", "0 18 * * *")
    scheduler = SurveyScheduler(session, clock=Clock(EVENING))
    session.move("BUREAU 203")
    assert session.busy and scheduler.check() is None
    assert scheduler.status()["waiting"] == ["evening"] and "busy" in scheduler.status()["reason"]
    with pytest.raises(BusyError, match="the robot is busy"):
        scheduler.run_now("evening")
    session.stop()
    _until(lambda: not session.busy)
    assert scheduler.check() == "evening" and session.surveys.running
    session.stop()  # the survey stopped: kept as cut short; the plan is not due again today
    _until(lambda: not session.busy)
    assert scheduler.check() is None and scheduler.status()["running"] is None


@pytest.mark.slow
def test_a_plan_is_run_now_over_the_api_and_a_second_run_is_409(demo_building, tmp_path):
    store = SiteStore(tmp_path / "site.db")
    save_plan(store, SurveyPlan("adhoc", rooms=("BUREAU 201",), timezone="UTC"))
    with running_server(demo_building, site=Site(demo_building, store=store), speedup=100.0) as (base, _, session):
        started = httpx.post(f"{base}/api/survey/plans/adhoc/run", headers=CONTROL)
        assert started.status_code == 200, started.text
        assert started.json()["running"] == "adhoc" and started.json()["plans"][0]["state"] == "running"
        assert session.surveys.running
        again = httpx.post(f"{base}/api/survey/plans/adhoc/run", headers=CONTROL)
        assert again.status_code == 409 and "the robot is busy" in again.json()["detail"]
        httpx.post(f"{base}/api/survey/stop", headers=CONTROL).raise_for_status()


def test_serve_names_the_scheduled_plans_and_their_next_run_a_missed_one_due_now(tmp_path):
    from bimnav.app.server.serve import scheduled_plans

    store = SiteStore(tmp_path / "site.db")
    _plan(store, "evening", "BUREAU 201", "0 18 * * *")
    _plan(store, "morning", "BUREAU 202", "0 7 * * 1-5")  # 2 June 2025 is a Monday: next on Tuesday 07:00
    save_plan(store, SurveyPlan("by-hand", timezone="UTC", created_s=NOON))
    assert scheduled_plans(store, NOON) == [
        "survey plan evening (0 18 * * *, Europe/Paris): next run 2025-06-02T18:00+02:00",
        "survey plan morning (0 7 * * 1-5, Europe/Paris): next run 2025-06-03T07:00+02:00"]
    assert scheduled_plans(store, EVENING + 86400 * 3)[0] == \
        "survey plan evening (0 18 * * *, Europe/Paris): due now (a run was missed)"
