"""Renders for ``moviola serve``, off the event loop: a pool of warm, killable processes.

Input: ``Job``s from the pages (a script to preview, or an animation to encode), each for a
client.
Knows: that a render must never block the event loop nor outlive its welcome. Renders run in
``concurrency + 1`` long-lived processes (the last free one is kept for a client with no render
running: ``turns``), forked from the multiprocessing fork server, which loaded and warmed the
compiler, the engine and the kernels once (``moviola.serve.warm``); a process
runs one job at a time and then the next, so a still edit costs its render (about 20 ms for the
robot), not a process start (measured: 150-220 ms a job when each render forked its own). A
process can be killed, which a thread cannot: when a newer edit supersedes its render (the
page's task is cancelled), when it runs past the time limit, or when it dies (its memory cap,
``worker.fence``); a fresh one is forked in its place. Jobs wait for a free process by turns
of clients (``turns.Turns``).
Output: the job's result dictionary, or an error result (timed out, out of memory).
"""

from __future__ import annotations

import asyncio
import contextlib
import multiprocessing
import multiprocessing.forkserver
import multiprocessing.util
import os
import tempfile
from dataclasses import dataclass
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any

from moviola.serve import worker as jobs
from moviola.serve.limits import ServeLimits
from moviola.serve.turns import Turns

PRELOAD = ["moviola.serve.warm"]


@dataclass(eq=False)
class Worker:
    process: BaseProcess
    conn: Connection


# A Unix socket's path is at most 107 bytes; the fork server's lives in multiprocessing's
# temporary folder, made in $TMPDIR, so a long $TMPDIR needs a shorter home for it.
_SOCKET_DIR_MAX = 64


def _start_fork_server() -> None:
    """Start the fork server, its socket in a short enough folder whatever $TMPDIR is."""
    long_tmp = len(tempfile.gettempdir()) > _SOCKET_DIR_MAX and os.path.isdir("/tmp")
    saved = tempfile.tempdir
    if long_tmp:
        tempfile.tempdir = "/tmp"
    try:
        multiprocessing.util.get_temp_dir()  # made once per process, then kept
    finally:
        tempfile.tempdir = saved
    multiprocessing.forkserver.ensure_running()


class Renderer:
    """Runs jobs in ``limits.concurrency + 1`` warm, fenced, killable processes."""

    def __init__(self, limits: ServeLimits) -> None:
        self.limits = limits
        self._context = multiprocessing.get_context("forkserver")
        self._context.set_forkserver_preload(PRELOAD)
        self._turns: Turns[Worker] = Turns()
        self._all: set[Worker] = set()

    @property
    def running(self) -> int:
        """Jobs in a process now."""
        return sum(self._turns.running.values())

    async def start(self) -> None:
        """Start the fork server (it imports and warms ``PRELOAD``) and the processes."""
        loop = asyncio.get_running_loop()
        await loop.run_in_executor(None, _start_fork_server)
        for _ in range(self.limits.concurrency + 1):
            await self._replace()

    async def stop(self) -> None:
        for worker in list(self._all):
            self._turns.drop(worker)
            self._kill(worker)

    async def run(self, job: jobs.Job, client: str) -> dict[str, Any]:
        """The job's result, once it is ``client``'s turn; cancelling the caller kills the
        process running it."""
        worker = await self._take(client)
        reading: asyncio.Future[Any] | None = None
        healthy = False
        try:
            worker.conn.send(job)  # a few kB: the pipe takes it without waiting
            async with asyncio.timeout(self.limits.render_seconds):
                await _readable(worker.conn)
                # The process writes its whole result at once. Shielded, so a cancelled
                # page never closes the pipe under the read.
                reading = asyncio.get_running_loop().run_in_executor(None, worker.conn.recv)
                result = await asyncio.shield(reading)
            healthy = True
            return result
        except TimeoutError:
            return jobs.error(f"the render took longer than {self.limits.render_seconds:g} s "
                              "and was stopped", "use fewer frames, a smaller canvas or fewer "
                              "shapes")
        except (EOFError, OSError):
            return jobs.error(f"the render needed more than the {self.limits.memory_mib} MiB "
                              "of memory a page may use, and was stopped",
                              "use fewer frames, a smaller canvas or fewer shapes")
        finally:
            self._turns.done(client)
            if healthy:
                self._turns.give(worker)
            else:
                self._kill(worker, reading)
                asyncio.get_running_loop().create_task(self._replace())

    async def _take(self, client: str) -> Worker:
        """A free process, at ``client``'s turn."""
        waiting = self._turns.wait(client)
        try:
            return await waiting
        except asyncio.CancelledError:
            if waiting.done() and not waiting.cancelled():  # given just as it was cancelled
                self._turns.done(client)
                self._turns.give(waiting.result())
            raise

    async def _replace(self) -> None:
        """Fork a new render process and add it to the idle ones."""
        receiver, sender = self._context.Pipe(duplex=True)
        process = self._context.Process(target=jobs.serve, args=(sender, self.limits),
                                        daemon=True, name="moviola-render")
        loop = asyncio.get_running_loop()
        await loop.run_in_executor(None, process.start)  # a request to the fork server
        sender.close()
        worker = Worker(process, receiver)
        self._all.add(worker)
        self._turns.give(worker)

    def _kill(self, worker: Worker, reading: asyncio.Future[Any] | None = None) -> None:
        """Kill the process, reap it on a thread, close its pipe once no read uses it."""
        self._all.discard(worker)
        with contextlib.suppress(OSError, ValueError):
            worker.process.kill()
        asyncio.get_running_loop().run_in_executor(None, worker.process.join)
        if reading is None or reading.done():
            worker.conn.close()
        else:
            reading.add_done_callback(lambda _: worker.conn.close())


async def _readable(conn: Connection) -> None:
    """Wait, without a thread, until the process has written to ``conn`` or closed it."""
    loop = asyncio.get_running_loop()
    ready: asyncio.Future[None] = loop.create_future()

    def wake() -> None:
        if not ready.done():
            ready.set_result(None)

    loop.add_reader(conn.fileno(), wake)
    try:
        await ready
    finally:
        loop.remove_reader(conn.fileno())
