"""Survey plans: a survey saved by name in the site state, and when it runs.

A plan holds what ``bimnav survey`` is asked (its rooms, storey, stale hours, coverage, dock, hazards
and closed doors) and, optionally, a schedule: a cron expression of five fields (minute, hour,
day of month, month, day of week; ``0 18 * * *`` is every day at 18:00) or a nickname (``@daily``,
``@hourly``, …), read on the wall clock of the plan's time zone (an IANA name, ``Europe/Paris``). The
schedule follows the clock through summer time: a time the clock skips in spring (02:30 on the night
it jumps from 02:00 to 03:00) runs when the clock comes back to the schedule, at 03:00; a time the
clock shows twice in autumn runs once, the first time.

Missed runs are coalesced (as anacron does, and APScheduler's ``coalesce``): a plan is due when a time
of its schedule has passed since it last started (or, never started, since it was saved), however many
such times passed, and starts once. So a server that was not running at 18:00 starts the survey when it
comes up, once, and a plan that waited for the robot (busy with a mission or another survey) starts
once it is free, once.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime, timedelta
from pathlib import Path
from zoneinfo import ZoneInfo, ZoneInfoNotFoundError

from croniter import CroniterError, croniter

from bimnav.app.services.survey import SurveyRequest
from bimnav.building import Building
from bimnav.errors import BimnavError
from bimnav.navigation import SiteStore

NICKNAMES = ("@yearly", "@annually", "@monthly", "@weekly", "@daily", "@midnight", "@hourly")
_EXAMPLE = "5 fields: minute hour day-of-month month day-of-week, e.g. '0 18 * * *' for every day at 18:00"
_HORIZON = timedelta(days=5 * 366)  # a schedule that never fires within it (30 February) is refused


class UnknownPlanError(BimnavError):
    """No survey plan of that name in the site state."""


class PlanExistsError(BimnavError):
    """A survey plan of that name is saved already, and was not to be replaced."""


@dataclass(frozen=True)
class SurveyPlan:
    """A survey saved by ``name``: what :class:`SurveyRequest` it makes, when it runs (``schedule``, cron, in
    ``timezone``; None: run by hand only), when it was saved and last started (epoch seconds), and the
    numbers of the survey runs it made."""

    name: str
    rooms: tuple[str, ...] = ()
    storey: str | None = None
    stale_hours: float | None = None
    coverage: float = 0.9
    dock: str | None = None
    hazards: tuple[str, ...] = ()
    closed_doors: tuple[str, ...] = ()
    schedule: str | None = None
    timezone: str = "UTC"
    created_s: float = 0.0
    last_started_s: float | None = None
    runs: tuple[int, ...] = field(default_factory=tuple)

    def request(self, *, state: Path | None, **drive) -> SurveyRequest:
        """The survey this plan asks, on the site state ``state``; ``drive``: the request's other fields
        (``seed``, ``robot``, ``world``, …)."""
        return self.apply(SurveyRequest(state=state, **drive))

    def apply(self, request: SurveyRequest) -> SurveyRequest:
        """``request`` (its way of driving) asked to survey what this plan surveys."""
        return replace(request, rooms=self.rooms, storey=self.storey, stale_hours=self.stale_hours,
                       coverage=self.coverage, dock=self.dock, hazards=self.hazards, closed_doors=self.closed_doors)

    def selection(self) -> dict:
        """What it surveys, as the site state keeps it."""
        return {"rooms": list(self.rooms), "storey": self.storey, "stale_hours": self.stale_hours,
                "coverage": self.coverage, "dock": self.dock, "hazards": list(self.hazards),
                "closed_doors": list(self.closed_doors)}

    @classmethod
    def from_stored(cls, stored: dict) -> SurveyPlan:
        """The plan of :meth:`bimnav.navigation.SiteStore.survey_plan`'s answer."""
        chosen = stored["selection"]
        return cls(stored["name"], tuple(chosen.get("rooms", ())), chosen.get("storey"), chosen.get("stale_hours"),
                   chosen.get("coverage", 0.9), chosen.get("dock"), tuple(chosen.get("hazards", ())),
                   tuple(chosen.get("closed_doors", ())), stored["schedule"], stored["timezone"],
                   stored["created_s"], stored["last_started_s"], tuple(stored["runs"]))

    def zone(self) -> ZoneInfo:
        return ZoneInfo(self.timezone)

    def next_run(self, after_s: float) -> datetime | None:
        """The first time of the schedule after ``after_s`` (epoch seconds), on the plan's wall clock;
        None without a schedule."""
        if self.schedule is None:
            return None
        return next_run(self.schedule, datetime.fromtimestamp(after_s, self.zone()))

    def due_at(self) -> datetime | None:
        """When the plan is due: the first time of its schedule after it last started (or was saved)."""
        since = self.last_started_s if self.last_started_s is not None else self.created_s
        return self.next_run(since)


