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


def test_animation_memory_is_checked_before_rendering(tmp_path: Path) -> None:
    script = tmp_path / "big.mdl"
    script.write_text("screen 4000 4000 frames 200 basename big vary k 0 199 0 1 move 0 0 0 k")
    # APNG goes through Pillow, which holds every frame (GIF, MP4 and frames hold a few).
    out = run_cli("render", script, "-o", tmp_path, "--format", "apng")
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert "GiB" in out.stderr and "--max-animation-gib" in out.stderr
    assert not (tmp_path / "anim").exists()
