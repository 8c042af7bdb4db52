"""The operator server against an attacker (bimnav.app.server.guard, bimnav.app.server.listener): another
site's page, a rebound host name, a guessed or leaked token, bodies too large or too slow, too many
viewers, half-sent requests; each request sent for real to a server on 127.0.0.1 (in this process, or
``bimnav demo`` in its own where the command line is what is checked)."""

from __future__ import annotations

import collections
import contextlib
import json
import os
import socket
import ssl
import statistics
import subprocess
import sys
import threading
import time
from html.parser import HTMLParser

import httpx
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from bimnav.app.server.guard import Backoff, Policy
from conftest import running_server

EVIL = "http://evil.example"
TOKEN = "attack-suite-token-0123456789"


@pytest.fixture(scope="module")
def guarded(demo_building):
    with running_server(demo_building, policy=Policy(TOKEN)) as running:
        yield running


def _host_port(base: str) -> tuple[str, int]:
    host, port = base.removeprefix("http://").split(":")
    return host, int(port)


def _raw(base: str, request: bytes, *, then: bytes = b"") -> bytes:
    """What the server answers to ``request`` (its head and the start of a body) before ``then`` is sent."""
    with socket.create_connection(_host_port(base), timeout=60) as raw:
        raw.sendall(request)
        answer = raw.recv(65536)
        if then:
            with pytest.raises(OSError):  # the server closed the connection after answering
                for _ in range(100):
                    raw.sendall(then)
                    time.sleep(0.01)
    return answer


def _state(base: str):
    return httpx.get(f"{base}/api/state", timeout=60).json()


@pytest.mark.parametrize("path", ["/", "/api/state", "/openapi.json", "/docs", "/api/findings.bcf",
                                  "/api/study/log.csv", "/api/rooms", "/static/js/main.js"])
def test_a_request_by_another_host_name_is_refused(guarded, path):
    base, _, _ = guarded
    refused = httpx.get(f"{base}{path}", headers={"Host": "evil.example"}, timeout=60)
    assert refused.status_code == 400 and "Host" in refused.json()["detail"]
    assert httpx.get(f"{base}{path}" if path != "/api/findings.bcf" else f"{base}/api/state", timeout=60).is_success


def test_a_websocket_from_another_site_is_refused_and_the_page_s_own_is_served(guarded):
    base, _, _ = guarded
    ws = base.replace("http", "ws") + "/ws"
    with pytest.raises(InvalidStatus) as refused:
        connect(ws, origin=EVIL, open_timeout=60)
    assert refused.value.response.status_code == 403
    for origin in (base, None):  # the page's own, or a client that is no browser
        with connect(ws, origin=origin, open_timeout=60) as viewer:
            assert "mission" in json.loads(viewer.recv(timeout=60))


def test_a_control_request_from_another_site_or_with_the_token_in_the_query_moves_nothing(guarded):
    base, _, session = guarded
    before = session.version
    attempts = [
        httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}, timeout=60,
                   headers={"X-Bimnav-Token": TOKEN, "Origin": EVIL}),
        httpx.post(f"{base}/api/mission/move?token={TOKEN}", content=b'{"goal": "CORRIDOR EST"}', timeout=60,
                   headers={"Origin": EVIL, "Content-Type": "text/plain"}),
        httpx.post(f"{base}/api/mission/move?token={TOKEN}", json={"goal": "CORRIDOR EST"}, timeout=60),
    ]
    assert [a.status_code for a in attempts] == [403, 403, 401]
    assert all("token" in a.json()["detail"] or "another site" in a.json()["detail"] for a in attempts)
    assert session.version == before and _state(base)["mission"]["state"] == "IDLE"
    own = httpx.post(f"{base}/api/mission/plan", json={"goal": "CORRIDOR EST"}, timeout=60,
                     headers={"X-Bimnav-Token": TOKEN, "Origin": base})
    assert own.status_code == 200


