"""Positions and the source map, against lines and columns counted the slow way."""

from __future__ import annotations

import pickle
import sys
from concurrent.futures import ThreadPoolExecutor

from hypothesis import given
from hypothesis import strategies as st

from moviola.compiler import compile_source
from moviola.diagnostics import Span
from moviola.source_map import SourceMap, end_of, pos, start_of


def slow_span(file: str, text: str, start: int, end: int) -> Span:
    """Line and column by counting every line break before ``start``."""
    line = text.count("\n", 0, start) + 1
    col = start - (text.rfind("\n", 0, start) + 1) + 1
    return Span(file, line, col, line, col + end - start)


@st.composite
def places(draw: st.DrawFn) -> tuple[str, int, int]:
    text = draw(st.text(st.sampled_from("ab \n\t\u00e9"), max_size=60))
    start = draw(st.integers(0, len(text)))
    end = draw(st.integers(start, len(text)))
    return text, start, end


@given(places())
def test_a_position_is_its_start_and_end(place: tuple[str, int, int]) -> None:
    text, start, end = place
    at = pos(start, end)
    assert (start_of(at), end_of(at)) == (start, end)
    assert SourceMap("f.mdl", text).span(at) == slow_span("f.mdl", text, start, end)


def test_a_line_break_belongs_to_the_line_it_ends() -> None:
    source = SourceMap("f.mdl", "ab\ncd\n")
    assert [source.line(pos(i, i)) for i in range(6)] == [1, 1, 1, 2, 2, 2]


def test_covering_spans_one_line_only() -> None:
    source = SourceMap("f.mdl", "vary k 0 50\nx 9")
    first, last, other = pos(7, 8), pos(9, 11), pos(14, 15)
    assert source.span(source.covering(first, last) or 0) == Span("f.mdl", 1, 8, 1, 12)
    assert source.covering(first, other) == first
    assert source.covering(None, last) is None


def test_a_program_names_where_each_op_is_even_pickled() -> None:
    program = compile_source("push\n  sphere 0 0 0 10\npop\n", "s.mdl")
    again = pickle.loads(pickle.dumps(program))
    assert [again.where(op) for op in again.ops] == [
        Span("s.mdl", 1, 1, 1, 5), Span("s.mdl", 2, 3, 2, 9), Span("s.mdl", 3, 1, 3, 4)]


@given(st.lists(st.integers(0, 200_000), min_size=1, max_size=6))
def test_lines_counted_so_far_answer_in_any_order(offsets: list[int]) -> None:
    text = "".join(f"{'x' * (k % 7)}\n" for k in range(50_000))  # over 3 chunks of counting
    source = SourceMap("f.mdl", text)
    for offset in offsets:
        at = min(offset, len(text))
        assert source.span(pos(at, at)) == slow_span("f.mdl", text, at, at)


def test_threads_asking_at_once_all_get_the_right_lines() -> None:
    """A render's frames share their program's map, each on its own thread."""
    text = "".join(f"{'x' * (k % 5)}\n" for k in range(300_000))
    source = SourceMap("f.mdl", text)
    offsets = [(k * 7919) % len(text) for k in range(2_000)]

    def ask(first: int) -> list[tuple[int, int]]:
        return [source.span(pos(o, o))[1:3] for o in offsets[first::8]]

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # threads switch as often as they can
    try:
        with ThreadPoolExecutor(8) as pool:
            got = list(pool.map(ask, range(8)))
    finally:
        sys.setswitchinterval(interval)
    for first, answers in enumerate(got):
        assert answers == [slow_span("f.mdl", text, o, o)[1:3] for o in offsets[first::8]]
