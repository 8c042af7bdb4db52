"""Survey plans: surveys saved by name in the site state, run on their schedule by the server's
:class:`bimnav.app.server.scheduler.SurveyScheduler`, or now."""

from __future__ import annotations

import time

from fastapi import APIRouter, HTTPException
from starlette.requests import HTTPConnection

from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.models import Problem
from bimnav.app.server.plan_models import PlanRemoved, SurveyPlanRequest, SurveyPlans, SurveyPlanView
from bimnav.app.server.scheduler import SurveyScheduler
from bimnav.app.services.survey_plans import (
    PlanExistsError,
    SurveyPlan,
    UnknownPlanError,
    check_selection,
    describe_plans,
    local_timezone,
    save_plan,
)
from bimnav.errors import UnknownRoomError

router = APIRouter(prefix="/api/survey/plans", tags=["survey plans"])
PROBLEMS = {400: "a bad schedule or time zone, or a room, storey or door the model lacks; or the survey refused",
            404: "no survey plan of that name",
            409: "a plan of that name is saved already (save), or the robot is busy: a mission or a survey runs (run)"}


def _controlled(*codes: int) -> dict:
    """:func:`bimnav.app.server.dependencies.controlled` with this router's own words for ``codes``."""
    options = controlled(*codes)
    for code in codes:
        options["responses"][code] = {"model": Problem, "description": PROBLEMS[code]}
    return options


def _scheduler(connection: HTTPConnection) -> SurveyScheduler:
    return connection.app.state.scheduler


def _plans(session, scheduler: SurveyScheduler) -> SurveyPlans:
    status = scheduler.status()
    with session.lock:
        described = describe_plans(session.site.store, scheduler.clock())
    views = [SurveyPlanView(**plan, problem=status["problems"].get(plan["name"]),
                            state="running" if plan["name"] == status["running"]
                            else "waiting" if plan["name"] in status["waiting"] else "idle") for plan in described]
    return SurveyPlans(plans=views, running=status["running"], waiting=status["waiting"], reason=status["reason"])


@router.get("", summary="The survey plans: schedule, next run, last run and the runs each made")
def plans(session: Session, connection: HTTPConnection) -> SurveyPlans:
    return _plans(session, _scheduler(connection))


@router.post("", summary="Save a survey plan", **_controlled(400, 409))
def save(request: SurveyPlanRequest, session: Session, connection: HTTPConnection) -> SurveyPlans:
    plan = SurveyPlan(request.name, tuple(request.rooms), request.storey, request.stale_hours, request.coverage,
                      request.dock, tuple(request.hazards), tuple(request.closed_doors), request.schedule,
                      request.timezone or local_timezone(), time.time())
    with session.lock:
        try:
            check_selection(session.site.building, plan)
            save_plan(session.site.store, plan, replace=request.replace)
        except UnknownRoomError as exc:  # a name in the body, not the address: a bad request
            raise HTTPException(400, str(exc)) from None
        except PlanExistsError as exc:
            raise HTTPException(409, str(exc)) from None
    session.bump()
    return _plans(session, _scheduler(connection))


@router.delete("/{name}", summary="Forget a survey plan (its runs stay in the site state)",
               **_controlled(404))
def remove(name: str, session: Session) -> PlanRemoved:
    with session.lock:
        if not session.site.store.delete_survey_plan(name):
            raise HTTPException(404, f"no survey plan called {name!r}")
    session.bump()
    return PlanRemoved(removed=name)


@router.post("/{name}/run", summary="Start a survey plan now", **_controlled(400, 404, 409))
def run(name: str, session: Session, connection: HTTPConnection) -> SurveyPlans:
    scheduler = _scheduler(connection)
    try:
        scheduler.run_now(name)  # busy: BusyError, 409
    except UnknownPlanError as exc:
        raise HTTPException(404, str(exc)) from None
    session.bump()
    return _plans(session, scheduler)
