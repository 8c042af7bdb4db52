"""The operator server while it starts (bimnav.app.server.starting): the page and its code at once, the API 503
with a Retry-After naming the phase, /api/health saying the phase, behind the same gate; then the operator app
answering everything; and a start that fails: shown to an open page, raised, ``bimnav serve`` exiting 2."""

from __future__ import annotations

import socket
import threading
import time

import httpx
import pytest
import uvicorn
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from bimnav.app.server.api import create_app
from bimnav.app.server.guard import Policy
from bimnav.app.server.listener import Listener
from bimnav.app.server.serve import serve
from bimnav.app.server.session import OperatorSession
from bimnav.app.server.starting import Starting
from bimnav.errors import IfcFileError
from bimnav.navigation import Site
from conftest import bimnav_cli
from small_buildings import two_rooms

TOKEN = "starting-test-token-0123"
CONTROL = {"X-Bimnav-Token": TOKEN}


@pytest.fixture
def starting():
    """A :class:`Starting` app served by uvicorn on 127.0.0.1, and a client of it."""
    app, port = Starting(Policy(TOKEN), source="big.ifc"), _port()
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", **Listener("127.0.0.1", port).uvicorn_options()))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60) as client:
        _until(lambda: server.started)
        yield app, client
    server.should_exit = True
    thread.join(10)


def test_while_the_building_is_read_the_page_and_its_code_answer_and_the_api_says_wait(starting):
    app, client = starting
    page = client.get("/")
    assert page.status_code == 200 and 'id="starting"' in page.text and "/static/js/main.js" in page.text
    assert client.get("/static/js/starting.js").status_code == 200
    assert client.get("/api/health").json() | {"elapsed_s": 0} == {
        "phase": "reading", "ready": False, "message": "reading the building big.ifc", "elapsed_s": 0}
    for method, path in (("GET", "/api/map"), ("GET", "/api/state"), ("POST", "/api/mission/stop"),
                         ("GET", "/openapi.json")):
        refused = client.request(method, path, headers=CONTROL)
        assert refused.status_code == 503 and refused.headers["retry-after"] == "1", path
        assert refused.json()["detail"] == "the server is starting (reading the building big.ifc): try again in a " \
                                           "moment"
    app.starting("starting the robot in Tower")
    assert client.get("/api/health").json()["phase"] == "starting"
    assert "starting the robot in Tower" in client.get("/api/rooms").json()["detail"]
    with connect(f"ws://{client.base_url.host}:{client.base_url.port}/ws", subprotocols=["bimnav"],
                 open_timeout=60) as viewer, pytest.raises(ConnectionClosed) as closed:
        viewer.recv(timeout=60)
    assert closed.value.rcvd.code == 1013 and "starting" in closed.value.rcvd.reason  # 1013: try again later


def test_the_gate_stands_before_the_start_too(starting):
    _, client = starting
    assert client.post("/api/mission/stop").status_code == 401  # no token: refused before the 503
    assert client.post("/api/mission/stop", headers={"X-Bimnav-Token": "wrong-token-wrong-token"}).status_code == 403
    assert client.get("/", headers={"Host": "evil.example"}).status_code == 400
    assert "default-src 'self'" in client.get("/").headers["content-security-policy"]


def test_once_ready_the_operator_app_answers_everything(starting):
    app, client = starting
    session = OperatorSession(Site(two_rooms()), localization="truth")
    operator = create_app(session, policy=Policy(TOKEN), started_s=app.started_s)
    try:
        app.ready(operator)
        health = client.get("/api/health").json()  # the operator app's own answer now
        assert health["phase"] == "ready" and health["ready"] is True and health["elapsed_s"] >= 0
        drawn, rooms = client.get("/api/map"), client.get("/api/rooms")
        assert drawn.status_code == 200 and [d["id"] for d in drawn.json()["doors"]] == ["D1"]
        assert {r["label"] for r in rooms.json()["rooms"]} == {"West", "East"}
        assert client.get("/openapi.json").json()["paths"]["/api/health"]
    finally:
        session.close()


def _port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_a_start_that_fails_is_shown_to_the_open_page_then_raised():
    go_on, port = threading.Event(), _port()

    def read():
        go_on.wait(60)
        raise IfcFileError("broken.ifc: the IFC file is truncated")

    raised: list[BaseException] = []
    serving = threading.Thread(target=lambda: _catch(raised, lambda: serve(
        read, listener=Listener("127.0.0.1", port), token=TOKEN, name="broken.ifc")), daemon=True)
    serving.start()
    base = f"http://127.0.0.1:{port}"
    health = _until(lambda: httpx.get(f"{base}/api/health", timeout=5).json())
    assert health["phase"] == "reading" and health["message"] == "reading the building broken.ifc"
    go_on.set()
    failed = _until(lambda: (h := httpx.get(f"{base}/api/health", timeout=5).json())["phase"] == "failed" and h)
    assert failed["message"] == "broken.ifc: the IFC file is truncated" and not failed["ready"]
    serving.join(30)
    assert not serving.is_alive() and [str(e) for e in raised] == ["broken.ifc: the IFC file is truncated"]


def test_serve_on_a_broken_file_says_why_in_one_line_and_exits_2(tmp_path):
    broken = tmp_path / "broken.ifc"
    broken.write_text("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n", encoding="utf-8")  # cut short
    out = bimnav_cli("serve", broken, "--port", _port())
    assert out.returncode == 2 and out.stderr.strip().splitlines() == [
        f"bimnav: error: {broken}: the IFC file is truncated (it does not end with END-ISO-10303-21;)"]
    assert "open http://127.0.0.1:" in out.stdout  # it listened while the file was read


def _catch(raised: list[BaseException], run) -> None:
    try:
        run()
    except BaseException as exc:
        raised.append(exc)


def _until(probe, timeout_s: float = 60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if value := probe():
                return value
        except httpx.TransportError:
            pass
        time.sleep(0.05)
    raise AssertionError("never came")
