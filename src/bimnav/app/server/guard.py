"""The operator server's gate: what every request and WebSocket passes before the app sees a byte of it.

An ASGI middleware around the whole app (:func:`bimnav.app.server.api.create_app`), checked in this order:

1. **Host**: the ``Host`` header names this server (:attr:`Policy.hosts`), so a page on another site whose
   name was rebound to this address (DNS rebinding) is refused: 400.
2. **Origin**: a browser's request that changes something (any method but GET, HEAD, OPTIONS) and every
   WebSocket come from this server's own page, or carry no Origin (a script, curl): else 403. This is
   what keeps a page the operator happens to visit from driving the robot or watching it.
3. **Token**, in the ``X-Bimnav-Token`` header only (never the query: it would stay in the address bar,
   the history and the proxies' logs): on every control request, and off loopback on every view of the
   site too (``Policy.view_needs_token``; a WebSocket offers it as the subprotocol ``bimnav.token.TOKEN``,
   browsers being unable to set its headers). None 401, a wrong one 403; a client that keeps guessing is
   made to wait (429 with ``Retry-After``), longer each time.
4. **Size**: a control request's body is read here, at most :attr:`Policy.max_body_bytes` (413 past it)
   and at most :attr:`Policy.body_timeout_s` between its parts (408), before the app parses it. A body is
   never read before the token is checked.
5. **Viewers**: at most :attr:`Policy.viewers_per_client` WebSockets from one address and
   :attr:`Policy.viewers` in all (a refused one is closed before it is accepted).

Every HTTP response gets the security headers of :data:`SECURITY_HEADERS` (a ``default-src 'self'``
content security policy, no framing, no sniffing, no referrer). The page's shell (``/``, ``/static``) and
the API's documentation hold no site data and need no token, so that a browser can load them before it
has one.
"""

from __future__ import annotations

import asyncio
import json
import math
import re
import secrets
import time
from collections import Counter, deque
from collections.abc import Awaitable, Callable, Iterable, MutableMapping
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import urlsplit

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]
Refusal = tuple[int, str] | tuple[int, str, float]  # status, detail and, for a 429, the seconds to wait

TOKEN_HEADER = b"x-bimnav-token"
TOKEN_SUBPROTOCOL = "bimnav.token."  # a WebSocket's token: the subprotocol "bimnav.token.<TOKEN>"
SUBPROTOCOL = "bimnav"  # what the server accepts a viewer's socket with
MIN_TOKEN_CHARS = 16
TOKEN_ALPHABET = re.compile(r"[A-Za-z0-9._~-]+")  # URL-safe and a valid subprotocol: it goes in both
LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "::1"})
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
PUBLIC_PATHS = ("/static/",)  # the page's code, no site data
PUBLIC_EXACT = frozenset({"/", "/favicon.ico", "/docs", "/redoc", "/openapi.json"})  # the shell, the API's docs

PAGE_POLICY = ("default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; "
               "base-uri 'none'; form-action 'self'; frame-ancestors 'none'")
# Swagger UI and ReDoc set styles inline and ReDoc runs a worker from a blob: their pages only
DOCS_POLICY = ("default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; "
               "worker-src 'self' blob:; connect-src 'self'; object-src 'none'; base-uri 'none'; "
               "frame-ancestors 'none'")
DOCS_PATHS = frozenset({"/docs", "/redoc"})
SECURITY_HEADERS = (
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
    (b"x-frame-options", b"DENY"),
    (b"cross-origin-opener-policy", b"same-origin"),
    (b"cross-origin-resource-policy", b"same-origin"),
    (b"permissions-policy", b"camera=(), microphone=(), geolocation=()"),
)


def check_token(token: str) -> str:
    """``token`` if it may be a session token (:data:`MIN_TOKEN_CHARS` or more, of :data:`TOKEN_ALPHABET`),
    else a ValueError saying why."""
    if len(token) < MIN_TOKEN_CHARS:
        raise ValueError(f"the session token is {len(token)} characters long: give at least {MIN_TOKEN_CHARS}")
    if not TOKEN_ALPHABET.fullmatch(token):
        raise ValueError("the session token may hold only letters, digits and . _ ~ -")
    return token


