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

_STOPPED = {"serve": "stopped serving", "watch": "stopped watching"}


def run() -> None:
    """Run the command and exit with its code (never returns). Nothing is imported before
    the ``try`` but what the interpreter has loaded already (not even ``typing``)."""
    import signal  # loaded with the interpreter

    stopped = None  # what serve and watch say when they stop
    for arg in sys.argv[1:]:  # the command's name (a loop: no Python call before the handler)
        if not arg.startswith("-"):
            stopped = _STOPPED.get(arg)
            break
    try:
        if stopped:  # ``kill -INT`` stops a server or a watch a script started with ``&``
            # (which ignores SIGINT) from the first moment, not once its modules have loaded
            signal.signal(signal.SIGINT, signal.default_int_handler)
        sys.unraisablehook = _interrupt_again
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
        from moviola import cli

        code = cli.main()
    except KeyboardInterrupt:  # while the command's modules load, or between its handlers
        print(stopped or "error: interrupted", file=sys.stderr)
        code = 130  # cli.EXIT_INTERRUPTED (cli may not be loaded yet)
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # from now on Ctrl-C just ends the process
    gc.freeze()
    raise SystemExit(code)


def _interrupt_again(unraisable: sys.UnraisableHookArgs) -> None:
    """``sys.unraisablehook``: a Ctrl-C (or SIGTERM) that struck in code whose exceptions
    are ignored (a weak reference's callback, a finalizer) would be lost and print a
    traceback; its signal is sent again instead, to stop the command where it can."""
    if unraisable.exc_type is None or not issubclass(unraisable.exc_type, KeyboardInterrupt):
        sys.__unraisablehook__(unraisable)
        return
    import signal
    import threading

    from moviola.signals import Terminated

    sent = signal.SIGTERM if issubclass(unraisable.exc_type, Terminated) else signal.SIGINT
    # A moment later, from another thread: a signal raised here would be handled, and lost,
    # in this hook itself; then it comes where the command is, at its next line of Python.
    later = threading.Timer(0.01, os.kill, (os.getpid(), sent))
    later.daemon = True
    later.start()
