"""Fair turns at the render processes of ``moviola serve``: which waiting render gets the next
free process.

Input: renders waiting, each for a client (``Turns.wait``), processes set free (``give``),
renders ended (``done``).
Knows: that clients take turns: round robin over the clients waiting, each client's oldest
render first, so a client with many pages waits its turn like one with one; and that a client
with a render running may not take the last free process: it is kept for a client with none,
so a newcomer's render starts at once even while another client floods every process with
heavy renders. A waiting render that is cancelled leaves its place.
Output: a future per waiting render, resolved to the process it may use.
"""

from __future__ import annotations

import asyncio
from collections import Counter, deque
from typing import Generic, TypeVar

T = TypeVar("T")


class Turns(Generic[T]):
    """Free processes (of any type ``T``) handed to waiting renders, by turns of clients."""

    def __init__(self) -> None:
        self._free: list[T] = []
        # Insertion order is the order of turns: a client served goes to the back.
        self._waiting: dict[str, deque[asyncio.Future[T]]] = {}
        self.running: Counter[str] = Counter()

    @property
    def free(self) -> int:
        return len(self._free)

    def wait(self, client: str) -> asyncio.Future[T]:
        """A future resolved with a process when it is ``client``'s turn; cancel it to leave
        the line (``take_back`` what it got if it was resolved meanwhile)."""
        future: asyncio.Future[T] = asyncio.get_running_loop().create_future()
        self._waiting.setdefault(client, deque()).append(future)
        self._dispatch()
        return future

    def give(self, process: T) -> None:
        """A process is free (a new one, or one whose render ended)."""
        self._free.append(process)
        self._dispatch()

    def done(self, client: str) -> None:
        """One of ``client``'s renders ended (its process is given back, or killed)."""
        self.running[client] -= 1
        if self.running[client] <= 0:
            del self.running[client]
        self._dispatch()

    def drop(self, process: T) -> None:
        """A free process went away (killed with the server)."""
        if process in self._free:
            self._free.remove(process)

    def _dispatch(self) -> None:
        while self._free:
            client = self._next()
            if client is None:
                return
            future = self._waiting[client].popleft()
            self._waiting[client] = self._waiting.pop(client)  # to the back of the line
            if not self._waiting[client]:
                del self._waiting[client]
            self.running[client] += 1
            future.set_result(self._free.pop(0))

    def _next(self) -> str | None:
        """The first client in line that may take a free process now."""
        for client in list(self._waiting):
            line = self._waiting[client]
            while line and line[0].done():  # cancelled while waiting
                line.popleft()
            if not line:
                del self._waiting[client]
            elif len(self._free) > 1 or not self.running[client]:
                return client
        return None
