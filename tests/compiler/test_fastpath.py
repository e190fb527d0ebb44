"""The parser's fast path (``compiler.fastpath``) gives what the Lark path gives: the same
nodes (spans included), the same program and the same diagnostics; and it is taken for plain
scripts, so the property below compares something."""

from __future__ import annotations

import contextlib
import dataclasses
import gc
import pickle
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola import compiler
from moviola.compiler import CompileError, compile_source, fastpath, parser
from moviola.compiler.commands import BY_NAME, COMMANDS, args_of

CORPUS = sorted((Path(__file__).parent / "course_corpus").glob("*.mdl"))
# Arguments: plain ones the fast path takes, and the ones Lark lexes otherwise.
ARGS = ["0", "1", "-2.5", ".5", "4.", "+3", "1e-3", "250", "1e999", "x", "y", "Z", "k",
        "shiny", "s.x", ".a", "_b", "flat", "Phong", "box", "BOX", "quit", "end", "linear",
        "ease_in", "a/b.png", "out.ppm", "#c", "//c", ":", "1-2", "3x", "é", "ease_in out",
        "1e", "1.2.3", "+-1", "-.e1", "e5", "E", "1e+", "5."]
SEPARATORS = [" ", "  ", "\n", "\t", " // note\n", " # note\n", "\r\n", "\n\n", "",
              "/* block */"]


PLAIN = {"NUMBER": ["0", "1", "-2.5", ".5", "4.", "+3", "1e-3", "250"],
         "NAME": ["k", "shiny", "s.x", ".a", "_b", "cs"], "AXIS": ["x", "y", "Z"],
         "MODE": ["flat", "Phong", "GOURAUD", "wireframe"], "FILENAME": ["a/b.png", "out"],
         "EASING": ["ease_in"], "ANY": ["1", "k"]}


@st.composite
def scripts(draw: st.DrawFn) -> str:
    """Commands of the table with their arguments, mostly well-formed, sometimes odd (an
    argument left out or added, an odd token, an odd separator)."""
    pieces = []
    for _ in range(draw(st.integers(0, 12))):
        entry = BY_NAME[draw(st.sampled_from(COMMANDS))]
        pieces.append(draw(st.sampled_from([entry.name, entry.name.upper()])))
        for arg in args_of(entry.syntax):
            if arg.optional and draw(st.booleans()):
                continue
            for _ in range(arg.count):
                odd = draw(st.integers(0, 30)) == 0
                pieces.append(draw(st.sampled_from(SEPARATORS[:8])))
                pieces.append(draw(st.sampled_from(ARGS if odd else PLAIN[arg.kind])))
        if entry.name == "mesh":
            pieces.append(" :tri.obj")
        pieces.append(draw(st.sampled_from(SEPARATORS[:7] if draw(st.integers(0, 9))
                                           else SEPARATORS)))
    return "".join(pieces)


def lark_alone(text: str, filename: str = "<string>", *, skip_unknown: bool = False
               ) -> parser.Parsed:
    """What Lark alone makes of ``text``: the parser as it was before the fast path."""
    return parser._lark_from(text, filename, [], 0, skip_unknown)


def outcome(text: str, lark_only: bool, monkeypatch: pytest.MonkeyPatch) -> object:
    """The program's ops and warnings, or the diagnostics of the CompileError."""
    with monkeypatch.context() as patch:
        if lark_only:
            patch.setattr(compiler, "parse_all", lark_alone)
        try:
            program = compile_source(text, "f.mdl")
        except CompileError as err:
            return ("error", err.diagnostics)
    return (program.ops, program.warnings, program.frames, program.basename,
            program.knobs.names, program.knobs.values.tolist(), program.lights)


def lark_nodes(text: str) -> tuple[object, ...]:
    return lark_alone(text, "f.mdl").script.commands


@settings(max_examples=400, deadline=None)
@given(scripts())
def test_the_fast_path_and_lark_agree(text: str) -> None:
    with pytest.MonkeyPatch.context() as monkeypatch:
        fast, lark_from = fastpath.parse(text, "f.mdl")
        if lark_from is None:
            assert tuple(fast) == lark_nodes(text)
        assert parser.parse_all(text, "f.mdl") == lark_alone(text, "f.mdl")
        assert outcome(text, False, monkeypatch) == outcome(text, True, monkeypatch)


