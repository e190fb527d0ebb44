"""The connections of ``moviola serve``: uvicorn's HTTP (h11) and websocket protocols with two
guards of the playground's own.

Input: bytes from clients, as uvicorn's protocols read them.
Knows: that a connection must finish sending its request's head (a websocket's handshake
included) within ``header_seconds`` of its first byte, or of its opening: a client that opens
connections and sends nothing, or a head a byte at a time, holds none for long (idle
keep-alive connections are uvicorn's to close, after 5 s; a websocket whose peer is gone stops
answering pings and is closed); and that a websocket text message that is not UTF-8 is handed
to the page's session as text with the bad bytes escaped (surrogates), for it to refuse with
an error reply, where uvicorn would log a traceback and drop the connection.
Output: ``protocols(header_seconds)``, the two protocol classes for ``uvicorn.Config``.
"""

from __future__ import annotations

import asyncio
from typing import Any

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol
from uvicorn.protocols.websockets.websockets_sansio_impl import WebSocketsSansIOProtocol


class HTTP(H11Protocol):
    """h11, closing a connection whose request head takes longer than ``head_seconds``."""

    head_seconds = 10.0

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._head_timer: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._arm()

    def data_received(self, data: bytes) -> None:
        if self.conn.their_state is h11.IDLE:
            self._arm()  # a new request's head begins (armed once: more bytes do not reset it)
        super().data_received(data)
        if self.conn.their_state is not h11.IDLE:
            self._disarm()

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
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
    """The websockets protocol, handing text that is not UTF-8 on escaped."""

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


def protocols(header_seconds: float) -> tuple[type[HTTP], type[WebSocket]]:
    """The HTTP protocol with its head deadline, and the websocket protocol."""
    return type("HTTP", (HTTP,), {"head_seconds": header_seconds}), WebSocket
