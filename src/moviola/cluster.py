"""Frames on a Dask cluster: each frame a task, the program sent to the workers once.

Input: a ``Program``, ``RenderSettings``, its ``Assets``, the frames to render (in the order
the writer wants them), their keys, and where the cluster is: a scheduler's address (``tcp://host:8786``),
``local:N`` (a ``LocalCluster`` of N single-threaded worker processes, started and stopped
here), or a ``distributed.Client`` the caller made.
Knows: that a frame is a pure function of (program, index), so any worker may render any
frame, in any order, and the bytes are those of a local render; the program and the files
it draws from are scattered to the workers once (``broadcast``) and each task names them;
workers send back the encoded files (``EncodedFrame``) or, with a shared folder, write them
there; at most a few tasks
per worker are in flight, so neither the workers' results nor the client's memory grow with
the number of frames. Faults: a worker that dies mid-frame loses nothing (the scheduler
gives its task to another; ``KilledWorker`` once that happened to the same frame as often as
the scheduler allows); a frame that raises is tried ``MAX_ATTEMPTS`` times in all, then the
render stops naming the frame and the error; a scheduler that goes away stops the render
with ``RenderError`` (the files written so far are whole: each is renamed into place).
Output: ``frames()``, the encoded frames as they finish.
"""

from __future__ import annotations

import contextlib
from collections.abc import Generator, Iterator, Sequence
from pathlib import Path
from typing import Any

from moviola import engine
from moviola.assets import Assets
from moviola.errors import MissingExtra, RenderError
from moviola.output import files
from moviola.output.writer import EncodedFrame, encode_frame
from moviola.program import ops
from moviola.settings import RenderSettings

MAX_ATTEMPTS = 3  # tries of one frame that raises, in all (Dask's retries= is one fewer)
TASKS_PER_WORKER = 4  # in flight per worker thread: enough to hide the round trips
CONNECT_TIMEOUT_S = 10
WORKERS_TIMEOUT_S = 60  # a render waits this long for a first worker


def render_task(work: tuple[ops.Program, Assets], settings: RenderSettings, index: int,
                key: str | None, shared_dir: str | None) -> EncodedFrame:
    """On a worker: frame ``index`` of the program (with the files it draws from), encoded;
    with ``shared_dir``, written there (each file atomically, the frame file last) and sent
    back without its bytes."""
    program, assets = work
    frame = engine.render_frame(program, index, settings, assets)
    encoded = encode_frame(program, frame, key, settings, assets)
    if shared_dir is None:
        return encoded
    root = Path(shared_dir)
    for rel, data in encoded.files:
        path = root / rel
        files.write_atomic(path if settings.allow_anywhere else files.confined(root, path),
                           data, root=None if settings.allow_anywhere else root)
    return EncodedFrame(index, tuple((rel, b"") for rel, _ in encoded.files),
                               encoded.displays, encoded.dropped, shared=True)


