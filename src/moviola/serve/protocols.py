"""The connections of ``moviola serve``: uvicorn's HTTP (h11) and websocket protocols with the
playground's own guards.

Input: connections and bytes from clients, as uvicorn's protocols read them.
Knows: that one client (``pages.client_of``) may hold at most ``max_connections_per_client``
connections at once (more are closed as they open: a flood of connections from one client
cannot take the server's descriptors); that a connection must finish sending its request's
head (a websocket's handshake included) within ``header_seconds`` of its first byte, or of
its opening: a client that opens connections and sends nothing, or a head a byte at a time,
holds none for long (idle keep-alive connections are uvicorn's to close, after 5 s; a
websocket whose peer is gone stops answering pings and is closed); that a websocket text
message that is not UTF-8 is handed to the page's session as text with the bad bytes escaped
(surrogates), for it to refuse with an error reply, where uvicorn would log a traceback and
drop the connection; that a peer sending pings while it reads nothing is cut off once
``PONGS_HELD`` bytes wait for it (each ping's pong would wait in memory); and that a reader
of an HTTP answer (a large result, a download) that holds the server's writes back for more
than ``held_seconds`` in all is cut off: a slow or stopped reader holds neither its
connection nor the file it reads (a result a newer one replaced, a download) for long.
Output: ``protocols(limits)``, the two protocol classes for ``uvicorn.Config``.
"""

from __future__ import annotations

import asyncio
from collections import Counter
from typing import Any

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol
from uvicorn.protocols.websockets.websockets_sansio_impl import WebSocketsSansIOProtocol

from moviola.serve.limits import ServeLimits
from moviola.serve.pages import client_of

PONGS_HELD = 1 << 20


class Connections:
    """The connections each client holds, at most ``cap`` at once."""

    def __init__(self, cap: int) -> None:
        self.cap = cap
        self._open: Counter[str] = Counter()

    def open(self, client: str) -> bool:
        """Count one more for ``client``, if it may have it."""
        if self._open[client] >= self.cap:
            return False
        self._open[client] += 1
        return True

    def close(self, client: str) -> None:
        self._open[client] -= 1
        if self._open[client] <= 0:
            del self._open[client]


def _client(transport: asyncio.BaseTransport) -> str:
    peer = transport.get_extra_info("peername")
    return client_of(str(peer[0])) if isinstance(peer, tuple) else ""


class HTTP(H11Protocol):
    """h11, closing a connection whose request head takes longer than ``head_seconds``, one
    its client may not open, and one whose reader holds the server's writes back for more
    than ``held_seconds`` in a request's answer."""

    head_seconds = 10.0
    held_seconds = 60.0
    per_client = Connections(256)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._head_timer: asyncio.TimerHandle | None = None
        self._counted: str | None = None  # the client this connection counts for
        self._held = 0.0  # seconds this request's answer has waited for its reader
        self._held_since: float | None = None
        self._held_timer: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        client = _client(transport)
        if not self.per_client.open(client):
            transport.close()
            return
        self._counted = client
        self._arm()

    def handle_websocket_upgrade(self, event: h11.Request) -> None:
        self._counted = None  # the websocket's protocol counts it from now on
        super().handle_websocket_upgrade(event)

    def data_received(self, data: bytes) -> None:
        if self.conn.their_state is h11.IDLE:
            self._arm()  # a new request's head begins (armed once: more bytes do not reset it)
            self._held = 0.0
        super().data_received(data)
        if self.conn.their_state is not h11.IDLE:
            self._disarm()

    def pause_writing(self) -> None:
        """The reader is behind (the transport's buffer is full): its time starts."""
        super().pause_writing()
        if self._held_since is None:
            self._held_since = self.loop.time()
            self._held_timer = self.loop.call_later(max(0.0, self.held_seconds - self._held),
                                                    self.transport.abort)

    def resume_writing(self) -> None:
        super().resume_writing()
        self._unhold()

    def _unhold(self) -> None:
        if self._held_since is not None:
            self._held += self.loop.time() - self._held_since
            self._held_since = None
        if self._held_timer is not None:
            self._held_timer.cancel()
            self._held_timer = None

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
        self._unhold()
        if self._counted is not None:
            self.per_client.close(self._counted)
            self._counted = None
        super().connection_lost(exc)

    def _arm(self) -> None:
        if self._head_timer is None:
            self._head_timer = self.loop.call_later(self.head_seconds, self._too_slow)

    def _disarm(self) -> None:
        if self._head_timer is not None:
            self._head_timer.cancel()
            self._head_timer = None

    def _too_slow(self) -> None:
        self._head_timer = None
        if self.conn.their_state is h11.IDLE and not self.transport.is_closing():
            self.transport.close()


class WebSocket(WebSocketsSansIOProtocol):
    """The websockets protocol (made only by an upgrade of ``HTTP``'s, whose count it takes
    over), handing text that is not UTF-8 on escaped, and cutting off a ping flood."""

    per_client = HTTP.per_client

    def connection_lost(self, exc: Exception | None) -> None:
        self.per_client.close(_client(self.transport))
        super().connection_lost(exc)

    def handle_ping(self) -> None:
        if self.transport.get_write_buffer_size() > PONGS_HELD:
            self.transport.abort()
            return
        super().handle_ping()

    def send_receive_event_to_app(self) -> None:
        if self.curr_msg_data_type != "text":
            super().send_receive_event_to_app()
            return
        data = b"".join(self.frames)
        try:
            data.decode("utf-8")
        except UnicodeDecodeError:
            self.frames = []
            if self.close_sent:
                return
            # As the parent does with a message: queue it, and read no more until it is taken.
            self.queue.put_nowait({"type": "websocket.receive",
                                   "text": data.decode("utf-8", "surrogateescape")})
            if not self.read_paused:
                self.read_paused = True
                self.transport.pause_reading()
            return
        self.frames = [data]
        super().send_receive_event_to_app()


def protocols(limits: ServeLimits) -> tuple[type[HTTP], type[WebSocket]]:
    """The HTTP protocol with its head deadline and the websocket protocol, sharing one count
    of connections (one server's)."""
    connections = Connections(limits.max_connections_per_client)
    http = type("HTTP", (HTTP,), {"head_seconds": limits.header_seconds,
                                  "held_seconds": limits.held_seconds,
                                  "per_client": connections})
    return http, type("WebSocket", (WebSocket,), {"per_client": connections})
