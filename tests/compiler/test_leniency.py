"""Parse-level leniency (MDL.md "Leniency", "Lexical structure"): what scripts of the course
write that is not quite MDL still compiles, to the program the plain script means."""

from __future__ import annotations

import pytest

from moviola.compiler import CompileError, compile_source, nodes
from moviola.compiler.parser import parse_all
from moviola.diagnostics import Diagnostic, Span, render
from moviola.source_map import start_of


def parse(text: str) -> nodes.Script:
    """The script of ``text``, which has no syntax error."""
    parsed = parse_all(text)
    assert not any(d.is_error for d in parsed.diagnostics), parsed.diagnostics
    return parsed.script


PLAIN = "push\nmove 250 250 0\nsphere 0 0 0 100\npop\nsave out.png\n"


def diagnostics(text: str, **kw: bool) -> list[Diagnostic]:
    try:
        return list(compile_source(text, "s.mdl", **kw).warnings)
    except CompileError as err:
        return err.diagnostics


@pytest.mark.parametrize("text", [
    PLAIN.replace("\n", "\r\n"),                     # Windows line ends
    PLAIN.replace(" ", "\t"),                        # tabs
    PLAIN.replace("\n", "   \n"),                    # trailing spaces
    PLAIN.rstrip("\n"),                              # no final newline
    "\ufeff" + PLAIN,                                # a UTF-8 byte-order mark
    "/* a header\n   over lines */\n" + PLAIN.replace("move", "move /* x */"),
    PLAIN + "end\n// bye\n",                         # a final end, comments after it
    PLAIN + "QUIT",
], ids=["crlf", "tabs", "trailing", "no-newline", "bom", "block-comments", "end", "quit"])
def test_the_same_program_as_the_plain_script(text: str) -> None:
    program = compile_source(text)
    assert program.ops == compile_source(PLAIN).ops
    assert program.warnings == ()


def test_a_crlf_script_shows_its_line_without_the_carriage_return() -> None:
    with pytest.raises(CompileError) as err:
        compile_source("push\r\nsphere 1 2 3 4 5\r\n", "s.mdl")
    (diag,) = err.value.diagnostics
    assert diag.span is not None and (diag.span.line, diag.span.col) == (2, 16)
    assert "\r" not in render(diag, err.value.sources)


def test_a_byte_order_mark_is_no_column() -> None:
    (diag,) = diagnostics("\ufeffsphre 1 2 3 4\n")
    assert diag.span is not None and (diag.span.line, diag.span.col) == (1, 1)
    with pytest.raises(CompileError) as err:
        compile_source("\ufeffsphre 1 2 3 4\n", "s.mdl")
    assert "    1 | sphre 1 2 3 4\n      | ^~~~~" in str(err.value)


def test_only_the_first_byte_order_mark_is_removed() -> None:
    """A second one is text (junk on line 1): what follows keeps its line and columns."""
    with pytest.raises(CompileError) as err:
        compile_source("\ufeff\ufeffpush\nsphre 1 2 3 4\n", "s.mdl")
    junk, unknown = err.value.diagnostics
    assert junk.span is not None and (junk.span.line, junk.span.col) == (1, 1)
    assert unknown.span == Span("s.mdl", 2, 1, 2, 6)
    assert "    2 | sphre 1 2 3 4\n      | ^~~~~" in str(err.value)


def test_everything_after_end_is_ignored_with_one_warning() -> None:
    (warning,) = diagnostics(PLAIN + "end\nsphre 1 2\n/* never closed\nbox 1\n")
    assert not warning.is_error and "everything after 'end' is ignored" in warning.message
    assert warning.span is not None and (warning.span.line, warning.span.col) == (7, 1)


def test_end_is_still_a_name_where_a_name_is_expected() -> None:
    script = parse("frames 10 save_knobs start save_knobs end tween 0 9 start end")
    tween = script.commands[-1]
    assert isinstance(tween, nodes.Tween) and tween.end_list.text == "end"


def test_an_unterminated_block_comment_is_an_error_at_its_start() -> None:
    (diag,) = diagnostics("push\n  /* no end\npop\n")
    assert diag.is_error and "unterminated comment" in diag.message
    assert diag.span is not None and (diag.span.line, diag.span.col) == (2, 3)


@pytest.mark.parametrize("form", ["mesh teapot.obj", "mesh :teapot.obj", "mesh : teapot.obj",
                                  "mesh teapot", "mesh c :teapot cs", "mesh teapot.obj cs"])
def test_mesh_with_or_without_the_colon(form: str) -> None:
    (mesh,) = parse(form).commands
    assert isinstance(mesh, nodes.Mesh) and mesh.path.startswith("teapot")
    assert start_of(mesh.path_span) == form.index("teapot")
    assert (mesh.material and mesh.material.text) == ("c" if " c " in form else None)
    assert (mesh.coords and mesh.coords.text) == ("cs" if form.endswith("cs") else None)


def test_mesh_then_a_command_is_a_mesh_without_a_file() -> None:
    (diag,) = diagnostics("mesh\nsphere 0 0 0 10\n")
    assert diag.is_error and "mesh expects a file name" in diag.message


def test_the_easing_is_any_name_as_text() -> None:
    vary = parse("frames 10 vary k 0 9 0 1 Sine_In_Out").commands[1]
    assert isinstance(vary, nodes.Vary) and vary.easing == "sine_in_out"
    assert vary.easing_span is not None and start_of(vary.easing_span) == 25


