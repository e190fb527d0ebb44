"""Helpers of the reliability tests: run ``moviola`` as a user does, judge how it failed.

Input: command-line arguments. Knows: the environment a CLI subprocess needs. Output: finished
processes and assertions on them.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def cli_env() -> dict[str, str]:
    """The environment of a CLI subprocess: plain messages."""
    return dict(os.environ, NO_COLOR="1")


def moviola_command(*args: str | Path) -> list[str]:
    return [sys.executable, "-m", "moviola", *map(str, args)]


def run_cli(*args: str | Path, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    """``run_cli("render", script, "-o", out, ...)``: the finished ``python -m moviola``."""
    return subprocess.run(moviola_command(*args), capture_output=True, text=True,
                          env=cli_env(), timeout=timeout)


def assert_clean_failure(out: subprocess.CompletedProcess[str], code: int) -> None:
    """Exit ``code``, an ``error:`` line, and no Python traceback."""
    assert out.returncode == code, (out.returncode, out.stderr)
    assert "Traceback" not in out.stderr, out.stderr
    assert "error:" in out.stderr, out.stderr