def test_a_body_is_never_read_before_the_token_nor_past_its_limit(guarded):
    base, _, _ = guarded
    host, port = _host_port(base)
    head = (f"POST /api/mission/plan HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Type: application/json\r\n"
            f"Content-Length: 50000000\r\n")
    # answered from the head alone, with 49.99 MB of the body never sent: the server did not wait for it
    assert _raw(base, (head + "\r\n").encode() + b"[" * 1024, then=b"[" * 65536).startswith(b"HTTP/1.1 401")
    with_token = (head + f"X-Bimnav-Token: {TOKEN}\r\n\r\n").encode()
    assert _raw(base, with_token + b"[" * 1024, then=b"[" * 65536).startswith(b"HTTP/1.1 413")
    chunked = (f"POST /api/mission/plan HTTP/1.1\r\nHost: {host}:{port}\r\nX-Bimnav-Token: {TOKEN}\r\n"
               "Transfer-Encoding: chunked\r\n\r\n").encode()
    chunk = b"10000\r\n" + b" " * 0x10000 + b"\r\n"  # 64 KiB a chunk: the second is past the limit
    assert _raw(base, chunked + chunk + chunk).startswith(b"HTTP/1.1 413")
    assert _state(base)["loop_rate_hz"] >= 0.0  # and it serves on


def test_a_client_that_keeps_guessing_the_token_is_made_to_wait(demo_building):
    policy = Policy(TOKEN, backoff=Backoff(allowed=10, window_s=60.0))
    with running_server(demo_building, policy=policy) as (base, _, _):
        def stop(token):
            return httpx.post(f"{base}/api/mission/stop", headers={"X-Bimnav-Token": token}, timeout=60)

        guesses = [stop(f"guess-{n:02d}-xxxxxxxxxxxx").status_code for n in range(11)]
        assert guesses == [403] * 11
        waiting = stop(TOKEN)  # even the right one, while it waits: a guess would learn nothing
        assert waiting.status_code == 429 and int(waiting.headers["Retry-After"]) >= 1
        assert "wrong session tokens" in waiting.json()["detail"]
        while (answer := stop(TOKEN)).status_code == 429:  # the wait ends (1 s the first time)
            time.sleep(0.1)
        assert answer.status_code == 200
        assert [stop(f"again-{n:02d}-xxxxxxxxxxxx").status_code for n in range(11)] == [403] * 11
        assert int(stop(TOKEN).headers["Retry-After"]) >= 2  # twice as long the second time


class _Sources(HTMLParser):
    def __init__(self):
        super().__init__()
        self.urls: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.urls += [value for name, value in attrs if name in ("src", "href") and value]


@pytest.mark.parametrize("path", ["/", "/docs", "/redoc"])
def test_every_page_has_the_security_headers_and_loads_nothing_from_elsewhere(guarded, path):
    base, _, _ = guarded
    page = httpx.get(f"{base}{path}", timeout=60)
    policy = page.headers["content-security-policy"]
    assert "default-src 'self'" in policy and "frame-ancestors 'none'" in policy and "script-src" not in policy
    assert page.headers["x-content-type-options"] == "nosniff" and page.headers["referrer-policy"] == "no-referrer"
    sources = _Sources()
    sources.feed(page.text)
    assert sources.urls and all(url.startswith("/") and not url.startswith("//") for url in sources.urls)
    for url in sources.urls:
        assert httpx.get(f"{base}{url}", timeout=60).status_code == 200, url
    api = httpx.get(f"{base}/api/state", timeout=60)
    assert api.headers["cache-control"] == "no-store" and "default-src 'self'" in api.headers["content-security-policy"]


def test_viewers_beyond_the_cap_are_refused_until_one_leaves(demo_building):
    with running_server(demo_building, policy=Policy(TOKEN, viewers_per_client=3, viewers=5)) as (base, _, _):
        ws = base.replace("http", "ws") + "/ws"
        with contextlib.ExitStack() as open_views:
            viewers = [open_views.enter_context(connect(ws, open_timeout=60)) for _ in range(3)]
            with pytest.raises(InvalidStatus):
                connect(ws, open_timeout=60)
            viewers.pop().close()
            while True:  # the server lets the closed one go, then takes a new one
                try:
                    viewers.append(open_views.enter_context(connect(ws, open_timeout=60)))
                    break
                except InvalidStatus:
                    time.sleep(0.05)
            assert all("mission" in json.loads(v.recv(timeout=60)) for v in viewers)


def test_half_sent_requests_and_idle_connections_are_closed(guarded):
    base, _, _ = guarded
    host, port = _host_port(base)
    half = socket.create_connection((host, port), timeout=120)
    half.sendall(f"GET /api/state HTTP/1.1\r\nHost: {host}:{port}\r\nX-Slow: ".encode())
    idle = socket.create_connection((host, port), timeout=120)
    idle.sendall(f"GET /api/state HTTP/1.1\r\nHost: {host}:{port}\r\n\r\n".encode())
    answered = idle.recv(65536)
    assert answered.startswith(b"HTTP/1.1 200")
    for connection in (half, idle):  # the server closes each: the read ends with nothing
        with connection:
            while chunk := connection.recv(65536):
                assert connection is idle and chunk  # the rest of the answer, then the close
    assert httpx.get(f"{base}/api/state", timeout=60).is_success


