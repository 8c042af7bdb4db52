"""Conditions on site, each changed through the session's :class:`bimnav.navigation.Site`:
construction zones, closed doors, the planner's weights."""

from __future__ import annotations

from fastapi import APIRouter

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.models import (
    DoorChanged,
    DoorRequest,
    HazardChanged,
    HazardRequest,
    Weights,
    WeightsChanged,
    WeightsRequest,
)

router = APIRouter(prefix="/api", tags=["site"])


@router.post("/hazards", summary="Flag or clear a construction zone", **controlled(404))
def hazards(request: HazardRequest, session: Session) -> HazardChanged:
    with session.lock:
        return HazardChanged(room=session.site.set_hazard(request.room, request.flagged).id, hazard=request.flagged)


@router.post("/doors", summary="Close or open a door", **controlled(404))
def doors(request: DoorRequest, session: Session) -> DoorChanged:
    with session.lock:
        return DoorChanged(door=session.site.set_door_closed(request.door, request.closed).id, closed=request.closed)


@router.get("/weights", summary="The planner's weight profile")
def weights(session: Session) -> Weights:
    return views.weights(session)


@router.post("/weights", summary="Change planner weights", **controlled())
def set_weights(request: WeightsRequest, session: Session) -> WeightsChanged:
    with session.lock:
        return WeightsChanged(weights=session.site.set_weights(request.weights).as_dict())
