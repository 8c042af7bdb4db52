"""The live state over a WebSocket."""

from __future__ import annotations

import asyncio
import time

from fastapi import APIRouter, WebSocket, WebSocketDisconnect

from bimnav.app.server import views
from bimnav.app.server.dependencies import Session

router = APIRouter(tags=["live"])

PERIOD_S = 0.05  # 20 Hz, the control rate


@router.websocket("/ws")
async def live(socket: WebSocket, session: Session) -> None:
    """The live state (:class:`bimnav.app.server.models.State`) at 20 Hz, as JSON messages."""
    await socket.accept()
    try:
        while True:
            started = time.perf_counter()
            await socket.send_text(views.state(session).model_dump_json())
            await asyncio.sleep(max(0.0, PERIOD_S - (time.perf_counter() - started)))
    except (WebSocketDisconnect, RuntimeError):
        return
