"""Where the robot is: the operator's pose estimate, or a search of the whole storey."""

from __future__ import annotations

from fastapi import APIRouter

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.models import PoseRequest, State

router = APIRouter(prefix="/api", tags=["localization"])


@router.post("/localization", summary="Tell the robot where it is (Nav2's 2D Pose Estimate), or have it search "
                                      "the storey", **controlled(400))
def localization(request: PoseRequest, session: Session) -> State:
    session.localize(request.x, request.y, request.yaw, relocalize=request.relocalize)
    return views.state(session)
