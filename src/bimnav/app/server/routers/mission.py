"""The mission: plan, move, stop; Continue after a hand-over."""

from __future__ import annotations

from fastapi import APIRouter

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.models import MoveRequest, PlanRequest, State

router = APIRouter(prefix="/api/mission", tags=["mission"])


@router.post("/plan", summary="Plan without moving", **controlled(400, 404, 409))
def plan(request: PlanRequest, session: Session) -> State:
    session.plan(request.target, mode=request.mode, via=request.via)
    return views.state(session)


@router.post("/move", summary="Move along the plan, or to a new goal (while moving: turn to the new goal at once)",
             **controlled(400, 404, 409))
def move(session: Session, request: MoveRequest | None = None) -> State:
    request = request or MoveRequest()
    session.move(request.target, mode=request.mode)
    return views.state(session)


@router.post("/continue", summary="The operator has carried the robot where the hand-over asked: drive on",
             **controlled(400))
def continue_handover(session: Session) -> State:
    session.continue_handover()
    return views.state(session)


@router.post("/stop", summary="Stop at the next control tick", **controlled())
def stop(session: Session) -> State:
    session.stop()
    return views.state(session)
