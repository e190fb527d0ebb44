"""The ``moviola`` command as a process: the entry of the console script and of
``python -m moviola``.

Input: the process's command line and environment.
Knows: what only a whole process may decide, and library code leaves alone: OpenBLAS's
threads (NumPy's BLAS starts one per core at import, for matrix products too small to share,
in frames that already run on every core: one is asked for, before NumPy loads, unless the
environment says otherwise); a Ctrl-C at any moment — while
the command's modules load, or once it is done — is one line and exit code 130, never a
traceback (for ``serve`` and ``watch``, SIGINT is heeded from the start even where a script's
``&`` had it ignored, and said as "stopped serving" or "stopped watching"); the garbage
collector at exit (the objects a render made are frozen out of it, so the interpreter's exit
does not collect them once more before freeing them). Both are speed devices of
``benchmarks/README.md`` ("one OpenBLAS thread", "gc frozen at exit").
Output: the exit status; ``moviola.cli`` decides every code.
"""

from __future__ import annotations

import gc
import os
import sys

_STOPPED = {"serve": "stopped serving", "watch": "stopped watching"}  # signals.STOPPED's copy


def run() -> None:
    """Run the command and exit with its code (never returns). Nothing is imported before
    the ``try`` but what the interpreter has loaded already (not even ``typing``)."""
    import signal  # loaded with the interpreter

    stopped = None  # what serve and watch say when they stop
    for arg in sys.argv[1:]:  # the command's name (a loop: no Python call before the handler)
        if not arg.startswith("-"):
            stopped = _STOPPED.get(arg)
            break
    interrupts = _Interrupts()
    try:
        # ``kill -INT`` stops a server or a watch a script started with ``&`` (which ignores
        # SIGINT) from the first moment, not once its modules have loaded
        if stopped or signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, interrupts.sigint)
        sys.unraisablehook = interrupts.unraisable
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
        from moviola import cli

        code = cli.main()
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # from now on Ctrl-C just ends the process
        if interrupts.came and code not in (130, 143):  # dropped on the way (_Interrupts)
            raise KeyboardInterrupt
    except KeyboardInterrupt:  # while the command's modules load, or between its handlers
        code = _interrupted(stopped)
    except Exception:
        # A Ctrl-C that struck while a class was made, as the command's modules loaded:
        # Python 3.11 raises a RuntimeError from it (cli._interrupt_inside says more).
        if not interrupts.came:
            raise
        code = _interrupted(stopped)
    gc.freeze()
    raise SystemExit(code)


def _interrupted(stopped: str | None) -> int:
    """The one line of a Ctrl-C, and its exit code: cli.EXIT_INTERRUPTED (cli may not be
    loaded yet)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)
    print(stopped or "error: interrupted", file=sys.stderr)
    return 130


class _Interrupts:
    """The command's SIGINT handler and ``sys.unraisablehook``. A Ctrl-C raises
    KeyboardInterrupt where the command is, and ``came`` remembers it: code that catches
    every exception can drop it (Cython's memoryview code registers its types with
    ``collections.abc`` under a bare ``except`` as a kernel loads), and the command then
    still exits 130. One that struck in code whose exceptions are ignored (a weak reference's
    callback, a finalizer) would print a traceback: its signal is sent again instead, to stop
    the command where it can. (A SIGTERM dropped so is remembered by ``cli``'s own handler,
    ``signals.Sigterm``, the same way.)"""

    came = False

    def sigint(self, _signum: int, _frame: object) -> None:
        self.came = True
        raise KeyboardInterrupt

    def unraisable(self, unraisable: sys.UnraisableHookArgs) -> None:
        if unraisable.exc_type is None or not issubclass(unraisable.exc_type,
                                                         KeyboardInterrupt):
            sys.__unraisablehook__(unraisable)
            return
        _send_again(unraisable.exc_type)


def _send_again(kind: type[BaseException]) -> None:
    """The signal behind ``kind`` (SIGINT, or SIGTERM for ``Terminated``), sent again."""
    import signal
    import threading

    from moviola.signals import Terminated

    sent = signal.SIGTERM if issubclass(kind, Terminated) else signal.SIGINT
    # A moment later, from another thread: a signal raised here would be handled, and lost,
    # in this hook itself; then it comes where the command is, at its next line of Python.
    later = threading.Timer(0.01, os.kill, (os.getpid(), sent))
    later.daemon = True
    later.start()
