"""Study mode: the scenario's task for a participant, every click logged, the results."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import Response

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.models import (
    StudyClick,
    StudyClickLogged,
    StudyResults,
    StudyStart,
    StudyStarted,
    StudyView,
)

router = APIRouter(prefix="/api/study", tags=["study"])


@router.get("", summary="The study task, and whether a run is going on")
def study(session: Session) -> StudyView:
    return views.study(session)


@router.post("/start", summary="Start the study task for a participant", **controlled(400))
def start(request: StudyStart, session: Session) -> StudyStarted:
    return StudyStarted.model_validate(session.study.start(request.participant, request.mode))


@router.post("/click", summary="Log one click of the participant", **controlled())
def click(request: StudyClick, session: Session) -> StudyClickLogged:
    return StudyClickLogged(logged=session.study.click(request.name))


@router.post("/finish", summary="End the task: completion time, area…", **controlled(400))
def finish(session: Session) -> StudyResults:
    return StudyResults.model_validate(session.study.finish())


@router.get("/log.csv", summary="Every click and result so far, as CSV", response_class=Response,
            responses={200: {"content": {"text/csv": {}}, "description": "participant, mode, t_s, kind, name, value"}})
def log(session: Session) -> Response:
    return Response(session.study.log.csv(), media_type="text/csv",
                    headers={"Content-Disposition": "attachment; filename=bimnav-study.csv"})
