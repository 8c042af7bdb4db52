"""Survey plans: a cron schedule's next times on a time zone's wall clock (against times worked out by
hand and against a minute-by-minute walk of the clock), across the summer-time changes of Europe/Paris;
which plans are due, missed times coalesced; bad schedules refused in one message naming them."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from zoneinfo import ZoneInfo

import pytest

from bimnav.app.services.survey import SurveyRequest
from bimnav.app.services.survey_plans import (
    PlanExistsError,
    SurveyPlan,
    check_schedule,
    check_timezone,
    describe_plans,
    due,
    next_run,
    save_plan,
    stored_plan,
)
from bimnav.errors import BimnavError, UnknownRoomError
from bimnav.navigation import SiteStore

PARIS = ZoneInfo("Europe/Paris")


def _utc(*parts: int) -> datetime:
    return datetime(*parts, tzinfo=UTC)


def _runs(schedule: str, after: datetime, count: int) -> list[datetime]:
    times = []
    for _ in range(count):
        after = next_run(schedule, after)
        times.append(after.astimezone(UTC))
    return times


def test_every_day_at_18_follows_the_paris_clock_into_summer_time():
    # 18:00 in Paris is 17:00 UTC in winter (UTC+1) and 16:00 UTC from 30 March 2025 (UTC+2)
    after = datetime(2025, 3, 29, 12, 0, tzinfo=PARIS)
    assert _runs("0 18 * * *", after, 3) == [_utc(2025, 3, 29, 17), _utc(2025, 3, 30, 16), _utc(2025, 3, 31, 16)]
    assert next_run("0 18 * * *", after).isoformat() == "2025-03-29T18:00:00+01:00"


def test_every_day_at_18_follows_the_paris_clock_back_to_winter_time():
    after = datetime(2025, 10, 25, 19, 0, tzinfo=PARIS)  # after that day's run: the next is on the 26th, UTC+1
    assert _runs("0 18 * * *", after, 2) == [_utc(2025, 10, 26, 17), _utc(2025, 10, 27, 17)]


def test_a_time_the_spring_change_skips_runs_when_the_clock_comes_back_to_the_schedule():
    # on 30 March 2025 Paris goes from 02:00 to 03:00: 02:30 does not happen; the run is at 03:00 (01:00 UTC)
    after = datetime(2025, 3, 29, 12, 0, tzinfo=PARIS)
    assert _runs("30 2 * * *", after, 2) == [_utc(2025, 3, 30, 1, 0), _utc(2025, 3, 31, 0, 30)]


def test_a_time_the_autumn_change_shows_twice_runs_once():
    # on 26 October 2025 Paris shows 02:30 at 00:30 UTC (summer time) and again at 01:30 UTC: one run, the first
    after = datetime(2025, 10, 25, 12, 0, tzinfo=PARIS)
    assert _runs("30 2 * * *", after, 2) == [_utc(2025, 10, 26, 0, 30), _utc(2025, 10, 27, 1, 30)]


def _walked(minute: int, hour: int, weekdays: set[int], start: datetime, end: datetime) -> list[datetime]:
    """Every UTC minute from ``start`` to ``end`` whose first showing on the Paris clock is ``hour:minute``
    on one of ``weekdays`` (cron's: 0 Sunday … 6 Saturday)."""
    found, t = [], start
    while t < end:
        local = t.astimezone(PARIS)
        if (local.hour, local.minute) == (hour, minute) and (local.isoweekday() % 7) in weekdays and not local.fold:
            found.append(t)
        t += timedelta(minutes=1)
    return found


@pytest.mark.parametrize("schedule, minute, hour, weekdays", [
    ("0 18 * * *", 0, 18, set(range(7))), ("15 9 * * 1-5", 15, 9, {1, 2, 3, 4, 5}), ("45 3 * * 0", 45, 3, {0})])
def test_the_next_times_are_the_clock_s_own_over_both_changes_of_2025(schedule, minute, hour, weekdays):
    for start, end in ((_utc(2025, 3, 20), _utc(2025, 4, 10)), (_utc(2025, 10, 18), _utc(2025, 11, 8))):
        walked = _walked(minute, hour, weekdays, start, end)
        runs, t = [], start.astimezone(PARIS)
        while (t := next_run(schedule, t)) < end:
            runs.append(t.astimezone(UTC))
        assert runs == walked and len(walked) >= 3


@pytest.mark.parametrize("schedule", ["0 25 * * *", "61 * * * *", "* * *", "0 18 * * * *", "every day", "",
                                      "0 0 30 2 *", "*/0 * * * *", "@reboot"])
def test_a_bad_schedule_is_refused_in_one_message_naming_it(schedule):
    with pytest.raises(BimnavError) as refused:
        check_schedule(schedule)
    message = str(refused.value)
    assert message.startswith(f"schedule {schedule!r} is not a cron expression: ") and "\n" not in message
    assert "'0 18 * * *'" in message  # what one looks like


def test_nicknames_and_names_of_days_are_schedules():
    assert [check_schedule(s) for s in ("@Daily", "0 7 * * mon-fri", "*/15 * * * *")] == [
        "@daily", "0 7 * * mon-fri", "*/15 * * * *"]
    assert next_run("@daily", datetime(2025, 3, 29, 12, 0, tzinfo=PARIS)).isoformat() == "2025-03-30T00:00:00+01:00"


def test_a_time_zone_is_an_iana_name():
    assert check_timezone("Europe/Paris") == "Europe/Paris"
    for bad in ("Mars/Olympus", "../etc/passwd", "CEST+2"):
        with pytest.raises(BimnavError, match="is not an IANA time zone name"):
            check_timezone(bad)


def test_a_plan_is_due_once_its_time_has_passed_since_it_last_started_missed_times_coalesced():
    saved = _utc(2025, 6, 1, 12).timestamp()
    nightly = SurveyPlan("nightly", schedule="0 18 * * *", timezone="Europe/Paris", created_s=saved)  # 16:00 UTC
    hourly = SurveyPlan("hourly", schedule="0 * * * *", timezone="UTC", created_s=saved)
    by_hand = SurveyPlan("by-hand", created_s=saved)
    plans = [nightly, hourly, by_hand]
    assert due(plans, _utc(2025, 6, 1, 12, 59).timestamp()) == []
    assert due(plans, _utc(2025, 6, 1, 13, 0).timestamp()) == [hourly]
    # three days without a server: each plan due once, the one waiting longest (hourly, since 13:00) first
    assert due(plans, _utc(2025, 6, 4, 9).timestamp()) == [hourly, nightly]
    started = SurveyPlan("nightly", schedule="0 18 * * *", timezone="Europe/Paris", created_s=saved,
                         last_started_s=_utc(2025, 6, 4, 9).timestamp())
    assert due([started], _utc(2025, 6, 4, 15, 59).timestamp()) == []
    assert due([started], _utc(2025, 6, 4, 16, 0).timestamp()) == [started]


def test_a_plan_makes_the_request_of_its_selection(tmp_path):
    plan = SurveyPlan("p", rooms=("A", "B"), storey="RDC", stale_hours=12.0, coverage=0.7, dock="HALL",
                      hazards=("C",), closed_doors=("D1",))
    request = plan.request(state=tmp_path / "s.db", seed=3)
    assert request == SurveyRequest(rooms=("A", "B"), storey="RDC", stale_hours=12.0, coverage=0.7, dock="HALL",
                                    hazards=("C",), closed_doors=("D1",), seed=3, state=tmp_path / "s.db")


def test_saved_plans_come_back_as_saved_and_are_not_replaced_unasked(tmp_path):
    store = SiteStore(tmp_path / "site.db")
    plan = SurveyPlan("nightly", rooms=("BUREAU 201",), coverage=0.8, schedule=" 0  18 * * * ", timezone="Europe/Paris",
                      created_s=10.0)
    saved = save_plan(store, plan)
    assert saved == SurveyPlan("nightly", rooms=("BUREAU 201",), coverage=0.8, schedule="0 18 * * *",
                               timezone="Europe/Paris", created_s=10.0) == stored_plan(store, "nightly")
    with pytest.raises(PlanExistsError, match="'nightly' is already saved"):
        save_plan(store, plan)
    for bad in ("a/b", "tab\there", " "):
        with pytest.raises(BimnavError, match="name"):
            save_plan(store, SurveyPlan(bad))
    with pytest.raises(BimnavError, match="schedule 'nope' is not a cron expression"):
        save_plan(store, SurveyPlan("other", schedule="nope"))
    with pytest.raises(BimnavError, match="no survey plan called 'x' in the site state \\(its plans: 'nightly'\\)"):
        stored_plan(store, "x")


def test_a_plan_lists_the_runs_it_made_with_their_outcomes(tmp_path):
    store = SiteStore(tmp_path / "site.db")
    save_plan(store, SurveyPlan("nightly", schedule="0 18 * * *", timezone="Europe/Paris",
                                created_s=_utc(2025, 6, 1, 12).timestamp()))
    started = _utc(2025, 6, 1, 16).timestamp()
    first = store.record_survey_run(started, started + 600, {"outcome": "SUCCEEDED"})
    store.record_survey_run(started + 700, started + 800, {"outcome": "FAILED"})  # not the plan's
    store.mark_survey_plan_started("nightly", started)
    store.add_survey_plan_run("nightly", first)
    [listed] = describe_plans(store, started + 3600)
    made = {"run": first, "outcome": "SUCCEEDED", "started": "2025-06-01T18:00:00+02:00",
            "finished": "2025-06-01T18:10:00+02:00"}
    assert listed["runs"] == [made] and listed["last_run"] == made
    assert listed["next_run"] == "2025-06-02T18:00:00+02:00" and not listed["due"]
    assert listed["last_started"] == "2025-06-01T18:00:00+02:00"


def test_a_plan_naming_a_room_the_model_lacks_is_refused(demo_building):
    from bimnav.app.services.survey_plans import check_selection

    check_selection(demo_building, SurveyPlan("ok", rooms=("BUREAU 201",), dock="HALL CENTRAL"))
    for plan in (SurveyPlan("p", rooms=("NOWHERE",)), SurveyPlan("p", dock="NOWHERE"),
                 SurveyPlan("p", hazards=("NOWHERE",)), SurveyPlan("p", storey="NOWHERE"),
                 SurveyPlan("p", closed_doors=("NOWHERE",))):
        with pytest.raises(UnknownRoomError, match="'NOWHERE'"):
            check_selection(demo_building, plan)