@pytest.mark.parametrize("path", CORPUS, ids=lambda p: p.stem)
def test_course_scripts_agree(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    text = path.read_text()
    fast, lark_from = fastpath.parse(text, path.name)
    if lark_from is None:
        assert tuple(fast) == lark_alone(text, path.name).script.commands
    assert parser.parse_all(text, path.name) == lark_alone(text, path.name)


def test_plain_scripts_take_it_and_odd_ones_do_not() -> None:
    plain = ("constants shiny 0.2 0.5 0.8 0.2 0.5 0.8 0.2 0.5 0.8\npush move 1 2 3 k "
             "rotate Y 30 sphere shiny 0 0 0 5 cs // note\n# note\nbox 1 2 3 4 5 6 pop "
             "save out/a.png shading FLAT frames 3 basename spin vary k 0 2 0 1 vary k 0 2 0 1 "
             "Ease_In")
    nodes, lark_from = fastpath.parse(plain, "f.mdl")
    assert lark_from is None and [type(n).__name__ for n in nodes] == [
        "Constants", "Push", "Move", "Rotate", "Shape", "Shape", "Pop", "Save", "Shading",
        "Frames", "Basename", "Vary", "Vary"]
    for odd in ("sphere 0 0 0 5 1", "move 1-2 3", "vary k 0 2 0 1 sine in", "box flat 1 2 3 4 5 6",
                "sphere 0 0 0 1e999", "/* c */ push", "push quit", "mesh :a.obj", "texture 1",
                "rotate w 30", "sphere 0 0 0 5 cs1 cs2", "sphre 0 0 0 5"):
        assert fastpath.parse(odd, "f.mdl") == ([], 0), odd
        nodes, lark_from = fastpath.parse(f"push pop push {odd}", "f.mdl")
        # Lark takes over at the command before the first it cannot take (or at that one,
        # where the odd command begins with a command the fast path takes: `sphere 0 0 0 5`)
        assert (len(nodes), lark_from) in ((2, 9), (3, 14)), odd


def test_nodes_and_programs_are_slotted_and_pickle() -> None:
    program = compile_source("constants c 1 1 1 1 1 1 1 1 1\nsphere c 0 0 0 5\nsave a.png")
    assert all(not hasattr(op, "__dict__") for op in program.ops)
    again = pickle.loads(pickle.dumps(program))
    assert again.ops == program.ops and dataclasses.fields(again) == dataclasses.fields(program)


def test_after_the_lines_lark_parses_the_fast_path_goes_on(monkeypatch: pytest.MonkeyPatch
                                                           ) -> None:
    def not_to_the_end(*args: object) -> None:
        raise AssertionError("Lark parsed to the end")

    text = ("box 0 0 0 1 1 1\npush /* odd */ pop\nframes 9 vary k 0 8 0 1 ease_in\nmesh :a.obj\n"
            "sphere 0 0 0 5 // the fast path again\n")
    alone = lark_alone(text, "f.mdl")
    monkeypatch.setattr(parser, "_lark_from", not_to_the_end)
    parsed = parser.parse_all(text, "f.mdl")
    assert [type(c).__name__ for c in parsed.script.commands] == [
        "Shape", "Push", "Pop", "Frames", "Vary", "Mesh", "Shape"]
    assert parsed == alone
    assert parsed.script.commands[-1].span == parser.Span("f.mdl", 5, 1, 5, 7)


@pytest.mark.parametrize("text", ["save /*x\npush\n*/ pop",
                                  "sphere 0 0 0 5 /* a\nbox 1 2 3 4 5 6\n*/ pop",
                                  "push /*\nmove 1 2 3\n*/\npop",
                                  "/* a robot\n  by me */\npush\n/* x */ pop /*/ y */ box 1 2 3 4 5"
                                  " 6"])
def test_a_block_comment_over_lines_the_fast_path_would_resume_at(text: str) -> None:
    """Found by review: the fast path resumed at a line inside a block comment that began in
    the stretch Lark read, so Lark read ``save /*x`` alone and the file name was ``/*x``."""
    assert parser.parse_all(text, "f.mdl") == lark_alone(text, "f.mdl")


def test_a_closed_block_comment_leaves_the_rest_to_the_fast_path() -> None:
    text = "/* a robot,\n   by me */\n" + "sphere 0 0 0 5\n" * 200
    reader = fastpath.Reader(text, "f.mdl")
    commands, _, stopped = reader.read(0)
    assert not commands and stopped == 0
    assert reader.resume(0) == text.index("sphere")
    assert not parser._open_comment(text, 0, text.index("sphere"))
    assert parser._open_comment("save /*x\npush", 0, 9)


@pytest.mark.parametrize("legacy", [False, True])
def test_compiling_leaves_no_cyclic_garbage(legacy: bool) -> None:
    """Found measuring 1M lines: the analyzer kept a dict of its own bound methods, a cycle
    that held the whole syntax tree until the cyclic collector walked millions of objects
    (a tenth of the compile). Every object of a compile is freed by its reference count."""
    text = "constants c 1 1 1 1 1 1 1 1 1\npush move 1 2 3 k sphere c 0 0 0 5 pop\n" * 20
    if legacy:
        text = "ident\n" + text
    gc.collect()
    gc.disable()
    try:
        with contextlib.suppress(CompileError):
            compile_source(text + "vary k 0 1 0 1 frames 2 basename b")
        assert gc.collect() == 0
    finally:
        gc.enable()


@pytest.mark.parametrize("text", ["ſphere 0 0 0 1", "conſtants c 1 1", "move 1 2 3 ſphere",
                                  "quıt", "ſhading flat", "shading ſlat", "\u212aelvin",
                                  "frames 2 basename b vary k 0 1 0 1 eaſe_in"])
def test_letters_that_fold_to_ascii_are_no_keywords(text: str) -> None:
    """Found by review: Python's case-insensitive regexes take ``ſ`` for ``s``, ``ı`` for
    ``i``, the Kelvin sign for ``k``; so ``ſphere`` was a sphere and ``conſtants`` a
    traceback (KeyError). The course's lexer is ASCII: they are unknown words, with the word
    as written in the message; both paths agree."""
    with pytest.raises(CompileError) as err:
        compile_source(text, "f.mdl")
    assert all(d.span is not None for d in err.value.diagnostics if d.is_error)
    assert parser.parse_all(text, "f.mdl") == lark_alone(text, "f.mdl")
    if text.startswith("con"):
        assert "unknown command 'conſtants'" in str(err.value)
