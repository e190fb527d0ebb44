"""``moviola watch``: re-render a script every time it is saved.

Input: the script's path, a function that renders it once (printing its diagnostics or the
paths it wrote, and returning an exit code), and a console for one-line notes.
Knows: how to wait for file changes (watchfiles), and the ways a save can look on disk — written
in place (modified), or written to a temporary file and renamed over the script (the script is
deleted and added, or just added), as many editors do. So it watches the script's folder, not
the file (a watch on the file itself is lost when the file is replaced), and looks only at
events for the script's path. A bad save, a vanished file or even a crash inside the render
must never end the watch: the user fixes the script and saves again.
Output: a render (or its diagnostics) after every save; when the user stops it (Ctrl-C,
SIGTERM), "stopped watching" and the interrupt goes on to the CLI, which exits with its code.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from moviola.console import Console
from moviola.signals import STOPPED


def _render_safely(render_once: Callable[[], int], console: Console) -> int | None:
    """One render; an unexpected exception is reported, not raised (the watch goes on)."""
    try:
        return render_once()
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # a bug in Moviola must not end the user's editing session
        console.error(f"internal error: {type(exc).__name__}: {exc} (still watching)")
        return None


def _saved(batch: Iterable[tuple[object, str]], target: Path) -> bool:
    """True when the script exists after this batch of events (written, replaced or added)."""
    return any(Path(path) == target for _change, path in batch) and target.is_file()


def watch(script: Path, render_once: Callable[[], int], console: Console,
          stop_after: int | None = None) -> int:
    """Render now, then after every save of ``script``; ``stop_after`` bounds it for tests.

    Returns the first render's exit code when the script's folder does not exist (there is
    nothing to watch), 0 after ``stop_after`` saves; Ctrl-C (KeyboardInterrupt) is passed on
    once "stopped watching" is said, for the CLI's exit code of an interrupt.
    """
    from watchfiles import watch as changes

    target = script.resolve()
    try:
        first = _render_safely(render_once, console)
        if not target.parent.is_dir():
            return first if first is not None else 1
        console.info(f"watching {script} (Ctrl-C to stop)")
        renders = 0
        for batch in changes(target.parent, debounce=200, step=50, recursive=False,
                             raise_interrupt=True,
                             watch_filter=lambda _change, path: Path(path) == target):
            if not _saved(batch, target):
                console.info(f"{script} is gone; waiting for it to be saved again")
                continue
            _render_safely(render_once, console)
            console.info(f"watching {script} (Ctrl-C to stop)")
            renders += 1
            if stop_after is not None and renders >= stop_after:
                break
    except KeyboardInterrupt:  # the normal way to stop watching: said once, then passed on
        console.info(STOPPED["watch"])
        raise
    return 0
