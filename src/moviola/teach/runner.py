"""Where a gallery's cards are made: warm worker processes, each card under a time limit,
here or on the workers of a Dask cluster.

Input: ``CardJob``s, how many workers, and each card's ``Budget`` (seconds, memory).
Knows: that a card runs in a process of its own, which can be killed (a thread cannot): past
its time limit the process is killed and a fresh one started for the next card; a process
that dies (its memory cap, a crash) gives a card that says so. A worker is a child Python
(``python -m moviola.teach.runner MIB``) that imports Moviola once and then makes card after
card, so a card costs its render, not a start; messages go over its stdin and stdout as
length-prefixed pickles (between this process and its own child only). Its address space is
capped at the budget's memory (``RLIMIT_AS``). On a cluster each task starts such a child on
its worker (a plain subprocess: Dask's worker processes may not fork multiprocessing
children), so the class folders must be at the same paths there.
Output: ``Result``s as they finish, in any order.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import queue
import select
import signal
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Iterable, Iterator
from typing import IO, Any

from moviola.teach.cards import Card, CardJob, Result, make_card_safely

START_SECONDS = 120.0  # a worker has this long to import Moviola and say it is ready
_LENGTH = struct.Struct(">Q")


def _send(out: IO[bytes], message: object) -> None:
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    out.write(_LENGTH.pack(len(data)) + data)
    out.flush()


def _read_exactly(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = os.read(fd, min(left, 1 << 20))
        if not chunk:
            raise EOFError("the worker closed its pipe")
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def _receive(fd: int) -> Any:
    (length,) = _LENGTH.unpack(_read_exactly(fd, _LENGTH.size))
    return pickle.loads(_read_exactly(fd, length))


def main() -> None:
    """A worker's body: cap the memory, then make each card it is sent (saying the card's
    key as soon as it is known), until its stdin closes. Ctrl-C is the parent's to act on."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    memory = int(sys.argv[1]) * 2**20
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    replies = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # anything printed goes to stderr, never into the replies
    import moviola.compiler
    import moviola.engine  # noqa: F401  (warm: the first card costs its render only)

    _send(replies, ("ready", None))
    while True:
        try:
            job = _receive(0)
        except EOFError:
            return
        _send(replies, ("card", make_card_safely(job, lambda key: _send(replies, ("key", key)))))


def _failed(job: CardJob, status: str, message: str, key: str | None) -> Result:
    return Result(Card(job.slug, job.folder, job.name, status, message, message,
                       job.budget.seconds, key=key,
                       budget=(job.budget.seconds, job.budget.memory_mib)))


class Worker:
    """One worker process and its pipes."""

    def __init__(self, memory_mib: int) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "moviola.teach.runner", str(memory_mib)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        requests, replies = self.process.stdin, self.process.stdout
        if requests is None or replies is None:  # asked for above: cannot happen
            raise RuntimeError("a gallery worker process has no pipes")
        self.requests, self.replies = requests, replies.fileno()
        if not self._ready(START_SECONDS) or _receive(self.replies)[0] != "ready":
            self.stop()
            raise RuntimeError("a gallery worker process did not start")

    def _ready(self, seconds: float) -> bool:
        return bool(select.select([self.replies], [], [], max(0.0, seconds))[0])

    def run(self, job: CardJob) -> tuple[Result, bool]:
        """The job's result, and whether this process may run the next one."""
        deadline = time.monotonic() + job.budget.seconds
        key = None
        try:
            _send(self.requests, job)
            while True:
                if not self._ready(deadline - time.monotonic()):
                    return _failed(job, "timeout", f"stopped after {job.budget.seconds:g} s "
                                   "(the time limit of a card)", key), False
                kind, value = _receive(self.replies)
                if kind == "card":
                    return value, True
                key = value
        except (EOFError, OSError):
            return _failed(job, "crashed", "the render process ended: out of memory (a card "
                           f"may use {job.budget.memory_mib} MiB) or a crash", None), False

    def stop(self) -> None:
        with contextlib.suppress(OSError):
            self.process.kill()
        self.process.wait()
        for pipe in (self.process.stdin, self.process.stdout):
            with contextlib.suppress(OSError):
                pipe.close()  # type: ignore[union-attr]


def run_here(jobs: Iterable[CardJob], workers: int, memory_mib: int) -> Iterator[Result]:
    """Each job's result as it finishes, on ``workers`` processes of this machine; closing
    the iterator early (Ctrl-C) kills them."""
    todo: queue.Queue[CardJob] = queue.Queue()
    for job in jobs:
        todo.put(job)
    count = todo.qsize()
    done: queue.Queue[Result | BaseException] = queue.Queue()
    live: set[Worker] = set()
    lock = threading.Lock()
    stopping = threading.Event()

    def slot() -> None:
        worker: Worker | None = None
        try:
            while not stopping.is_set():
                try:
                    job = todo.get_nowait()
                except queue.Empty:
                    return
                if worker is None:
                    worker = Worker(memory_mib)
                    with lock:
                        live.add(worker)
                result, healthy = worker.run(job)
                if not healthy:
                    _retire(worker, live, lock)
                    worker = None
                done.put(result)
        except BaseException as exc:  # reported to the caller, which stops the others
            done.put(exc)
        finally:
            if worker is not None:
                _retire(worker, live, lock)

    threads = [threading.Thread(target=slot, name="moviola-gallery", daemon=True)
               for _ in range(max(1, min(workers, count)))]
    for thread in threads:
        thread.start()
    try:
        for _ in range(count):
            item = done.get()
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stopping.set()
        with lock:
            for worker in list(live):
                with contextlib.suppress(OSError):
                    worker.process.kill()  # a card under way: its thread sees the pipe close
        for thread in threads:
            thread.join()


def _retire(worker: Worker, live: set[Worker], lock: threading.Lock) -> None:
    with lock:
        live.discard(worker)
    worker.stop()


def card_on_cluster(job: CardJob, memory_mib: int) -> Result:
    """A cluster task: the card made by a worker process of its own, under its time limit."""
    worker = Worker(memory_mib)
    try:
        return worker.run(job)[0]
    finally:
        worker.stop()


def run_on_cluster(jobs: Iterable[CardJob], address: object, memory_mib: int
                   ) -> Iterator[Result]:
    """Each job's result as it finishes, as tasks on a Dask cluster (``address``: a
    scheduler's address, ``local:N`` or a ``distributed.Client``)."""
    from moviola.cluster import connect

    with connect(address) as client:
        from distributed import as_completed

        futures = [client.submit(card_on_cluster, job, memory_mib, pure=False) for job in jobs]
        for future in as_completed(futures):
            yield future.result()


if __name__ == "__main__":
    main()
