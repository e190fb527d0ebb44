"""The CLI names what is wrong with a script path."""

from __future__ import annotations

from pathlib import Path

from moviola import cli
from reliability.subprocesses import assert_clean_failure, run_cli


def test_a_folder_given_as_the_script_is_called_a_folder(tmp_path: Path) -> None:
    for command in ("render", "check"):
        out = run_cli(command, tmp_path)
        assert_clean_failure(out, cli.EXIT_NOINPUT)
        assert "is a folder" in out.stderr, out.stderr