def token_matches(given: str, token: str) -> bool:
    """Whether ``given`` is ``token``, in constant time, as bytes (``compare_digest`` refuses a str with
    non-ASCII characters: a TypeError, a 500)."""
    return secrets.compare_digest(given.encode("utf-8", "surrogateescape"), token.encode())


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or name to listen on) is this machine only."""
    return host in LOOPBACK_HOSTS or host.startswith("127.")


@dataclass
class Backoff:
    """Wrong tokens by client address: past ``allowed`` within ``window_s``, the client waits, twice as long
    each time (from 1 s, at most ``max_wait_s``); a right token forgets the failures, not how long the last
    wait was. At most ``clients`` addresses are remembered (past that, all are forgotten)."""

    allowed: int = 10
    window_s: float = 60.0
    max_wait_s: float = 300.0
    clients: int = 10_000
    _failures: dict[str, deque[float]] = field(default_factory=dict)
    _waits: Counter[str] = field(default_factory=Counter)
    _until: dict[str, float] = field(default_factory=dict)

    def wait_s(self, client: str, now: float) -> float:
        """How long ``client`` must still wait before its token is looked at (0: it need not)."""
        return max(0.0, self._until.get(client, 0.0) - now)

    def failed(self, client: str, now: float) -> None:
        recent = self._failures.setdefault(client, deque())
        recent.append(now)
        while recent and recent[0] < now - self.window_s:
            recent.popleft()
        if len(recent) > self.allowed:
            self._until[client] = now + min(self.max_wait_s, 2.0 ** self._waits[client])
            self._waits[client] += 1
            recent.clear()
        if len(self._failures) > self.clients:  # bounded, whoever sends from however many addresses
            self._failures.clear()
            self._waits.clear()
            self._until.clear()

    def succeeded(self, client: str) -> None:
        self._failures.pop(client, None)


@dataclass
class Policy:
    """What the gate lets through (see the module's text)."""

    token: str
    hosts: frozenset[str] = LOOPBACK_HOSTS  # Host header names (no port), lower case
    view_needs_token: bool = False
    max_body_bytes: int = 64 * 1024
    body_timeout_s: float = 10.0
    viewers_per_client: int = 8
    viewers: int = 32
    backoff: Backoff = field(default_factory=Backoff)


class Guard:
    """The ASGI middleware that holds :class:`Policy` for ``app``."""

    def __init__(self, app: ASGIApp, policy: Policy) -> None:
        self.app, self.policy = app, policy
        self.viewers: Counter[str] = Counter()

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            await self._http(scope, receive, _with_headers(scope, send))
        elif scope["type"] == "websocket":
            await self._websocket(scope, receive, send)
        else:
            await self.app(scope, receive, send)

    async def _http(self, scope: Scope, receive: Receive, send: Send) -> None:
        headers = _headers(scope)
        path, control = scope["path"], scope["method"] not in SAFE_METHODS
        refusal = self._host_refusal(headers) or (self._origin_refusal(headers) if control else None)
        if refusal is None and (control or (self.policy.view_needs_token and not _public(path))):
            refusal = self._token_refusal(_client(scope), headers.get("x-bimnav-token"))
        if refusal is not None:
            await _refuse(send, *refusal)
            return
        if control:
            body = await self._body(receive, headers)
            if isinstance(body, tuple):
                await _refuse(send, *body)
                return
            receive = _replay(body, receive)
        await self.app(scope, receive, send)

    async def _websocket(self, scope: Scope, receive: Receive, send: Send) -> None:
        headers = _headers(scope)
        offered = [p.strip() for p in headers.get("sec-websocket-protocol", "").split(",") if p.strip()]
        refusal = self._host_refusal(headers) or self._origin_refusal(headers)
        client = _client(scope)
        if refusal is None and self.policy.view_needs_token:
            given = next((p.removeprefix(TOKEN_SUBPROTOCOL) for p in offered if p.startswith(TOKEN_SUBPROTOCOL)), None)
            refusal = self._token_refusal(client, given)
        if refusal is None and (self.viewers[client] >= self.policy.viewers_per_client
                                or sum(self.viewers.values()) >= self.policy.viewers):
            refusal = (503, "too many viewers: close another view of the robot first")
        if refusal is not None:
            await receive()  # websocket.connect
            await send({"type": "websocket.close", "code": 1008, "reason": refusal[1][:120]})
            return
        scope["bimnav.subprotocol"] = SUBPROTOCOL if SUBPROTOCOL in offered else None
        self.viewers[client] += 1
        try:
            await self.app(scope, receive, send)
        finally:
            self.viewers[client] -= 1
            if not self.viewers[client]:
                del self.viewers[client]

    def _host_refusal(self, headers: dict[str, str]) -> Refusal | None:
        if _hostname(headers.get("host", "")) in self.policy.hosts:
            return None
        return 400, "this server does not answer to that Host: open it by the address it printed"

    @staticmethod
    def _origin_refusal(headers: dict[str, str]) -> Refusal | None:
        origin = headers.get("origin")
        if origin is None or _same_origin(origin, headers.get("host", "")):
            return None
        return 403, "a request from another site's page is refused: use the operator page of this server"

    def _token_refusal(self, client: str, given: str | None) -> Refusal | None:
        backoff, now = self.policy.backoff, time.monotonic()
        if not given:
            return 401, "this request needs the session token (the X-Bimnav-Token header): give it"
        wait = backoff.wait_s(client, now)
        if wait > 0:
            return 429, f"too many wrong session tokens from this address: wait {math.ceil(wait)} s", wait
        if token_matches(given, self.policy.token):
            backoff.succeeded(client)
            return None
        backoff.failed(client, now)
        return 403, "wrong session token"

    async def _body(self, receive: Receive, headers: dict[str, str]) -> bytes | Refusal:
        limit = self.policy.max_body_bytes
        too_big = (413, f"the request body is larger than this server takes ({limit // 1024} KB)")
        declared = headers.get("content-length")
        if declared is not None and (not declared.isdigit() or int(declared) > limit):
            return too_big if declared.isdigit() else (400, "malformed Content-Length")
        parts, size = [], 0
        while True:
            try:
                message = await asyncio.wait_for(receive(), self.policy.body_timeout_s)
            except TimeoutError:
                return 408, f"the request body did not arrive within {self.policy.body_timeout_s:g} s"
            if message["type"] == "http.disconnect":
                return 400, "the client went away before its request body arrived"
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                return too_big
            parts.append(chunk)
            if not message.get("more_body", False):
                return b"".join(parts)


def _public(path: str) -> bool:
    return path in PUBLIC_EXACT or path.startswith(PUBLIC_PATHS)


def _headers(scope: Scope) -> dict[str, str]:
    return {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", ())}


def _client(scope: Scope) -> str:
    client = scope.get("client")
    return str(client[0]) if client else "?"


def _hostname(host: str) -> str:
    """The name of a Host header (or an Origin's authority), without its port, lower case."""
    host = host.strip().lower()
    if host.startswith("["):  # [::1]:8765
        return host[1:host.find("]")] if "]" in host else host
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


def _same_origin(origin: str, host: str) -> bool:
    """Whether a browser's ``Origin`` is the site whose ``Host`` header came with it (its port included)."""
    parts = urlsplit(origin)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        return False
    default = {"http": 80, "https": 443}[parts.scheme]
    try:
        port = parts.port or default
    except ValueError:
        return False
    asked = host.strip().lower()
    asked_port = int(asked.rsplit(":", 1)[1]) if re.search(r":\d+$", asked) else default
    return _hostname(asked) == parts.hostname and asked_port == port


async def _refuse(send: Send, status: int, detail: str, retry_after_s: float | None = None) -> None:
    body = json.dumps({"detail": detail}).encode()
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
               (b"connection", b"close")]
    if retry_after_s is not None:
        headers.append((b"retry-after", str(math.ceil(retry_after_s)).encode()))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


def _replay(body: bytes, receive: Receive) -> Receive:
    """A ``receive`` that gives the app the body read already, then what the connection says next."""
    sent = False

    async def replayed() -> Message:
        nonlocal sent
        if not sent:
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}
        return await receive()

    return replayed


def _with_headers(scope: Scope, send: Send) -> Send:
    policy = (DOCS_POLICY if scope["path"] in DOCS_PATHS else PAGE_POLICY).encode()
    extra: Iterable[tuple[bytes, bytes]] = (*SECURITY_HEADERS, (b"content-security-policy", policy))
    if scope["path"].startswith("/api/"):
        extra = (*extra, (b"cache-control", b"no-store"))

    async def sending(message: Message) -> None:
        if message["type"] == "http.response.start":
            present = {k.lower() for k, _ in message.get("headers", ())}
            message["headers"] = [*message.get("headers", ()), *((k, v) for k, v in extra if k not in present)]
        await send(message)

    return sending
