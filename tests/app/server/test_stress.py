"""The server under stress: viewers that stop reading or send garbage, operators racing Move and Stop, and a
restart in the middle of a mission. Each against a real server (or session) on the demo building."""

from __future__ import annotations

import asyncio
import socket
import threading
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from bimnav.app.server import views
from bimnav.app.server.routers import live
from bimnav.app.server.session import OperatorSession
from bimnav.navigation import MissionState, Site, SiteStore

GOAL = "CORRIDOR EST"
pytestmark = pytest.mark.serial  # the control rate, measured while viewers misbehave
MIN_RATE_HZ = 15.0  # the control loop runs at 20 Hz


def _ws(base: str) -> str:
    return base.replace("http", "ws") + "/ws"


def _hanging_viewer(base: str) -> socket.socket:
    """A WebSocket client that completes the handshake and then never reads again (its receive buffer small)."""
    host, port = base.removeprefix("http://").split(":")
    raw = socket.socket()
    raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    raw.connect((host, int(port)))
    raw.sendall(f"GET /ws HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n".encode())
    assert raw.recv(12) == b"HTTP/1.1 101"
    return raw


def _rates_while_reading(base: str, frames: int) -> tuple[list[float], list[float]]:
    """``frames`` states read by a viewer that keeps up: their robot clocks and the loop rates they report."""
    import json

    from websockets.sync.client import connect

    clocks, rates = [], []
    with connect(_ws(base)) as viewer:
        for _ in range(frames):
            state = json.loads(viewer.recv(timeout=10))
            clocks.append(state["time_s"])
            rates.append(state["loop_rate_hz"])
    return clocks, rates


def _assert_at_control_rate(rates: list[float]) -> None:
    """The loop rates reported past the first measured window, all at the control rate. 0.0: none measured
    yet; the first window may predate the stress and hold the session's start (a cold start's first ticks
    are slow), and a viewer is sent its rate for a second of frames, so it is skipped by its value (all of
    one value: several windows alike, each of them kept)."""
    measured = [r for r in rates if r > 0.0]
    later = next((i for i, r in enumerate(measured) if r != measured[0]), 0)
    settled = measured[later:]
    assert settled and min(settled) >= MIN_RATE_HZ, rates


def test_a_viewer_that_stops_reading_costs_neither_the_control_rate_nor_other_viewers_their_frames(server):
    base, _, session = server
    hanging = [_hanging_viewer(base) for _ in range(3)]
    try:
        clocks, rates = _rates_while_reading(base, 80)  # 4 s of frames while three viewers hang
    finally:
        for raw in hanging:
            raw.close()
    assert clocks == sorted(clocks) and clocks[-1] > clocks[0]
    _assert_at_control_rate(rates)
    assert session.loop_rate_hz >= MIN_RATE_HZ


class _StuckSocket:
    """A viewer's socket whose first send never completes: what a client that stopped reading looks like."""

    def __init__(self):
        self.frames = []

    async def send_text(self, frame: str) -> None:
        self.frames.append(frame)
        await asyncio.Event().wait()


def test_a_stalled_viewer_is_sent_one_frame_and_let_go_rather_than_queued_for(monkeypatch, demo_building):
    monkeypatch.setattr(live, "STALLED_S", 0.2)
    session = OperatorSession(Site(demo_building))
    stuck = _StuckSocket()
    asyncio.run(asyncio.wait_for(live._send(stuck, session), 10))  # returns: the viewer was let go
    assert len(stuck.frames) == 1  # nothing was built or buffered behind the frame it did not take


def test_garbage_binary_huge_and_fleeting_websocket_clients_leave_the_server_serving_at_its_rate(server):
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    base, _, session = server
    with connect(_ws(base)) as client:
        client.send("{not json")
        client.send(b"\x00\xff\xfe binary")
        client.send("x" * 1_000_000)
        client.recv(timeout=10)
    with connect(_ws(base), max_size=None) as client, pytest.raises(ConnectionClosed):
        client.send("y" * 20_000_000)  # over the server's message limit: it closes this one (1009)
        for _ in range(1000):
            client.recv(timeout=10)
    for _ in range(100):  # connect and leave at once
        with connect(_ws(base)):
            pass
    host, port = base.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port))) as raw:  # not even HTTP
        raw.sendall(b"\x16\x03\x01 garbage\r\n\r\n")
    _, rates = _rates_while_reading(base, 60)
    _assert_at_control_rate(rates)
    assert httpx.get(f"{base}/api/state").status_code == 200


