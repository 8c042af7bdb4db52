"""The live state over a WebSocket."""

from __future__ import annotations

import asyncio
import contextlib
import time

from fastapi import APIRouter, WebSocket, WebSocketDisconnect

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session, fleet_of
from bimnav.app.server.session import OperatorSession
from bimnav.errors import UnknownRobotError

router = APIRouter(tags=["live"])

STALLED_S = 5.0  # a viewer that has not taken one frame for this long has stopped reading: it is let go


@router.websocket("/ws")
async def live(socket: WebSocket, session: Session, robot: str | None = None) -> None:
    """The live state (:class:`bimnav.app.server.models.State`) at the control rate (20 Hz), as JSON messages:
    the first robot's, or with ``?robot=ID`` that robot's of the fleet (an unknown one: closed with code 4404).

    A viewer is sent the newest state only, one frame at a time: while it is slow to take a frame the
    states in between are dropped, never queued, and one that stops reading is closed after
    ``STALLED_S``. What a viewer sends is read and dropped (it commands nothing), so a client that writes
    garbage is not kept in a buffer either."""
    await socket.accept(subprotocol=socket.scope.get("bimnav.subprotocol"))  # as the gate chose it
    if robot is not None:
        try:
            session = fleet_of(socket).robot(robot)
        except UnknownRobotError as exc:
            await socket.close(code=4404, reason=str(exc)[:120])
            return
    tasks = [asyncio.create_task(_send(socket, session)), asyncio.create_task(_drain(socket))]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for task in tasks:
            task.cancel()
        for task in tasks:
            with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect, RuntimeError, OSError):
                await task


async def _send(socket: WebSocket, session: OperatorSession) -> None:
    while True:
        started = time.perf_counter()
        frame = views.state(session).model_dump_json()
        try:
            await asyncio.wait_for(socket.send_text(frame), STALLED_S)
        except (TimeoutError, WebSocketDisconnect, RuntimeError, OSError):
            return
        await asyncio.sleep(max(0.0, session.runtime.dt_s - (time.perf_counter() - started)))  # the control rate


async def _drain(socket: WebSocket) -> None:
    while (await socket.receive())["type"] != "websocket.disconnect":
        pass
