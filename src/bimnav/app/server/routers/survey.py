"""The whole-floor survey: start, follow, Stop, Resume."""

from __future__ import annotations

from fastapi import APIRouter

from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.survey_models import SurveyStart, SurveyView
from bimnav.app.services.survey import SurveyRequest

router = APIRouter(prefix="/api/survey", tags=["survey"])


@router.get("", summary="The survey going on (rooms done and left, each room's share seen, time left), or the last")
def survey(session: Session) -> SurveyView:
    return SurveyView.model_validate(session.surveys.status())


@router.post("", summary="Start a whole-floor survey from where the robot stands, back to the dock",
             **controlled(400, 404, 409))
def start(request: SurveyStart, session: Session) -> SurveyView:
    session.surveys.start(SurveyRequest(rooms=tuple(request.rooms), storey=request.storey,
                                        stale_hours=request.stale_hours, coverage=request.coverage, dock=request.dock))
    return SurveyView.model_validate(session.surveys.status())


@router.post("/stop", summary="Stop the survey; the site state keeps it to resume", **controlled())
def stop(session: Session) -> SurveyView:
    session.stop()
    return SurveyView.model_validate(session.surveys.status())


@router.post("/resume", summary="Go on with the survey cut short: its rooms not yet seen", **controlled(400, 404, 409))
def resume(session: Session) -> SurveyView:
    session.surveys.resume()
    return SurveyView.model_validate(session.surveys.status())
