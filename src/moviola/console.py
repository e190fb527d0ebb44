"""Where the command's messages go: stderr, coloured only on a terminal.

Input: messages, diagnostics with their sources, and the command line's ``--no-color`` and
``--quiet``.
Knows: when colour is on (a terminal, no ``--no-color``, no ``NO_COLOR``); that what a message
echoes of the user's input is cut: a path longer than ``ECHO_LIMIT`` shortened at its start,
control characters escaped (``diagnostics.bounded``).
Output: lines on stderr (``Console``), and ``echoed`` for a path as messages show it.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from moviola.diagnostics import ECHO_LIMIT, Diagnostic, bounded, render_all

_LONG = re.compile(rf"[^\s'…]{{{ECHO_LIMIT + 1},}}")  # a long path in a message


def echoed(path: Path | str) -> str:
    """A path as messages echo it: at most ``ECHO_LIMIT`` characters, a longer one cut at
    its start (``…`` and its end: the file name is what tells it apart)."""
    text = str(path)
    return text if len(text) <= ECHO_LIMIT else "…" + text[-(ECHO_LIMIT - 1):]


def _cut(message: str) -> str:
    """A message as shown: each path in it longer than ``ECHO_LIMIT`` ``echoed``, then
    ``bounded`` (control characters escaped, a long quoted name cut)."""
    return bounded(_LONG.sub(_echo_word, message))


def _echo_word(found: re.Match[str]) -> str:
    word = found.group()
    path = word.rstrip(":;,")  # the punctuation after a path stays
    return echoed(path) + word[len(path):]


class Console:
    """Where messages go: stderr, coloured only on a terminal (and never with --no-color);
    what they echo of the user's input is cut (``_cut``)."""

    def __init__(self, color: bool, quiet: bool) -> None:
        self.color = color
        self.quiet = quiet

    def info(self, message: str) -> None:
        if not self.quiet:
            print(_cut(message), file=sys.stderr)

    def error(self, message: str) -> None:
        prefix = "\x1b[1;31merror:\x1b[0m" if self.color else "error:"
        print(f"{prefix} {_cut(message)}", file=sys.stderr)

    def diagnostics(self, diags: Sequence[Diagnostic], sources: dict[str, str]) -> None:
        """The diagnostics, each file named as ``echoed`` names it."""
        if not diags:
            return
        names = {d.span.file for d in diags if d.span is not None}
        if any(len(name) > ECHO_LIMIT for name in names):
            short = {name: echoed(name) for name in names}
            diags = [replace(d, span=d.span._replace(file=short[d.span.file]))
                     if d.span is not None else d for d in diags]
            sources = {short.get(name, name): text for name, text in sources.items()}
        print(render_all(diags, sources, color=self.color), file=sys.stderr)


def console_for(args: argparse.Namespace) -> Console:
    """The console the parsed command line asks for."""
    color = (not getattr(args, "no_color", False) and sys.stderr.isatty()
             and "NO_COLOR" not in os.environ)
    return Console(color=color, quiet=getattr(args, "quiet", False))