def check_schedule(schedule: str) -> str:
    """``schedule`` as kept (trimmed, one space between fields) when it is a cron expression of five fields or a
    nickname; else :class:`BimnavError` naming it.

    >>> check_schedule(" 0  18 * * 1-5 ")
    '0 18 * * 1-5'
    """
    text = " ".join(schedule.split())
    fields = text.split(" ")
    if text.lower() in NICKNAMES:
        return text.lower()
    problem = f"it has {len(fields)} field{'s' if len(fields) != 1 else ''}" if len(fields) != 5 else None
    if problem is None:
        try:
            start = datetime(2000, 1, 1, tzinfo=UTC)
            when = croniter(text, start).get_next(datetime)
            problem = "it never comes round" if when - start > _HORIZON else None
        except (CroniterError, ValueError, KeyError) as exc:
            problem = str(exc).replace(f"[{text}] is", "a field is").replace("failed to find next date",
                                                                                  "it never comes round")
    if problem is not None:
        raise BimnavError(f"schedule {schedule!r} is not a cron expression: {problem} ({_EXAMPLE})")
    return text


def check_timezone(name: str) -> str:
    """``name`` when it is an IANA time zone (``Europe/Paris``, ``UTC``); else :class:`BimnavError` naming it."""
    try:
        ZoneInfo(name)
    except (ZoneInfoNotFoundError, ValueError):
        raise BimnavError(f"time zone {name!r} is not an IANA time zone name (e.g. Europe/Paris, UTC)") from None
    return name


def local_timezone() -> str:
    """This machine's time zone, as an IANA name: ``TZ`` if it names one, else where ``/etc/localtime``
    points, else UTC."""
    given = os.environ.get("TZ", "").lstrip(":")
    candidates = [given] if given else []
    try:
        target = os.path.realpath("/etc/localtime")
        if "zoneinfo/" in target:
            candidates.append(target.split("zoneinfo/", 1)[1])
    except OSError:
        pass
    for name in candidates:
        try:
            return check_timezone(name)
        except BimnavError:
            continue
    return "UTC"


def next_run(schedule: str, after: datetime) -> datetime:
    """The first time of ``schedule`` (cron, on the wall clock of ``after``'s time zone) strictly after
    ``after``, an aware datetime in that zone. A wall-clock time shown twice (the autumn change) counts once.

    >>> from zoneinfo import ZoneInfo
    >>> next_run("0 18 * * *", datetime(2025, 3, 29, 19, 0, tzinfo=ZoneInfo("Europe/Paris"))).isoformat()
    '2025-03-30T18:00:00+02:00'
    """
    zone = after.tzinfo
    times = croniter(schedule, after)
    while True:
        when = times.get_next(datetime).astimezone(UTC).astimezone(zone)  # fold set by the zone
        if not when.fold:  # the second showing of a wall-clock time the autumn change repeats
            return when


def due(plans: list[SurveyPlan], now_s: float) -> list[SurveyPlan]:
    """The plans due at ``now_s`` (epoch seconds), the longest waiting first (then by name): those with a
    schedule whose next time after they last started (or were saved) is not after ``now_s``. Missed
    times are coalesced: a plan is due once, however many of its times passed."""
    waiting = [(when.timestamp(), plan.name, plan) for plan in plans
               if (when := plan.due_at()) is not None and when.timestamp() <= now_s]
    return [plan for _, _, plan in sorted(waiting, key=lambda item: item[:2])]


