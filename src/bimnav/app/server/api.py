"""The HTTP API (documented at /docs by OpenAPI), the WebSocket of live state, and the GUI page.

Viewing needs no token; every control request needs the session token, in the ``X-Bimnav-Token``
header or a ``token`` query parameter (the GUI takes it from the URL it was opened with).
"""

from __future__ import annotations

import asyncio
import secrets
import time
from importlib import resources
from typing import Annotated, Literal

from fastapi import Depends, FastAPI, Header, HTTPException, Query, Request, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field

from bimnav.app.server.session import OperatorSession
from bimnav.errors import BimnavError, NoRouteError, UnknownRoomError, WeightError
from bimnav.geometry.polygons import polygon_to_coords
from bimnav.semantic.weights import TERMS


Finite = Annotated[float, Field(allow_inf_nan=False)]  # JSON as Python reads it allows NaN and Infinity
Metres = Finite


class PlanRequest(BaseModel):
    mode: Literal["semantic", "basic"] = "semantic"
    goal: str | None = Field(None, description="a room: GlobalId, Name or LongName (semantic mode)")
    goal_xy: tuple[Metres, Metres] | None = Field(None, description="a point on the map, metres (basic mode)")
    via: list[str] = Field(default_factory=list, description="rooms to pass through, in order (hybrid mode)")


class MoveRequest(BaseModel):
    mode: Literal["semantic", "basic"] | None = None
    goal: str | None = None
    goal_xy: tuple[Metres, Metres] | None = None


class HazardRequest(BaseModel):
    room: str
    flagged: bool = True


class DoorRequest(BaseModel):
    door: str
    closed: bool = True


class StudyStart(BaseModel):
    participant: str = Field(..., min_length=1, max_length=64)
    mode: Literal["semantic", "basic"]


class StudyClick(BaseModel):
    name: str = Field(..., min_length=1, max_length=64)


class StoreyRequest(BaseModel):
    storey: str = Field(..., description="storey GlobalId or name")


class PoseRequest(BaseModel):
    x: Metres | None = Field(None, description="where the robot is, world metres")
    y: Metres | None = None
    yaw: Finite | None = Field(
        None, description="its heading, radians (none: keep the estimate's)")
    relocalize: bool = Field(False, description="instead: search the whole storey for the robot")


class LocateRequest(BaseModel):
    id: str = Field(..., min_length=1, max_length=64, description="the beacon, as the robot hears it")
    room: str | None = Field(None, description="the room it stands in, if known: the robot drives there and "
                                                "looks for it inside only")
    height_m: Metres | None = Field(None, ge=0.0, le=50.0,
                                    description="its mounting height (default: the equipment register's)")


class WeightsRequest(BaseModel):
    weights: dict[str, float] = Field(..., description=f"any of {', '.join(TERMS)}")


