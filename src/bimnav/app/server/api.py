"""The HTTP API (documented at /docs by OpenAPI), the WebSocket of live state, and the GUI page.

The operations live in :mod:`bimnav.app.server.routers`, one router by concern, their bodies in
:mod:`bimnav.app.server.models`. Viewing needs no token; every control request needs the session
token (:func:`bimnav.app.server.dependencies.control`), and every request passes the gate of
:mod:`bimnav.app.server.guard` first (Host, Origin, token, size, viewers). Errors reach the client as one line in
``detail``: an unknown room 404, no route 409, a weight it cannot take or a malformed request 422,
anything else the session refuses 400.
"""

from __future__ import annotations

import secrets
import time
from collections.abc import Callable
from importlib import resources

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.exceptions import HTTPException

from bimnav.app.server.exports import RenderProcess, findings_export
from bimnav.app.server.fleet import Fleet
from bimnav.app.server.guard import Guard, Policy
from bimnav.app.server.model3d import gltf_export
from bimnav.app.server.routers import ROUTERS
from bimnav.app.server.scheduler import SurveyScheduler
from bimnav.app.server.session import OperatorSession
from bimnav.errors import BimnavError, BusyError, NoRouteError, UnknownRoomError, WeightError

STATUS = ((UnknownRoomError, 404), (NoRouteError, 409), (BusyError, 409), (WeightError, 422), (BimnavError, 400))  # first match


def create_app(session: OperatorSession, *, token: str | None = None, policy: Policy | None = None,
               fleet: Fleet | None = None, started_s: float | None = None) -> FastAPI:
    """The app of ``session``, behind :class:`~bimnav.app.server.guard.Guard` with ``policy`` (by default:
    on loopback, with ``token`` or a new one); with ``fleet`` (whose first robot ``session`` is), its robots
    by id at ``/api/robots/…``, else ``session``'s robot alone as ``r1``; ``started_s`` (monotonic) when the server
    started listening, by default now."""
    policy = policy or Policy(token or secrets.token_urlsafe(16))
    app = FastAPI(title="bimnav operator API", version="1", docs_url=None, redoc_url=None,
                  description="Semantic navigation of a robot in a BIM-modelled building.")
    app.state.token = policy.token
    app.state.started_s = started_s if started_s is not None else time.monotonic()
    app.state.session = session
    app.state.fleet = fleet or Fleet.of(session)
    app.state.scheduler = SurveyScheduler(session)  # its thread started by serve(): checks by hand elsewhere
    renderer = RenderProcess(session.site.building)  # started by serve(), or by the first download
    app.state.renderer, app.state.findings_bcf = renderer, findings_export(session, renderer)
    app.state.building_glb = gltf_export(session.site.building.source, renderer)
    app.router.add_event_handler("shutdown", renderer.close)
    app.add_middleware(Guard, policy=policy)
    static = resources.files("bimnav.app.server") / "static"
    app.mount("/static", StaticFiles(directory=str(static)), name="static")
    # Starlette types a handler as taking any Exception; these take the one they are registered for
    app.add_exception_handler(RequestValidationError, _malformed)  # type: ignore[arg-type]
    app.add_exception_handler(BimnavError, _refused)  # type: ignore[arg-type]
    app.add_exception_handler(HTTPException, _http_error)  # type: ignore[arg-type]  # Starlette's: FastAPI raises it
    for router in ROUTERS:
        app.include_router(router)

    for path, page in (("/", "index.html"), ("/docs", "docs.html"), ("/redoc", "redoc.html")):
        app.add_api_route(path, _page(static / page), response_class=HTMLResponse, include_in_schema=False)

    return app


def _page(file) -> Callable[[], str]:
    html = file.read_text(encoding="utf-8")
    return lambda: html


async def _malformed(_: Request, exc: RequestValidationError) -> JSONResponse:
    # one line per problem, without echoing the input (a NaN in it is not even JSON)
    return JSONResponse({"detail": "malformed request: " + "; ".join(map(_problem, exc.errors()))}, status_code=422)


def _problem(error: dict) -> str:
    if error["type"] == "json_invalid":  # its loc is ("body", character): say what the body is
        return f"body: not JSON ({error['ctx']['error']} at character {error['loc'][-1]})"
    where = ".".join(str(part) for part in error["loc"] if part != "body") or "body"
    # a check of the whole body says its own words, without pydantic's "Value error, "
    what = str(error["ctx"]["error"]) if error["type"] == "value_error" and "ctx" in error else error["msg"]
    return f"{where}: {what}"


async def _http_error(request: Request, exc: HTTPException) -> Response:
    # FastAPI reads a body that is not UTF-8 (nor UTF-16/32) as a failure to parse it (400, no field
    # named); it is a malformed body like any other that is not JSON
    if isinstance(exc.__cause__, UnicodeDecodeError):
        return JSONResponse({"detail": f"malformed request: body: not JSON ({exc.__cause__.reason} at byte "
                                       f"{exc.__cause__.start})"}, status_code=422)
    return await http_exception_handler(request, exc)


async def _refused(_: Request, exc: BimnavError) -> JSONResponse:
    status = next(code for kind, code in STATUS if isinstance(exc, kind))
    return JSONResponse({"detail": str(exc)}, status_code=status)