def _demo(*args: str, env: dict | None = None) -> tuple[subprocess.Popen[str], int]:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    process = subprocess.Popen([sys.executable, "-m", "bimnav", "demo", "--port", str(port), *args],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=os.environ | {"BIMNAV_TOKEN": TOKEN} | (env or {}))
    return process, port


def _wait_listening(port: int, process: subprocess.Popen[str], scheme: str = "http", client=httpx) -> None:
    """Until the server is ready (it listens first, and answers 503 while it reads the building)."""
    while True:
        try:
            health = client.get(f"{scheme}://127.0.0.1:{port}/api/health", timeout=60,
                                headers={"X-Bimnav-Token": TOKEN})
            if health.json().get("ready"):
                return
            time.sleep(0.1)
        except httpx.ConnectError:
            assert process.poll() is None, process.stderr.read() if process.stderr else ""
            time.sleep(0.1)


def _ended(process: subprocess.Popen[str]) -> tuple[str, str]:
    process.terminate()
    out, err = process.communicate(timeout=60)
    return out, err


@pytest.mark.slow
def test_listening_on_the_network_warns_and_viewing_needs_the_token(tmp_path):
    process, port = _demo("--host", "0.0.0.0")
    try:
        assert process.stderr is not None
        warning = process.stderr.readline()
        assert "warning: listening on 0.0.0.0" in warning and "plain HTTP" in warning and "token" in warning
        _wait_listening(port, process)
        base = f"http://127.0.0.1:{port}"
        assert httpx.get(f"{base}/api/state", timeout=60).status_code == 401
        assert httpx.get(f"{base}/api/state", headers={"X-Bimnav-Token": TOKEN}, timeout=60).status_code == 200
        for public in ("/", "/static/js/api.js", "/docs", "/openapi.json"):  # the page's shell and the API's docs
            assert httpx.get(f"{base}{public}", timeout=60).status_code == 200, public
        assert httpx.get(f"{base}/api/rooms", timeout=60).status_code == 401
        ws = f"ws://127.0.0.1:{port}/ws"
        with pytest.raises(InvalidStatus):
            connect(ws, open_timeout=60)
        with pytest.raises(InvalidStatus):
            connect(ws, subprotocols=["bimnav", "bimnav.token.not-the-token-at-all"], open_timeout=60)
        with connect(ws, subprotocols=["bimnav", f"bimnav.token.{TOKEN}"], open_timeout=60) as viewer:
            assert viewer.subprotocol == "bimnav" and "mission" in json.loads(viewer.recv(timeout=60))
    finally:
        out, _ = _ended(process)
    printed = [line for line in out.splitlines() if "open " in line]
    assert printed and not any("0.0.0.0" in line or "127.0.0.1" in line for line in printed)
    assert all(line.split("open ")[1].startswith("http://") and f":{port}/?token={TOKEN}" in line for line in printed)


@pytest.mark.slow
def test_with_a_certificate_it_serves_https_and_prints_that_address(tmp_path):
    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=localhost",
                    "-addext", "subjectAltName=IP:127.0.0.1", "-keyout", key, "-out", cert],
                   check=True, capture_output=True)
    process, port = _demo("--tls-cert", str(cert), "--tls-key", str(key))
    try:
        assert process.stdout is not None
        assert f"open https://127.0.0.1:{port}/?token={TOKEN}" in process.stdout.readline()
        with httpx.Client(verify=ssl.create_default_context(cafile=cert)) as client:  # checked, as a browser would
            _wait_listening(port, process, "https", client)
            assert client.get(f"https://127.0.0.1:{port}/api/state", timeout=60).status_code == 200
    finally:
        _ended(process)


@pytest.mark.parametrize(("token", "why"), [("s3cret", "at least 16"), ("a-long-enough-token-%41", "may hold only")])
def test_a_weak_or_unsafe_bimnav_token_is_refused_in_one_line(token, why):
    from conftest import bimnav_process

    refused = bimnav_process("demo", env=os.environ | {"BIMNAV_TOKEN": token}, timeout=120)
    assert refused.returncode == 2 and refused.stderr.strip().splitlines() == [refused.stderr.strip()]
    assert "BIMNAV_TOKEN" in refused.stderr and why in refused.stderr