@contextlib.contextmanager
def connect(target: object) -> Iterator[Any]:
    """A ``distributed.Client`` for ``target`` (closed at the end unless the caller's)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise MissingExtra("--cluster", "cluster", "distributed") from exc
    if isinstance(target, Client):
        yield target
        return
    address = str(target)
    with contextlib.ExitStack() as stack:
        if address.startswith("local:"):
            workers = _local_workers(address)
            import logging

            try:
                # No dashboard; the scheduler's HTTP server (which it starts all the same)
                # on a free port, not 8787, where a second cluster would warn of the first.
                where: Any = stack.enter_context(LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True,
                    dashboard_address=None, scheduler_kwargs={"dashboard_address": ":0"},
                    silence_logs=logging.ERROR))
            except Exception as exc:  # Dask's, whatever its kind: "Nanny failed to start"
                raise RenderError(f"cannot start a local Dask cluster of {workers} workers: "
                                  f"its processes died as they started ({type(exc).__name__}: "
                                  f"{exc})") from None
        else:
            where = address
        try:
            client = stack.enter_context(Client(where, timeout=CONNECT_TIMEOUT_S))
        except (OSError, TimeoutError, ValueError) as exc:  # ValueError: no such address
            raise RenderError(f"cannot reach the Dask scheduler at {address}: "
                                     f"{exc}") from None
        yield client


def _local_workers(address: str) -> int:
    count = address.removeprefix("local:")
    if not count.isdigit() or int(count) < 1:
        raise RenderError(f"--cluster {address}: expected local:N with N at least 1 "
                                 "(worker processes)")
    return int(count)


def frames(program: ops.Program, settings: RenderSettings, assets: Assets,
           order: Sequence[int], frame_keys: Sequence[str] | None, target: object,
           shared_dir: Path | None = None) -> Generator[EncodedFrame, None, None]:
    """The frames ``order`` rendered on the cluster ``target``, as they finish."""
    with connect(target) as client:
        yield from _run(client, (program, assets), settings, list(order), frame_keys,
                        None if shared_dir is None else str(shared_dir))


def _run(client: Any, work: tuple[ops.Program, Assets], settings: RenderSettings,
         order: list[int],
         frame_keys: Sequence[str] | None, shared_dir: str | None
         ) -> Generator[EncodedFrame, None, None]:
    from distributed import as_completed
    from distributed.comm.core import CommClosedError

    address = client.scheduler.address if client.scheduler else "?"
    try:
        client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
    except TimeoutError:
        raise RenderError(f"no Dask worker joined the scheduler at {address} within "
                                 f"{WORKERS_TIMEOUT_S} s (start some: dask worker "
                                 f"{address})") from None
    try:
        threads = sum(client.nthreads().values()) or 1
        scattered = client.scatter(work, broadcast=True, hash=False)
    except (OSError, TimeoutError, CommClosedError) as exc:
        raise RenderError(_lost(address, str(exc) or type(exc).__name__)) from None
    waiting = iter(order)
    running: dict[Any, int] = {}
    # Results fetched as tasks finish, in the background: a result() per frame would be a
    # round trip to the worker each, one after another (measured: 80 ms a frame).
    finished = as_completed(with_results=True, raise_errors=False)

    def submit() -> None:
        index = next(waiting, None)
        if index is None:
            return
        future = client.submit(render_task, scattered, settings, index,
                               frame_keys[index] if frame_keys else None, shared_dir,
                               pure=False, retries=MAX_ATTEMPTS - 1)
        running[future] = index
        finished.add(future)

    try:
        for _ in range(TASKS_PER_WORKER * threads):
            submit()
        for future, outcome in finished:
            index = running.pop(future)
            frame = _result(outcome, index, address)
            submit()
            yield frame
    finally:
        if running:
            with contextlib.suppress(Exception):
                client.cancel(list(running))


def _result(outcome: object, index: int, address: str) -> EncodedFrame:
    """The frame a finished task made, or ``RenderError`` saying why it has none
    (``outcome``: the task's result, or ``sys.exc_info()`` of its error)."""
    from concurrent.futures import CancelledError

    from distributed import KilledWorker
    from distributed.comm.core import CommClosedError

    if isinstance(outcome, tuple) and len(outcome) == 3:  # an error: (type, value, traceback)
        outcome = outcome[1]
    try:
        if isinstance(outcome, BaseException):
            raise outcome
        assert isinstance(outcome, EncodedFrame), outcome
        return outcome
    except KilledWorker as exc:
        raise RenderError(f"frame {index} failed: the workers rendering it died "
                                 f"each time ({exc})") from None
    except CancelledError as exc:
        if "connection" in str(exc):
            raise RenderError(_lost(address, "the connection was lost")) from None
        # The scheduler drops ("forgets") a frame whose workers all died.
        raise RenderError(f"frame {index} failed: the workers rendering it died each time "
                          f"(the cluster cancelled it: {exc})") from None
    except (OSError, TimeoutError, CommClosedError) as exc:
        raise RenderError(_lost(address, str(exc) or type(exc).__name__)) from None
    except Exception as exc:  # the task's own error, after Dask's retries
        raise RenderError(f"frame {index} failed after {MAX_ATTEMPTS} attempts: "
                                 f"{type(exc).__name__}: {exc}") from None


def _lost(address: str, reason: str) -> str:
    return (f"lost the Dask scheduler at {address} ({reason}); every file written so far is "
            "complete: run the same command again to render the rest")


def quiet_logs() -> None:
    """For the command line: Dask's own log lines (a lost connection, a restarted worker)
    would repeat what Moviola's one error line says."""
    import logging

    import distributed  # noqa: F401  (its import sets the levels of its loggers)

    # tornado's: the results fetched in the background log the lost connection too.
    for name in ["distributed", "tornado", *logging.root.manager.loggerDict]:
        if name.split(".")[0] in ("distributed", "tornado"):
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
