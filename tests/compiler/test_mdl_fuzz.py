"""Whatever the input, compile_* raise nothing but CompileError, and spans point into the file."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from moviola.compiler import CompileError, compile_file, compile_source, tokenize
from moviola.compiler.commands import COMMANDS

CORPUS = [p.read_text() for p in sorted((Path(__file__).parent / "corpus").glob("*.mdl"))]
WORDS = [*COMMANDS, "x", "y", "z", "k", "shiny", "flat", "phong", "ease_in", ":", ":teapot",
         "1", "-2.5", ".5", "4.", "+3", "1e-3", "1e999", "-1e400", "9" * 400, "nan", "inf",
         "//", "#", "\n", "@", "\x00", "out/a.png", "1.2.3", "3x", "é", "\t", "\r\n",
         "/*", "*/", "end", "quit", "mesh teapot", "tetra", "sine_in_out"]


def check(text: str) -> None:
    for skip_unknown in (False, True):
        try:
            diagnostics = list(compile_source(text, "f.mdl", skip_unknown=skip_unknown).warnings)
            assert not any(d.is_error for d in diagnostics)
        except CompileError as err:
            assert any(d.is_error for d in err.diagnostics)
            str(err)  # rendering never fails either
            diagnostics = err.diagnostics
        lines = text.split("\n")
        for d in diagnostics:
            if d.span is None:
                continue
            assert 1 <= d.span.line <= len(lines), d
            assert 1 <= d.span.col <= len(lines[d.span.line - 1]) + 1, d


@given(st.lists(st.sampled_from(WORDS), max_size=60).map(" ".join))
def test_token_soup(text: str) -> None:
    check(text)


@st.composite
def mutated(draw: st.DrawFn) -> str:
    tokens = draw(st.sampled_from(CORPUS)).split(" ")
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(tokens) - 1))
        action = draw(st.sampled_from(["delete", "duplicate", "swap", "bytes", "huge", "word"]))
        if action == "delete":
            del tokens[i]
        elif action == "duplicate":
            tokens.insert(i, tokens[i])
        elif action == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif action == "bytes":
            tokens[i] = draw(st.text(max_size=8))
        elif action == "huge":
            tokens[i] = draw(st.sampled_from(["1e309", "-" + "9" * 500, "1" * 5000]))
        else:
            tokens[i] = draw(st.sampled_from(WORDS))
        if not tokens:
            tokens = ["push"]
    return " ".join(tokens)


@given(mutated())
def test_mutated_corpus(text: str) -> None:
    check(text)


@given(st.text(max_size=200))
def test_arbitrary_text(text: str) -> None:
    check(text)
    tokenize(text)


@settings(max_examples=50)
@given(st.binary(max_size=200))
def test_arbitrary_bytes_from_a_file(tmp_path_factory: object, data: bytes) -> None:
    path = Path(str(tmp_path_factory.mktemp("fuzz"))) / "f.mdl"  # type: ignore[attr-defined]
    path.write_bytes(data)
    try:
        compile_file(path)
    except CompileError as err:
        assert err.diagnostics


def test_big_inputs() -> None:
    check("push " * 20_000 + "pop " * 20_000)  # deep nesting is just a counter
    check("sphere " + "1 " * 200_000)  # one command with far too many numbers
    check("@" * 1_000_000)  # a 1 MB line of junk
    check("sphre 1 2 3 4\n" * 2_000)  # many errors: capped, with a note
    check("move 1 2 3\n" * 100_000 + "pop")  # 400k tokens, one error at the end
