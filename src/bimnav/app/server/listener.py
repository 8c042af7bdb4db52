"""Where the operator server listens: the address and names it answers to, TLS, and the limits of the HTTP
connections themselves (a request's headers must arrive in time, an idle connection is closed, a
WebSocket message is small), so that half-sent requests and silent connections do not pile up."""

from __future__ import annotations

import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvicorn.protocols.http.h11_impl import H11Protocol

from bimnav.app.server.guard import LOOPBACK_HOSTS, is_loopback
from bimnav.errors import BimnavError

HEADERS_TIMEOUT_S = 10.0  # from a connection's (or a request's) first byte to the end of its headers
IDLE_TIMEOUT_S = 5  # a kept-alive connection with no next request
MAX_WS_MESSAGE_BYTES = 64 * 1024  # a viewer sends nothing the server reads: a small cap


class HeaderTimeoutProtocol(H11Protocol):
    """uvicorn's HTTP/1.1 protocol, closing a connection whose request's headers are not all there within
    :data:`HEADERS_TIMEOUT_S` (uvicorn has no such timeout: a client that sends a header a minute, or
    half a request and nothing more, would hold its connection for ever)."""

    _deadline: Any = None

    def connection_made(self, transport) -> None:
        super().connection_made(transport)
        self._arm()

    def data_received(self, data: bytes) -> None:
        before = self.cycle
        if self._deadline is None and (before is None or before.response_complete):
            self._arm()  # the first bytes of a next request on a kept-alive connection
        super().data_received(data)
        if self.cycle is not before:  # its headers are in: the request is the app's now
            self._disarm()

    def handle_websocket_upgrade(self, event) -> None:
        self._disarm()  # the connection is the WebSocket protocol's now
        super().handle_websocket_upgrade(event)

    def connection_lost(self, exc) -> None:
        self._disarm()
        super().connection_lost(exc)

    def _arm(self) -> None:
        self._disarm()
        self._deadline = self.loop.call_later(HEADERS_TIMEOUT_S, self._late)

    def _disarm(self) -> None:
        if self._deadline is not None:
            self._deadline.cancel()
            self._deadline = None

    def _late(self) -> None:
        self._deadline = None
        if not self.transport.is_closing():
            self.transport.close()


@dataclass(frozen=True)
class Listener:
    """The address to listen on, the names clients reach it by, and TLS if given."""

    host: str = "127.0.0.1"
    port: int = 8765
    tls_cert: Path | None = None
    tls_key: Path | None = None
    allowed_hosts: tuple[str, ...] = ()  # more names it answers to (a reverse proxy's public name)

    def __post_init__(self) -> None:
        if (self.tls_cert is None) != (self.tls_key is None):
            raise BimnavError("TLS needs both --tls-cert and --tls-key")
        for path in (self.tls_cert, self.tls_key):
            if path is not None and not Path(path).is_file():
                raise BimnavError(f"{path}: no such file (TLS certificate or key)")

    @property
    def loopback(self) -> bool:
        return is_loopback(self.host)

    @property
    def scheme(self) -> str:
        return "https" if self.tls_cert else "http"

    def hosts(self) -> frozenset[str]:
        """The names the ``Host`` header may give: loopback's, the address listened on, and off loopback
        this machine's name and addresses, with :attr:`allowed_hosts`."""
        names = set(LOOPBACK_HOSTS) | {self.host.lower().strip("[]")} | {h.lower() for h in self.allowed_hosts}
        if self.host in ("0.0.0.0", "::", ""):
            names |= {name.lower() for name in (socket.gethostname(), socket.getfqdn())} | set(self.addresses())
        return frozenset(names - {"0.0.0.0", "::", ""})

    def addresses(self) -> list[str]:
        """This machine's addresses that are not loopback, by its own name (nothing is sent anywhere)."""
        try:
            found = socket.getaddrinfo(socket.gethostname(), None, proto=socket.IPPROTO_TCP)
        except OSError:
            return []
        return sorted({str(info[4][0]) for info in found} - {"127.0.0.1", "::1"})

    def urls(self) -> list[str]:
        """The addresses to open, as a person types them: the one listened on, or, on every address
        (``0.0.0.0``), this machine's name and addresses."""
        if self.host not in ("0.0.0.0", "::", ""):
            shown = f"[{self.host}]" if ":" in self.host else self.host
            return [f"{self.scheme}://{shown}:{self.port}"]
        names = [socket.gethostname(), *(a for a in self.addresses() if not a.startswith("127."))]
        return [f"{self.scheme}://{f'[{n}]' if ':' in n else n}:{self.port}" for n in names]

    def uvicorn_options(self) -> dict[str, Any]:
        tls = {"ssl_certfile": str(self.tls_cert), "ssl_keyfile": str(self.tls_key)} if self.tls_cert else {}
        return {"host": self.host, "port": self.port, "http": HeaderTimeoutProtocol,
                "timeout_keep_alive": IDLE_TIMEOUT_S, "ws_max_size": MAX_WS_MESSAGE_BYTES, **tls}
