"""What Moviola says about hostile input is short and safe to print: a long name is cut, a
control byte is escaped, a junk mesh is named as the wrong format, a folder is no file name,
SIGTERM stops like Ctrl-C with its own line and code, and ``watch`` exits as ``render``."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import pytest

from moviola.compiler import CompileError, compile_source
from moviola.diagnostics import bounded
from reliability.subprocesses import assert_clean_failure, cli_env, moviola_command, run_cli

SCRIPTS = Path(__file__).parent / "scripts"


def test_a_long_name_is_cut_with_an_ellipsis_and_nothing_is_written(tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("sphere 250 250 0 50\nsave " + "a" * 1_000_000 + ".png\n")
    out = run_cli("render", script, "-o", tmp_path / "out")
    assert_clean_failure(out, 65)
    assert "s.mdl:2:1: error: save 'aaaa" in out.stderr and "…'" in out.stderr
    assert len(out.stderr) < 1000 and not (tmp_path / "out").exists()


def test_every_message_is_bounded() -> None:
    assert bounded("mesh file '" + "m" * 500 + "' not found") == (
        "mesh file '" + "m" * 80 + "…' not found")
    assert bounded("x" * 10_000) == "x" * 240 + "…"
    assert bounded("tab\tand\nnewline stay; NUL \x00 ESC \x1b DEL \x7f go") == (
        "tab\tand\nnewline stay; NUL \\x00 ESC \\x1b DEL \\x7f go")


def test_control_bytes_are_escaped_in_the_message_and_the_source_line(tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_bytes(b"sphere 0 0 0 5 \x00 \x1b[31m\n")
    out = run_cli("render", script, "-o", tmp_path)
    assert_clean_failure(out, 65)
    assert "\x00" not in out.stderr and "\x1b" not in out.stderr
    assert "s.mdl:1:16: error: unexpected '\\x00'" in out.stderr
    line, caret = out.stderr.splitlines()[1:3]
    assert line.endswith("| sphere 0 0 0 5 \\x00 \\x1b[31m")
    assert caret.index("^") == line.index("\\x00") and caret.endswith("^~~~")


@pytest.mark.parametrize("suffix", [".obj", ".off", ".stl"])
def test_a_junk_mesh_is_named_as_the_wrong_format(tmp_path: Path, suffix: str) -> None:
    (tmp_path / f"junk{suffix}").write_bytes(bytes(range(256)) * 8)
    script = tmp_path / "s.mdl"
    script.write_text(f"mesh :junk{suffix}\n")
    out = run_cli("render", script, "-o", tmp_path / "out")
    assert_clean_failure(out, 65)
    assert f"junk{suffix}: not an " in out.stderr and "file (binary data at byte 0)" in out.stderr
    assert "charset_normalizer" not in out.stderr


@pytest.mark.parametrize("command", ["save .", "save ./", "save sub/.", "save ..x/.",
                                     "basename .", "basename anim/"])
def test_a_folder_is_no_output_name(command: str) -> None:
    with pytest.raises(CompileError, match="names a folder") as err:
        compile_source(f"frames 2 basename b\nsphere 1 1 0 1\n{command}\n")
    (diag,) = [d for d in err.value.diagnostics if d.is_error]
    assert diag.span is not None and (diag.span.line, diag.span.col) == (3, 1)


def _stop_when(proc: subprocess.Popen[str], ready: bool, sig: int) -> tuple[int, str]:
    proc.send_signal(sig) if ready else proc.kill()
    _, stderr = proc.communicate(timeout=60)
    return proc.returncode, stderr


def _wait_for(condition: object, proc: subprocess.Popen[str], seconds: float = 60) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and proc.poll() is None:
        if condition():  # type: ignore[operator]
            return True
        time.sleep(0.01)
    return False


def test_sigterm_stops_a_render_like_ctrl_c_with_its_own_line_and_code(tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = subprocess.Popen(moviola_command("render", SCRIPTS / "lit_spin.mdl", "-o", out,
                                            "--workers", "2", "--steps", "200", "--quiet"),
                            stderr=subprocess.PIPE, text=True, env=cli_env())
    ready = _wait_for(lambda: len(list((out / "anim").glob("*.png"))) >= 1, proc)
    code, stderr = _stop_when(proc, ready, signal.SIGTERM)
    assert ready and code == 143, stderr
    assert stderr.strip() == "error: terminated"
    assert not list(out.rglob("*.part")) and not (out / "spin.gif").exists()


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_watch_exits_with_the_code_of_what_stopped_it(tmp_path: Path, sig: int,
                                                      code: int) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("screen 20 20\nsphere 10 10 0 5\nsave a.png\n")
    log = tmp_path / "stderr.txt"
    with log.open("w") as stderr:
        proc = subprocess.Popen(moviola_command("watch", script, "-o", tmp_path),
                                stderr=stderr, text=True, env=cli_env())
        ready = _wait_for(lambda: "watching" in log.read_text(), proc)
        time.sleep(0.3)  # the watcher starts listening just after it says so
        got, _ = _stop_when(proc, ready, sig)
    assert ready and got == code, log.read_text()
    assert log.read_text().strip().endswith("stopped watching")
    assert "Traceback" not in log.read_text()
