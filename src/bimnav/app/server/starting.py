"""The operator server while it starts: listening and showing its page at once, the building read and the robot
started behind it.

:class:`Starting` is the ASGI app uvicorn serves from the first moment. Until the operator app is made
(:meth:`Starting.ready`) it answers, behind the same gate (:class:`bimnav.app.server.guard.Guard`):

- the page (``/``, the API's documentation pages) and its code (``/static``), which say what is going on;
- ``GET /api/health``: ``{"phase", "ready", "message"}``, the phase being ``reading`` (the building),
  ``starting`` (the robot and the session), ``ready`` or ``failed`` (the message says why);
- everything else under ``/api`` (and ``/openapi.json``): 503 with a ``Retry-After`` and a message naming the
  phase; a WebSocket is closed with the same message (code 1013, try again later).

Once ready, every request goes to the operator app (whose ``/api/health`` says ``ready``). It imports the web
framework's small parts only (the operator app's imports take seconds of their own).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from contextlib import asynccontextmanager
from importlib import resources
from typing import Any

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import HTMLResponse, JSONResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket

from bimnav.app.server.guard import ASGIApp, Guard, Policy, Receive, Scope, Send

READING, STARTING, READY, FAILED = "reading", "starting", "ready", "failed"
RETRY_AFTER_S = 1
METHODS = ["GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"]
PAGES = (("/", "index.html"), ("/docs", "docs.html"), ("/redoc", "redoc.html"))


class Starting:
    """The app that stands for the operator app until :meth:`ready` hands it over (see the module's text);
    ``source`` names what is read (a file's name), for the messages; ``on_startup`` and ``on_shutdown`` are called as
    the server starts and stops (the operator app, once it is made, has no start and stop of its own)."""

    def __init__(self, policy: Policy, *, source: str, on_startup: Callable[[], None] | None = None,
                 on_shutdown: Callable[[], None] | None = None) -> None:
        self.phase, self.message = READING, f"reading the building {source}"
        self.app: ASGIApp | None = None
        self.started_s = time.monotonic()
        self.polled = threading.Event()  # a page asked how the start goes
        self.failure_seen = threading.Event()  # a page was told the start failed
        static = resources.files("bimnav.app.server") / "static"
        routes: list[Any] = [Route(path, _page(static / page)) for path, page in PAGES]
        routes += [Route("/api/health", self._health), Mount("/static", StaticFiles(directory=str(static))),
                   Route("/{path:path}", self._refused, methods=METHODS),
                   WebSocketRoute("/{path:path}", self._socket_refused)]
        self._loading = Guard(Starlette(routes=routes, lifespan=_lifespan(on_startup, on_shutdown)), policy)

    def starting(self, message: str) -> None:
        self.phase, self.message = STARTING, message

    def ready(self, app: ASGIApp) -> None:
        self.app, self.phase, self.message = app, READY, "ready"

    def failed(self, message: str) -> None:
        self.phase, self.message = FAILED, message

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        app = self.app
        await (app if app is not None and scope["type"] != "lifespan" else self._loading)(scope, receive, send)

    def health(self) -> dict[str, Any]:
        return {"phase": self.phase, "ready": self.phase == READY, "message": self.message,
                "elapsed_s": round(time.monotonic() - self.started_s, 3)}

    def refusal(self) -> str:
        if self.phase == FAILED:
            return f"the server could not start: {self.message}"
        return f"the server is starting ({self.message}): try again in a moment"

    async def _health(self, _: Request) -> Response:
        self.polled.set()
        if self.phase == FAILED:
            self.failure_seen.set()
        return JSONResponse(self.health())

    async def _refused(self, _: Request) -> Response:
        return JSONResponse({"detail": self.refusal()}, status_code=503,
                            headers={"retry-after": str(RETRY_AFTER_S)})

    async def _socket_refused(self, socket: WebSocket) -> None:
        await socket.accept(subprotocol=socket.scope.get("bimnav.subprotocol"))  # accepted, to say why it closes
        await socket.close(code=1013, reason=self.refusal()[:120])  # 1013: try again later


def _page(file):
    html = file.read_text(encoding="utf-8")

    async def page(_: Request) -> Response:
        return HTMLResponse(html)

    return page


def _lifespan(on_startup, on_shutdown):
    """Calls ``on_startup`` as uvicorn starts, ``on_shutdown`` as it stops (on SIGTERM, uvicorn raises the signal
    again once it has stopped: what the caller would do after the server ends it does not get to)."""
    @asynccontextmanager
    async def lifespan(_):
        if on_startup is not None:
            on_startup()
        yield
        if on_shutdown is not None:
            on_shutdown()

    return lifespan