def create_app(session: OperatorSession, *, token: str | None = None) -> FastAPI:
    token = token or secrets.token_urlsafe(16)
    app = FastAPI(title="bimnav operator API", version="1",
                  description="Semantic navigation of a robot in a BIM-modelled building.")
    app.state.token = token
    app.state.session = session
    static = resources.files("bimnav.app.server") / "static"
    app.mount("/static", StaticFiles(directory=str(static)), name="static")

    def control(x_bimnav_token: str | None = Header(None), token_q: str | None = Query(None, alias="token")) -> None:
        given = x_bimnav_token or token_q
        if not given:
            raise HTTPException(401, "this request changes the robot or the site: give the session token")
        if not secrets.compare_digest(given, token):
            raise HTTPException(403, "wrong session token")

    @app.exception_handler(RequestValidationError)
    async def malformed(_: Request, exc: RequestValidationError) -> JSONResponse:
        # one line per problem, without echoing the input (a NaN in it is not even JSON)
        problems = ["%s: %s" % (".".join(str(part) for part in error["loc"] if part != "body") or "body",
                                error["msg"]) for error in exc.errors()]
        return JSONResponse({"detail": "malformed request: " + "; ".join(problems)}, status_code=422)

    @app.exception_handler(UnknownRoomError)
    async def unknown(_: Request, exc: UnknownRoomError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=404)

    @app.exception_handler(WeightError)
    async def bad_weight(_: Request, exc: WeightError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=422)

    @app.exception_handler(NoRouteError)
    async def no_route(_: Request, exc: NoRouteError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(BimnavError)
    async def bad(_: Request, exc: BimnavError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=400)

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    def index() -> str:
        return (static / "index.html").read_text(encoding="utf-8")

    @app.get("/api/state", summary="The robot's pose, the mission and the route")
    def state() -> dict:
        return session.state()

    @app.get("/api/path", summary="The metric path the robot follows, world metres")
    def path() -> dict:
        return {"points": session.path(), "version": session.version}

    @app.get("/api/trail", summary="Where the robot has been")
    def trail() -> dict:
        with session.lock:
            return {"points": [[round(x, 3), round(y, 3)] for x, y in session.trail]}

    @app.get("/api/map", summary="What to draw: walls, glass, doors and rooms of the storey")
    def map_() -> dict:
        b = session.building
        walls = [w for w in b.walls if w.storey == session.storey]
        return {
            "building": b.name, "storey": session.storey,
            "bounds": list(session.grid.frame.bounds),
            "walls": [polygon_to_coords(w.footprint) for w in walls if not w.is_glass],
            "glass": [polygon_to_coords(w.footprint) for w in walls if w.is_glass]
                     + [polygon_to_coords(w.footprint) for w in b.windows if w.storey == session.storey],
            "columns": [polygon_to_coords(c.footprint) for c in b.columns if c.storey == session.storey],
            "doors": [{"id": d.id, "name": d.name, "centre": list(d.centre), "width_m": d.width_m,
                       "spaces": list(d.spaces), "closed": d.id in session.planner.conditions.closed_doors}
                      for d in b.doors if d.storey == session.storey],
            "storeys": [{"id": s.id, "name": s.name} for s in b.storeys if any(True for _ in b.spaces_on(s.id))],
        }

    @app.get("/api/rooms", summary="Rooms with their attributes: area, materials, scan age, hazards, assets")
    def rooms() -> dict:
        with session.lock:
            now = session.runtime.now_s()
            conditions = session.planner.conditions
            assets = session.site.assets()
            out = []
            for space in session.building.spaces:
                scanned = conditions.last_scanned_s.get(space.id)
                out.append({
                    "id": space.id, "name": space.name, "long_name": space.long_name, "label": space.label,
                    "storey": space.storey, "area_m2": round(space.area_m2, 1), "materials": list(space.wall_materials),
                    "glazed": space.glazed_fraction, "interior": [round(c, 3) for c in space.interior_point],
                    "outline": polygon_to_coords(space.footprint), "hazard": space.id in conditions.hazards,
                    "scan_age_s": None if scanned is None else round(now - scanned, 1),
                    "assets": [a["id"] for a in assets if a["space"] == space.id],
                })
            return {"rooms": sorted(out, key=lambda r: r["label"]), "version": session.version}

    @app.get("/api/weights", summary="The planner's weight profile")
    def weights() -> dict:
        return {"weights": session.planner.profile.as_dict(), "profile": session.planner.profile.name}

    @app.post("/api/mission/plan", dependencies=[Depends(control)], summary="Plan without moving")
    def plan(request: PlanRequest) -> dict:
        goal = _goal(request)
        with session.lock:
            for room in request.via:
                session.building.space(room)  # an unknown via room is a 404, not a failed mission
            path = session.runtime.plan(goal, mode=request.mode, via=tuple(request.via))
            session.bump()
            if path is None:
                raise HTTPException(409, session.runtime.reason)
            return session.state()

    @app.post("/api/mission/move", dependencies=[Depends(control)],
              summary="Move along the plan, or to a new goal (while moving: turn to the new goal at once)")
    def move(request: MoveRequest | None = None) -> dict:
        request = request or MoveRequest()
        goal = _goal(request) if (request.goal or request.goal_xy) else None
        with session.lock:
            session.runtime.move(goal, mode=request.mode)
            session.bump()
            if session.runtime.state.value == "FAILED":
                raise HTTPException(409, session.runtime.reason)
            return session.state()

    @app.post("/api/mission/stop", dependencies=[Depends(control)], summary="Stop at the next control tick")
    def stop() -> dict:
        with session.lock:
            session.runtime.stop()
            return session.state()

    @app.post("/api/hazards", dependencies=[Depends(control)], summary="Flag or clear a construction zone")
    def hazards(request: HazardRequest) -> dict:
        with session.lock:
            space = session.site.set_hazard(request.room, request.flagged)
            return {"room": space.id, "hazard": request.flagged}

    @app.post("/api/doors", dependencies=[Depends(control)], summary="Close or open a door")
    def doors(request: DoorRequest) -> dict:
        with session.lock:
            door = session.site.set_door_closed(request.door, request.closed)
            return {"door": door.id, "closed": request.closed}

    @app.post("/api/localization", dependencies=[Depends(control)],
              summary="Tell the robot where it is (Nav2's 2D Pose Estimate), or have it search the storey")
    def localization(request: PoseRequest) -> dict:
        if request.relocalize:
            session.relocalize()
        elif request.x is None or request.y is None:
            raise HTTPException(400, "give x and y (and yaw if you know it), or relocalize: true")
        else:
            session.set_pose(request.x, request.y, request.yaw)
        return session.state()

    @app.get("/api/beacons", summary="The UWB beacons heard, the assets located, and the survey going on")
    def beacons() -> dict:
        return session.beacons()

    @app.post("/api/beacons/locate", dependencies=[Depends(control)],
              summary="Locate a heard beacon: an active survey round it; it becomes an asset on the map")
    def locate(request: LocateRequest) -> dict:
        session.locate(request.id, room=request.room, height_m=request.height_m)
        return session.state()

    @app.post("/api/storey", dependencies=[Depends(control)], summary="Show and drive another storey")
    def storey(request: StoreyRequest) -> dict:
        session.switch_storey(request.storey)
        return session.state() | {"storey": session.storey}

    @app.post("/api/weights", dependencies=[Depends(control)], summary="Change planner weights")
    def set_weights(request: WeightsRequest) -> dict:
        with session.lock:
            return {"weights": session.site.set_weights(request.weights).as_dict()}

    @app.get("/api/study", summary="The study task, and whether a run is going on")
    def study() -> dict:
        return {"task": session.task.describe() if session.task else None, "running": session.study is not None,
                "participant": (session.study or {}).get("participant"), "mode": (session.study or {}).get("mode")}

    @app.post("/api/study/start", dependencies=[Depends(control)], summary="Start the study task for a participant")
    def study_start(request: StudyStart) -> dict:
        return session.study_start(request.participant, request.mode)

    @app.post("/api/study/click", dependencies=[Depends(control)], summary="Log one click of the participant")
    def study_click(request: StudyClick) -> dict:
        session.study_click(request.name)
        return {"logged": session.study is not None}

    @app.post("/api/study/finish", dependencies=[Depends(control)], summary="End the task: completion time, area…")
    def study_finish() -> dict:
        return session.study_finish()

    @app.get("/api/study/log.csv", summary="Every click and result so far, as CSV")
    def study_log() -> Response:
        return Response(session.study_log.csv(), media_type="text/csv",
                        headers={"Content-Disposition": "attachment; filename=bimnav-study.csv"})

    @app.websocket("/ws")
    async def live(socket: WebSocket) -> None:
        """Live state at 20 Hz (the control rate), as JSON messages."""
        await socket.accept()
        try:
            while True:
                started = time.perf_counter()
                await socket.send_json(session.state())
                await asyncio.sleep(max(0.0, 0.05 - (time.perf_counter() - started)))
        except (WebSocketDisconnect, RuntimeError):
            return

    return app


def _goal(request) -> str | tuple[float, float]:
    if request.goal_xy is not None:
        return (float(request.goal_xy[0]), float(request.goal_xy[1]))
    if request.goal:
        return request.goal
    raise HTTPException(422, "give a goal: a room (goal) or a point (goal_xy)")