def test_skip_unknown_skips_a_command_with_its_arguments() -> None:
    text = "push\nheart 1 2 3 red\nsphere 0 0 0 10\npop\n"
    (error,) = diagnostics(text)
    assert error.is_error and error.message == "unknown command 'heart'"
    program = compile_source(text, skip_unknown=True)
    assert program.ops == compile_source("push\nsphere 0 0 0 10\npop\n").ops
    (warning,) = program.warnings
    assert "unknown command 'heart' skipped" in warning.message
    assert warning.span is not None and (warning.span.line, warning.span.col) == (2, 1)


def test_skip_unknown_warns_once_per_unknown_command() -> None:
    text = "sphre 1 2 3 4\nmycmd 1 2\n 3\nsphere 250 250 0 50\n"
    program = compile_source(text, skip_unknown=True)
    assert [(w.span and w.span.line, w.message) for w in program.warnings] == [
        (1, "unknown command 'sphre' skipped with its arguments"),
        (2, "unknown command 'mycmd' skipped with its arguments")]
    assert program.ops == compile_source("sphere 250 250 0 50\n").ops


def test_skip_unknown_leaves_other_syntax_errors_errors() -> None:
    found = diagnostics("heart 1 2\nsphere 1 2 @ 3\n", skip_unknown=True)
    assert [(d.is_error, d.span and d.span.line) for d in found] == [(False, 1), (True, 2)]


def test_the_caret_is_under_the_extra_number() -> None:
    with pytest.raises(CompileError) as err:
        compile_source("box 1 2 3 4 5 6 7\n", "s.mdl")
    assert "    1 | box 1 2 3 4 5 6 7\n      |                 ^" in str(err.value)


@pytest.mark.parametrize(("text", "plain", "dropped"), [
    ("frames 100 basename a\nvary k 0 99 0 1 5\nmove 1 1 1 k", "frames 100 basename a\n"
     "vary k 0 99 0 1\nmove 1 1 1 k", "vary expects 4 numbers (f0 f1 v0 v1), got 5"),
    ("sphere 0 0 0 50 0.04", "sphere 0 0 0 50", "sphere expects 4 numbers (x y z r), got 5"),
    ("torus 0 0 0 10 40 0.05", "torus 0 0 0 10 40", "torus expects 5 numbers"),
    ("set k 1 150 201\nmove 1 1 1 k", "set k 1\nmove 1 1 1 k", "set expects 1 number"),
    ("push 0 60\npop", "push\npop", "push takes no numbers, got 2"),
    ("sphere 0 0 0 50 0.04 cs", "sphere 0 0 0 50 cs", "sphere expects 4 numbers"),
    ("light 255 255 255 1 1 1 0 0 0", "light 255 255 255 1 1 1", "light expects 6 numbers"),
    ("frames 9 basename a\nvary k 0 8 0 1 linear 5\nmove 1 1 1 k",
     "frames 9 basename a\nvary k 0 8 0 1 linear\nmove 1 1 1 k", "vary expects 4 numbers"),
])
def test_numbers_beyond_the_longest_form_are_dropped_with_skip_unknown(
        text: str, plain: str, dropped: str) -> None:
    (error,) = [d for d in diagnostics(text) if d.is_error]
    assert error.message.startswith(dropped)
    program = compile_source(text, "s.mdl", skip_unknown=True)
    assert program.ops == compile_source(plain, skip_unknown=True).ops
    (warning,) = [w for w in program.warnings if "dropped" in w.message]
    assert warning.message.startswith(dropped) and "dropped" in warning.message
    assert warning.span == error.span  # under the first number too many


def test_a_command_short_of_numbers_is_skipped_with_skip_unknown() -> None:
    text = "camera 0 0 0\nsphere 250 250 0 50\n"
    (error,) = diagnostics(text)
    assert error.is_error and error.message.startswith("camera expects 6 numbers")
    program = compile_source(text, skip_unknown=True)
    assert program.camera is None and program.ops == compile_source("sphere 250 250 0 50").ops
    (warning,) = program.warnings
    assert warning.message == ("camera expects 6 numbers (ex ey ez ax ay az), got 3; the camera "
                               "is skipped")
    assert warning.span is not None and (warning.span.line, warning.span.col) == (1, 1)


@pytest.mark.parametrize("skip_unknown", [False, True])
def test_an_easing_before_the_numbers_is_read_as_the_last_argument(skip_unknown: bool) -> None:
    program = compile_source("frames 40 basename a\nvary k linear 0 39 0 1\nmove 1 1 1 k",
                             skip_unknown=skip_unknown)
    same = compile_source("frames 40 basename a\nvary k 0 39 0 1 linear\nmove 1 1 1 k")
    assert program.knobs.values.tolist() == same.knobs.values.tolist()
    (warning,) = program.warnings
    assert warning.message == ("the easing 'linear' comes before vary's numbers; it is read as "
                               "the last argument")
    assert warning.span is not None and (warning.span.line, warning.span.col) == (2, 8)


def test_an_unknown_word_before_vary_s_numbers_is_still_an_error() -> None:
    (error,) = diagnostics("frames 40 basename a\nvary k wobble 0 39 0 1\nmove 1 1 1 k")
    assert error.is_error and error.message == "unexpected name 'wobble' in vary"
