"""``moviola watch``: re-render a script every time it is saved.

Input: the script's path and a function that renders it once (returning an exit code).
Knows: how to wait for file changes (watchfiles), and that a bad save must never end the watch.
Output: a render (or its diagnostics) after every save; the exit code when the user stops it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Protocol


class _Console(Protocol):
    def info(self, message: str) -> None: ...


def watch(script: Path, render_once: Callable[[], int], console: _Console,
          stop_after: int | None = None) -> int:
    """Render now, then after every change to ``script``; ``stop_after`` bounds it for tests."""
    from watchfiles import watch as changes

    render_once()
    console.info(f"watching {script} (Ctrl-C to stop)")
    seen = 0
    target = script.resolve()
    for batch in changes(target.parent, debounce=200, step=50, rust_timeout=0,
                         watch_filter=lambda _change, path: Path(path) == target):
        if batch:
            render_once()
            seen += 1
            if stop_after is not None and seen >= stop_after:
                break
    return 0