def check_selection(building: Building, plan: SurveyPlan) -> None:
    """Every room, dock, storey, hazard and door the plan names is in ``building`` (else
    :class:`bimnav.errors.UnknownRoomError` naming it)."""
    for room in (*plan.rooms, *plan.hazards, *((plan.dock,) if plan.dock else ())):
        building.space(room)
    if plan.storey is not None:
        building.storey(plan.storey)
    for door in plan.closed_doors:
        building.door(door)
    if not 0.0 < plan.coverage <= 1.0:
        raise BimnavError(f"the coverage target is a share of the floor, in (0, 1]: got {plan.coverage}")


def iso(when_s: float | None, zone: str) -> str | None:
    """``when_s`` (epoch seconds) in ISO 8601 on the wall clock of ``zone``, to the second."""
    if when_s is None:
        return None
    return datetime.fromtimestamp(when_s, ZoneInfo(zone)).isoformat(timespec="seconds")


def stored_plans(store: SiteStore) -> list[SurveyPlan]:
    """The survey plans of the site state, by name."""
    return [SurveyPlan.from_stored(stored) for stored in store.survey_plans()]


def stored_plan(store: SiteStore, name: str) -> SurveyPlan:
    """The survey plan ``name`` of the site state; :class:`UnknownPlanError` when there is none."""
    stored = store.survey_plan(name)
    if stored is None:
        known = ", ".join(repr(plan["name"]) for plan in store.survey_plans()) or "none"
        raise UnknownPlanError(f"no survey plan called {name!r} in the site state (its plans: {known})")
    return SurveyPlan.from_stored(stored)


def save_plan(store: SiteStore, plan: SurveyPlan, *, replace: bool = False) -> SurveyPlan:
    """Save ``plan`` (its schedule and time zone checked); one of the same name is replaced only with
    ``replace`` (else :class:`PlanExistsError`). Returns the plan as the site state now holds it."""
    if not plan.name.strip():
        raise BimnavError("a survey plan needs a name")
    if "/" in plan.name or not plan.name.isprintable():
        raise BimnavError(f"survey plan name {plan.name!r}: a name has no '/' and no control characters (it is "
                          "part of the plan's address in the API)")
    schedule = check_schedule(plan.schedule) if plan.schedule is not None else None
    check_timezone(plan.timezone)
    if not replace and store.survey_plan(plan.name) is not None:
        raise PlanExistsError(f"a survey plan called {plan.name!r} is already saved: remove it first, or replace it")
    store.save_survey_plan(plan.name, plan.selection(), schedule=schedule, timezone=plan.timezone,
                           created_s=plan.created_s)
    return stored_plan(store, plan.name)


def describe(plan: SurveyPlan, runs: dict[int, dict], now_s: float) -> dict:
    """What a person reads of ``plan`` at ``now_s``: its selection and schedule, when it runs next
    (``next_run``, ISO 8601 on its wall clock; ``due``: that time has passed and it waits to start), when it
    last started, and the runs it made (``runs``: the site state's survey runs by number) with their outcome."""
    upcoming = plan.due_at()
    made = [{"run": number, "outcome": runs[number]["record"].get("outcome", "UNKNOWN"),
             "started": iso(runs[number]["started_s"], plan.timezone),
             "finished": iso(runs[number]["finished_s"], plan.timezone)} for number in plan.runs if number in runs]
    return {"name": plan.name, **plan.selection(), "schedule": plan.schedule, "timezone": plan.timezone,
            "next_run": None if upcoming is None else upcoming.isoformat(timespec="seconds"),
            "due": upcoming is not None and upcoming.timestamp() <= now_s,
            "last_started": iso(plan.last_started_s, plan.timezone), "runs": made, "last_run": made[-1] if made else None}


def describe_plans(store: SiteStore, now_s: float) -> list[dict]:
    """:func:`describe` of every plan of the site state, by name."""
    runs = {run["run"]: run for run in store.survey_runs()}
    return [describe(plan, runs, now_s) for plan in stored_plans(store)]