def _press(base: str, token: str, what: str) -> int:
    return _pressed(base, token, what).status_code


def _pressed(base: str, token: str, what: str) -> httpx.Response:
    body = {"json": {}} if what == "move" else {}
    return httpx.post(f"{base}/api/mission/{what}", headers={"X-Bimnav-Token": token}, timeout=30, **body)


def test_operators_pressing_move_and_stop_at_once_the_robot_is_stopped_when_the_last_stop_returns(server):
    base, token, session = server
    assert httpx.post(f"{base}/api/mission/plan", json={"goal": GOAL}, headers={"X-Bimnav-Token": token}).is_success

    def operator(_: int) -> list[int]:
        return [_press(base, token, "move"), _press(base, token, "stop")]

    for _ in range(5):
        with ThreadPoolExecutor(8) as pool:
            codes = [code for pair in pool.map(operator, range(8)) for code in pair]
        # each operator's Stop came after their Move: whichever order the server took them in, it ends stopped
        assert httpx.get(f"{base}/api/state").json()["mission"]["state"] != "MOVING"
        assert set(codes) <= {200, 400}


def test_moves_waiting_for_the_session_while_a_stop_is_handled_are_void(server):
    base, token, session = server
    assert httpx.post(f"{base}/api/mission/plan", json={"goal": GOAL}, headers={"X-Bimnav-Token": token}).is_success
    entered = {"move": threading.Semaphore(0), "stop": threading.Semaphore(0)}
    for name in entered:
        original = getattr(session, name)

        def counted(*args, _original=original, _name=name, **kwargs):
            entered[_name].release()
            return _original(*args, **kwargs)

        setattr(session, name, counted)
    refused = []
    with ThreadPoolExecutor(4) as pool:
        for _ in range(12):  # the lock lets waiters in in no set order: each round is a fresh draw of it
            with session.lock:  # both presses wait for the session, as behind a long control tick
                stop = pool.submit(_pressed, base, token, "stop")
                assert entered["stop"].acquire(timeout=30)
                move = pool.submit(_pressed, base, token, "move")  # pressed while the Stop is handled
                assert entered["move"].acquire(timeout=30)
            assert stop.result().status_code == 200
            # whichever went first, the robot is stopped: the Move before the Stop, or the Move refused after it
            assert httpx.get(f"{base}/api/state").json()["mission"]["state"] != "MOVING"
            if move.result().status_code != 200:
                refused.append(move.result())
    assert all(r.status_code == 400 and "stopped while this Move waited" in r.json()["detail"] for r in refused)


def test_a_restart_on_the_same_state_brings_back_the_site_and_reports_the_running_mission_interrupted(
        demo_building, tmp_path):
    state = tmp_path / "site.sqlite"
    first = OperatorSession(Site(demo_building, store=SiteStore(state)))
    hazard = next(s for s in demo_building.spaces if s.long_name == "CORRIDOR NORD")
    first.site.set_hazard(hazard.id)
    first.move(GOAL)
    assert first.runtime.state == MissionState.MOVING
    goal_label = demo_building.space(GOAL).label
    first.site.store.close()  # the process dies here, mid-mission

    second = OperatorSession(Site(demo_building, store=SiteStore(state)))
    mission = views.state(second).model_dump(mode="json")["mission"]
    assert mission["state"] not in ("SUCCEEDED", "MOVING")
    assert mission["interrupted"] == {"goal": goal_label, "mode": "semantic"}
    assert hazard.id in second.site.conditions.hazards
    second.site.store.close()

    third = OperatorSession(Site(demo_building, store=SiteStore(state)))  # a second restart still says so
    assert views.state(third).mission.interrupted is not None
    third.move(GOAL)
    assert "interrupted" not in views.state(third).model_dump(mode="json")["mission"]
    third.stop()
    third.site.store.close()

    fourth = OperatorSession(Site(demo_building, store=SiteStore(state)))  # a mission that ended is not reported
    assert views.state(fourth).mission.interrupted is None
