"""What viewers read, without a token: the live state, the map, the rooms, the path and the trail."""

from __future__ import annotations

import time
from typing import Annotated

from fastapi import APIRouter, Query
from starlette.requests import HTTPConnection

from bimnav.app.server import models, views
from bimnav.app.server.dependencies import Session, problems

router = APIRouter(prefix="/api", tags=["views"])


@router.get("/health", summary="Whether the server is ready: the building read and the robot started")
def health(connection: HTTPConnection) -> models.Health:
    return models.Health(phase="ready", ready=True, message="ready",
                         elapsed_s=round(time.monotonic() - connection.app.state.started_s, 3))


@router.get("/state", summary="The robot's pose, the mission and the route")
def state(session: Session) -> models.State:
    return views.state(session)


@router.get("/map", summary="What to draw: walls, glass, doors and rooms of the storey")
def site_map(session: Session) -> models.SiteMap:
    return views.site_map(session)


@router.get("/rooms", summary="Rooms with their attributes: area, materials, scan age, hazards, assets",
            responses=problems(404, 422))
def rooms(session: Session,
          storey: Annotated[str | None, Query(description="only this storey's rooms (its GlobalId or name); "
                                                         "by default every room of the building")] = None,
          outlines: Annotated[bool, Query(description="false: each room's outline left empty (a big model's "
                                                      "list of every room, for its names)")] = True) -> models.Rooms:
    return views.rooms(session, storey, outlines=outlines)


@router.get("/path", summary="The metric path the robot follows, world metres")
def path(session: Session) -> models.PathView:
    return views.path(session)


@router.get("/trail", summary="Where the robot has been")
def trail(session: Session) -> models.Trail:
    return views.trail(session)
