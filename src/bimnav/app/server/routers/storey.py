"""The storey shown and driven."""

from __future__ import annotations

from fastapi import APIRouter

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.models import StoreyRequest, StoreyState

router = APIRouter(prefix="/api", tags=["storey"])


@router.post("/storey", summary="Show and drive another storey", **controlled(400, 404))
def storey(request: StoreyRequest, session: Session) -> StoreyState:
    session.switch_storey(request.storey)
    return views.storey_state(session)