class _Attack:
    """Attackers of one server, each in a thread of its own until :meth:`stop`: ``slow`` half-sent requests
    kept open (each closed one opened again) and ``bodies`` clients sending 50 MB bodies without a token
    over and over."""

    def __init__(self, base: str, *, slow: int, bodies: int):
        self.base, (self.host, self.port) = base, _host_port(base)
        self.done = threading.Event()
        self.sent = collections.Counter()
        self.threads = [threading.Thread(target=self._slow, args=(slow,), daemon=True)]
        self.threads += [threading.Thread(target=self._body, daemon=True) for _ in range(bodies)]
        for thread in self.threads:
            thread.start()

    def _slow(self, count: int) -> None:
        head = f"GET /api/state HTTP/1.1\r\nHost: {self.host}:{self.port}\r\nX-Slow: ".encode()
        sockets: list[socket.socket] = []
        while not self.done.is_set():
            for s in [s for s in sockets if _closed(s)]:
                sockets.remove(s)
                s.close()
            while len(sockets) < count and not self.done.is_set():
                s = socket.create_connection((self.host, self.port), timeout=30)
                s.sendall(head)
                s.setblocking(False)
                sockets.append(s)
                self.sent["slow"] += 1
            self.done.wait(0.2)
        for s in sockets:
            s.close()

    def _body(self) -> None:
        head = (f"POST /api/mission/plan HTTP/1.1\r\nHost: {self.host}:{self.port}\r\nContent-Type: application/json\r\n"
                "Content-Length: 50000000\r\n\r\n").encode()
        chunk = b"[" * (1 << 20)
        while not self.done.is_set() and self.sent["bodies"] < 500:
            with socket.create_connection((self.host, self.port), timeout=30) as s:
                self.sent["bodies"] += 1
                with contextlib.suppress(OSError):
                    s.sendall(head)
                    for _ in range(50):  # the server answers and closes long before the 50th megabyte
                        s.sendall(chunk)

    def stop(self) -> None:
        self.done.set()
        for thread in self.threads:
            thread.join(timeout=120)


def _closed(s: socket.socket) -> bool:
    try:
        return s.recv(1) == b""
    except BlockingIOError:
        return False
    except OSError:
        return True


def _hanging_viewers(base: str, count: int) -> list[socket.socket]:
    """``count`` WebSocket handshakes of clients that never read; the sockets the server accepted."""
    host, port = _host_port(base)
    accepted = []
    for _ in range(count):
        raw = socket.create_connection((host, port), timeout=30)
        raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        raw.sendall(f"GET /ws HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n".encode())
        if raw.recv(12) == b"HTTP/1.1 101":
            accepted.append(raw)
        else:
            raw.close()
    return accepted


@pytest.mark.slow
@pytest.mark.serial  # the control rate and the answer time, measured
def test_the_control_loop_and_the_api_keep_pace_under_attack():
    process, port = _demo()
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_listening(port, process)
        headers = {"X-Bimnav-Token": TOKEN}
        assert httpx.post(f"{base}/api/mission/move", json={"goal": "CORRIDOR EST"}, headers=headers).is_success
        while httpx.get(f"{base}/api/state", timeout=60).json()["loop_rate_hz"] < 18.0:  # driving, at its rate
            time.sleep(0.1)
        viewers = _hanging_viewers(base, 300)
        attack = _Attack(base, slow=300, bodies=3)
        answers_s, rates = [], []
        try:
            while attack.sent["slow"] < 300:  # all 300 half-sent requests open
                time.sleep(0.05)
            for _ in range(40):
                started = time.perf_counter()
                state = httpx.get(f"{base}/api/state", headers=headers, timeout=60).json()
                answers_s.append(time.perf_counter() - started)
                rates.append(state["loop_rate_hz"])
                time.sleep(0.25)
        finally:
            attack.stop()
            for viewer in viewers:
                viewer.close()
    finally:
        _ended(process)
    print(f"\nunder attack ({dict(attack.sent)}, {len(viewers)} of 300 viewers accepted): /api/state answered in "
          f"{statistics.median(answers_s) * 1e3:.0f} ms median, {max(answers_s) * 1e3:.0f} ms at most; loop "
          f"{min(rates):.1f}-{max(rates):.1f} Hz")
    assert len(viewers) <= 8  # the per-client cap
    assert attack.sent["bodies"] >= 3
    assert min(rates) >= 18.0, rates
    assert max(answers_s) <= 0.5, answers_s
