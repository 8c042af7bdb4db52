"""``bimnav survey-plan``: surveys saved by name in the site state, with a schedule that ``bimnav serve``
keeps; and :func:`survey_by_plan`, what ``bimnav survey --plan NAME`` drives."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from bimnav.app.sanitize import shown
from bimnav.cli._context import load, print_json, site_state_file
from bimnav.cli._options import DEFAULT_COVERAGE, site_options, survey_selection_options

if TYPE_CHECKING:
    from bimnav.app.services.survey import SurveyRequest, SurveyResult


def add_parser(commands: argparse._SubParsersAction) -> None:
    command = commands.add_parser(
        "survey-plan", help="save a survey by name, with a schedule that bimnav serve keeps; list and remove them",
        description="A survey plan is a survey (its rooms, storey, coverage, dock, …) saved by name in the site "
                    "state, run by hand (bimnav survey --plan NAME, or the GUI) or on a cron schedule by "
                    "bimnav serve --state SITE.db, which starts it when due and never two at once. A run missed "
                    "while no server ran is made once when one starts.",
    )
    actions = command.add_subparsers(dest="action", metavar="ACTION", required=True)
    add = actions.add_parser("add", help="save a survey plan",
                             description="Save a survey plan: the survey's options as bimnav survey takes them, "
                                         "and when it runs.")
    add.add_argument("file", metavar="FILE.ifc", type=Path, help="the model the plan's rooms are checked against")
    add.add_argument("name", metavar="NAME")
    survey_selection_options(add)
    site_options(add)
    add.add_argument("--schedule", metavar="CRON",
                     help="when it runs: a cron expression of 5 fields, minute hour day-of-month month day-of-week "
                          "('0 18 * * *': every day at 18:00; '0 7 * * 1-5': weekdays at 07:00), or @daily, @hourly, "
                          "@weekly, @monthly (default: by hand only)")
    add.add_argument("--timezone", metavar="TZ",
                     help="the time zone the schedule is read in, an IANA name such as Europe/Paris (default: this "
                          "machine's)")
    add.add_argument("--replace", action="store_true", help="replace a plan of the same name (its history stays)")
    _state_option(add)
    add.set_defaults(run=run_add)
    listing = actions.add_parser("list", help="the plans: schedule, next run, last run and the runs each made")
    _state_option(listing)
    listing.add_argument("--json", action="store_true", help="print JSON")
    listing.set_defaults(run=run_list)
    remove = actions.add_parser("remove", help="forget a plan (the runs it made stay in the site state)")
    remove.add_argument("name", metavar="NAME")
    _state_option(remove)
    remove.set_defaults(run=run_remove)


def _state_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--state", required=True, type=Path, metavar="SITE.db", help="the site state (SQLite)")


def run_add(args: argparse.Namespace) -> int:
    from bimnav.app.services.survey_plans import (
        SurveyPlan,
        check_schedule,
        check_selection,
        check_timezone,
        local_timezone,
        save_plan,
    )
    from bimnav.navigation import SiteStore

    plan = SurveyPlan(args.name, rooms=tuple(args.rooms), storey=args.storey, stale_hours=args.stale_hours,
                      coverage=args.coverage, dock=args.dock, hazards=tuple(args.hazard),
                      closed_doors=tuple(args.closed_door), schedule=args.schedule,
                      timezone=args.timezone or local_timezone(), created_s=time.time())
    if args.schedule is not None:  # a bad schedule or zone is refused before the model is read
        check_schedule(args.schedule)
    check_timezone(plan.timezone)
    check_selection(load(args), plan)
    store = SiteStore(args.state)
    try:
        saved = save_plan(store, plan, replace=args.replace)
    finally:
        store.close()
    upcoming = saved.due_at()
    when = f"next run {upcoming.isoformat(timespec='minutes')}" if upcoming is not None else "run by hand only"
    print(f"saved survey plan {shown(saved.name)}: {when}")
    return 0


def run_list(args: argparse.Namespace) -> int:
    from bimnav.app.services.survey_plans import describe_plans
    from bimnav.navigation import SiteStore

    store = SiteStore(site_state_file(args.state))
    try:
        plans = describe_plans(store, time.time())
    finally:
        store.close()
    if args.json:
        print_json(plans)
        return 0
    if not plans:
        print("no survey plans")
    for plan in plans:
        last = plan["last_run"]
        ran = f"last run {last['run']} {last['outcome']} at {last['started']}" if last else "never run"
        runs = ", ".join(str(r["run"]) for r in plan["runs"]) or "none"
        upcoming = ("due now" if plan["due"] else f"next {plan['next_run']}") if plan["next_run"] else "by hand"
        print(f"{shown(plan['name'])}: {plan['schedule'] or 'no schedule'} ({plan['timezone']}); {upcoming}; {ran}; "
              f"runs: {runs}")
    return 0


def run_remove(args: argparse.Namespace) -> int:
    from bimnav.app.services.survey_plans import stored_plan
    from bimnav.navigation import SiteStore

    store = SiteStore(site_state_file(args.state))
    try:
        stored_plan(store, args.name)  # an unknown name is refused, naming the plans there are
        store.delete_survey_plan(args.name)
    finally:
        store.close()
    print(f"removed survey plan {shown(args.name)}")
    return 0


def survey_by_plan(args: argparse.Namespace, request: SurveyRequest,
                   drive: Callable[[SurveyRequest], SurveyResult]) -> SurveyResult:
    """``bimnav survey FILE.ifc --plan NAME --state SITE.db``: the survey the plan ``args.plan`` saves, with
    ``request``'s way of driving (seed, robot, world, localization, resume), driven by ``drive``; the plan
    is marked started and given the run. The survey's own selection options are refused beside it."""
    from bimnav.app.services.survey_plans import stored_plan
    from bimnav.errors import BimnavError
    from bimnav.navigation import SiteStore

    given = [flag for flag, value in (
        ("--rooms", args.rooms), ("--storey", args.storey), ("--stale-hours", args.stale_hours is not None),
        ("--coverage", args.coverage != DEFAULT_COVERAGE), ("--dock", args.dock), ("--hazard", args.hazard),
        ("--closed-door", args.closed_door)) if value]
    if given:
        raise BimnavError(f"--plan {args.plan}: the plan says what to survey; leave out {', '.join(given)}")
    store = SiteStore(site_state_file(args.state))
    try:
        plan = stored_plan(store, args.plan)
        store.mark_survey_plan_started(plan.name, time.time())
        result = drive(plan.apply(request))
        if result.run is not None:
            store.add_survey_plan_run(plan.name, result.run)
    finally:
        store.close()
    return result
