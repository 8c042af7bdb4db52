"""A Foxglove WebSocket client for the tests (the ``foxglove.sdk.v1`` subprotocol over a real socket):
the topics a server advertises, and the first message on one of them."""

from __future__ import annotations

import asyncio
import json
import struct

import websockets


def first_message(port: int, topic: str, *, wait_for: frozenset[str] | set[str] = frozenset(),
                  timeout_s: float = 120.0) -> tuple[set[str], bytes]:
    """``(topics advertised, the first message on topic)`` from the server on 127.0.0.1:``port``, once it
    has advertised ``topic`` and ``wait_for``."""

    async def run() -> tuple[set[str], bytes]:
        async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"]) as ws:
            channels: dict[str, int] = {}
            while not {topic, *wait_for} <= set(channels):
                message = await asyncio.wait_for(ws.recv(), timeout=30)
                if isinstance(message, str) and json.loads(message).get("op") == "advertise":
                    channels |= {c["topic"]: c["id"] for c in json.loads(message)["channels"]}
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": channels[topic]}]}))
            while True:  # a latched message comes when it is made (the building: once read)
                message = await asyncio.wait_for(ws.recv(), timeout=timeout_s)
                if isinstance(message, bytes) and struct.unpack_from("<BI", message)[1] == 7:
                    return set(channels), message

    return asyncio.run(run())
