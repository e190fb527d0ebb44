"""The host names ``moviola serve`` answers to: its guard against DNS rebinding.

Input: every HTTP request's and websocket handshake's ``Host`` and ``Origin`` headers.
Knows: that any web page a student visits can rebind its own name to 127.0.0.1 and then use a
playground on loopback as if it were its own site (its requests then carry ``Host:
its.name``), so the server answers only the names it serves: loopback names (``localhost``,
``*.localhost``) and addresses (127.0.0.0/8, ::1), the address it listens on, and the names
given with ``--allowed-host``; that a ``Host`` is one name and port, nothing more (no user
part, no path, not given twice), as a browser sends it; that a browser's ``Origin``, when
sent, must be this very site (one of those names, with the ``Host``'s name and port), so no
other site's page may open a websocket or post an upload. Jupyter's allowed-hosts check is
the model.
Output: ``AllowedHosts``; ``HostGuard``, an ASGI middleware refusing any other request with a
403 that says why, before any route runs (for a websocket, before it opens).
"""

from __future__ import annotations

import ipaddress
import re
from collections.abc import Iterable
from dataclasses import dataclass
from urllib.parse import urlsplit

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send

from moviola.diagnostics import bounded

# RFC 9110's Host: a name or an IPv4 address, or an IPv6 one in brackets, and a port; nothing
# else (no user part, no path), which urlsplit would skip over to find a name.
_HOST = re.compile(r"(?:\[[0-9a-fA-F:.]+\]|[A-Za-z0-9._~-]+)(?::[0-9]{1,5})?")


def _name(netloc: str) -> str | None:
    """The host name of a ``host[:port]`` (lower case, no brackets, no final dot)."""
    if not _HOST.fullmatch(netloc):
        return None
    try:
        parts = urlsplit(f"//{netloc}")
        _ = parts.port  # a port past 65535: no valid Host
    except ValueError:
        return None
    return (parts.hostname or "").rstrip(".") or None


def _loopback(name: str) -> bool:
    if name == "localhost" or name.endswith(".localhost"):  # RFC 6761: never resolved out
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class AllowedHosts:
    """Loopback names and addresses, and ``names`` (lower case)."""

    names: frozenset[str] = frozenset()

    @classmethod
    def of(cls, names: Iterable[str]) -> AllowedHosts:
        return cls(frozenset(n.lower().strip("[]").rstrip(".") for n in names))

    def allows(self, name: str) -> bool:
        return name in self.names or _loopback(name)

    def refusal(self, headers: Headers) -> str | None:
        """Why a request with these headers is refused, or None."""
        hosts = headers.getlist("host")
        host = hosts[0] if len(hosts) == 1 else ", ".join(hosts)  # several: none is valid
        name = _name(host)
        if name is None or not self.allows(name):
            return (f"this server does not answer to the host name '{bounded(host)}': "
                    "moviola serve --allowed-host NAME adds a name it serves")
        origin = headers.get("origin")
        if origin is None:  # not sent by a browser's page
            return None
        parts = urlsplit(origin)
        if parts.scheme not in ("http", "https") or parts.netloc.lower() != host.lower():
            return f"a page of another site ({bounded(origin)}) may not use this playground"
        return None


class HostGuard:
    """ASGI middleware: requests that ``hosts`` refuses get a 403 and its reason."""

    def __init__(self, app: ASGIApp, hosts: AllowedHosts) -> None:
        self.app = app
        self.hosts = hosts

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] in ("http", "websocket"):
            reason = self.hosts.refusal(Headers(scope=scope))
            if reason is not None:
                await _refuse(scope, send, reason)
                return
        await self.app(scope, receive, send)


async def _refuse(scope: Scope, send: Send, reason: str) -> None:
    body = reason.encode("utf-8")
    head = [(b"content-type", b"text/plain; charset=utf-8"),
            (b"content-length", str(len(body)).encode())]
    prefix = "http"
    if scope["type"] == "websocket":
        if "websocket.http.response" not in scope.get("extensions", {}):
            await send({"type": "websocket.close", "code": 1008})
            return
        prefix = "websocket.http"
    await send({"type": f"{prefix}.response.start", "status": 403, "headers": head})
    await send({"type": f"{prefix}.response.body", "body": body})
