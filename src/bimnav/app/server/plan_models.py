"""The bodies of the survey plans' API (:mod:`bimnav.app.server.routers.survey_plans`): times are ISO 8601
on the plan's wall clock (its time zone)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from bimnav.app.server.models import Finite


class SurveyPlanRequest(BaseModel):
    """A survey saved by name: what it surveys (as ``bimnav survey`` takes it) and when it runs."""

    name: str = Field(..., min_length=1, max_length=100)
    rooms: list[str] = Field(default_factory=list, description="rooms (GlobalId, Name or LongName); none: every "
                                                                "room of the storey")
    storey: str | None = Field(None, description="the storey to survey (default: the dock's)")
    stale_hours: Finite | None = Field(None, gt=0, description="only the rooms not scanned for so many hours")
    coverage: Finite = Field(0.9, gt=0, le=1, description="the share of each room's free floor the lidar must see")
    dock: str | None = Field(None, description="where the robot starts and ends (a room)")
    hazards: list[str] = Field(default_factory=list, description="rooms flagged as construction zones")
    closed_doors: list[str] = Field(default_factory=list, description="doors treated as closed")
    schedule: str | None = Field(None, description="a cron expression of 5 fields ('0 18 * * *': every day at "
                                                   "18:00) or @daily, @hourly, …; none: run by hand only")
    timezone: str | None = Field(None, description="the IANA time zone the schedule is read in (default: the "
                                                   "server machine's)")
    replace: bool = Field(False, description="replace a plan of the same name (else: 409)")


class PlanRun(BaseModel):
    """A survey run the plan made, from the site state's runs."""

    run: int = Field(..., description="its number in the site state's survey runs")
    outcome: str = Field(..., description="SUCCEEDED, INCOMPLETE or FAILED")
    started: str
    finished: str


class SurveyPlanView(BaseModel):
    name: str
    rooms: list[str]
    storey: str | None
    stale_hours: float | None
    coverage: float
    dock: str | None
    hazards: list[str]
    closed_doors: list[str]
    schedule: str | None
    timezone: str
    next_run: str | None = Field(..., description="the next time of its schedule (none: run by hand only)")
    due: bool = Field(..., description="that time has passed: it starts when the robot is free")
    last_started: str | None
    runs: list[PlanRun]
    last_run: PlanRun | None
    state: Literal["running", "waiting", "idle"] = Field(..., description="waiting: due, the robot busy")
    problem: str | None = Field(None, description="why its last start was refused")


class SurveyPlans(BaseModel):
    plans: list[SurveyPlanView]
    running: str | None = Field(..., description="the plan whose survey is under way")
    waiting: list[str] = Field(..., description="the plans due, waiting for the robot")
    reason: str | None = Field(..., description="why they wait")


class PlanRemoved(BaseModel):
    removed: str
