"""What messages say and where their carets sit: a suggestion only for a close word, carets
under the token a message names, a knob's misspelling from both sides, a script that is not
UTF-8 shown with its bad bytes escaped."""

from __future__ import annotations

from pathlib import Path

import pytest

from moviola.compiler import CompileError, compile_file, compile_source, read_script
from moviola.compiler.commands import COMMANDS
from moviola.compiler.knobs import SUGGESTIONS
from moviola.diagnostics import closest


@pytest.mark.parametrize(("word", "candidates", "meant"), [
    ("sphre", COMMANDS, "sphere"), ("frmes", COMMANDS, "frames"), ("bxo", COMMANDS, "box"),
    ("boxx", COMMANDS, "box"), ("generate_rayfile", COMMANDS, "generate_rayfiles"),
    ("bounce_ot", SUGGESTIONS, "bounce_out"), ("Shiny", ["shiny"], "shiny"),
    ("tetra", COMMANDS, None), ("heart", COMMANDS, None), ("smoth", SUGGESTIONS, None),
    ("wobble", COMMANDS, None), ("x", ["y", "z"], "y")])
def test_a_suggestion_only_for_a_close_word(word: str, candidates: list[str],
                                            meant: str | None) -> None:
    assert closest(word, candidates) == meant


def test_tetra_gets_no_suggestion() -> None:
    with pytest.raises(CompileError) as err:
        compile_source("tetra 0 0 0 10\n", "s.mdl")
    (diag,) = err.value.diagnostics
    assert diag.message == "unknown command 'tetra'" and diag.hint is None


def test_the_caret_is_under_the_number_a_message_names() -> None:
    with pytest.raises(CompileError) as err:
        compile_source("frames 2.5\nbasename a\n", "s.mdl")
    assert "    1 | frames 2.5\n      |        ^~~" in str(err.value)


def test_a_misspelt_knob_is_named_from_both_sides() -> None:
    program = compile_source("frames 10 basename b\nvary spin 0 9 0 360\nrotate y 1 spinn\n")
    messages = {w.message: w.hint for w in program.warnings}
    assert messages["knob 'spinn' is never set or varied; its value is 0"] == \
        "did you mean 'spin'?"
    assert messages["knob 'spin' is varied but no move, scale or rotate uses it"] == \
        "line 3 uses 'spinn'; did you mean 'spin' there?"


def test_a_script_that_is_not_utf8_shows_its_line_escaped(tmp_path: Path) -> None:
    path = tmp_path / "latin1.mdl"
    path.write_bytes(b"box 0 20 0 10 10 10\n// caf\xe9 au lait\n")
    with pytest.raises(CompileError) as err:
        compile_file(path)
    assert (f"{path}:2:7: error: the file is not UTF-8 text (byte 0xe9 at offset 26)\n"
            "    2 | // caf\\xe9 au lait\n      |       ^~~~") in str(err.value)
    with pytest.raises(CompileError):
        read_script(path)


def test_a_byte_order_mark_counts_no_column_before_a_bad_byte(tmp_path: Path) -> None:
    path = tmp_path / "bom.mdl"
    path.write_bytes(b"\xef\xbb\xbfbox \xff\n")
    with pytest.raises(CompileError) as err:
        compile_file(path)
    (diag,) = err.value.diagnostics
    assert diag.span is not None and (diag.span.line, diag.span.col) == (1, 5)
