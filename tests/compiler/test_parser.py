"""The parser against its slow twin (``reference/twin.py``: the grammar in Lark, its trees made
into nodes): on every script the twin parses, the same nodes (spans included) and the same
diagnostics; and a script the parser reads without a word to say is one the twin parses."""

from __future__ import annotations

import contextlib
import dataclasses
import gc
import pickle
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compiler.reference import twin
from compiler.test_mdl_forms import FORMS
from moviola.compiler import CompileError, compile_source
from moviola.compiler.commands import BY_NAME, COMMANDS, args_of
from moviola.compiler.parser import parse_all

HERE = Path(__file__).parent
SCRIPTS = sorted((HERE / "course_corpus").glob("*.mdl")) + sorted((HERE / "corpus").glob("*.mdl"))
# Arguments: plain ones, and ones that lex otherwise (a keyword, a number where a name is).
ARGS = ["0", "1", "-2.5", ".5", "4.", "+3", "1e-3", "250", "1e999", "x", "y", "Z", "k",
        "shiny", "s.x", ".a", "_b", "flat", "Phong", "box", "BOX", "quit", "end", "linear",
        "ease_in", "a/b.png", "out.ppm", "#c", "//c", ":", "1-2", "3x", "é", "ease_in out",
        "1e", "1.2.3", "+-1", "-.e1", "e5", "E", "1e+", "5.", ".5e+3", "heart", "sine in",
        "a:b", "ſphere"]
SEPARATORS = [" ", "  ", "\n", "\t", " // note\n", " # note\n", "\r\n", "\n\n", "",
              "/* block */"]
PLAIN = {"NUMBER": ["0", "1", "-2.5", ".5", "4.", "+3", "1e-3", "250"],
         "NAME": ["k", "shiny", "s.x", ".a", "_b", "cs"], "AXIS": ["x", "y", "Z"],
         "MODE": ["flat", "Phong", "GOURAUD", "wireframe"], "FILENAME": ["a/b.png", "out"],
         "EASING": ["ease_in", "sine in", "Quad-Out"], "ANY": ["1", "k", "reflect", ".5"]}
MESH = [" :tri.obj", " c :t.obj", " t.obj", " t.obj cs", " : t.obj", " c:t"]


@st.composite
def scripts(draw: st.DrawFn) -> str:
    """Commands of the table with their arguments, mostly well-formed, sometimes odd (an
    argument left out or added, an odd token, an odd separator)."""
    pieces = []
    for _ in range(draw(st.integers(0, 12))):
        entry = BY_NAME[draw(st.sampled_from(COMMANDS))]
        pieces.append(draw(st.sampled_from([entry.name, entry.name.upper()])))
        if entry.read:
            pieces.append(draw(st.sampled_from(MESH)))
        for arg in args_of(entry.syntax):
            if arg.optional and draw(st.booleans()):
                continue
            count = draw(st.integers(0, 3)) if arg.kind == "ANY" else arg.count
            for _ in range(count):
                odd = draw(st.integers(0, 30)) == 0
                pieces.append(draw(st.sampled_from(SEPARATORS[:8])))
                pieces.append(draw(st.sampled_from(ARGS if odd else PLAIN[arg.kind])))
        pieces.append(draw(st.sampled_from(SEPARATORS[:7] if draw(st.integers(0, 9))
                                           else SEPARATORS)))
    return "".join(pieces)


def agree(text: str) -> bool:
    """Whether the twin parses ``text`` (and if so, the parser made the same of it)."""
    ours = parse_all(text, "f.mdl")
    theirs = twin.parse(text, "f.mdl")
    if theirs is not None:
        assert (list(ours.script.commands), ours.diagnostics) == theirs
    if not ours.diagnostics:
        assert theirs is not None, "the parser reads what the twin does not"
    return theirs is not None


@settings(max_examples=400, deadline=None)
@given(scripts())
def test_the_parser_and_its_twin_agree(text: str) -> None:
    agree(text)


@pytest.mark.parametrize(("form", "node"), FORMS, ids=[f for f, _ in FORMS])
def test_every_form_of_every_command_agrees(form: str, node: type) -> None:
    """Each command's forms parse in both, to the same node (so the property above compares
    every command's parse, not only the errors)."""
    assert agree(form)


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.stem)
def test_course_scripts_agree(path: Path) -> None:
    assert agree(path.read_text())


@pytest.mark.parametrize("text", [
    "save /*x\npush\n*/ pop", "sphere 0 0 0 5 /* a\nbox 1 2 3 4 5 6\n*/ pop",
    "push /*\nmove 1 2 3\n*/\npop", "/* a robot\n  by me */\npush\n/* x */ pop /*/ y */ box 1 2 3"
    " 4 5 6", "save a//b.png # c", "mesh :a/*b.obj", "sphere 0 0 0 5 .5", "rotate .5 30",
    "move 1 2 3\nrotate x 30 k\nsphere shiny 0 0 0 5 cs", "vary k 0 9 0 1 sine in\nframes 10",
    "frames 10 vary k 0 9 0 1\nheart\nbox 0 0 0 1 1 1",
    "texture a.png 0 0 0 1 0 0 1 1 0 0 1 0\npush", "quit now",
    "move 1-2 3", "box 1 2 3 4 5 6\nend\nsphre 1 2", "sphere box 1 2 3 4", "line 1 2 3 box 4 5 6",
    "finish c reflect .5 shine 20", "mesh teapot.obj cs", "tween 0 9 start end", "PUSH Pop"])
def test_the_odd_corners_agree(text: str) -> None:
    assert agree(text)


def test_nodes_and_programs_are_slotted_and_pickle() -> None:
    program = compile_source("constants c 1 1 1 1 1 1 1 1 1\nsphere c 0 0 0 5\nsave a.png")
    assert all(not hasattr(op, "__dict__") for op in program.ops)
    again = pickle.loads(pickle.dumps(program))
    assert again.ops == program.ops and dataclasses.fields(again) == dataclasses.fields(program)


@pytest.mark.parametrize("legacy", [False, True])
def test_compiling_leaves_no_cyclic_garbage(legacy: bool) -> None:
    """Every object of a compile is freed by its reference count: the collector finds no
    cycle to break (a dict of the analyzer's own bound methods was one, holding the whole
    syntax tree until a full collection)."""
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
    """Python's case-insensitive matching takes ``ſ`` for ``s``, ``ı`` for ``i``, the Kelvin
    sign for ``k``; the course's lexer is ASCII: they are unknown words, with the word as
    written in the message."""
    with pytest.raises(CompileError) as err:
        compile_source(text, "f.mdl")
    assert all(d.span is not None for d in err.value.diagnostics if d.is_error)
    assert twin.parse(text) is None
    if text.startswith("con"):
        assert "unknown command 'conſtants'" in str(err.value)
