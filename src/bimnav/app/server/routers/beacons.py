"""The UWB beacons the robot hears, and the survey that locates one of them as an asset."""

from __future__ import annotations

from fastapi import APIRouter

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session, controlled
from bimnav.app.server.models import Beacons, LocateRequest, State

router = APIRouter(prefix="/api/beacons", tags=["beacons"])


@router.get("", summary="The UWB beacons heard, the assets located, and the survey going on")
def beacons(session: Session) -> Beacons:
    return views.beacons(session)


@router.post("/locate", summary="Locate a heard beacon: an active survey round it; it becomes an asset on the map",
             **controlled(400, 404))
def locate(request: LocateRequest, session: Session) -> State:
    session.beacons.locate(request.id, room=request.room, height_m=request.height_m)
    return views.state(session)
