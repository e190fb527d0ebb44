"""SIGTERM stops a command as Ctrl-C does.

Input: a SIGTERM while a command runs (``kill``, a job scheduler's time limit, a container
stopping).
Knows: that Ctrl-C's clean stop is a ``KeyboardInterrupt`` in the main thread — running writes
finish, jobs not started are dropped, nothing half-written stays — so SIGTERM raises a kind of
it, ``Terminated``; and that watchfiles turns a signal's exception into a plain
``KeyboardInterrupt``, so the handler also remembers that it ran.
Output: ``sigterm_stops_cleanly()``, a context for the command's run; the CLI tells the two
apart by ``Terminated`` or ``Sigterm.received`` and gives each its line and exit code;
``STOPPED``, what a command that runs until it is stopped says then.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

# ``process.py`` says it too, from its own copy: it runs before anything is imported.
STOPPED = {"serve": "stopped serving", "watch": "stopped watching"}


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C raises KeyboardInterrupt: the same clean stop (running
    writes finish, nothing half-written stays), its own message and exit code."""


class Sigterm:
    """SIGTERM while the command runs: remembered (watchfiles turns any signal's exception
    into a KeyboardInterrupt) and raised as ``Terminated``."""

    def __init__(self) -> None:
        self.received = False

    def __call__(self, _signum: int, _frame: object) -> None:
        self.received = True
        raise Terminated


@contextlib.contextmanager
def sigterm_stops_cleanly() -> Iterator[Sigterm]:
    """SIGTERM handled like SIGINT while the command runs (only the main thread may set a
    handler; elsewhere, as in an embedding program's thread, it is left alone)."""
    handler = Sigterm()
    if threading.current_thread() is not threading.main_thread():
        yield handler
        return
    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield handler
    finally:
        signal.signal(signal.SIGTERM, previous)
